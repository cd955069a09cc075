"""One grasp flown on the real ArduCopter SITL (ArduPilot's Copter firmware and its physics).

Paper example (a)'s boundary states and target with ``vehicle: {preset: arducopter_sitl}``,
planned with defaults, flown by ``aerograsp fly --configure-autopilot`` (the default
control path) at speed-up 1; over the closure window the gripper must stay within the issue's
5 cm and 0.1 m/s of the target by the autopilot's estimate (LOCAL_POSITION_NED + ATTITUDE,
stamped by the autopilot), and within a looser bound by the simulator's truth (SIM_STATE, which
has no stamp of its own: see TRUTH_BOUND), and
every parameter set for the flight must be back afterwards (read by a second client on the
SITL's SERIAL1 port, independently of fly).

The SITL is found at ``AEROGRASP_ARDUCOPTER`` or ``../shared/sitl/ardupilot`` relative to the
repository root; where neither holds one, this test alone is skipped with one line saying so.
A free instance is picked (-I N: SERIAL0 tcp 5760 + 10 N) so parallel runs do not collide.
About 90 s wall (the EKF needs ~40 s before the vehicle can arm).
"""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[3]
HOST = "127.0.0.1"
#: The issue's requirement over the closure window (m, m/s), asserted on the autopilot's own
#: estimate. With the EKF told the SITL's sensor lags and noise (GPS1_DELAY_MS 115,
#: EK3_HGT_DELAY 0, EK3_VELNE_M_NSE 0.05, EK3_POSNE_M_NSE 0.3, EK3_ALT_M_NSE 0.1), the drag
#: tilt's gripper swing taken out of the centre's reference and vertical gains 30, 11, 10,
#: paper (a) measured 0.030-0.033 m and 0.070-0.075 m/s by the estimate in every flight at loads
#: up to 4.4 (docs/flying-ardupilot.md): margins of 1.5x and 1.3x. This test beside two other
#: flights once had its process starved for 60 ms in the window, and the late attitude target
#: shook the gripper to 0.118 m/s; the suite runs it alone.
ESTIMATE_BOUND = (0.05, 0.10)
#: The bound by the simulator's truth (m, m/s). The truth measured 0.028-0.036 m and
#: 0.059-0.081 m/s in the same flights, within the requirement too, but SIM_STATE carries no
#: timestamp: fly stamps it on arrival, and in the starved flight above its rows read 0.069 m
#: while the SITL's own log had the truth within 2.1 cm of the estimate. The truth bound leaves
#: room for that and still catches a regression to the 0.10 m / 0.21 m/s of an EKF told the
#: wrong GPS lag (100 ms), to GUIDED's own position path and to unconfigured limits (0.2-1.4 m);
#: the sensor rows themselves are checked below (SENSOR_LAGS).
TRUTH_BOUND = (0.09, 0.20)


def sitl_dir() -> "Path | None":
    """Where the ArduCopter SITL is (start.sh and the arducopter binary), or None."""
    for candidate in (os.environ.get("AEROGRASP_ARDUCOPTER"), str(ROOT.parent / "shared" / "sitl" / "ardupilot")):
        if candidate and (Path(candidate) / "start.sh").is_file() and (Path(candidate) / "arducopter").is_file():
            return Path(candidate)
    return None


def _port_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((HOST, port))
        except OSError:
            return False
    return True


def free_instance() -> int:
    """An instance whose three TCP ports (5760 + 10 N, +2, +3) are all free."""
    for n in range(5, 60):
        if all(_port_free(5760 + 10 * n + k) for k in (0, 2, 3)):
            return n
    raise RuntimeError("no free ArduCopter SITL instance (ports 5810..6353 all taken)")


def aerograsp(*args: str):
    return [sys.executable, "-m", "aerograsp.cli", *map(str, args)]


def read_parameters(port: int, names):
    """Parameters read over MAVLink by a second client (SERIAL1), independently of fly."""
    from aerograsp.mavlink.transport.dialect import mavutil

    client = mavutil.mavlink_connection(f"tcp:{HOST}:{port}", source_system=252)
    values, deadline = {}, time.monotonic() + 30
    try:
        client.wait_heartbeat(timeout=10)
        while len(values) < len(names) and time.monotonic() < deadline:
            for name in names:
                if name not in values:
                    client.mav.param_request_read_send(1, 1, name.encode(), -1)
            msg = client.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.5)
            while msg is not None:
                values[msg.param_id] = round(msg.param_value, 5)
                msg = client.recv_match(type="PARAM_VALUE", blocking=False)
    finally:
        client.close()
    return values


@pytest.fixture
def arducopter(tmp_path):
    where = sitl_dir()
    if where is None:
        print("\nArduCopter SITL not found (AEROGRASP_ARDUCOPTER unset, no ../shared/sitl/ardupilot): "
              "skipping the SITL grasp test")
        pytest.skip("ArduCopter SITL not found (set AEROGRASP_ARDUCOPTER)")
    instance = free_instance()
    started = subprocess.run(["bash", str(where / "start.sh"), "-I", str(instance), "-s", "1", "-d",
                              str(tmp_path / "sitl")], capture_output=True, text=True, timeout=60)
    assert started.returncode == 0, started.stderr
    pid = int(started.stdout.strip().splitlines()[-1])
    try:
        yield 5760 + 10 * instance
    finally:
        try:
            os.kill(pid, 15)
        except ProcessLookupError:
            pass


#: ArduCopter's defaults of the parameters fly sets (the SITL starts from them).
DEFAULTS = {"ANGLE_MAX": 3000.0, "ATC_INPUT_TC": 0.15, "GUID_OPTIONS": 0.0, "ATC_ANGLE_BOOST": 1.0,
            "GUID_TIMEOUT": 3.0, "GPS1_DELAY_MS": 0.0, "EK3_HGT_DELAY": 60.0, "EK3_VELNE_M_NSE": 0.3,
            "EK3_POSNE_M_NSE": 0.5, "EK3_ALT_M_NSE": 2.0}
#: What the EKF is told for the flight: the SITL's own SIM_GPS1_LAG_MS (+ 15 ms to the EKF) and
#: SIM_BARO_DELAY (start.sh's copter.parm leaves them at ArduPilot's SITL defaults, 100 ms and 0 ms),
#: and its noise-free GPS velocity and barometer at EKF3's floors (0.05 m/s, 0.1 m), the GPS
#: position at the accuracy the simulated receiver reports (SIM_GPS1_ACC 0.3 m).
SENSOR_LAGS = {"GPS1_DELAY_MS": 115.0, "EK3_HGT_DELAY": 0.0, "EK3_VELNE_M_NSE": 0.05, "EK3_POSNE_M_NSE": 0.3,
               "EK3_ALT_M_NSE": 0.1}


def test_a_grasp_on_the_arducopter_sitl_keeps_the_gripper_at_the_target(arducopter, tmp_path):
    scenario = yaml.safe_load((ROOT / "examples" / "paper_a.yaml").read_text())
    scenario["vehicle"] = {"preset": "arducopter_sitl"}
    (tmp_path / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    plan = tmp_path / "plan"
    done = subprocess.run(aerograsp("plan", tmp_path / "scenario.yaml", "-o", plan, "-q"), capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    flown = subprocess.run(aerograsp("fly", plan, "--connect", f"tcp:{HOST}:{arducopter}", "--autopilot", "ardupilot",
                                     "--configure-autopilot", "-o", tmp_path / "out"),
                           capture_output=True, text=True, timeout=170)
    assert flown.returncode == 0, flown.stderr[-3000:]
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())
    gripper, velocity = summary["gripper_to_target_m"], summary["gripper_velocity_error_m_s"]
    print(f"\nArduCopter SITL grasp ({summary['control']}): gripper to target max {gripper['estimate']['max']:.3f} m "
          f"(truth {gripper['truth']['max']:.3f} m), velocity error max {velocity['estimate']['max']:.3f} m/s "
          f"(truth {velocity['truth']['max']:.3f} m/s)")
    for source, (position_bound, velocity_bound) in (("estimate", ESTIMATE_BOUND), ("truth", TRUTH_BOUND)):
        assert gripper[source]["samples"] >= 10, summary
        assert gripper[source]["max"] <= position_bound, (source, gripper)
        assert velocity[source]["max"] <= velocity_bound, (source, velocity)
    assert summary["autopilot_parameters"]["set"] == pytest.approx({**summary["autopilot_parameters"]["set"],
                                                                     **SENSOR_LAGS})
    assert summary["autopilot_parameters"]["restored"] is True
    assert read_parameters(arducopter + 2, list(DEFAULTS)) == pytest.approx(DEFAULTS, abs=1e-4)
