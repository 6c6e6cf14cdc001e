"""Patients of a clinic: create, read, update, search."""
