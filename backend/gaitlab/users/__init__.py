"""Administration of a clinic's accounts: users (with roles) and EHR API clients (admins only)."""
