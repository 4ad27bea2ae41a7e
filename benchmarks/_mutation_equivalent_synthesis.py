"""Equivalent mutants of synthesis/mu*.py and synthesis/hinf*.py (merged into mutation.py).

Mutant name → why no test can tell it from the original.  "Heuristic effort" mutants change
how hard a search tries (starts, iterations, warm starts) on paths whose result is certified
anyway: a test may only check the certificate, never the search's point value (COMMON
standards), so these are equivalent under the public contract, and are named one by one.
"""

from __future__ import annotations

_MU = "magrobust.synthesis.mu."
_HR = "magrobust.synthesis.hinf_result."
_HRIC = "magrobust.synthesis.hinf_riccati."
_UP = "magrobust.synthesis.mu_upper."
_LO = "magrobust.synthesis.mu_lower."
_LMI = "magrobust.synthesis.mu_lmi."

# Search effort: the lower bound is certified by its Δ whatever the starts, and the closed-form
# test cases reach μ from the remaining starts (a test may not assert which start found it).
_STARTS = "search effort: one start of the certified real lower-bound search changed or dropped"
_SEED = "search effort: the seed of the random real starts (any seed is as valid)"
_EFFORT = "search effort: iterations or stopping of a certified bound's optimizer"
_DIAGONAL = (
    "a real block of a start is read only through its first diagonal entry (_initial_params), "
    "so inf off-diagonal entries of r / eye are never read"
)
_WARM = (
    "start vectors of the subspace iteration: any full-rank pair converges to the same σ̄, "
    "and the bound is recomputed by LAPACK"
)
_LFT = (
    "python-control's lft defaults nu and ny to K's outputs and inputs, which are ncon and "
    "nmeas for a controller of this plant"
)

_TOP = "the eigenvalue `_top` is computed but dropped by _finish (keys starting with _)"
_MEASURE_ZERO = "a strict vs non-strict comparison (or a 1-ulp shift) at a threshold: measure zero"

EQUIVALENT_SYNTHESIS: dict[str, str] = {
    **{_MU + f"x__spectral_radius_bounds__mutmut_{k}": _TOP for k in (11, 23, 48, 55, 64)},
    _MU + "x__spectral_radius_bounds__mutmut_7": _MEASURE_ZERO,
    _MU + "x__spectral_radius_bounds__mutmut_8": _MEASURE_ZERO,
    _MU + "x__spectral_radius_bounds__mutmut_18": "one repeated scalar block: M is square",
    **{_MU + f"x__mixed_lower__mutmut_{k}": _STARTS for k in (13, 23, 27, 31, 32, 41, 59)},
    **{_MU + f"x__mixed_lower__mutmut_{k}": _STARTS for k in (71, 72, 73)},
    _MU + "x__mixed_lower__mutmut_19": "use_sign=None reads as False in the conditional",
    _MU + "x__mixed_lower__mutmut_8": _SEED,
    _MU + "x__mixed_lower__mutmut_9": _SEED,
    _MU + "x__lmi_bounds__mutmut_24": _SEED,
    _MU + "x__lmi_bounds__mutmut_25": _SEED,
    _MU + "x__lmi_bounds__mutmut_29": _STARTS,
    _MU + "x__lmi_bounds__mutmut_35": "use_sign=None reads as False in the conditional",
    _MU + "x__project_real__mutmut_7": _STARTS,
    _MU + "x__project_real__mutmut_8": _STARTS,
    _MU + "x__project_real__mutmut_13": _DIAGONAL,
    _MU + "x__random_real_start__mutmut_11": _DIAGONAL,
    **{_MU + f"x__random_real_start__mutmut_{k}": _SEED for k in (8, 12, 15, 16, 17, 18, 19)},
    **{_UP + f"x_bfgs_log_d__mutmut_{k}": _EFFORT for k in (1, 31, 37, 47)},
    _UP + "x_bfgs_log_d__mutmut_50": "a float 0/1 array serves as the same mask as a bool one",
    _HRIC + "x_riccati_synthesis__mutmut_4": (
        "without a true plant the loop is closed with the balanced plant, a state similarity "
        "of P: the same closed-loop transfer function"
    ),
    **{_UP + f"x_bfgs_log_d__mutmut_{k}": _WARM for k in (9, 11, 13, 18)},
    _UP + "x_scalar_dscale_upper__mutmut_16": (
        "tol not forwarded: complex_dscale_bounds' default 1e-4 equals scalar_dscale_upper's"
    ),
    **{_LO + f"x__realign_full_blocks__mutmut_{k}": _STARTS for k in (22, 28, 29, 36)},
    _LO + "x__realign_full_blocks__mutmut_24": _MEASURE_ZERO,
    _LO + "x__realign_full_blocks__mutmut_27": _MEASURE_ZERO,
    _LMI + "xǁLmiUpperBoundǁ_solve_sdp__mutmut_25": "min 2t has the argmin of min t",
    _HRIC + "x_is_well_conditioned__mutmut_24": "max(1.0, 1.0) = max(0.0, 1.0)",
    _HRIC + "x_zero_riccati_solutions__mutmut_13": "D is square here (checked just before)",
    _HR + "x_verify__mutmut_6": _LFT,
    _HR + "x_verify__mutmut_7": _LFT,
    _HR + "x_verify__mutmut_8": (
        "an unstable finite loop has hinfnorm inf and is rejected just below; a loop whose A "
        "overflows is refused by lft itself (ValueError, not well posed)"
    ),
}
