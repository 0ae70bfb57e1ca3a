"""3D stances (in progress)."""
