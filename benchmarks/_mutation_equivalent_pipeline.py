"""Equivalent mutants of the pipeline, report-verdict and flight-software targets of
benchmarks/mutation.py: mutant name → why no test can tell it from the original."""

from __future__ import annotations

_G = "magrobust.pipeline.gate."
_NOT_FALSE = "default_applies is only read as `not default_applies`: None acts as False"
_DEFAULT_NONE = (
    "the schema's default of this bound is None (recipes/schema.py, Gate), so a bound the "
    "recipe did not set is skipped before default_applies is read"
)
_F = "magrobust.sim.fsw."
_AT_LIMIT = "> vs >= at exactly the limit: the scale is then limit/largest = 1, the same dipole"
_ANY_NUMBER = (
    "asarray without dtype=float: integer or bool input reaches the compiled kernels as int64, "
    "which numba compiles too, and every result is float arithmetic (a division, a float "
    "weight) with the same value"
)
_ONE_COLON = (
    "no gate message holds a second ': ' (scenario names match [A-Za-z0-9_.-], schema "
    "ScenarioSpec.name; the check lines have none), so split/rsplit at ': ' once, twice or "
    "at every one give the same last part"
)

EQUIVALENT: dict[str, str] = {
    **{_G + f"x_evaluate_gate__mutmut_{k}": _NOT_FALSE for k in (103, 175, 187, 208)},
    **{_G + f"x_evaluate_gate__mutmut_{k}": _DEFAULT_NONE for k in (117, 182, 203, 224)},
    _G + "x_evaluate_gate__mutmut_134": "dict.get(key, None) and dict.get(key) are the same",
    **{_G + f"x__verdict_text__mutmut_{k}": _ONE_COLON for k in (23, 24, 26)},
    **{
        f"magrobust.pipeline.validation.x_build_controller__mutmut_{k}": (
            "the gains times the float σ are float64 whatever asarray's dtype (the schema's "
            "kp, kd are numbers)"
        )
        for k in (87, 89, 95, 97)
    },
    "magrobust.pipeline.validation.x_build_scenario__mutmut_26": (
        "InitialState normalizes q_BO: (2, 0, 0, 0) becomes (1, 0, 0, 0)"
    ),
    _F + "allocation.x_saturate_preserving_direction__mutmut_13": _AT_LIMIT,
    _F + "basic.xǁBdotControllerǁstep__mutmut_30": _AT_LIMIT,
    **{
        _F + name: "Command's wheel torque defaults to 0.0"
        for name in (
            "basic.xǁZeroControllerǁstep__mutmut_4",
            "pd.xǁClassicalPDControllerǁstep__mutmut_5",
            "pd.xǁClassicalPDControllerǁstep__mutmut_21",
            "lti_controller.xǁMuControllerǁstep__mutmut_12",
            "lti_controller.xǁMuControllerǁstep__mutmut_19",
            "quasi_pd.xǁQuasiPDControllerǁstep__mutmut_5",
            "quasi_pd.xǁQuasiPDControllerǁstep__mutmut_10",
        )
    },
    **{
        _F + f"basic.xǁBdotControllerǁreset__mutmut_{k}": (
            "_previous_t_s is read only once _previous_B_T is set, and the two are set together"
        )
        for k in (2, 3)
    },
    **{
        _F + f"feedback_linearization.x_linearizing_torque__mutmut_{k}": (
            "for numbers (int, float, bool) v − α is float64 whatever asarray's dtype"
        )
        for k in (10, 12)
    },
    **{_F + f"allocation.x_dipole_from_torque__mutmut_{k}": _ANY_NUMBER for k in (4, 6, 9, 11)},
    **{
        _F + f"feedback_linearization.x__split_state__mutmut_{k}": _ANY_NUMBER
        for k in (3, 5, 15, 17)
    },
    _F + "feedback_linearization.x_feedback_linearization_terms__mutmut_46": (
        "output_derivatives returns 9 values, so terms[6:10] is terms[6:9]"
    ),
    **{
        _F + f"lti_controller.x_chen2009_paper_controller__mutmut_{k}": (
            "one factor with timebase None in series with dt = 0.1 factors: python-control "
            "0.10 gives the cascade dt = 0.1, the same system"
        )
        for k in (10, 40)
    },
    **{
        _F + f"lti_controller.x_chen2009_paper_controller__mutmut_{k}": (
            "zip's strict only matters for unequal lengths; the 4 zeros and poles[:4] are equal"
        )
        for k in (25, 28, 34)
    },
    _F + "lti_controller.xǁMuControllerǁstep__mutmut_3": (
        "> vs >= at periods exactly 1e-9 s apart (measure zero)"
    ),
    _F + "lti_controller.x_discrete_siso_matrices__mutmut_29": (
        "math.isclose's default rel_tol is 1e-9, the value given"
    ),
    _F + "lti_controller.x_discrete_siso_matrices__mutmut_46": (
        "flight_realization of a static K (0 states) returns it unchanged (checked: A 0×0, "
        "same D and dt)"
    ),
    _F + "pd.xǁClassicalPDControllerǁreset__mutmut_3": (
        "the workspace has 11 floats, so [8:12] is the same slice as [8:11]"
    ),
    _F + "sequence.xǁRecoverySequenceǁreset__mutmut_4": (
        "_started is only read as `not self._started`: None acts as False"
    ),
    "magrobust.report.html.x_render_html__mutmut_55": (
        "jinja2's PackageLoader.get_source does not read its environment argument"
    ),
}
