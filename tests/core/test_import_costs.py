"""What a fresh process imports for an analysis: the 4-sensor path of the default estimator leaves out
``scipy.linalg`` (0.135 s per process, 7 % of the hour's 2 s budget; see ``gaitcore.knee``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from gaitcore.simulate import GaitScenario, simulate
from gaitlab.importers.canonical import simulated_canonical_csv

CHILD = """
import json, sys
from pathlib import Path
from gaitcore.pipeline import AnalysisConfig
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording

analysis = analyze_recording(load_recording([Path(sys.argv[1])]), BodySize(height_m=1.75), AnalysisConfig())
print(json.dumps({"scipy_linalg": "scipy.linalg" in sys.modules, "sensors": analysis.sensors,
                  "steps": len(analysis.steps)}))
"""


def test_a_four_sensor_analysis_does_not_import_scipy_linalg(tmp_path: Path) -> None:
    walk = simulate(GaitScenario(name="walk", walk_distance_m=30.0, turns_deg=()), seed=1)
    csv = tmp_path / "walk.csv"
    csv.write_bytes(simulated_canonical_csv(walk))
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(csv)], capture_output=True, text=True, check=True, timeout=300
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["sensors"] == 4
    assert result["steps"] > 20
    assert result["scipy_linalg"] is False
