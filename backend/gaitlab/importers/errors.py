"""The one error type raised by every recording importer."""


class RecordingImportError(ValueError):
    """The upload cannot be imported as given; the message names the file, line/column and what was expected."""
