"""Spaces of the auvtrack environments.

``Box`` is ``gymnasium.spaces.Box`` when gymnasium is importable. Without gymnasium it is a
minimal stand-in with the same constructor and the parts that environment code and the
PettingZoo/Gymnasium API tests use: ``shape``, ``dtype``, ``low``, ``high``, ``seed()``,
``sample()`` (reproducible after ``seed(n)``), ``contains()`` / ``in`` and ``is_bounded()``.
"""

from __future__ import annotations

import numpy as np

try:  # pragma: no cover - depends on the environment
    from gymnasium.spaces import Box  # type: ignore[assignment]

    HAVE_GYMNASIUM = True
except ImportError:  # the stand-in below
    HAVE_GYMNASIUM = False

    class Box:  # type: ignore[no-redef]
        """A box in R^n: every element x[i] lies in [low[i], high[i]] (bounds may be ±inf)."""

        def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
            self.dtype = np.dtype(dtype)
            if shape is None:
                shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
            self.shape = tuple(int(s) for s in shape)
            self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
            self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
            if np.any(self.low > self.high):
                raise ValueError(f"Box: low must be <= high (low={self.low}, high={self.high})")
            self._np_random = None
            if seed is not None:
                self.seed(seed)

        @property
        def np_random(self) -> np.random.Generator:
            if self._np_random is None:
                self.seed()
            return self._np_random

        def seed(self, seed=None):
            """Seeds the sampler; the same seed gives the same sequence of samples."""
            self._np_random = np.random.default_rng(seed)
            return [seed]

        def is_bounded(self, manner: str = "both") -> bool:
            below = bool(np.all(np.isfinite(self.low)))
            above = bool(np.all(np.isfinite(self.high)))
            if manner == "both":
                return below and above
            if manner == "below":
                return below
            if manner == "above":
                return above
            raise ValueError(f"manner must be 'both', 'below' or 'above' (got {manner!r})")

        def sample(self, mask=None):
            """Uniform on bounded elements, normal / shifted exponential on unbounded ones."""
            if mask is not None:
                raise ValueError("Box.sample: masks are not supported for Box spaces")
            rng = self.np_random
            low = self.low.astype(np.float64)
            high = self.high.astype(np.float64)
            finite_low, finite_high = np.isfinite(low), np.isfinite(high)
            out = np.empty(self.shape, dtype=np.float64)
            both = finite_low & finite_high
            out[both] = rng.uniform(low[both], high[both])
            neither = ~finite_low & ~finite_high
            out[neither] = rng.normal(size=int(neither.sum()))
            lower = finite_low & ~finite_high
            out[lower] = low[lower] + rng.exponential(size=int(lower.sum()))
            upper = ~finite_low & finite_high
            out[upper] = high[upper] - rng.exponential(size=int(upper.sum()))
            if np.issubdtype(self.dtype, np.integer):
                out = np.floor(out)
            return np.clip(out.astype(self.dtype), self.low, self.high)

        def contains(self, x) -> bool:
            if not isinstance(x, np.ndarray):
                try:
                    x = np.asarray(x, dtype=self.dtype)
                except (ValueError, TypeError):
                    return False
            return bool(
                np.can_cast(x.dtype, self.dtype)
                and x.shape == self.shape
                and np.all(x >= self.low)
                and np.all(x <= self.high)
            )

        def __contains__(self, x) -> bool:
            return self.contains(x)

        def __eq__(self, other) -> bool:
            return (
                isinstance(other, Box)
                and self.shape == other.shape
                and self.dtype == other.dtype
                and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high)
            )

        __hash__ = None  # mutable bounds, like gymnasium's

        def __repr__(self) -> str:
            def bound(a):
                return str(a.flat[0]) if a.size and np.all(a == a.flat[0]) else str(a)

            return f"Box({bound(self.low)}, {bound(self.high)}, {self.shape}, {self.dtype})"


__all__ = ["Box", "HAVE_GYMNASIUM"]
