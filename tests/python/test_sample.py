"""samples/python/wave.py, the notebook-style example, runs headless in its fast mode, and
its trajectory is the bytes of `granwave sim deposit` + `sim anneal` with the same seed."""
import os
import subprocess
import sys
from pathlib import Path

import granwave

G = os.environ.get("GRANWAVE", "granwave")
G = os.path.abspath(G) if os.sep in G else G  # the runs below change folder
SAMPLE = Path(__file__).resolve().parents[2] / "samples" / "python" / "wave.py"


def test_wave_sample_runs_and_matches_the_cli(tmp_path):
    done = subprocess.run([sys.executable, str(SAMPLE), "-o", str(tmp_path)], check=True,
                          capture_output=True, text=True, timeout=120)
    assert "ordered front" in done.stdout and "wrote" in done.stdout
    img = granwave.read_png(tmp_path / "wave.png")
    assert img.shape[0] > 400 and img.shape[1] > 700  # three panels, a title, a colour bar
    # the sample's fast-mode run, from the command line
    for args in (["deposit", "--n", "400", "--box", "6x6", "--seed", "4", "-o", "bed.xyz"],
                 ["anneal", "--in", "bed.xyz", "--ramp", "0.05,0.5", "--step", "0.01",
                  "--every", "5", "--seed", "4", "-o", "cli.xyz"]):
        subprocess.run([G, "sim", *args, "-q"], check=True, cwd=tmp_path)
    assert (tmp_path / "run.xyz").read_bytes() == (tmp_path / "cli.xyz").read_bytes()
