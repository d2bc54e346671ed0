"""Batched time simulation: exact discretisation of linear parts, fixed-step integration of the rest."""
