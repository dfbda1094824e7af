"""studies/girder_daf.py end to end at one speed: the bogie crossing five flexible spans, its midspan
DAF against the undamped single moving force of Frýba's series (girder/moving_force.py), the
independent reference the README's DAF plot is drawn against. The vehicle's 1 % damping and its
spread load keep the DAF a little below the single force's, and above the static 1."""
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_daf_at_10_m_s_lies_between_static_and_the_single_moving_force(tmp_path):
    png = tmp_path / "daf.png"
    proc = subprocess.run([sys.executable, str(REPO / "studies" / "girder_daf.py"), "--speeds", "10", "--png", str(png)],
                          capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = re.search(r"DAF = ([0-9.]+)\s+\(single force, undamped: ([0-9.]+)\)", proc.stdout)
    assert m, proc.stdout
    daf, single = float(m.group(1)), float(m.group(2))
    assert 1.0 < daf <= single and single - daf < 0.05, (daf, single)
    static = float(re.search(r"at rest: ([0-9.]+) mm", proc.stdout).group(1))
    # 0.74984 mm: beam theory for the default girder under the bogie's four lifts at rest at midspan,
    # sum P b x (L^2 - b^2 - x^2) / (6 EI L) (vehicle.girders.static_deflection, as in test_vehicle_girders)
    assert abs(static - 0.74984) / 0.74984 < 0.01
    assert png.stat().st_size > 0
