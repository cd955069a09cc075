"""One grasp flown on the real PX4 SITL (SIH): `aerograsp fly --autopilot px4 --configure-autopilot`.

The SITL is found at ``$AEROGRASP_PX4_SITL`` or ``<repo>/../shared/sitl/px4`` (its
``start.sh``); where neither exists this test alone is skipped, with one line saying so.
It starts its own PX4 on a free instance (ports 14540 + i ...) in a fresh run directory
(default parameters), and kills it afterwards. About 35 s of wall time.

Checked independently of fly: the exit code and flight.json's status; the autopilot's
parameters, read back over MAVLink by a second client after the flight, are PX4's defaults
again (fly set and restored them); the closure window's gripper-to-target error, from the
estimate and from the simulator's truth, is measured and within bounds that every measured
flight met (GRIPPER_BOUND; docs/flying-px4.md gives the figures).
"""
from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: What fly sets on PX4 for this plan and must restore (PX4 defaults in a fresh run directory).
RESTORED = {"MPC_XY_P": 0.95, "MPC_XY_VEL_P_ACC": 1.8, "MPC_TILTMAX_AIR": 45.0, "MPC_Z_VEL_MAX_DN": 1.5}
#: Gripper-to-target bounds over the closure asserted here, m (estimate, truth). Not the grasp's
#: 10 cm, which this SITL does not reach (its estimator, docs/flying-px4.md: 0.15-0.61 m by the
#: estimate, 0.31-1.03 m by the truth on the paper's plans): bounds that every measured flight
#: met and that a flight gone wrong (a frame or sign error, a limit left unconfigured, a stale
#: clock) exceeds by metres.
GRIPPER_BOUND = {"estimate": 0.8, "truth": 1.5}

SCENARIO = """\
name: px4-sitl-test
vehicle: {preset: px4_sih_quadx}
gripper: {alpha: 0.7853981633974483, beta: 2.6, rho: 0.35, grasp_time_min: 0.5}
start: {position: [0, 2, 3], yaw: -2.356194490192345}
goal: {position: [0, -2, 3], yaw: -2.356194490192345}
target: {position: [0, 0, 0.478], velocity: [0, 1, 0], timing: free}
planner: {maneuvers: [horizontal_ccw, horizontal_cw, vertical], rotor_speed_margin: 0.2}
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


def free_instance() -> int:
    """A PX4 instance in 2..9 whose UDP ports (ours and PX4's own) are all free."""
    for i in range(2, 10):
        ports = (14540 + i, 14580 + i, 18570 + i, 14280 + i, 13030 + i, 19450 + i)
        if all(_udp_free(p) for p in ports) and not Path(f"/tmp/px4-sock-{i}").exists():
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


@pytest.fixture
def px4(tmp_path):
    sitl = find_sitl()
    if sitl is None:
        pytest.skip("PX4 SITL not found (../shared/sitl/px4 or $AEROGRASP_PX4_SITL): PX4 flight test skipped")
    instance = free_instance()
    out = subprocess.run(["bash", str(sitl / "start.sh"), "-i", str(instance), "-d", str(tmp_path / "px4")],
                         capture_output=True, text=True, timeout=60, check=True)
    pid = int(out.stdout.strip().splitlines()[-1])
    try:
        yield 14540 + instance
    finally:
        os.kill(pid, signal.SIGTERM)
        for _ in range(50):
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            os.kill(pid, signal.SIGKILL)


def test_a_grasp_flown_on_px4_sitl(px4, tmp_path):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(SCENARIO)
    subprocess.run(aerograsp("plan", scenario, "-o", tmp_path / "plan", "-q"), check=True, timeout=120)
    done = subprocess.run(aerograsp("fly", tmp_path / "plan", "--connect", f"udpin:0.0.0.0:{px4}", "--autopilot",
                                    "px4", "--configure-autopilot", "-o", tmp_path / "out"),
                          capture_output=True, text=True, timeout=150)
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())
    assert summary["status"] == "completed"
    assert summary["autopilot_parameters"]["restored"] is True
    for source in ("estimate", "truth"):
        error = summary["gripper_to_target_m"][source]
        assert error["samples"] > 10, (source, error)
        assert math.isfinite(error["max"]) and error["max"] <= GRIPPER_BOUND[source], (
            source, summary["gripper_to_target_m"])
    after = read_parameters(px4, list(RESTORED))
    assert after.keys() == RESTORED.keys(), after
    for name, default in RESTORED.items():
        assert math.isclose(after[name], default, rel_tol=1e-5), (name, after[name])
