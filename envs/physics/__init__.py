"""Vehicle models: parameters, effects and the mechanical network they are built from."""
