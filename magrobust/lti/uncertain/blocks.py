"""Descriptors of the uncertain elements and the maps between physical and normalized values.

Each element is normalized to a unit-bounded perturbation: a real ``δ ∈ [-1, 1]`` for
:class:`UReal`, a complex ``|δ| ≤ 1`` for :class:`UComplex`, and ``‖Δ‖∞ ≤ 1`` for
:class:`ULTIDyn`.  An element is the upper LFT ``Fu(N, δ) = N22 + N21 δ (1 - N11 δ)^-1 N12`` of
a small constant matrix N (:meth:`lft_matrix`), so δ = 0 is always the nominal value.

Real parameters with an asymmetric range use the same bilinear (LFT) map as MATLAB's ``ureal``:
``p(δ) = nominal + a δ / (1 + b δ)`` with ``b = (dl - dh) / (dl + dh)`` and
``a = 2 dl dh / (dl + dh)`` where ``dl = nominal - lo`` and ``dh = hi - nominal``; it is
monotone on [-1, 1], gives ``p(-1) = lo``, ``p(0) = nominal``, ``p(1) = hi``, and is linear
(b = 0) when the range is symmetric.  One Δ channel per occurrence either way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from magrobust.errors import InvalidInputError


@dataclass(frozen=True)
class UReal:
    """A real parameter in ``[lo, hi]`` with its nominal value (normalized δ ∈ [-1, 1])."""

    name: str
    nominal: float
    lo: float
    hi: float

    kind = "ureal"
    shape = (1, 1)

    @property
    def _ab(self) -> tuple[float, float]:
        dl, dh = self.nominal - self.lo, self.hi - self.nominal
        return 2 * dl * dh / (dl + dh), (dl - dh) / (dl + dh)

    def lft_matrix(self) -> np.ndarray:
        a, b = self._ab
        return np.array([[-b, 1.0], [a, self.nominal]])

    def physical(self, delta: float) -> float:
        """The parameter value at normalized δ."""
        a, b = self._ab
        return self.nominal + a * delta / (1 + b * delta)

    def normalized(self, value) -> float:
        """The normalized δ of a physical value (must lie in [lo, hi])."""
        value = float(value)
        if not np.isfinite(value):
            raise InvalidInputError(f"value of ureal {self.name!r} must be finite, got {value}")
        a, b = self._ab
        offset = value - self.nominal
        return offset / (a - b * offset)


@dataclass(frozen=True)
class UComplex:
    """A complex parameter in the disc ``|p - nominal| ≤ radius`` (normalized |δ| ≤ 1)."""

    name: str
    nominal: float  # real: the fixed part M is a real StateSpace
    radius: float

    kind = "ucomplex"
    shape = (1, 1)

    def lft_matrix(self) -> np.ndarray:
        return np.array([[0.0, 1.0], [self.radius, self.nominal]])

    def physical(self, delta) -> complex:
        return self.nominal + self.radius * complex(delta)

    def normalized(self, value) -> complex:
        return (complex(value) - self.nominal) / self.radius


@dataclass(frozen=True)
class ULTIDyn:
    """An unknown stable LTI system ny × nu with ``‖Δ‖∞ ≤ bound`` (normalized ‖Δ‖∞ ≤ 1)."""

    name: str
    shape: tuple[int, int]
    bound: float

    kind = "ultidyn"

    def lft_matrix(self) -> np.ndarray:
        ny, nu = self.shape
        N = np.zeros((nu + ny, ny + nu))
        N[:nu, ny:] = np.eye(nu)  # z = u
        N[nu:, :ny] = self.bound * np.eye(ny)  # y = bound · w
        return N


Block = UReal | UComplex | ULTIDyn
