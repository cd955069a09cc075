"""The numbered Python example runs and reports a successful closed-loop grasp."""
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "01_plan.py"


def test_example_01_plans_and_grasps():
    proc = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "grasp succeeded" in proc.stdout
    total = float(proc.stdout.split(" s in all")[0].split()[-1])
    assert 3.0 < total < 10.0
