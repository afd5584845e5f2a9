"""The checked-in conformance vectors are what the spec gives at 60 digits today."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_vectors_are_current(request):
    if request.config.getoption("--update"):
        subprocess.run([sys.executable, "-m", "conformance.vectors"], cwd=ROOT, check=True, capture_output=True)
    res = subprocess.run(
        [sys.executable, "-m", "conformance.vectors", "--check"], cwd=ROOT, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr + res.stdout[-2000:]
