"""Modal analysis of vehicle models: natural frequencies, damping ratios, mode shapes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .network import VehicleModel


@dataclass(frozen=True)
class Mode:
    """One oscillatory (complex-pair) or relaxation (real) mode of the damped system."""

    natural_frequency: float
    """Undamped natural frequency |lambda| / 2 pi [Hz]."""
    damped_frequency: float
    """Im(lambda) / 2 pi [Hz] (0 for a real mode)."""
    damping_ratio: float
    """-Re(lambda) / |lambda| [-] (1 for a real mode)."""
    shape: dict[str, complex]
    """Displacement of each coordinate, normalised so the largest is 1."""
    dominant: str
    """Coordinate with the largest displacement."""


@dataclass(frozen=True)
class ModalResult:
    """Result of :func:`modal_analysis`."""

    coords: tuple[str, ...]
    undamped_frequencies: np.ndarray
    """Natural frequencies of the conservative system, ascending [Hz]."""
    undamped_shapes: np.ndarray
    """Mass-normalised mode shapes, one column per frequency (rows follow ``coords``)."""
    modes: tuple[Mode, ...]
    """Oscillatory modes of the damped system, ascending natural frequency."""
    relaxation_modes: tuple[Mode, ...]
    """Real (overdamped / viscoelastic relaxation) modes."""

    def undamped_dominant(self) -> list[str]:
        """Dominant coordinate of each undamped mode (by kinetic energy share)."""
        return [self.coords[int(np.argmax(np.abs(v)))] for v in self.undamped_shapes.T]


def stiffness_matrix(model: VehicleModel, mounts: str = "relaxed") -> np.ndarray:
    """Stiffness matrix [N/m, N m/rad]; Zener mounts at their ``relaxed`` (k0) or
    ``instantaneous`` (k0 + k1) stiffness."""
    if mounts not in ("relaxed", "instantaneous"):
        raise ValueError("mounts must be 'relaxed' or 'instantaneous'")
    kz = model.zk0 + (model.zk1 if mounts == "instantaneous" else 0.0)
    return (model.G.T * model.k) @ model.G + (model.Gz.T * kz) @ model.Gz


def damping_matrix(model: VehicleModel) -> np.ndarray:
    """Viscous damping matrix of the linear elements [N s/m]."""
    return (model.G.T * model.c) @ model.G


def modal_analysis(model: VehicleModel, mounts: str = "relaxed") -> ModalResult:
    """Undamped modes from ``det(K - w^2 M) = 0`` and damped modes from ``eig(A)``.

    Rubber mounts enter the undamped problem at their relaxed (k0) or instantaneous
    (k0 + k1) stiffness; the damped analysis uses the full viscoelastic state space.
    """
    K = stiffness_matrix(model, mounts)
    M = np.diag(model.mass)
    w2, vecs = eigh(K, M)
    f_und = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
    lam, V = np.linalg.eig(model.state_space().A)
    n = model.n_coords
    modes, relax = [], []
    for i in np.argsort(np.abs(lam)):
        li = lam[i]
        if li.imag < -1e-9:
            continue  # keep one of each conjugate pair
        shape = V[:n, i]
        k = int(np.argmax(np.abs(shape)))
        shape = shape / shape[k] if abs(shape[k]) > 0 else shape
        mode = Mode(
            natural_frequency=float(abs(li) / (2 * np.pi)),
            damped_frequency=float(abs(li.imag) / (2 * np.pi)),
            damping_ratio=float(-li.real / abs(li)) if abs(li) > 0 else 1.0,
            shape={c: complex(s) for c, s in zip(model.coords, shape, strict=True)},
            dominant=model.coords[k],
        )
        (modes if abs(li.imag) > 1e-9 else relax).append(mode)
    return ModalResult(model.coords, f_und, vecs, tuple(modes), tuple(relax))
