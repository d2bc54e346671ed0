"""Baselines, training, evaluation and the ``suspension-gym`` command line."""
