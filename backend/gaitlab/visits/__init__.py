"""Visits (gait sessions) of a patient: date and time, condition, test, notes."""
