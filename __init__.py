"""suspension-gym: vehicle vertical dynamics, roads, ISO 2631 comfort and Gymnasium environments.

Importing the package registers the Gymnasium environment ids (``suspension_gym/...``).
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
