"""Recipe weights: the weight spec forms, their checks and :func:`weight_system`."""

from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import PlainValidator, WithJsonSchema

from magrobust.errors import InvalidInputError
from magrobust.lti.tfstring import parse_tf
from magrobust.lti.weights import as_weight, makeweight
from magrobust.recipes.schema._base import _HUGE, _Model

_WEIGHT_SCHEMA = {
    "description": (
        "A stable, proper weight: a number, a transfer-function text such as "
        "'(67.003*s + 0.268)/(s + 0.4)', {zeros, poles, gain}, {num, den} (descending powers "
        "of s) or {makeweight: {dc_gain, crossover_rad_s, hf_gain, gain_at_crossover, order}}."
    ),
    "anyOf": [
        {"type": "number"},
        {"type": "string"},
        {
            "type": "object",
            "properties": {
                "zeros": {"type": "array"},
                "poles": {"type": "array"},
                "gain": {"type": "number"},
            },
            "required": ["gain"],
            "additionalProperties": False,
        },
        {
            "type": "object",
            "properties": {"num": {"type": "array"}, "den": {"type": "array"}},
            "required": ["num", "den"],
            "additionalProperties": False,
        },
        {
            "type": "object",
            "properties": {
                "makeweight": {
                    "type": "object",
                    "properties": {
                        "dc_gain": {"type": "number"},
                        "crossover_rad_s": {"type": "number"},
                        "gain_at_crossover": {"type": "number"},
                        "hf_gain": {"type": "number"},
                        "order": {"type": "integer"},
                    },
                    "required": ["dc_gain", "crossover_rad_s", "hf_gain"],
                    "additionalProperties": False,
                }
            },
            "required": ["makeweight"],
            "additionalProperties": False,
        },
    ],
}
_MAKEWEIGHT_KEYS = {"dc_gain", "crossover_rad_s", "gain_at_crossover", "hf_gain", "order"}


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def weight_system(spec, name: str):
    """The control.StateSpace of a recipe weight spec (already validated by the schema)."""
    if isinstance(spec, dict) and "makeweight" in spec:
        options = spec["makeweight"]
        crossover = (
            options["crossover_rad_s"]
            if "gain_at_crossover" not in options
            else (options["crossover_rad_s"], options["gain_at_crossover"])
        )
        return makeweight(
            options["dc_gain"], crossover, options["hf_gain"], options.get("order", 1), name=name
        )
    if isinstance(spec, dict) and "num" in spec:
        return as_weight((spec["num"], spec["den"]), name=name)
    return as_weight(spec, name=name)


def _check_weight(spec):
    if isinstance(spec, bool) or not (
        _is_number(spec) or isinstance(spec, str) or isinstance(spec, dict)
    ):
        raise ValueError(
            "must be a number, a transfer-function text or a mapping (zeros/poles/gain, "
            f"num/den or makeweight), not {type(spec).__name__}"
        )
    if _is_number(spec) and not math.isfinite(spec):
        raise ValueError("must be finite")
    if _is_number(spec) and abs(spec) > _HUGE:
        raise ValueError(f"must have a magnitude of at most {_HUGE:g}")
    if isinstance(spec, dict):
        keys = set(map(str, spec))
        if "makeweight" in keys:
            options = spec["makeweight"]
            if keys != {"makeweight"} or not isinstance(options, dict):
                raise ValueError("a makeweight weight is {makeweight: {dc_gain, ...}} alone")
            unknown = sorted(set(map(str, options)) - _MAKEWEIGHT_KEYS)
            if unknown:
                raise ValueError(f"unknown makeweight keys {unknown}")
            for key, value in options.items():
                if not _is_number(value) or not math.isfinite(value) or abs(value) > _HUGE:
                    raise ValueError(f"makeweight {key} must be a finite number")
            missing = sorted({"dc_gain", "crossover_rad_s", "hf_gain"} - set(options))
            if missing:
                raise ValueError(f"makeweight needs {missing}")
            if "order" in options and not isinstance(options["order"], int):
                raise ValueError("makeweight order must be an integer")
        elif "num" in keys or "den" in keys:
            if keys != {"num", "den"}:
                raise ValueError("a coefficient weight has the keys num and den only")
            for key in ("num", "den"):
                values = spec[key]
                if not isinstance(values, list) or not values or len(values) > 50:
                    raise ValueError(f"{key} must be a list of 1 to 50 numbers")
                for value in values:
                    if not _is_number(value) or not math.isfinite(value) or abs(value) > _HUGE:
                        raise ValueError(f"{key} must be a list of finite numbers")
        else:
            unknown = sorted(keys - {"zeros", "poles", "gain"})
            if unknown or "gain" not in keys:
                raise ValueError(
                    "a zpk weight has the keys zeros, poles and gain (required) only"
                    + (f", not {unknown}" if unknown else "")
                )
            for key in ("zeros", "poles"):
                values = spec.get(key, [])
                if not isinstance(values, list) or len(values) > 50:
                    raise ValueError(f"{key} must be a list of at most 50 roots")
                for value in values:
                    parts = value if isinstance(value, list) else [value]
                    if len(parts) not in (1, 2) or not all(
                        _is_number(p) and math.isfinite(p) and abs(p) <= _HUGE for p in parts
                    ):
                        raise ValueError(f"{key} must be finite numbers or [re, im] pairs")
            gain = spec["gain"]
            if not _is_number(gain) or not math.isfinite(gain) or abs(gain) > _HUGE:
                raise ValueError("gain must be a finite number")
    polynomials = _weight_polynomials(spec)
    if polynomials is not None:
        _check_order(len(np.trim_zeros(np.asarray(polynomials[1], float), "f")) - 1)
        _check_coefficients(*polynomials)
    try:
        system = weight_system(spec, "W")
    except InvalidInputError as error:
        raise ValueError(str(error).removeprefix("weight W: ").removeprefix("weight W ")) from None
    except (ValueError, TypeError, ArithmeticError, OverflowError) as error:
        raise ValueError(f"is not a valid weight ({' '.join(str(error).split())[:100]})") from None
    _check_order(system.nstates)
    return spec


def _check_order(order: int) -> None:
    if order > MAX_WEIGHT_ORDER:
        raise ValueError(
            f"has order {order}, above the {MAX_WEIGHT_ORDER} that synthesis is measured to "
            f"handle (the augmented plant at most {MAX_AUGMENTED_ORDER} states); use a "
            "lower-order weight (a makeweight of order ≤ 10, or fewer poles)"
        )


# Measured with benchmarks/bench_weight_order.py (designs/chen2009_mu.yaml, W1 multiplied by
# ((s+2)/(s+1))^n): hinf and musyn give the same verified γ / μ up to 41-45 states (at most
# 75 s), while at 50 states (where the weight's coefficients also pass 1e12, see
# _check_coefficients) hinf reports a false InfeasibleError.
MAX_WEIGHT_ORDER = 36
"""Highest order (number of states) of one weight."""

MAX_AUGMENTED_ORDER = 40
"""Highest number of states of the augmented plant: the plant plus every weight."""


def _weight_polynomials(spec):
    """(numerator, denominator) coefficients of a text, num/den or zpk weight; else None."""
    if isinstance(spec, str):
        try:
            tf = parse_tf(spec)
        except InvalidInputError as error:
            raise ValueError(str(error)) from None
        return tf.num[0][0], tf.den[0][0]
    if isinstance(spec, dict) and "num" in spec:
        return spec["num"], spec["den"]
    if isinstance(spec, dict) and "gain" in spec:

        def roots(key):
            return [complex(*r) if isinstance(r, list) else complex(r) for r in spec.get(key, [])]

        with np.errstate(all="ignore"):
            num = spec["gain"] * np.real(np.poly(roots("zeros")))
            return np.atleast_1d(num), np.atleast_1d(np.real(np.poly(roots("poles"))))
    return None


def _check_coefficients(num, den) -> None:
    """Every coefficient at most 1e12 times the leading denominator coefficient: beyond that
    the polynomial-to-state-space step (SLICOT TD04AD) overflows or loses every digit."""
    num = [float(c) for c in num]
    den = [float(c) for c in den]
    while den and den[0] == 0.0:
        den.pop(0)
    if not den:
        raise ValueError("has a zero denominator")
    lead = den[0]
    for label, coefficients in (("numerator", num), ("denominator", den)):
        for c in coefficients:
            ratio = abs(c / lead)
            if not math.isfinite(ratio) or ratio > _HUGE:
                raise ValueError(
                    f"has a {label} coefficient {c:g}, {ratio:.3g} times the leading "
                    f"denominator coefficient, above the {_HUGE:g} up to which it can be "
                    "realized accurately; scale the weight's gain or frequencies down, or "
                    "lower its order"
                )


WeightSpec = Annotated[Any, PlainValidator(_check_weight), WithJsonSchema(_WEIGHT_SCHEMA)]


class Weights(_Model):
    """Weighting functions; each key is optional and defaults to the plant's published one."""

    W0: WeightSpec | None = None
    Wn: WeightSpec | None = None
    W1: WeightSpec | None = None
    W2: WeightSpec | None = None
    Wact: WeightSpec | None = None
    Wunc: WeightSpec | None = None
    Wi: WeightSpec | None = None
    Wp: WeightSpec | None = None

    def given(self) -> dict:
        """The weights the recipe sets, by name."""
        return {key: value for key, value in self.model_dump().items() if value is not None}
