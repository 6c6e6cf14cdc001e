"""Trends: each metric of a patient per visit over time — the clinic's chosen analysis, like with like, each
value's uncertainty, a change called real only beyond both the MCID and its margin (docs/metrics.md)."""
