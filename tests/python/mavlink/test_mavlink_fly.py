"""`aerograsp fly` against `aerograsp sitl` over real UDP sockets on 127.0.0.1 (free ports
picked at run time): a full flight of paper example (a) on the ArduPilot and the PX4
flavours, link loss, refused plans, wrong autopilot, no vehicle, and a mode change by
someone else. Both tools run as subprocesses;
the vehicle runs SPEEDUP times faster than real time to keep the file short."""
from __future__ import annotations

import csv
import json
import os
import select
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import List

import numpy as np
import pytest

from aerograsp import cli

ROOT = Path(__file__).resolve().parents[3]
SPEEDUP = 2.0  # 5 is too fast on a loaded 2-core machine: a starved process misses setpoints
HOST = "127.0.0.1"  # never any other address


def aerograsp(*args: str) -> List[str]:
    return [sys.executable, "-m", "aerograsp.cli", *map(str, args)]


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    # Example (a) planned to be flown: 10 % of the rotor-speed range kept for feedback
    # (paper_a_robust.yaml). The minimum-time plan of paper_a.yaml runs the rotors at their
    # bounds, and the test vehicle, which follows setpoints without the plan's snap, has
    # been seen to fall behind it in the dive and hit the ground (5.3 m tracking error).
    out = tmp_path_factory.mktemp("fly") / "paper_a"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_robust.yaml"), "-o", str(out), "-q"]) == 0
    return out


class Sitl:
    """`aerograsp sitl` on a free port, stopped (or killed) at the end."""

    def __init__(self, log: Path, flavour: str = "ardupilot", refuse: str = "", sensor_lags: bool = False) -> None:
        self.port = free_udp_port()
        self._log = open(log, "w")
        extra = (["--refuse-param", refuse] if refuse else []) + (["--sitl-sensor-lags"] if sensor_lags else [])
        self.proc = subprocess.Popen(aerograsp("sitl", "--listen", f"udpin:{HOST}:{self.port}", "--speedup", SPEEDUP,
                                               "--duration", 1200, "--flavour", flavour, *extra),
                                     stdout=self._log, stderr=subprocess.STDOUT)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        self._log.close()


@pytest.fixture
def sitl(tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log")
    yield vehicle
    vehicle.stop()


def fly_args(plan: Path, port: int, outdir: Path, *extra: str) -> List[str]:
    return aerograsp("fly", plan, "--connect", f"udpout:{HOST}:{port}", "--autopilot", "ardupilot",
                     "--speedup", SPEEDUP, "--approach-speed", 2.0, "--settle-time", 0.5, "--hold-time", 1.0,
                     "--heartbeat-timeout", 10, "--configure-autopilot", "--control", "position", "-o", outdir,
                     *extra)


def without(args: List[str], option: str) -> List[str]:
    return [a for a in args if a != option]


def read_parameters(port: int, names: List[str]) -> dict:
    """The test vehicle's parameters as a second client reads them over MAVLink (independent of fly)."""
    from aerograsp.mavlink.transport.dialect import mavutil

    client = mavutil.mavlink_connection(f"udpout:{HOST}:{port}", source_system=251)
    values, deadline = {}, time.monotonic() + 20
    try:
        while len(values) < len(names) and time.monotonic() < deadline:
            for name in names:
                if name not in values:
                    client.mav.param_request_read_send(1, 1, name.encode(), -1)
            msg = client.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.5)
            while msg is not None:
                values[msg.param_id] = msg.param_value
                msg = client.recv_match(type="PARAM_VALUE", blocking=False)
    finally:
        client.close()
    return {name: round(value, 5) for name, value in values.items()}  # PARAM_VALUE is a float32


def write_parameter(port: int, name: str, value: float) -> "float | None":
    """Set one of the test vehicle's parameters as a second client would; the value it echoes."""
    from aerograsp.mavlink.transport.dialect import mavlink, mavutil

    client = mavutil.mavlink_connection(f"udpout:{HOST}:{port}", source_system=251)
    deadline = time.monotonic() + 20
    try:
        while time.monotonic() < deadline:
            client.mav.param_set_send(1, 1, name.encode(), value, mavlink.MAV_PARAM_TYPE_REAL32)
            msg = client.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.5)
            if msg is not None and msg.param_id == name:
                return round(msg.param_value, 5)
    finally:
        client.close()
    return None


def test_fly_paper_example_a_on_the_test_vehicle(plan_dir, sitl, tmp_path):
    started = time.monotonic()
    done = subprocess.run(fly_args(plan_dir, sitl.port, tmp_path / "out", "-q"), capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())
    assert summary["status"] == "completed"
    overall, grasp = summary["tracking_error_m"], summary["grasp_tracking_error_m"]
    assert overall["samples"] > 100 and overall["max"] <= 0.1, overall  # 6-8 mm measured
    assert grasp["samples"] > 5 and grasp["max"] is not None and grasp["rms"] <= grasp["max"]
    plan = json.loads((plan_dir / "plan.json").read_text())
    assert summary["grasp_window"] == pytest.approx([plan["t_grasp"], plan["t_grasp"] + plan["grasp_duration"]])
    with open(tmp_path / "out" / "flight.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    stages = [r["stage"] for r in rows]
    assert {"takeoff", "approach", "settle", "plan", "hold"} <= set(stages)
    assert {r["phase"] for r in rows if r["stage"] == "plan"} == {"transfer_in", "grasp", "transfer_out"}
    print(f"\nflight: max {overall['max']:.3f} m, RMS {overall['rms']:.3f} m; grasp window max {grasp['max']:.3f} m, "
          f"RMS {grasp['rms']:.3f} m; {time.monotonic() - started:.1f} s wall")


#: The test vehicle's (ArduCopter's) defaults of the limits GUIDED shapes a plan with.
DEFAULTS = {"ANGLE_MAX": 3000.0, "WPNAV_ACCEL": 250.0, "PSC_JERK_XY": 5.0, "ATC_INPUT_TC": 0.15}


def _peak_tilt_deg(plan: Path) -> float:
    """The plan's largest tilt, from its CSV (computed here, not by fly)."""
    import math
    g = json.loads((plan / "plan.json").read_text())["vehicle"]["gravity"]
    with open(plan / "trajectory.csv", newline="") as fh:
        return max(math.degrees(math.atan2(math.hypot(float(r["ax"]), float(r["ay"])), float(r["az"]) + g))
                   for r in csv.DictReader(fh))


def test_limits_that_would_reshape_the_plan_refuse_it_before_arming(plan_dir, sitl, tmp_path):
    done = subprocess.run(without(fly_args(plan_dir, sitl.port, tmp_path / "out"), "--configure-autopilot"),
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 3, done.stderr
    line = [x for x in done.stderr.splitlines() if x.startswith("infeasible:")]
    assert len(line) == 1, done.stderr
    tilt = _peak_tilt_deg(plan_dir)
    assert tilt > 30.0  # the plan leans further than ANGLE_MAX 3000 cdeg allows
    for name, value in DEFAULTS.items():
        assert f"{name} is {value:g}" in line[0], line[0]
    assert "--configure-autopilot" in line[0]
    assert "[fly] armed" not in done.stderr and "takeoff" not in done.stderr
    assert json.loads((tmp_path / "out" / "flight.json").read_text())["setpoints_sent"] == 0
    assert read_parameters(sitl.port, list(DEFAULTS)) == DEFAULTS  # nothing was written


def test_configured_parameters_are_restored_after_the_flight(plan_dir, sitl, tmp_path):
    done = subprocess.run(fly_args(plan_dir, sitl.port, tmp_path / "out"), capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "set ANGLE_MAX 3000 -> " in done.stderr and "autopilot parameters restored" in done.stderr
    set_angle = json.loads((tmp_path / "out" / "flight.json").read_text())["autopilot_parameters"]["set"]["ANGLE_MAX"]
    assert set_angle >= 100 * _peak_tilt_deg(plan_dir)
    assert read_parameters(sitl.port, list(DEFAULTS)) == DEFAULTS


#: The EKF lags and noise of a vehicle with ArduPilot SITL's parameters (the test vehicle's
#: --sitl-sensor-lags): ArduPilot's defaults; fly tells the EKF SIM_GPS1_LAG_MS 100 + 15 ms,
#: SIM_BARO_DELAY 0, and the noise-free sensors' noise at EKF3's floors (SIM_GPS1_ACC for the position).
SENSOR_DEFAULTS = {"GPS1_DELAY_MS": 0.0, "EK3_HGT_DELAY": 60.0, "EK3_VELNE_M_NSE": 0.3, "EK3_POSNE_M_NSE": 0.5,
                   "EK3_ALT_M_NSE": 2.0}
SENSOR_TOLD = {"GPS1_DELAY_MS": 115.0, "EK3_HGT_DELAY": 0.0, "EK3_VELNE_M_NSE": 0.05, "EK3_POSNE_M_NSE": 0.3,
               "EK3_ALT_M_NSE": 0.1}


def test_a_sitl_sensor_lag_mismatch_is_reported_not_refused(plan_dir, tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log", sensor_lags=True)
    try:
        done = subprocess.run(without(fly_args(plan_dir, vehicle.port, tmp_path / "out"), "--configure-autopilot"),
                              capture_output=True, text=True, timeout=60)
        after = read_parameters(vehicle.port, list(SENSOR_DEFAULTS))
    finally:
        vehicle.stop()
    assert done.returncode == 3, done.stderr  # refused for the limits (ANGLE_MAX ...), not for the lags
    refusal = [x for x in done.stderr.splitlines() if x.startswith("infeasible:")]
    assert len(refusal) == 1 and "ANGLE_MAX is 3000" in refusal[0], done.stderr
    assert "GPS1_DELAY_MS" not in refusal[0] and "EK3_HGT_DELAY" not in refusal[0]
    assert "note: GPS1_DELAY_MS is 0, GPS1_DELAY_MS == 115" in done.stderr
    assert "note: EK3_HGT_DELAY is 60, EK3_HGT_DELAY == 0" in done.stderr
    assert "note: EK3_VELNE_M_NSE is 0.3, EK3_VELNE_M_NSE <= 0.05" in done.stderr
    assert after == pytest.approx(SENSOR_DEFAULTS)  # nothing written


def test_a_sitl_is_told_its_sensor_lags_for_the_flight_and_they_are_restored(plan_dir, tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log", sensor_lags=True)
    try:
        done = subprocess.run(fly_args(plan_dir, vehicle.port, tmp_path / "out"), capture_output=True, text=True,
                              timeout=120)
        after = read_parameters(vehicle.port, list(SENSOR_DEFAULTS))
    finally:
        vehicle.stop()
    assert done.returncode == 0, done.stderr
    assert "set GPS1_DELAY_MS 0 -> 115" in done.stderr and "set EK3_HGT_DELAY 60 -> 0" in done.stderr
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())["autopilot_parameters"]
    assert {k: summary["set"][k] for k in SENSOR_DEFAULTS} == pytest.approx(SENSOR_TOLD)
    assert summary["restored"] is True and after == pytest.approx(SENSOR_DEFAULTS)


def test_a_refused_parameter_write_aborts_and_restores_the_others(plan_dir, tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log", refuse="WPNAV_ACCEL")
    try:
        done = subprocess.run(fly_args(plan_dir, vehicle.port, tmp_path / "out"), capture_output=True, text=True,
                              timeout=120)
        after = read_parameters(vehicle.port, list(DEFAULTS))
    finally:
        vehicle.stop()
    assert done.returncode == 5, done.stderr
    assert "error: aborted: parameter WPNAV_ACCEL: writing" in done.stderr and "not confirmed" in done.stderr
    assert "[fly] armed" not in done.stderr
    assert after == DEFAULTS  # ANGLE_MAX and the rest were written back


def test_fly_on_the_px4_flavour(plan_dir, tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log", flavour="px4")
    try:
        # the test vehicle holds its start exactly: settle as tightly as on ArduPilot (PX4's
        # defaults, 0.5 m / 0.8 m/s, come from the SIH vehicle's hold noise); and it has no
        # attitude lag for PX4's default --accel-lead (0.1 s, the SIH vehicle's) to make up:
        # with it the test vehicle fell 5.6 m behind the plan in the dive
        # (with the closure loop on: its plumbing, telemetry in and shifted setpoints out, is checked here;
        # what it does for the grasp is measured on PX4 SITL, docs/flying-px4.md section 17. Gentle and
        # late: this plan's dive and pull-up run the test vehicle at its rotor limits, where the loop's
        # default gains (a 2-8 cm shift) left it 0.2-1.5 m off the plan)
        args = fly_args(plan_dir, vehicle.port, tmp_path / "out", "--settle-tolerance", "0.1", "--settle-speed", "0.1",
                        "--accel-lead", "0", "--closure-loop", "on", "--closure-loop-from", "0.4",
                        "--closure-loop-gains", "0.3,0.3")
        args[args.index("ardupilot")] = "px4"
        done = subprocess.run(args, capture_output=True, text=True, timeout=120)
    finally:
        vehicle.stop()
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("[fly] ")]
    # pre-stream, then OFFBOARD, arm, climb and approach (no takeoff command), HOLD at the end
    for want in ("(px4), mode POSCTL", "mode OFFBOARD", "armed", "approach to the start", "streaming the plan",
                 "mode LOITER", "completed"):
        assert any(want in line for line in lines), (want, done.stderr)
    assert not any("takeoff" in line for line in lines)
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())
    assert summary["tracking_error_m"]["max"] <= 0.1, summary
    with open(tmp_path / "out" / "flight.csv", newline="") as fh:
        stages = {r["stage"] for r in csv.DictReader(fh)}
    assert {"prestream", "approach", "settle", "plan", "hold"} <= stages
    loop = summary["closure_loop"]
    span = loop["window"][1] - loop["from"]  # 50 Hz telemetry over the loop's span, some lost to a loaded machine
    assert loop["updates"] >= 0.5 * 50 * span and loop["skipped_non_finite"] == 0, loop
    assert 0.0 < loop["peak_offset_m"] <= loop["settings"]["max_offset_m"] + 1e-9, loop  # a shift was sent
    assert any("closure loop (ki" in line for line in lines), done.stderr


#: A PX4 SITL's simulated-sensor parameters (the px4 flavour's --sitl-sensor-lags), with EKF2's
#: GNSS lag as a real vehicle's parameter file would have it (PX4's default, 110 ms): fly tells
#: EKF2 SIH's simulated receiver has none (docs/flying-px4.md) and leaves the noise alone.
PX4_SENSOR_BEFORE = {"EKF2_GPS_DELAY": 110.0, "EKF2_BARO_DELAY": 0.0, "EKF2_NOAID_NOISE": 10.0, "EKF2_BARO_NOISE": 3.5}


def test_a_px4_sitl_is_told_its_simulated_sensors_lag_and_it_is_restored(plan_dir, tmp_path):
    vehicle = Sitl(tmp_path / "sitl.log", flavour="px4", sensor_lags=True)
    try:
        assert write_parameter(vehicle.port, "EKF2_GPS_DELAY", 110.0) == 110.0
        # as test_fly_on_the_px4_flavour: the test vehicle's own settle and no attitude lag
        # (with the closure loop on: its plumbing, telemetry in and shifted setpoints out, is checked here;
        # what it does for the grasp is measured on PX4 SITL, docs/flying-px4.md section 17. Gentle and
        # late: this plan's dive and pull-up run the test vehicle at its rotor limits, where the loop's
        # default gains (a 2-8 cm shift) left it 0.2-1.5 m off the plan)
        args = fly_args(plan_dir, vehicle.port, tmp_path / "out", "--settle-tolerance", "0.1", "--settle-speed", "0.1",
                        "--accel-lead", "0", "--closure-loop", "on", "--closure-loop-from", "0.4",
                        "--closure-loop-gains", "0.3,0.3")
        args[args.index("ardupilot")] = "px4"
        done = subprocess.run(args, capture_output=True, text=True, timeout=120)
        after = read_parameters(vehicle.port, list(PX4_SENSOR_BEFORE))
    finally:
        vehicle.stop()
    assert done.returncode == 0, done.stderr
    assert "set EKF2_GPS_DELAY 110 -> 0" in done.stderr
    for name in ("EKF2_BARO_DELAY", "EKF2_NOAID_NOISE", "EKF2_BARO_NOISE"):  # already right / not told
        assert f"set {name}" not in done.stderr, done.stderr
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())["autopilot_parameters"]
    assert summary["set"]["EKF2_GPS_DELAY"] == 0.0
    assert summary["restored"] is True and after == pytest.approx(PX4_SENSOR_BEFORE)


def read_until(proc: subprocess.Popen, text: str, timeout: float) -> str:
    """stderr of ``proc`` (opened unbuffered, bytes) up to ``text``, bounded in time.

    Raw ``os.read`` on the descriptor: a buffered readline could hold the line we wait for
    in Python's buffer, where select() cannot see it."""
    seen, deadline = b"", time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stderr], [], [], 0.1)
        if ready:
            chunk = os.read(proc.stderr.fileno(), 65536)
            if not chunk:
                break
            seen += chunk
            if text.encode() in seen:
                return seen.decode()
    raise AssertionError(f"{text!r} not seen within {timeout} s: {seen.decode()}")


def start_fly(*args: str) -> subprocess.Popen:
    return subprocess.Popen(list(args), stderr=subprocess.PIPE, bufsize=0)


def test_killing_the_vehicle_mid_flight_stops_fly_soon_after_the_link_timeout(plan_dir, sitl, tmp_path):
    fly = start_fly(*fly_args(plan_dir, sitl.port, tmp_path / "out"))
    try:
        read_until(fly, "streaming the plan", timeout=60)
        sitl.proc.kill()
        killed = time.monotonic()
        code = fly.wait(timeout=10)
        elapsed = time.monotonic() - killed
        err = fly.stderr.read().decode()
    finally:
        if fly.poll() is None:
            fly.kill()
    assert code == 4, err
    # fly declares the link lost after --link-timeout (1 s) of silence; the bound leaves 4 s
    # of wall-clock slack for a loaded machine (the suite shares 2 cores), and still fails a
    # fly that never notices (it would run on to the 10 s wait above).
    assert elapsed <= 5.0
    assert "error: link lost:" in err
    assert json.loads((tmp_path / "out" / "flight.json").read_text())["status"] == "LinkLostError"
    print(f"\nfly exited {elapsed:.2f} s after the vehicle was killed")


def edited_plan(plan_dir: Path, dst: Path, how: str) -> Path:
    shutil.copytree(plan_dir, dst)
    if how == "nan":
        lines = (dst / "trajectory.csv").read_text().splitlines()
        cells = lines[100].split(",")
        cells[2] = "nan"  # x
        lines[100] = ",".join(cells)
        (dst / "trajectory.csv").write_text("\n".join(lines) + "\n")
    else:
        doc = json.loads((dst / "plan.json").read_text())
        doc["vehicle"]["rotor_speed_max"] = 0.97 * doc["rotor_speed_range"][1]
        (dst / "plan.json").write_text(json.dumps(doc))
    return dst


@pytest.mark.parametrize("how, code, prefix", [("nan", 2, "error: trajectory.csv.x: non-finite"),
                                               ("rotor", 3, "infeasible: plan refused:")])
def test_bad_plans_are_refused_before_anything_is_sent(plan_dir, tmp_path, how, code, prefix):
    bad = edited_plan(plan_dir, tmp_path / how, how)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as vehicle:
        vehicle.bind((HOST, 0))
        port = vehicle.getsockname()[1]
        done = subprocess.run(fly_args(bad, port, tmp_path / "out"), capture_output=True, text=True, timeout=60)
        vehicle.settimeout(0.5)
        with pytest.raises(socket.timeout):
            vehicle.recvfrom(4096)  # not one datagram
    assert done.returncode == code
    assert done.stderr.strip().startswith(prefix) and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert not (tmp_path / "out").exists()


def test_wrong_autopilot_is_bad_input(plan_dir, sitl, tmp_path):
    args = fly_args(plan_dir, sitl.port, tmp_path / "out", "-q")
    args[args.index("ardupilot")] = "px4"
    done = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.startswith("error: --autopilot:"), done.stderr


@pytest.mark.parametrize("extra, field", [
    (["--physics-rate", "1e9"], "--physics-rate"),   # would slip forever behind the wall clock
    (["--home", "100,0,0"], "--home"),               # latitude beyond 90 deg, named as itself
    (["--refuse-param", "NOPE"], "--refuse-param"),
    (["--vehicle", "no/such/plan"], "--vehicle"),
])
def test_bad_test_vehicle_options_are_bad_input(extra, field):
    done = subprocess.run(aerograsp("sitl", "--listen", f"udpin:{HOST}:{free_udp_port()}", "--duration", "1", *extra),
                          capture_output=True, text=True, timeout=60)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and lines[0].startswith(f"error: {field}:"), done.stderr


def test_no_vehicle_is_link_lost(plan_dir, tmp_path):
    args = fly_args(plan_dir, free_udp_port(), tmp_path / "out", "-q")
    args[args.index("--heartbeat-timeout") + 1] = "1"
    started = time.monotonic()
    done = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert done.returncode == 4 and "no autopilot HEARTBEAT" in done.stderr, done.stderr
    # --heartbeat-timeout 1 s: 9 s of slack for start-up and a loaded machine, far below the
    # default 30 s wait that would show the option being ignored.
    assert time.monotonic() - started < 10


def test_leaving_guided_aborts_the_flight(plan_dir, sitl, tmp_path):
    from aerograsp.mavlink.transport.dialect import mavlink, mavutil

    fly = start_fly(*fly_args(plan_dir, sitl.port, tmp_path / "out"))
    pilot = mavutil.mavlink_connection(f"udpout:{HOST}:{sitl.port}", source_system=250)
    try:
        read_until(fly, "streaming the plan", timeout=60)
        pilot.mav.command_long_send(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0,
                                    mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 17, 0, 0, 0, 0, 0)  # BRAKE
        code = fly.wait(timeout=20)
        err = fly.stderr.read().decode()
    finally:
        pilot.close()
        if fly.poll() is None:
            fly.kill()
    assert code == 5, err
    assert "left GUIDED (now in BRAKE)" in err
    assert "autopilot parameters restored" in err
    assert read_parameters(sitl.port, list(DEFAULTS)) == DEFAULTS  # written back after the abort


def _headroom(plan: Path) -> float:
    """Fraction of the rotor-speed range the plan's CSV leaves free (computed here, not by the gate)."""
    vehicle = json.loads((plan / "plan.json").read_text())["vehicle"]
    with open(plan / "trajectory.csv", newline="") as fh:
        speeds = [float(row[f"w{i}"]) for row in csv.DictReader(fh) for i in range(1, 5)]
    lo, hi = vehicle["rotor_speed_min"], vehicle["rotor_speed_max"]
    return min(hi - max(speeds), min(speeds) - lo) / (hi - lo)


def test_fly_warns_about_a_plan_without_rotor_headroom(plan_dir, tmp_path):
    minimum_time = tmp_path / "paper_a"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a.yaml"), "-o", str(minimum_time), "-q"]) == 0
    for plan, warned in ((minimum_time, True), (plan_dir, False)):
        assert (_headroom(plan) < 0.05) == warned, _headroom(plan)
        done = subprocess.run(aerograsp("fly", plan, "--autopilot", "ardupilot", "--dry-run", "-q"),
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr  # a warning, not a refusal
        warnings = [line for line in done.stderr.splitlines() if line.startswith("warning: ")]
        assert len(warnings) == int(warned), done.stderr
        if warned:
            assert "rotor-speed range free" in warnings[0] and "rotor_speed_margin" in warnings[0]


def test_the_vehicle_flies_the_plan_in_the_world_frame(plan_dir, tmp_path):
    """End to end against the vehicle's ground truth: the test vehicle runs in this process
    (its own W <-> NED conversion, testvehicle/ned.py), and its true W positions, sampled while
    `fly` streams the plan, must pass within 0.15 m of every plan row (6-8 mm tracking error
    measured; 0.15 m leaves room for a loaded machine). fly's own tracking report cannot show a
    wrong frame: it converts the telemetry back with the same frame functions it sent with.
    Time-free (nearest truth sample per row), so it does not depend on the wall clock."""
    import threading

    from aerograsp import _core, io
    from aerograsp.mavlink.testvehicle.copter_model import SimulatedCopter
    from aerograsp.mavlink.testvehicle.sitl_endpoint import SitlEndpoint

    port = free_udp_port()
    endpoint = SitlEndpoint(f"udpin:{HOST}:{port}", SimulatedCopter(_core.default_vehicle()), speedup=SPEEDUP)
    endpoint.log = lambda text: None
    truth = []
    advance = endpoint.copter.advance

    def advance_and_record(*args, **kwargs):  # the truth after every physics slice (4 ms)
        result = advance(*args, **kwargs)
        truth.append(np.array(endpoint.copter.state().position))
        return result

    endpoint.copter.advance = advance_and_record
    server = threading.Thread(target=endpoint.run, args=(1200.0,), daemon=True)
    server.start()
    fly = subprocess.Popen(fly_args(plan_dir, port, tmp_path / "out", "-q"), stderr=subprocess.PIPE, text=True)
    try:
        err = fly.communicate(timeout=180)[1]
        # On a loaded machine the vehicle's simulation time can slip behind fly's clock: let it
        # finish flying the setpoints it was sent (its last one holds the goal) before judging.
        time.sleep(3.0)
    finally:
        if fly.poll() is None:
            fly.kill()
        endpoint.stopped = True
        server.join(timeout=10)
        endpoint.close()
    assert fly.returncode == 0, err
    c = io.read_trajectory_csv(plan_dir / "trajectory.csv")
    plan = np.column_stack([c["x"], c["y"], c["z"]])
    path = np.array(truth)
    nearest = np.array([np.min(np.linalg.norm(path - p, axis=1)) for p in plan[::5]])
    print(f"\ntruth: {len(path)} samples; plan rows' distance to the true path: max {nearest.max():.3f} m")
    assert nearest.max() <= 0.15
