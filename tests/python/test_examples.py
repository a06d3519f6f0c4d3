# The examples under tools/examples/ run: tour.py (the README's), study.py (Table 2's reference
# row and Fig. 6 from Python; matplotlib comes with tools/setup) and, where Yade is installed,
# yade_clump.py (one wall impact of a qsphere clump in Yade).
import os
import re
import shutil
import subprocess
import sys

import pytest

EXAMPLES = os.environ.get("QSPHERE_EXAMPLES", os.path.join(os.path.dirname(__file__), "..", "..", "tools", "examples"))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(EXAMPLES)))


def test_study_prints_the_reference_row_and_draws_fig6(tmp_path):
    figure = tmp_path / "fig6.png"
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "study.py"), "--impacts", "400", "--figure", str(figure)],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    row = re.search(r"\| reference \| 300 \| ([\d.]+) ± ([\d.]+) \| 32\.17 \| ([\d.]+) ± ([\d.]+) \| 16\.70 \|", r.stdout)
    assert row, r.stdout
    # qsphere's 10⁴-impact means for the reference are 23.96 ± 0.05 N and 21.93 ± 0.03 µs (the
    # README's Table 2; the paper's 32.17 N, 16.70 µs): 400 impacts (sd about 2.4 N, 1.3 µs) put
    # the mean within ±0.3 N and ±0.2 µs of them, so ±2 N and ±2 µs fail only on a wrong set-up.
    assert abs(float(row.group(1)) - 23.96) < 2 and abs(float(row.group(3)) - 21.93) < 2
    assert "| sphere | 1 | 32.20 |" in r.stdout  # the analytic Hertz impact, 32.2028 N
    assert figure.stat().st_size > 10000 and figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.skipif(shutil.which("yade") is None, reason="Yade is not installed (it is not a dependency)")
def test_yade_clump_impact_agrees_with_qsphere():
    env = dict(os.environ, QSPHERE_DATA=os.path.join(ROOT, "data"))
    r = subprocess.run(["yade", "-n", "-x", os.path.join(EXAMPLES, "yade_clump.py")], capture_output=True, text=True,
                       env=env, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"relative difference ([-+.\de]+)", r.stdout)
    assert m, r.stdout
    # Yade steps 1e-8 s, qsphere 1e-7 s with its end-point correction; Yade's clump turns about the
    # members' centroid, not O: 2.4e-5 measured, 1e-3 is the bar of a correct set-up (the mass or
    # Yade's wall radius wrong give 10 % and more).
    assert abs(float(m.group(1))) < 1e-3


def test_the_readme_tour_runs():
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, "tour.py")], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    # The README shows this output; the numbers are exact (or seeded), so the same here.
    assert "qsphere.Particle(N=300, R=1, source='data/particles/reference.json') (300, 4)" in r.stdout
    assert "z_mean 0.036981 R, z_max 0.082365 R" in r.stdout
    assert re.search(r"mesh: \d+ vertices, \d+ triangles, \d+ crease edges", r.stdout)
    assert "10000 impacts: F_max" in r.stdout
