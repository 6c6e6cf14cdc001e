"""SQLAlchemy models, one per module; importing this package registers them all on ``Base.metadata``."""

from gaitlab.models.analysis import Analysis
from gaitlab.models.analysis_trace import AnalysisTrace
from gaitlab.models.api_client import ApiClient
from gaitlab.models.audit_event import AuditEvent
from gaitlab.models.audit_throttle import AuditThrottle
from gaitlab.models.base import Base
from gaitlab.models.clinic import Clinic
from gaitlab.models.column_template import ColumnTemplate
from gaitlab.models.idempotency_key import IdempotencyKey
from gaitlab.models.login_throttle import LoginThrottle
from gaitlab.models.patient import Patient
from gaitlab.models.raw_blob import RawBlob
from gaitlab.models.recording import Recording
from gaitlab.models.sensor_assignment import SensorAssignment
from gaitlab.models.step import Step
from gaitlab.models.user import User
from gaitlab.models.user_session import UserSession
from gaitlab.models.visit import Visit

__all__ = [
    "Analysis",
    "AnalysisTrace",
    "ApiClient",
    "AuditEvent",
    "AuditThrottle",
    "Base",
    "Clinic",
    "ColumnTemplate",
    "IdempotencyKey",
    "LoginThrottle",
    "Patient",
    "RawBlob",
    "Recording",
    "SensorAssignment",
    "Step",
    "User",
    "UserSession",
    "Visit",
]
