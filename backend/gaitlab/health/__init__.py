"""Service health: version, database reachability and migration state."""
