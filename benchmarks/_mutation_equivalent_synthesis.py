"""Equivalent mutants of synthesis/mu*.py and synthesis/hinf*.py (merged into mutation.py).

Mutant name → why no test can tell it from the original.  "Heuristic effort" mutants change
how hard a search tries (starts, iterations, warm starts) on paths whose result is certified
anyway: a test may only check the certificate, never the search's point value (COMMON
standards), so these are equivalent under the public contract, and are named one by one.
"""

from __future__ import annotations

_MU = "magrobust.synthesis.mu."

_TOP = "the eigenvalue `_top` is computed but dropped by _finish (keys starting with _)"
_MEASURE_ZERO = "a strict vs non-strict comparison (or a 1-ulp shift) at a threshold: measure zero"

EQUIVALENT_SYNTHESIS: dict[str, str] = {
    **{_MU + f"x__spectral_radius_bounds__mutmut_{k}": _TOP for k in (11, 23, 48, 55, 64)},
    _MU + "x__spectral_radius_bounds__mutmut_7": _MEASURE_ZERO,
    _MU + "x__spectral_radius_bounds__mutmut_8": _MEASURE_ZERO,
    _MU + "x__spectral_radius_bounds__mutmut_18": "one repeated scalar block: M is square",
}
