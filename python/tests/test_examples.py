"""The Python examples run (examples/python/), so that they cannot rot."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR


def test_seed_orbit_example(tmp_path):
    script = os.path.join(SOURCE_DIR, "examples", "python", "seed_orbit.py")
    proc = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--samples", "2000"], capture_output=True,
                          text=True, timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr
    assert "det(STM) - 1" in proc.stdout and "second order" in proc.stdout
    png = tmp_path / "seed_orbit_uncertainty.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
