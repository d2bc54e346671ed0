"""ISO 2631-1 frequency weightings as analog second-order sections and state-space systems.

The weightings of ISO 2631-1:1997 Annex A are products of second-order factors; they are
kept as such (never multiplied out into one high-order polynomial, whose roots are
ill-conditioned). With ``s = j 2 pi f`` and ``w_i = 2 pi f_i``:

* band limiting: ``Hh = s^2 / (s^2 + w1 s / Q1 + w1^2)`` and
  ``Hl = w2^2 / (s^2 + w2 s / Q2 + w2^2)``, ``f1 = 0.4 Hz``, ``f2 = 100 Hz``,
  ``Q1 = Q2 = 1/sqrt(2)``;
* acceleration-velocity transition ``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)``;
* upward step ``Hs = (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2``.

The step factor is ``(w5/w6)^2``, which makes ``Hs`` the ratio of two *monic* quadratics
(gain 1/2 at 0 Hz, 1 at high frequency). ``(w6/w5)^2`` would be 4x too large.

Also available are two rational Wk approximations used by the source papers, factored into
sections from the published coefficients: ``Wk_seed001`` (5th order, seed
``001_01f27f058d4b0ec3.txt`` section 4.1.1) and ``Wk_seed003`` (3rd order, eq. 13 of
``003_16a51ce0f608854a.txt``). Neither includes the band limiting.

Section arrays have one row per section, ``[b2, b1, b0, a2, a1, a0]``: numerator and
denominator coefficients in descending powers of ``s`` [rad/s] (the row layout of
``scipy.signal.zpk2sos(..., analog=True)``). First-order sections have ``b2 = a2 = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WEIGHTINGS: tuple[str, ...] = ("Wk", "Wd", "Wk_seed001", "Wk_seed003")
"""Names accepted by every function taking ``weighting``."""

_Q_BAND = 1.0 / np.sqrt(2.0)


@dataclass(frozen=True)
class IsoWeighting:
    """Corner frequencies [Hz] and quality factors [-] of one ISO 2631-1 Annex A weighting."""

    f1: float
    """High-pass band limit [Hz]."""
    f2: float
    """Low-pass band limit [Hz]."""
    f3: float
    """Transition-numerator corner [Hz]."""
    f4: float
    """Transition-denominator corner [Hz]."""
    q4: float
    """Transition quality factor [-]."""
    f5: float | None = None
    """Upward-step numerator corner [Hz]; ``None`` when the weighting has no step."""
    q5: float | None = None
    """Upward-step numerator quality factor [-]."""
    f6: float | None = None
    """Upward-step denominator corner [Hz]."""
    q6: float | None = None
    """Upward-step denominator quality factor [-]."""


ISO_WEIGHTINGS: dict[str, IsoWeighting] = {
    # ISO 2631-1:1997 Annex A, parameters of the principal weightings.
    "Wk": IsoWeighting(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": IsoWeighting(0.4, 100.0, 2.0, 2.0, 0.63),
}

# Published coefficients, descending powers of s. The papers give them rounded to 4-5
# significant figures, so the sections reproduce the papers, not the ISO formula.
SEED_POLYNOMIALS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "Wk_seed001": ((87.73, 1139.0, 11336.0, 5453.0, 5509.0),
                   (1.0, 92.82, 2557.0, 25900.0, 81210.0, 79830.0)),
    "Wk_seed003": ((80.03, 989.0, 0.02108), (1.0, 78.92, 2412.0, 5614.0)),
}


def canonical_name(weighting: str) -> str:
    """Validate ``weighting`` (case-insensitive) and return its canonical spelling.

    Raises
    ------
    ValueError
        If the name is not one of :data:`WEIGHTINGS`.
    """
    for name in WEIGHTINGS:
        if str(weighting).lower() == name.lower():
            return name
    raise ValueError(f"unknown weighting {weighting!r}; choose one of {', '.join(WEIGHTINGS)}")


def _quadratic(w0: float, q: float) -> list[float]:
    return [1.0, w0 / q, w0 * w0]


def _iso_sections(p: IsoWeighting) -> np.ndarray:
    w1, w2, w3, w4 = (2.0 * np.pi * f for f in (p.f1, p.f2, p.f3, p.f4))
    rows = [
        [1.0, 0.0, 0.0, *_quadratic(w1, _Q_BAND)],
        [0.0, 0.0, w2 * w2, *_quadratic(w2, _Q_BAND)],
        # Ht scaled by w4^2 top and bottom so its denominator is monic.
        [0.0, w4 * w4 / w3, w4 * w4, *_quadratic(w4, p.q4)],
    ]
    if p.f5 is not None:
        w5, w6 = 2.0 * np.pi * p.f5, 2.0 * np.pi * p.f6
        rows.append([*_quadratic(w5, p.q5), *_quadratic(w6, p.q6)])
    return np.array(rows, dtype=float)


def _real_factors(roots: np.ndarray, pair_reals: bool) -> list[np.ndarray]:
    """Real polynomials of degree <= 2 with the given roots, conjugates kept together.

    Sorted by natural frequency. Real roots are paired into quadratics if ``pair_reals``.
    """
    roots = np.asarray(roots, dtype=complex)
    is_real = np.abs(roots.imag) <= 1e-9 * np.maximum(np.abs(roots), 1.0)
    factors = [np.real(np.poly([r, np.conj(r)])) for r in roots[~is_real] if r.imag > 0]
    reals = sorted(roots[is_real].real, key=abs)
    step = 2 if pair_reals else 1
    factors += [np.poly(reals[i:i + step]) for i in range(0, len(reals), step)]
    return sorted(factors, key=lambda c: abs(c[-1]) ** (1.0 / (c.size - 1)))


def _seed_sections(num: tuple[float, ...], den: tuple[float, ...]) -> np.ndarray:
    dens = _real_factors(np.roots(den), pair_reals=True)
    nums = _real_factors(np.roots(num), pair_reals=False)
    # Give each pole section the lowest-frequency zeros that fit (keeping sections proper),
    # so zeros and poles of similar frequency share a section and partly cancel.
    section_nums = [np.array([1.0]) for _ in dens]
    for factor in nums:
        for i, d in enumerate(dens):
            if section_nums[i].size + factor.size - 1 <= d.size:
                section_nums[i] = np.polymul(section_nums[i], factor)
                break
        else:  # pragma: no cover - only for numerators with more complex pairs than slots
            raise ValueError("cannot split the numerator into proper sections")
    rows = np.array([np.r_[np.zeros(3 - n.size), n, np.zeros(3 - d.size), d]
                     for n, d in zip(section_nums, dens)], dtype=float)
    # Unit gain at each section's pole frequency keeps internal signal levels comparable;
    # the overall gain goes into the last section.
    gain = num[0] / den[0]
    for row in rows:
        g = abs(_section_response(row, np.array([_natural_frequency(row)]))[0])
        row[:3] /= g
        gain *= g
    rows[-1, :3] *= gain
    return rows


def analog_sections(weighting: str = "Wk") -> np.ndarray:
    """Analog sections of a weighting, applied in series from the first row.

    Parameters
    ----------
    weighting : str
        One of :data:`WEIGHTINGS`.

    Returns
    -------
    numpy.ndarray
        Shape ``(n_sections, 6)``, rows ``[b2, b1, b0, a2, a1, a0]`` in powers of ``s``
        [rad/s]; the product of the sections maps acceleration [m/s^2] to weighted
        acceleration [m/s^2].
    """
    name = canonical_name(weighting)
    if name in ISO_WEIGHTINGS:
        return _iso_sections(ISO_WEIGHTINGS[name])
    return _seed_sections(*SEED_POLYNOMIALS[name])


def _natural_frequency(row: np.ndarray) -> float:
    """Pole natural frequency of one section [rad/s]."""
    if row[3] != 0.0:
        return float(np.sqrt(row[5] / row[3]))
    return float(abs(row[5] / row[4]))


def _section_response(row: np.ndarray, w: np.ndarray) -> np.ndarray:
    s = 1j * w
    return np.polyval(row[:3], s) / np.polyval(row[3:], s)


def sections_response(sections: np.ndarray, f_hz) -> np.ndarray:
    """Complex response of analog sections in series at frequencies ``f_hz`` [Hz]."""
    w = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    out = np.ones(w.shape, dtype=complex)
    for row in np.asarray(sections, dtype=float):
        out = out * _section_response(row, w)
    return out


def analog_response(f_hz, weighting: str = "Wk") -> np.ndarray:
    """Complex weighting factor at frequencies ``f_hz`` [Hz], from the defining formula.

    For ``Wk``/``Wd`` this evaluates the ISO 2631-1 Annex A factors ``Hh Hl Ht Hs``
    literally (independently of :func:`analog_sections`); for the seed approximations, the
    published polynomials.

    Returns
    -------
    numpy.ndarray
        Complex, dimensionless (m/s^2 per m/s^2), same shape as ``f_hz``.
    """
    name = canonical_name(weighting)
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    if name in SEED_POLYNOMIALS:
        num, den = SEED_POLYNOMIALS[name]
        return np.polyval(num, s) / np.polyval(den, s)
    p = ISO_WEIGHTINGS[name]
    w1, w2, w3, w4 = (2.0 * np.pi * f for f in (p.f1, p.f2, p.f3, p.f4))
    h = (s * s / (s * s + w1 * s / _Q_BAND + w1 * w1)
         * w2 * w2 / (s * s + w2 * s / _Q_BAND + w2 * w2)
         * (1 + s / w3) / (1 + s / (p.q4 * w4) + s * s / (w4 * w4)))
    if p.f5 is not None:
        w5, w6 = 2.0 * np.pi * p.f5, 2.0 * np.pi * p.f6
        h = h * ((1 + s / (p.q5 * w5) + s * s / (w5 * w5))
                 / (1 + s / (p.q6 * w6) + s * s / (w6 * w6)) * (w5 / w6) ** 2)
    return h


@dataclass(frozen=True, eq=False)
class WeightingStateSpace:
    """Continuous-time weighting filter ``x' = A x + B a``, ``a_w = C x + D a``.

    Input ``a`` and output ``a_w`` are accelerations [m/s^2]; time is in seconds. Unpacks
    as ``A, B, C, D = weighting_state_space("Wk")``.
    """

    A: np.ndarray
    """State matrix (n, n) [1/s]."""
    B: np.ndarray
    """Input matrix (n, 1)."""
    C: np.ndarray
    """Output matrix (1, n)."""
    D: np.ndarray
    """Feed-through (1, 1); zero for all built-in weightings (they are strictly proper)."""
    weighting: str
    """Name of the weighting."""

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D))

    @property
    def n_states(self) -> int:
        """Number of filter states."""
        return self.A.shape[0]

    def frequency_response(self, f_hz) -> np.ndarray:
        """Complex ``C (j w I - A)^-1 B + D`` at frequencies ``f_hz`` [Hz], shape of ``f_hz``."""
        f = np.asarray(f_hz, dtype=float)
        eye = np.eye(self.n_states)
        out = np.array([(self.C @ np.linalg.solve(2j * np.pi * fi * eye - self.A, self.B)
                         + self.D)[0, 0] for fi in f.ravel()], dtype=complex)
        return out.reshape(f.shape)


def _section_state_space(row: np.ndarray):
    """Realisation of one section scaled by its natural frequency ``w0``.

    Second order: ``A = [[0, w0], [-w0, -a1]]``, ``B = [0, w0]``; then ``x1 = w0^2/D(s) u``
    and ``x2 = w0 s/D(s) u`` have the size of ``u`` near ``w0`` and ``A`` has entries of
    size ``w0`` rather than the ``w0^2`` of the companion form.
    """
    b2, b1, b0, a2, a1, a0 = row
    if a2 == 0.0:
        b1, b0, a0 = b1 / a1, b0 / a1, a0 / a1
        return (np.array([[-a0]]), np.array([[a0]]), np.array([[(b0 - b1 * a0) / a0]]),
                np.array([[b1]]))
    b2, b1, b0, a1, a0 = b2 / a2, b1 / a2, b0 / a2, a1 / a2, a0 / a2
    w0 = np.sqrt(a0)
    A = np.array([[0.0, w0], [-w0, -a1]])
    B = np.array([[0.0], [w0]])
    C = np.array([[(b0 - b2 * a0) / a0, (b1 - b2 * a1) / w0]])
    return A, B, C, np.array([[b2]])


def weighting_state_space(weighting: str = "Wk") -> WeightingStateSpace:
    """Continuous-time state space of a weighting: its sections in series.

    A simulation can append these states to the vehicle model and feed the filter with the
    model's acceleration output, so the weighted acceleration is an exact state output
    (``D`` is zero) instead of a post-processed signal.

    Parameters
    ----------
    weighting : str
        One of :data:`WEIGHTINGS`.

    Returns
    -------
    WeightingStateSpace
        Frozen ``(A, B, C, D)`` with read-only arrays; ``A`` is block lower-triangular,
        one diagonal block per section (8 states for Wk, 6 for Wd, 5 and 3 for the seeds).
    """
    name = canonical_name(weighting)
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for row in analog_sections(name):
        a, b, c, d = _section_state_space(row)
        n, k = A.shape[0], a.shape[0]
        # Series: the new section's input is the current output y = C x + D u.
        A_new = np.zeros((n + k, n + k))
        A_new[:n, :n] = A
        A_new[n:, :n] = b @ C
        A_new[n:, n:] = a
        B = np.vstack([B, b @ D])
        C = np.hstack([d @ C, c])
        A, D = A_new, d @ D
    for M in (A, B, C, D):
        M.setflags(write=False)
    return WeightingStateSpace(A, B, C, D, name)
