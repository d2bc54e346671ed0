"""Sim-to-real gap diagnosis from measured logs."""
