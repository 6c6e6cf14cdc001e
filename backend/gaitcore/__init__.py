"""gaitcore: GaitLab's numerical core.

Pure functions on arrays plus thin classes holding frozen configurations. No web, database or file I/O
lives here (a lint rule in ``backend/gaitcore/ruff.toml`` and ``tests/core/test_purity.py`` enforce it).
Frames, signs and units are defined once in ``docs/conventions.md`` and in :mod:`gaitcore.conventions`.
"""

__version__ = "0.1.0"
ALGORITHM_VERSION = "gaitcore-0.3.3"
