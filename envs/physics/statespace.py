"""Named continuous-time state-space systems and their frequency response."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class StateSpace:
    """``x' = A x + B u``, ``y = C x + D u`` with named states, inputs and outputs.

    For vehicle models the inputs are ``[r..., r_rate..., u...]``: road elevations [m], their
    time derivatives [m/s] and actuator force commands [N]; see :meth:`road_frf`.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    def __post_init__(self) -> None:
        n, m, p = len(self.states), len(self.inputs), len(self.outputs)
        for name, M, shape in (("A", self.A, (n, n)), ("B", self.B, (n, m)),
                               ("C", self.C, (p, n)), ("D", self.D, (p, m))):
            if M.shape != shape:
                raise ValueError(f"StateSpace.{name} has shape {M.shape}, expected {shape}")

    def _index(self, names, pool, what) -> list[int]:
        out = []
        for name in names:
            if name not in pool:
                raise ValueError(f"no {what} {name!r}; available: {', '.join(pool)}")
            out.append(pool.index(name))
        return out

    def select(self, inputs=None, outputs=None) -> StateSpace:
        """Subsystem with a subset of inputs and/or outputs (by name)."""
        ii = self._index(inputs, self.inputs, "input") if inputs is not None else list(
            range(len(self.inputs)))
        oo = self._index(outputs, self.outputs, "output") if outputs is not None else list(
            range(len(self.outputs)))
        return StateSpace(self.A, self.B[:, ii], self.C[oo], self.D[np.ix_(oo, ii)], self.states,
                          tuple(self.inputs[i] for i in ii), tuple(self.outputs[o] for o in oo))

    def frequency_response(self, freq_hz: np.ndarray) -> np.ndarray:
        """Complex FRF ``C (j w I - A)^-1 B + D``, shape (n_freq, n_outputs, n_inputs)."""
        freq_hz = np.atleast_1d(np.asarray(freq_hz, dtype=float))
        n = self.A.shape[0]
        out = np.empty((freq_hz.size, len(self.outputs), len(self.inputs)), dtype=complex)
        eye = np.eye(n)
        for i, f in enumerate(freq_hz):
            s = 2j * np.pi * f
            out[i] = self.C @ np.linalg.solve(s * eye - self.A, self.B) + self.D
        return out

    def road_frf(self, freq_hz: np.ndarray, outputs=None) -> dict[str, np.ndarray]:
        """Response of the named outputs to the road elevation(s) [output unit per m].

        The road-rate input is folded in as ``s * r``, so this is the physical transfer from
        road displacement. Returns ``{"<output>/<road input>": complex array (n_freq,)}``.
        """
        roads = [n for n in self.inputs if not n.endswith(("_rate", "_command"))]
        H = self.frequency_response(freq_hz)
        s = 2j * np.pi * np.atleast_1d(np.asarray(freq_hz, dtype=float))
        outs = self.outputs if outputs is None else outputs
        result = {}
        for o in outs:
            oi = self._index([o], self.outputs, "output")[0]
            for r in roads:
                ri = self.inputs.index(r)
                resp = H[:, oi, ri]
                rate = f"{r}_rate"
                if rate in self.inputs:
                    resp = resp + s * H[:, oi, self.inputs.index(rate)]
                result[f"{o}/{r}"] = resp
        return result

    def series_filter(self, output: str, filt: StateSpace, name: str) -> StateSpace:
        """Append a SISO filter driven by ``output``; its output becomes ``name``.

        Used to carry the ISO 2631 weighting as states inside the simulation.
        """
        oi = self._index([output], self.outputs, "output")[0]
        if filt.B.shape[1] != 1 or filt.C.shape[0] != 1:
            raise ValueError("series_filter needs a single-input single-output filter")
        n, nf = self.A.shape[0], filt.A.shape[0]
        c_o, d_o = self.C[oi:oi + 1], self.D[oi:oi + 1]
        A = np.block([[self.A, np.zeros((n, nf))], [filt.B @ c_o, filt.A]])
        B = np.vstack([self.B, filt.B @ d_o])
        C = np.block([[self.C, np.zeros((self.C.shape[0], nf))], [filt.D @ c_o, filt.C]])
        D = np.vstack([self.D, filt.D @ d_o])
        states = (*self.states, *(f"{name}_filter_{i}" for i in range(nf)))
        return StateSpace(A, B, C, D, states, self.inputs, (*self.outputs, name))
