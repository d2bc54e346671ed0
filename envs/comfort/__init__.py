"""ISO 2631-1 frequency weightings and ride-comfort / road-holding metrics."""
