"""Analyses: run the numerical core on an imported recording and turn its result into documents."""
