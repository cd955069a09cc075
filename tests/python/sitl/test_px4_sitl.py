"""One grasp flown three times on the real PX4 SITL (SIH): `aerograsp fly --autopilot px4 --configure-autopilot`,
on SIH's simulated GPS, then with `--external-position sitl-truth` (the motion-capture stand-in),
then the same with `--control attitude` (aerograsp's own SE(3) loop instead of PX4's position
controller).

The SITL is found at ``$AEROGRASP_PX4_SITL`` or ``<repo>/../shared/sitl/px4`` (its
``start.sh``); where neither exists this test alone is skipped, with one line saying so.
It starts its own PX4 on a free instance (ports 14540 + i ...; ``$AEROGRASP_PX4_INSTANCE``
picks one on a shared machine) in a fresh run directory
(default parameters), sets the two parameters EKF2 reads at boot only (BOOT_PARAMETERS),
restarts it, and kills it afterwards. About 80 s of wall time (two runs, load 1.3-2.5).

Checked independently of fly: the exit codes and flight.json's status; the autopilot's
parameters, read back over MAVLink by a second client after the flights, are PX4's defaults
again (fly set and restored them; the integer ones decoded from PX4's bytewise encoding here);
the closure window's gripper-to-target error, from the estimate and from the simulator's
truth, is measured and within bounds that every measured flight met (GRIPPER_BOUND,
EXTERNAL_BOUND; docs/flying-px4.md gives the figures).
"""
from __future__ import annotations

import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
#: What fly sets on PX4 for this plan and must restore (PX4 defaults in a fresh run directory).
RESTORED = {"MPC_XY_P": 0.95, "MPC_XY_VEL_P_ACC": 1.8, "MPC_TILTMAX_AIR": 45.0, "MC_ROLL_P": 4.0,
            "EKF2_ACC_NOISE": 0.35, "EKF2_EV_CTRL": 0, "EKF2_HGT_REF": 1, "EKF2_GPS_CTRL": 7}
INTEGER_PARAMETERS = ("EKF2_EV_CTRL", "EKF2_HGT_REF", "EKF2_GPS_CTRL")
#: Read by EKF2 at boot only: set before the flights (a restart), as docs/flying-px4.md does.
BOOT_PARAMETERS = {"EKF2_DELAY_MAX": 30.0, "EKF2_EV_DELAY": 15.0}
#: Gripper-to-target bounds over the closure asserted here, m (estimate, truth), on SIH's GPS.
#: Not the grasp's 10 cm, which this SITL's estimator does not allow (docs/flying-px4.md: the
#: paper's plans 0.07-0.26 m by the estimate, 0.15-0.57 m by the truth; this test's plan
#: 0.20-0.22 / 0.39-0.47 m in 3 runs, 0.18-0.22 / 0.38-0.40 m in 2 more with the drag tilt and
#: the drag-aware tilt limit): bounds that every measured flight met with about 0.2 / 0.25 m to
#: spare, and that a flight gone wrong (a frame or sign error, a limit left unconfigured, a
#: stale clock) exceeds by metres. (Before the estimator tuning and attitude gains: 0.8 / 1.5 m;
#: then 0.5 / 0.9 m.)
GRIPPER_BOUND = {"estimate": 0.4, "truth": 0.7}
#: The same with the motion-capture stand-in (--external-position sitl-truth): estimate and
#: truth agree to a few cm and what is left is PX4's tracking (paper plans 0.09-0.52 m by the
#: estimate, 0.06-0.32 m by the truth, the worst a flight whose estimate lost the fixes for a
#: moment; this test's plan 0.11-0.12 / 0.11-0.18 m in 3 runs, 0.058-0.065 / 0.10-0.13 m in 2
#: more with the drag tilt and the drag-aware tilt limit): twice the worst measured, and more
#: than 0.1 m to spare (was 0.6 / 0.5 m).
EXTERNAL_BOUND = {"estimate": 0.3, "truth": 0.3}
#: The same on the attitude path (--control attitude, with the stand-in): this test's plan
#: 0.062 / 0.120 m and 0.106 / 0.094 m in 2 runs, the paper's plans 0.040-0.128 / 0.085-0.154 m
#: over 20 flights (docs/flying-px4.md, section 12): the stand-in's bound, more than twice the
#: worst measured, which a broken loop (a frame, sign or thrust-scale error) exceeds by metres.
ATTITUDE_BOUND = {"estimate": 0.3, "truth": 0.3}

SCENARIO = """\
name: px4-sitl-test
vehicle: {preset: px4_sih_quadx}
gripper: {alpha: 0.7853981633974483, beta: 2.6, rho: 0.35, grasp_time_min: 0.5}
start: {position: [0, 2, 3], yaw: -2.356194490192345}
goal: {position: [0, -2, 3], yaw: -2.356194490192345}
target: {position: [0, 0, 0.478], velocity: [0, 1, 0], timing: free}
planner: {maneuvers: [horizontal_ccw, horizontal_cw, vertical], rotor_speed_margin: 0.35}
"""


def find_sitl() -> "Path | None":
    env = os.environ.get("AEROGRASP_PX4_SITL")
    for candidate in ([Path(env)] if env else []) + [ROOT.parent / "shared" / "sitl" / "px4"]:
        if (candidate / "start.sh").is_file():
            return candidate
    return None


def _udp_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(("0.0.0.0", port))
        except OSError:
            return False
    return True


def _px4_listening(path: Path) -> bool:
    """Whether a PX4 serves its shell socket at ``path`` (PX4 leaves the file behind when it
    stops, and replaces a stale one when it starts: only a live listener takes the instance)."""
    if not path.exists():
        return False
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        try:
            s.connect(str(path))
        except OSError:
            return False
    return True


def free_instance() -> int:
    """A PX4 instance in 2..9 (or ``$AEROGRASP_PX4_INSTANCE`` alone, on a shared machine) whose
    UDP ports (ours and PX4's own) are all free."""
    wanted = os.environ.get("AEROGRASP_PX4_INSTANCE")
    for i in ([int(wanted)] if wanted else range(2, 10)):
        ports = (14540 + i, 14580 + i, 18570 + i, 14280 + i, 13030 + i, 19450 + i)
        if all(_udp_free(p) for p in ports) and not _px4_listening(Path(f"/tmp/px4-sock-{i}")):
            return i
    pytest.skip("no free PX4 SITL instance (2..9): every one has a port in use")


def aerograsp(*args: object) -> list:
    return [sys.executable, "-m", "aerograsp.cli", *map(str, args)]


def read_parameters(port: int, names: list) -> dict:
    """PX4's parameters as a second client reads them over MAVLink (independent of fly)."""
    from pymavlink import mavutil

    client = mavutil.mavlink_connection(f"udpin:0.0.0.0:{port}", source_system=250)
    try:
        assert client.wait_heartbeat(timeout=10) is not None
        values, deadline = {}, time.monotonic() + 20
        while len(values) < len(names) and time.monotonic() < deadline:
            for name in names:
                if name not in values:
                    client.mav.param_request_read_send(client.target_system, 1, name.encode(), -1)
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                msg = client.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.2)
                if msg is not None and msg.param_id in names:
                    values[msg.param_id] = msg.param_value
        return values
    finally:
        client.close()


def start_px4(sitl: Path, instance: int, run_dir: Path) -> int:
    out = subprocess.run(["bash", str(sitl / "start.sh"), "-i", str(instance), "-d", str(run_dir)],
                         capture_output=True, text=True, timeout=60, check=True)
    return int(out.stdout.strip().splitlines()[-1])


def stop_px4(pid: int) -> None:
    os.kill(pid, signal.SIGTERM)
    for _ in range(50):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(pid, signal.SIGKILL)


def set_boot_parameters(port: int, values: dict) -> None:
    """PARAM_SET (float parameters) with a second client, each confirmed by its PARAM_VALUE, then saved."""
    from pymavlink import mavutil

    client = mavutil.mavlink_connection(f"udpin:0.0.0.0:{port}", source_system=250)
    try:
        assert client.wait_heartbeat(timeout=20) is not None
        for name, value in values.items():
            for _ in range(10):
                client.mav.param_set_send(client.target_system, 1, name.encode(), value,
                                          mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
                msg = client.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
                if msg is not None and msg.param_id == name and math.isclose(msg.param_value, value):
                    break
            else:
                raise AssertionError(f"{name} = {value} not confirmed")
        # written to the run directory's parameters.bson now (PX4 saves on its own only later)
        client.mav.command_long_send(client.target_system, 1, mavutil.mavlink.MAV_CMD_PREFLIGHT_STORAGE, 0,
                                     1, 0, 0, 0, 0, 0, 0)
        ack = client.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
        assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED, ack
        time.sleep(1.0)
    finally:
        client.close()


@pytest.fixture
def px4(tmp_path):
    sitl = find_sitl()
    if sitl is None:
        pytest.skip("PX4 SITL not found (../shared/sitl/px4 or $AEROGRASP_PX4_SITL): PX4 flight test skipped")
    instance = free_instance()
    run_dir = tmp_path / "px4"
    pid = start_px4(sitl, instance, run_dir)
    try:
        # what EKF2 reads at boot only, for the external position (docs/flying-px4.md): set, then restart
        set_boot_parameters(14540 + instance, BOOT_PARAMETERS)
    finally:
        stop_px4(pid)
    pid = start_px4(sitl, instance, run_dir)
    try:
        yield 14540 + instance, run_dir
    finally:
        stop_px4(pid)


def fly(plan: Path, port: int, out: Path, *extra: str) -> dict:
    done = subprocess.run(aerograsp("fly", plan, "--connect", f"udpin:0.0.0.0:{port}", "--autopilot", "px4",
                                    "--configure-autopilot", "-o", out, *extra),
                          capture_output=True, text=True, timeout=150)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "flight.json").read_text())
    assert summary["status"] == "completed"
    assert summary["autopilot_parameters"]["restored"] is True
    return summary


def check_gripper(summary: dict, bound: dict) -> None:
    for source in ("estimate", "truth"):
        error = summary["gripper_to_target_m"][source]
        assert error["samples"] > 10, (source, error)
        assert math.isfinite(error["max"]) and error["max"] <= bound[source], (source, summary["gripper_to_target_m"])


def test_a_grasp_flown_on_px4_sitl(px4, tmp_path):
    port, run_dir = px4
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(SCENARIO)
    subprocess.run(aerograsp("plan", scenario, "-o", tmp_path / "plan", "-q"), check=True, timeout=120)
    # 1. on SIH's simulated GPS (PX4's own estimator, as a user flies it)
    check_gripper(fly(tmp_path / "plan", port, tmp_path / "gps"), GRIPPER_BOUND)
    # 2. with the motion-capture stand-in: the simulator's truth fed to EKF2 as external vision
    summary = fly(tmp_path / "plan", port, tmp_path / "ev", "--external-position", "sitl-truth")
    assert summary["external_position"]["fixes_sent"] > 500, summary["external_position"]
    assert not summary["autopilot_parameters"]["boot"]["warnings"], summary["autopilot_parameters"]["boot"]
    check_gripper(summary, EXTERNAL_BOUND)
    # PX4's default vertical closure loop (docs/flying-px4.md section 17) closed on every position
    # report of its window and kept to its bounds
    loop = summary["closure_loop"]
    assert loop is not None and loop["settings"]["ki_xy_1_s"] == 0.0 and loop["settings"]["ki_z_1_s"] > 0.0, loop
    assert loop["updates"] > 20 and loop["skipped_non_finite"] == 0, loop
    assert 0.0 < loop["peak_offset_m"] <= loop["settings"]["max_offset_m"] + 1e-9, loop
    assert loop["peak_rate_m_s"] <= loop["settings"]["max_rate_m_s"] + 1e-9, loop
    # 3. the same on aerograsp's own attitude loop: the start correction, the drag-aware tilt
    # limit and the loop's velocity window are PX4 defaults on this path
    summary = fly(tmp_path / "plan", port, tmp_path / "att", "--external-position", "sitl-truth",
                  "--control", "attitude")
    assert summary["control"] == "attitude" and summary["start_correction"] is not None, summary["start_correction"]
    assert summary["loop_gains"]["velocity_window_s"] > 0.0, summary["loop_gains"]
    check_gripper(summary, ATTITUDE_BOUND)
    after = read_parameters(port, list(RESTORED))
    assert after.keys() == RESTORED.keys(), after
    for name, default in RESTORED.items():
        value = after[name]
        if name in INTEGER_PARAMETERS:  # PX4 sends its integers bytewise in the float field
            value = struct.unpack("<i", struct.pack("<f", value))[0]
        assert math.isclose(value, default, rel_tol=1e-5), (name, value)
