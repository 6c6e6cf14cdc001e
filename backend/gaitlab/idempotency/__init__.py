"""``Idempotency-Key``: a retried request gets the first response instead of doing the work twice."""
