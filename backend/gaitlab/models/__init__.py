"""SQLAlchemy models, one per module; importing this package registers them all on ``Base.metadata``."""

from gaitlab.models.base import Base
from gaitlab.models.clinic import Clinic
from gaitlab.models.user import User

__all__ = ["Base", "Clinic", "User"]
