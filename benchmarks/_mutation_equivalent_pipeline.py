"""Equivalent mutants of the pipeline, report-verdict and flight-software targets of
benchmarks/mutation.py: mutant name → why no test can tell it from the original."""

from __future__ import annotations

_G = "magrobust.pipeline.gate."
_NOT_FALSE = "default_applies is only read as `not default_applies`: None acts as False"
_DEFAULT_NONE = (
    "the schema's default of this bound is None (recipes/schema.py, Gate), so a bound the "
    "recipe did not set is skipped before default_applies is read"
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
    "magrobust.report.html.x_render_html__mutmut_55": (
        "jinja2's PackageLoader.get_source does not read its environment argument"
    ),
}
