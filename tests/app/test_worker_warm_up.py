"""The worker's warm-up: afterwards an upload's analysis, in any sensor configuration, loads no kernel."""

from __future__ import annotations

import json
import subprocess
import sys

CHILD = """
import json
from numba.core import dispatcher

from gaitcore.pipeline import AnalysisConfig
from gaitcore.simulate import GaitScenario, simulate
from gaitlab.analyses.document import analysis_document
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.analyses.worker import warm_up
from gaitlab.importers import load_bytes
from gaitlab.importers.canonical import simulated_canonical_csv

compiled = []
original = dispatcher.Dispatcher.compile

def counting(self, sig):
    compiled.append(self.py_func.__qualname__)
    return original(self, sig)

dispatcher.Dispatcher.compile = counting
seconds = warm_up()
during = sorted(set(compiled))
compiled.clear()
# another upload: a longer walk with a turn, other seed; ≈ 15 MB, so the CSV is parsed in chunks on threads
# (tables.PARALLEL_MIN_BYTES), unlike the warm-up's 0.7 MB
walk = simulate(GaitScenario(name="upload", walk_distance_m=300.0, turns_deg=(180.0,)), seed=3)
raw = simulated_canonical_csv(walk)
from gaitlab.importers.tables import PARALLEL_MIN_BYTES
assert len(raw) >= PARALLEL_MIN_BYTES, len(raw)
recording = load_bytes("upload.csv", raw)
steps = []
for config in (AnalysisConfig(), AnalysisConfig(sensors=3, thigh="right"), AnalysisConfig(sensors=2)):
    doc = analysis_document(analyze_recording(recording, BodySize(height_m=1.8), config))
    steps.append(len(doc["steps"]))
print(json.dumps({"seconds": seconds, "during": during, "after": sorted(set(compiled)), "steps": steps}))
"""


def test_after_warm_up_an_upload_loads_no_kernel() -> None:
    out = subprocess.run(
        [sys.executable, "-c", CHILD], capture_output=True, text=True, check=True, timeout=600
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["seconds"] > 0.0
    assert "tilt_smoother_kernel" in result["during"]  # the warm-up did load the estimator's kernels
    assert result["after"] == []
    assert all(n > 20 for n in result["steps"])  # the upload was analysed in all three configurations
