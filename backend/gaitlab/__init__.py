"""gaitlab: GaitLab's clinic application (FastAPI service, worker, CLI) built on the gaitcore numerical core."""

__version__ = "0.1.0"
