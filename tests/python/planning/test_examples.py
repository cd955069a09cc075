"""The shipped examples: the numbered Python example runs and reports a successful closed-loop
grasp, and the paper scenario files are the library's paper_example_a/b."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import aerograsp
from aerograsp import planning, scenario

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "examples" / "01_plan.py"


def test_example_01_plans_and_grasps():
    proc = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "grasp succeeded" in proc.stdout
    total = float(proc.stdout.split(" s in all")[0].split()[-1])
    assert 3.0 < total < 10.0


def _fields(problem):
    """Every number of a GraspProblem that a scenario file sets, by name."""
    v, g = problem.vehicle, problem.gripper
    out = {f"vehicle.{k}": getattr(v, k) for k in ("mass", "arm_length", "k_f", "k_m", "rotor_speed_min",
                                                    "rotor_speed_max", "gravity")}
    out["vehicle.inertia"] = np.asarray(v.inertia)
    out.update({f"gripper.{k}": getattr(g, k) for k in ("alpha", "beta", "rho", "grasp_time_min")})
    for end in ("start", "goal"):
        s = getattr(problem, end)
        out.update({f"{end}.{k}": np.asarray(getattr(s, k)) for k in ("position", "velocity", "acceleration",
                                                                        "jerk", "yaw", "yaw_rate")})
    t = problem.target
    out.update({"target.position": np.asarray(t.position), "target.velocity": np.asarray(t.velocity),
                "target.timing": str(t.timing), "start_time": problem.start_time, "action": str(problem.action)})
    return out


@pytest.mark.parametrize("name", ["a", "b"])
def test_shipped_paper_scenarios_are_the_librarys(name):
    # The C++ tests and benchmarks use aerograsp::paper_example_a/b; the CLI and the README
    # use examples/paper_a.yaml and paper_b.yaml. They must describe the same problem.
    problem, _ = planning.problem_from_scenario(scenario.load_scenario(ROOT / "examples" / f"paper_{name}.yaml"))
    library = getattr(aerograsp, f"paper_example_{name}")()
    got, want = _fields(problem), _fields(library)
    assert got.keys() == want.keys()
    for key in want:
        if isinstance(want[key], str):
            assert got[key] == want[key], key
        else:
            np.testing.assert_allclose(got[key], want[key], rtol=1e-12, atol=1e-12, err_msg=key)


@pytest.mark.parametrize("name", ["a", "b"])
@pytest.mark.parametrize("flight_stack, preset", [("arducopter", "arducopter_sitl"), ("px4", "px4_sih_quadx")])
def test_flight_stack_examples_are_the_paper_scenarios_for_their_vehicle(name, flight_stack, preset):
    # The requirement flights (docs/flying-ardupilot.md, docs/flying-px4.md) fly the paper's
    # boundary states and target with the flight stack's vehicle: everything but the vehicle
    # (and the planner's margin) must be paper_a/b's, and the vehicle the named preset's.
    paper, _ = planning.problem_from_scenario(scenario.load_scenario(ROOT / "examples" / f"paper_{name}.yaml"))
    stack_scenario = scenario.load_scenario(ROOT / "examples" / f"paper_{name}_{flight_stack}.yaml")
    stack, _ = planning.problem_from_scenario(stack_scenario)
    got, want = _fields(stack), _fields(paper)
    for key in want:
        if key.startswith("vehicle."):
            continue
        if isinstance(want[key], str):
            assert got[key] == want[key], key
        else:
            np.testing.assert_allclose(got[key], want[key], rtol=1e-12, atol=1e-12, err_msg=key)
    expected = aerograsp.vehicle_preset(preset).vehicle
    assert stack.vehicle.mass == expected.mass and stack.vehicle.k_f == expected.k_f
    assert stack.vehicle.rotor_speed_max == expected.rotor_speed_max
