"""Trends: each metric of a patient per visit over time, one series per configuration, MCIDs marked."""
