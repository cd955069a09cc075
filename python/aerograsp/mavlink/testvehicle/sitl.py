"""``aerograsp sitl``: a MAVLink *test vehicle* - the core's simulator and SE(3) controller
behind an ArduCopter-like endpoint (:mod:`.sitl_endpoint`, :mod:`.copter_model`).

It exists so that ``aerograsp fly`` can be tested end to end without installing a flight
stack. It is not one: no estimator, no failsafes (but PX4's offboard loss), no parameters,
no missions - only what ``fly`` needs (modes, arming, takeoff, position targets,
telemetry), answered like ArduCopter or, with ``--flavour px4``, like PX4. Fly a plan on
ArduPilot or PX4 SITL to test against a real flight stack.
"""
from __future__ import annotations

import argparse
import math
import signal
import sys
from pathlib import Path

from ... import _core
from ..options import positive

#: The test vehicle's physics and controller rates, Hz: from the closed-loop simulation's
#: lowest step rate (``simulation.physics_rate``) to the fastest the endpoint keeps up with in
#: real time (each step is one simulator and one controller call in Python).
PHYSICS_RATE_RANGE = (500.0, 10000.0)


def _vehicle(path: "str | None") -> "_core.VehicleParams":
    """The model: plan.json's resolved vehicle, a scenario's, or the core's default."""
    if path is None:
        return _core.default_vehicle()
    from ...planning import vehicle_from_dict

    p = Path(path)
    if not p.exists():
        raise _core.InvalidParameterError(f"--vehicle: {path} does not exist (a plan directory, its plan.json or "
                                          "a scenario file)", "--vehicle")
    if p.is_dir():
        p = p / "plan.json"
    if p.suffix == ".json" and p.name == "plan.json":
        from ...io.plan_files import read_plan_summary

        return vehicle_from_dict(read_plan_summary(p)["vehicle"])
    from ...scenario import load_scenario

    return vehicle_from_dict(load_scenario(p).vehicle)


def _home(text: "str | None"):
    from .sitl_endpoint import Home

    if text is None:
        return Home()
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values) or not -90 <= values[0] <= 90:
        raise _core.InvalidParameterError(f"--home: expected LAT,LON,ALT (deg, deg, m), got {text!r}", "--home")
    return Home(*values)


def _parameters(args: argparse.Namespace):
    """The parameter store: ArduCopter's defaults for the ardupilot flavour, PX4's for px4."""
    from .parameters import ARDUPILOT_SITL_SENSOR_LAGS, PX4_DEFAULTS, PX4_SITL_SENSORS, ParameterStore

    refused = frozenset(n.strip() for n in (args.refuse_param or "").split(",") if n.strip())
    store = ParameterStore(refused=refused)
    if args.flavour == "px4":
        store = ParameterStore(values=dict(PX4_DEFAULTS), refused=refused)
    if getattr(args, "sitl_sensor_lags", False):
        store.values.update(PX4_SITL_SENSORS if args.flavour == "px4" else ARDUPILOT_SITL_SENSOR_LAGS)
    unknown = sorted(refused - set(store.values))
    if unknown:
        raise _core.InvalidParameterError(f"--refuse-param: no such parameter {unknown[0]!r} "
                                          f"(known: {', '.join(sorted(store.values))})", "--refuse-param")
    return store


def run(args: argparse.Namespace) -> int:
    """The ``sitl`` command handler; serves until SIGINT/SIGTERM or --duration."""
    # Imported here: the simulator bindings and pymavlink load only when the vehicle runs.
    from .copter_model import SimulatedCopter
    from .sitl_endpoint import PROFILES, SitlEndpoint

    speedup = positive(args.speedup, "--speedup")
    rate = positive(args.physics_rate, "--physics-rate")
    if not PHYSICS_RATE_RANGE[0] <= rate <= PHYSICS_RATE_RANGE[1]:
        raise _core.InvalidParameterError(f"--physics-rate: must be in [{PHYSICS_RATE_RANGE[0]:g}, "
                                          f"{PHYSICS_RATE_RANGE[1]:g}] Hz, got {rate:g}", "--physics-rate")
    duration = math.inf if args.duration is None else positive(args.duration, "--duration")
    if not 1 <= args.system_id <= 255:
        raise _core.InvalidParameterError(f"--system-id: must be in [1, 255], got {args.system_id}", "--system-id")
    copter = SimulatedCopter(_vehicle(args.vehicle), physics_rate=rate)
    home, parameters = _home(args.home), _parameters(args)  # their own errors, before the endpoint's
    try:
        endpoint = SitlEndpoint(args.listen, copter, speedup=speedup, home=home, system_id=args.system_id,
                                profile=PROFILES[args.flavour], parameters=parameters)
    except Exception as exc:  # pymavlink raises anything from ValueError to OSError for a bad URL
        raise _core.InvalidParameterError(f"--listen: cannot open {args.listen!r}: {exc}", "--listen") from None

    def stop(signum, frame) -> None:  # a clean exit on Ctrl-C and on `kill`
        endpoint.stopped = True
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    if not args.quiet:
        print(f"[sitl] test vehicle (not a flight stack) on {args.listen}, system {args.system_id}, "
              f"speed-up {speedup:g}, physics {rate:g} Hz", file=sys.stderr, flush=True)
    else:
        endpoint.log = lambda text: None
    try:
        endpoint.run(duration)
    finally:
        endpoint.close()
    return 0


def register(subparsers: "argparse._SubParsersAction") -> None:
    """Add the ``sitl`` subcommand to the ``aerograsp`` parser."""
    p = subparsers.add_parser(
        "sitl", help="run a MAVLink test vehicle (simulator + SE(3) controller; not a flight stack)",
        description="A MAVLink test vehicle for `aerograsp fly`: the closed-loop simulator and the geometric "
                    "SE(3) controller behind an endpoint that answers like ArduCopter (HEARTBEAT as a "
                    "quadrotor with ArduCopter mode numbers; SET_MODE / MAV_CMD_DO_SET_MODE, arm/disarm, "
                    "MAV_CMD_NAV_TAKEOFF with COMMAND_ACK; SET_POSITION_TARGET_LOCAL_NED followed in GUIDED; "
                    "LOCAL_POSITION_NED, ATTITUDE, GLOBAL_POSITION_INT). It starts landed and disarmed in "
                    "STABILIZE at the local origin. A test vehicle, not a flight stack: no estimator, no "
                    "failsafes.",
        epilog="Pair it with fly: `aerograsp sitl --listen udpin:127.0.0.1:14560` and "
               "`aerograsp fly PLAN_DIR --connect udpout:127.0.0.1:14560 --autopilot ardupilot`. "
               "Exit codes: 0 stopped (SIGINT, SIGTERM or --duration), 2 bad option.")
    p.add_argument("--listen", required=True, metavar="URL",
                   help="pymavlink URL to serve on, e.g. udpin:127.0.0.1:14560 (answers whoever talks to it)")
    p.add_argument("--speedup", type=float, default=1.0, metavar="K",
                   help="run simulation time K times faster than the wall clock (default 1); give fly the same "
                        "--speedup")
    p.add_argument("--physics-rate", type=float, default=500.0, metavar="HZ",
                   help="physics and controller rate, Hz, in [500, 10000] (default 500)")
    p.add_argument("--vehicle", metavar="PATH",
                   help="take the vehicle model from a plan directory / plan.json or a scenario file "
                        "(default: the core's default vehicle)")
    p.add_argument("--home", metavar="LAT,LON,ALT", help="geodetic position of the local origin for "
                   "GLOBAL_POSITION_INT (default -35.363261,149.165230,584)")
    p.add_argument("--system-id", type=int, default=1, metavar="ID", help="MAVLink system id (default 1)")
    p.add_argument("--flavour", choices=("ardupilot", "px4"), default="ardupilot",
                   help="answer like ArduCopter (default) or like PX4 (its mode numbers, OFFBOARD granted only "
                        "to a running setpoint stream, no takeoff command: it lifts off in OFFBOARD)")
    p.add_argument("--refuse-param", metavar="NAMES",
                   help="comma-separated parameters whose PARAM_SET the vehicle does not take (it answers with "
                        "the old value), to exercise fly's handling of a refused write")
    p.add_argument("--sitl-sensor-lags", action="store_true",
                   help="also have the sensor lag and noise parameters of the flavour's SITL (they change nothing "
                        "here): ardupilot SIM_GPS1_LAG_MS 100, SIM_BARO_DELAY 0, GPS1_DELAY_MS 0, EK3_HGT_DELAY 60, "
                        "SIM_GPS1_VERR_X/Y 0, SIM_GPS1_ACC 0.3, SIM_BARO_RND 0, EK3_VELNE_M_NSE 0.3, EK3_POSNE_M_NSE 0.5, "
                        "EK3_ALT_M_NSE 2; px4 (SIH) SENS_EN_GPSSIM 1, SENS_EN_BAROSIM 1, EKF2_GPS_DELAY 0, "
                        "EKF2_BARO_DELAY 0, EKF2_NOAID_NOISE 10, EKF2_BARO_NOISE 3.5")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S s of simulation time")
    p.add_argument("-q", "--quiet", action="store_true", help="no log lines on stderr")
    p.set_defaults(handler=run)


__all__ = ["register", "run"]
