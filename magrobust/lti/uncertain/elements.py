"""The uncertain elements ``ureal``, ``ucomplex`` and ``ultidyn`` as uncertain systems.

Each returns an :class:`~magrobust.lti.uncertain.system.UncertainSystem`, so an element is an
ordinary value in system arithmetic (``k / (m * s**2)`` style expressions, ``feedback``,
``connect``); see :mod:`magrobust.lti.uncertain.blocks` for the normalization.
"""

from __future__ import annotations

import math

import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain.blocks import UComplex, ULTIDyn, UReal
from magrobust.lti.uncertain.system import UncertainSystem


def _check_name(name) -> str:
    if not isinstance(name, str) or not name.isidentifier():
        raise InvalidInputError(f"an uncertain element needs an identifier name, got {name!r}")
    return name


def _finite(name: str, what: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} of {name!r} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InvalidInputError(f"{what} of {name!r} must be finite, got {value!r}")
    return number


def ureal(name, nominal, *, percent=None, plusminus=None, range=None) -> UncertainSystem:
    """An uncertain real parameter (MATLAB ``ureal``).

    Parameters
    ----------
    name : str
        Identifier of the parameter (the same name in two places means the same parameter).
    nominal : float
        Nominal value (normalized δ = 0).
    percent : float or (float, float), optional
        Relative deviation in percent of ``|nominal|``; a pair gives (below, above).
    plusminus : float or (float, float), optional
        Absolute deviation; a pair ``(lo, hi)`` as in MATLAB means ``[nominal + lo,
        nominal + hi]`` (lo < 0 < hi).
    range : (float, float), optional
        The interval ``[lo, hi]``; must contain the nominal strictly inside.

    Exactly one of ``percent``, ``plusminus``, ``range`` must be given.  δ = -1 gives lo and
    δ = +1 gives hi; asymmetric ranges use MATLAB's bilinear map (see ``blocks``).

    Raises
    ------
    InvalidInputError
        Two or none of the range options, a non-positive deviation, or a range that does not
        contain the nominal.
    """
    name = _check_name(name)
    nominal = _finite(name, "nominal", nominal)
    given = [
        k
        for k, v in (("percent", percent), ("plusminus", plusminus), ("range", range))
        if v is not None
    ]
    if len(given) != 1:
        raise InvalidInputError(
            f"ureal {name!r}: give exactly one of percent, plusminus or range, got "
            f"{given or 'none'}"
        )
    if range is not None:
        lo, hi = _pair(name, "range", range)
    else:
        value = percent if percent is not None else plusminus
        if np.ndim(value) == 0:
            below = above = _finite(name, given[0], value)
            if below <= 0:
                raise InvalidInputError(f"ureal {name!r}: {given[0]} must be > 0, got {value!r}")
        else:
            below, above = _pair(name, given[0], value)
            below = -below
            if below <= 0 or above <= 0:
                raise InvalidInputError(
                    f"ureal {name!r}: {given[0]} pair must be (negative, positive), got {value!r}"
                )
        if percent is not None:
            if nominal == 0:
                raise InvalidInputError(f"ureal {name!r}: percent needs a nonzero nominal")
            below, above = below * abs(nominal) / 100, above * abs(nominal) / 100
        lo, hi = nominal - below, nominal + above
    if not lo < nominal < hi:
        raise InvalidInputError(
            f"ureal {name!r}: range [{lo:g}, {hi:g}] does not contain the nominal {nominal:g}"
        )
    return UncertainSystem.from_block(UReal(name, nominal, lo, hi))


def _pair(name: str, what: str, value) -> tuple[float, float]:
    if np.ndim(value) != 1 or len(value) != 2:
        raise InvalidInputError(f"ureal {name!r}: {what} must be a pair, got {value!r}")
    return _finite(name, what, value[0]), _finite(name, what, value[1])


def ucomplex(name, nominal, radius) -> UncertainSystem:
    """An uncertain complex parameter in the disc ``|p - nominal| ≤ radius`` (radius > 0)."""
    name = _check_name(name)
    radius = _finite(name, "radius", radius)
    if radius <= 0:
        raise InvalidInputError(f"ucomplex {name!r}: radius must be > 0, got {radius!r}")
    if np.iscomplexobj(nominal) and complex(nominal).imag != 0:
        # the fixed part M is a real StateSpace; a complex nominal would make it complex
        raise InvalidInputError(f"ucomplex {name!r}: only a real nominal is supported")
    nominal = _finite(name, "nominal", np.real(nominal))
    return UncertainSystem.from_block(UComplex(name, nominal, radius))


def ultidyn(name, shape, bound=1.0) -> UncertainSystem:
    """An uncertain stable LTI system of ``shape = (ny, nu)`` with ``‖Δ‖∞ ≤ bound``."""
    name = _check_name(name)
    if (
        np.ndim(shape) != 1
        or len(shape) != 2
        or not all(isinstance(n, (int, np.integer)) and n > 0 for n in shape)
    ):
        raise InvalidInputError(f"ultidyn {name!r}: shape must be (ny, nu) > 0, got {shape!r}")
    bound = _finite(name, "bound", bound)
    if bound <= 0:
        raise InvalidInputError(f"ultidyn {name!r}: bound must be > 0, got {bound!r}")
    return UncertainSystem.from_block(ULTIDyn(name, (int(shape[0]), int(shape[1])), bound))
