"""How much of each real walk the session means rest on (docs/metrics.md, "What a mean rests on").

Per recording: sensors used, steps found, steps in the means, their share, whether the means are *partial*
(:data:`gaitcore.metrics.MEANS_MIN_SHARE`) and the three flags that kept most steps out. A measurement of
the rule, not a fit: nothing here chooses a constant.

    PYTHONPATH=backend .venv/bin/python bench/means_coverage.py [folder ...]   # default: pd-fog-apdm
"""

from __future__ import annotations

import sys
from pathlib import Path

from gaitcore.metrics import means_coverage
from gaitcore.pipeline import AnalysisConfig
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def main(folders: list[Path]) -> None:
    for folder in folders:
        for path in sorted(folder.glob("*.csv.gz")):
            analysis = analyze_recording(load_recording([path]), BodySize(height_m=1.70), AnalysisConfig())
            m = analysis.metrics
            c = means_coverage(m.n_steps_included, m.n_steps, 10)
            top = sorted(
                ((n, f) for f, n in m.n_steps_by_flag.items() if f in m.excluded_flags), reverse=True
            )
            reasons = ", ".join(f"{n} {f}" for n, f in top[:3])
            print(
                f"{path.name}\t{analysis.sensors}\t{m.n_steps}\t{m.n_steps_included}\t{c.share:.2f}\t"
                f"{'partial' if c.partial else '-'}\t{reasons}",
                flush=True,
            )


if __name__ == "__main__":
    main([Path(a) for a in sys.argv[1:]] or [DATA / "pd-fog-apdm"])
