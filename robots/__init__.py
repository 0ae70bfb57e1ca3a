"""Real robots (in progress)."""
