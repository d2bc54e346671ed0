"""``ActionBox``: the action space, a :class:`gymnasium.spaces.Box` whose ``sample()`` is cheap.

``Box.sample`` classifies every coordinate (unbounded, bounded on one side, bounded) and
draws each class separately: a dozen array operations, about 15x CartPole's
``Discrete.sample`` on the 2-core machine, so a random-action loop spent more time drawing
actions than stepping the env. An action box is bounded on every side, so the same draw is
one ``uniform`` call: the generator consumes the same numbers in the same order and the
samples are bit-identical to ``Box.sample`` (tested), for the single and the batched space.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


class ActionBox(spaces.Box):
    """A float :class:`~gymnasium.spaces.Box` bounded on every side (see module docstring)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if self.dtype.kind != "f" or not self.is_bounded("both"):
            raise ValueError("ActionBox needs a float box bounded on every side")
        lo, hi = self.low.astype(np.float64), self.high.astype(np.float64)
        # Scalar bounds where they are one value (the actions' [-1, 1]): numpy's uniform
        # broadcasts array bounds at several times the cost of the draw; the values are equal.
        one = lo.size and np.all(lo == lo.flat[0]) and np.all(hi == hi.flat[0])
        self._bounds = (float(lo.flat[0]), float(hi.flat[0])) if one else (lo, hi)

    @classmethod
    def like(cls, box: spaces.Box) -> ActionBox:
        """The same space as ``box``, sharing its generator (e.g. from ``batch_space``)."""
        return cls(box.low, box.high, dtype=box.dtype, seed=box.np_random)

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None:
            return super().sample(mask, probability)  # its error messages
        rng = self._np_random
        if rng is None:  # Space.np_random seeds lazily; the attributes skip its property
            rng = self.np_random
        lo, hi = self._bounds
        return rng.uniform(lo, hi, self._shape).astype(self.dtype)
