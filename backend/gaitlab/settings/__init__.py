"""Clinic settings: the sensor registry (device MAC / serial → location) and column-mapping templates."""
