"""Recording import: sniff the format of an upload, parse it, check it and align it on one time grid.

Formats (``docs/formats.md``): GaitLab canonical CSV, MbientLab MetaBase CSV exports, APDM Opal .h5,
wide CSV with a :class:`ColumnMapping` (built in: pd-fog-apdm), HuGaDB v1 text files and Gait Up Physilog CSV
exports.
Every failure raises :class:`RecordingImportError` with a message naming the file, line and column.
"""

from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.load import FORMATS, load_bytes, load_recording, sniff_format
from gaitlab.importers.model import ImportedRecording, SensorStream
from gaitlab.importers.sources import DEFAULT_MAX_BYTES, ImportLimits
from gaitlab.importers.wide import PD_FOG_APDM_MAPPING, ColumnMapping, ColumnSpec

__all__ = [
    "DEFAULT_MAX_BYTES",
    "FORMATS",
    "PD_FOG_APDM_MAPPING",
    "ColumnMapping",
    "ColumnSpec",
    "ImportLimits",
    "ImportedRecording",
    "RecordingImportError",
    "SensorStream",
    "load_bytes",
    "load_recording",
    "sniff_format",
]
