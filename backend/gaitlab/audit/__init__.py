"""The audit trail of patient data: append-only, hash-chained ``audit_event`` rows; admin views and exports."""
