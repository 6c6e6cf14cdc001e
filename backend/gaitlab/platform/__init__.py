"""Process-level plumbing: the embedded PostgreSQL cluster, the dev runner, migrations at start-up."""
