"""suspension-gym: vehicle vertical dynamics, roads, ISO 2631 comfort and Gymnasium environments.

Importing the package registers the Gymnasium environment ids (``suspension_gym/...``).
"""

from __future__ import annotations

from .envs.gym.registration import ENV_IDS, register_envs

__version__ = "0.1.0"

__all__ = ["ENV_IDS", "__version__", "register_envs"]

register_envs()
