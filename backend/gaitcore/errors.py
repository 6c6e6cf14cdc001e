"""Error types of the numerical core. Every error the core raises on bad input subclasses one of these."""


class GaitCoreError(ValueError):
    """Base class: the input cannot be analysed as given (the message says why)."""


class SignalError(GaitCoreError):
    """A signal has the wrong shape, non-finite values, or an implausible range."""


class ConfigurationError(GaitCoreError):
    """The requested sensor configuration, method or parameter is not valid for this input."""


class NotEnoughGaitError(GaitCoreError):
    """The recording does not contain enough walking (e.g. fewer than 4 steps) to analyse."""


class CalibrationError(GaitCoreError):
    """A sensor's sagittal plane or mounting cannot be determined from the data."""
