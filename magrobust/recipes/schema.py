"""The design-recipe schema: pydantic models of ``designs/NAME.yaml``.

Every model forbids unknown keys (a typo is an error, never silently ignored), refuses
non-finite numbers and converts nothing implicitly (``"0.3"`` is not a number, ``1`` is not a
bool).  Units are SI unless a key's suffix says otherwise (``_deg``, ``_deg_s``).

Top-level sections::

    name            identifier of the design (letters, digits, _ . -); default report folder
    description     free text
    source          the paper or book the design reproduces
    assumptions     list of {key | topic, value, reason}: choices where the source is silent
    plant           kind: chen2009 | tf | zpk | ss | skogestad_distillation
    interconnection chen2009_fig1 (default for SISO plants) | skogestad_input_uncertainty
    weights         W0 Wn W1 W2 Wact Wunc (Chen 2009) or Wi Wp (Skogestad): tf text, number,
                    {zeros, poles, gain}, {num, den} or {makeweight: {...}}
    uncertainty     blocks: MATLAB mussv block rows (default: the interconnection's)
    synthesis       method: hinf | musyn | pd | quasi_pd | pid, with its options
    discretization  Ts_s, method (zoh | foh | tustin | matched), prewarp_rad_s
    validation      spacecraft and scenarios of the nonlinear simulation
    gate            bounds on γ, μ, loop margins and simulation metrics
    quick           the shortened settings of ``--quick`` (D-K iterations, durations)
    report          report options
    export          file names of the controller exports, relative to the report folder

``assumptions`` entries with a ``key`` must name a value of the recipe (``plant.b0``); their
``value`` is that value (filled in when left out, an error when it differs).  Entries about
something that is not one recipe value (the interconnection of Fig. 1) use ``topic``.
"""

from __future__ import annotations

import math
import re
from pathlib import PurePosixPath, PureWindowsPath
from typing import Annotated, Any, Literal

import control
import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from magrobust.errors import InvalidInputError
from magrobust.lti.plant_checks import ZERO_GAIN_FLOOR, hidden_modes, is_numerically_zero
from magrobust.lti.tfstring import parse_tf
from magrobust.lti.weights import as_weight, makeweight

__all__ = [
    "MANIFEST_FILE",
    "REPORT_FOLDER_FILES",
    "SYNTHESIS_METHODS",
    "Recipe",
    "weight_system",
]

SYNTHESIS_METHODS = ("hinf", "musyn", "pd", "quasi_pd", "pid")

# Largest magnitude accepted for any number of a recipe: far beyond every physical value,
# small enough that squares and products stay finite.
_HUGE = 1e12
AT_MARK = "\x1f"  # separates the key path from the problem in errors of cross-section checks


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


def at(path: str, problem: str) -> ValueError:
    """An error of a cross-section check, located at ``path`` (read by the loader)."""
    return ValueError(f"{AT_MARK}{path}{AT_MARK}{problem}")


def _bounded(value: float) -> float:
    if abs(value) > _HUGE:
        raise ValueError(f"must have a magnitude of at most {_HUGE:g}")
    return float(value)


Real = Annotated[float, AfterValidator(_bounded)]
Positive = Annotated[float, Field(gt=0), AfterValidator(_bounded)]
NonNegative = Annotated[float, Field(ge=0), AfterValidator(_bounded)]
Fraction = Annotated[float, Field(gt=0, lt=1)]
Vector3 = Annotated[list[Real], Field(min_length=3, max_length=3)]
Seed = Annotated[int, Field(ge=0, le=2**63 - 1)]


# -- weights -------------------------------------------------------------------------------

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


# -- plant ---------------------------------------------------------------------------------


def _check_tf_text(text: str) -> str:
    try:
        tf = parse_tf(text)
    except InvalidInputError as error:
        raise ValueError(str(error)) from None
    num = [c for c in tf.num[0][0]]
    den = [c for c in tf.den[0][0]]
    while num and num[0] == 0:
        num.pop(0)
    if len(num) > len(den):
        raise ValueError(f"the transfer function {text!r} is improper (more zeros than poles)")
    return text


TfText = Annotated[str, Field(min_length=1, max_length=1000), AfterValidator(_check_tf_text)]
Matrix = list[list[Real]]


_ZERO_PLANT = (
    f"gives a plant whose gain is below {ZERO_GAIN_FLOOR:g} at every frequency from 1e-6 to "
    "1e6 rad/s (got {value}): the control would have no effect; give the plant's real gain"
)
_CANCELLED_POLE = (
    "cancels the unstable or marginal pole at s = {pole} with a zero, which hides it from the "
    "loop (no controller can stabilize it); remove the common factor or give the plant in ss form"
)


def _complex_text(value: complex) -> str:
    value = complex(value)
    return f"{value.real:.6g}" if value.imag == 0 else f"{value.real:.6g}{value.imag:+.6g}j"


def _cancelled_unstable_poles(num, poles) -> list[complex]:
    """Unstable or marginal poles at which the numerator vanishes (relative to its terms)."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    poles = np.asarray(poles, dtype=complex).ravel()
    if num.size <= 1 or poles.size == 0:
        return []
    floor = 100.0 * np.finfo(float).eps * float(np.max(np.abs(poles)))
    unsafe = poles[poles.real >= -(1e-8 * np.abs(poles) + floor)]
    powers = np.arange(num.size - 1, -1, -1)
    found = []
    for pole in unsafe:
        terms = np.abs(num) * np.abs(pole) ** powers
        if abs(np.polyval(num, pole)) <= 1e-8 * float(np.sum(terms)):
            found.append(complex(pole))
    return found


class Chen2009Plant(_Model):
    """One axis of Chen, Jing & Li (2009) after the transform (31): G = b0/(s² + a1 s + a0)."""

    kind: Literal["chen2009"]
    a0: Real = Field(description="transform (31) coefficient a0 (1/s²)")
    a1: Real = Field(description="transform (31) coefficient a1 (1/s)")
    b0: Real = Field(description="transform (31) gain b0 (non-zero)")

    @field_validator("b0")
    @classmethod
    def _nonzero(cls, value):
        if value == 0:
            raise ValueError("must be non-zero, otherwise the control has no effect")
        return value

    @model_validator(mode="after")
    def _not_numerically_zero(self):
        G = control.tf([self.b0], [1.0, self.a1, self.a0])
        if is_numerically_zero(G):
            raise at("plant.b0", _ZERO_PLANT.format(value=self.b0))
        return self


class TfPlant(_Model):
    """A SISO plant as transfer-function text; a list is the series product of its items."""

    kind: Literal["tf"]
    tf: TfText | list[TfText] = Field(description="e.g. '1/(0.00222*s^2 + 2.2*s)'")

    @field_validator("tf")
    @classmethod
    def _not_empty(cls, value):
        if isinstance(value, list) and not 1 <= len(value) <= 10:
            raise ValueError("must list 1 to 10 transfer functions")
        return value

    @model_validator(mode="after")
    def _keeps_gain_and_unstable_poles(self):
        texts = [self.tf] if isinstance(self.tf, str) else self.tf
        num, den = np.ones(1), np.ones(1)
        for text in texts:
            factor = parse_tf(text)
            num = np.polymul(num, factor.num[0][0])
            den = np.polymul(den, factor.den[0][0])
        if is_numerically_zero(control.tf(num, den)):
            raise at("plant.tf", _ZERO_PLANT.format(value=self.tf))
        cancelled = _cancelled_unstable_poles(num, np.roots(np.trim_zeros(den, "f")))
        if cancelled:
            raise at("plant.tf", _CANCELLED_POLE.format(pole=_complex_text(cancelled[0])))
        return self


class ZpkPlant(_Model):
    """A SISO plant as zeros, poles (numbers or [re, im] pairs) and gain."""

    kind: Literal["zpk"]
    zeros: list[Real | Annotated[list[Real], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list, max_length=50
    )
    poles: list[Real | Annotated[list[Real], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list, max_length=50
    )
    gain: Real

    @model_validator(mode="after")
    def _keeps_gain_and_unstable_poles(self):
        zeros = [complex(*z) if isinstance(z, list) else z for z in self.zeros]
        poles = [complex(*p) if isinstance(p, list) else p for p in self.poles]
        num = self.gain * np.real(np.poly(zeros)) if zeros else np.array([self.gain])
        den = np.real(np.poly(poles)) if poles else np.array([1.0])
        if len(num) <= len(den) and is_numerically_zero(control.tf(num, den)):
            raise at("plant.gain", _ZERO_PLANT.format(value=self.gain))
        cancelled = _cancelled_unstable_poles(np.real(np.poly(zeros)), np.array(poles))
        if cancelled:
            raise at("plant.zeros", _CANCELLED_POLE.format(pole=_complex_text(cancelled[0])))
        return self


class SsPlant(_Model):
    """A plant as state-space matrices A, B, C, D."""

    kind: Literal["ss"]
    A: Matrix
    B: Matrix
    C: Matrix
    D: Matrix

    @model_validator(mode="after")
    def _shapes(self):
        n = len(self.A)
        if n > 100:
            raise ValueError("at most 100 states")
        if any(len(row) != n for row in self.A):
            raise ValueError("A must be square")
        if len(self.B) != n or len(self.C[0] if self.C else []) != n:
            raise ValueError("B must have as many rows and C as many columns as A")
        inputs = len(self.B[0]) if self.B else len(self.D[0]) if self.D else 0
        outputs = len(self.C)
        if len(self.D) != outputs or any(len(row) != inputs for row in self.D):
            raise ValueError("D must be outputs × inputs")
        if any(len(row) != inputs for row in self.B):
            raise ValueError("every row of B must have the same length")
        if any(len(row) != n for row in self.C):
            raise ValueError("every row of C must have as many columns as A")
        D = np.array(self.D, dtype=float).reshape(outputs, inputs)
        if n == 0:
            if not np.any(np.abs(D) > ZERO_GAIN_FLOOR):
                raise at("plant.D", _ZERO_PLANT.format(value=self.D))
            return self
        A = np.array(self.A, dtype=float)
        B = np.array(self.B, dtype=float).reshape(n, inputs)
        C = np.array(self.C, dtype=float).reshape(outputs, n)
        modes = hidden_modes(A, B, C)
        if modes:
            raise at(
                "plant.A",
                f"{modes[0].describe('B (the plant inputs)', 'C (the plant outputs)')}, so no "
                "controller can stabilize the loop; make it controllable and observable or "
                "remove it",
            )
        if is_numerically_zero(control.ss(A, B, C, D)):
            key = "plant.B" if not np.any(B) else "plant.C" if not np.any(C) else "plant"
            raise at(key, _ZERO_PLANT.format(value="A, B, C, D"))
        return self


class SkogestadPlant(_Model):
    """The distillation column of Skogestad & Postlethwaite (2005), eq. (8.143)."""

    kind: Literal["skogestad_distillation"]


Plant = Annotated[
    Chen2009Plant | TfPlant | ZpkPlant | SsPlant | SkogestadPlant, Field(discriminator="kind")
]


class Uncertainty(_Model):
    """μ block structure (MATLAB mussv rows; the last block is the performance block)."""

    blocks: list[Annotated[list[int], Field(min_length=2, max_length=2)]] | None = Field(
        default=None, max_length=20
    )

    @field_validator("blocks")
    @classmethod
    def _sizes(cls, blocks):
        for rows, columns in blocks or ():
            if not (-50 <= rows <= 50 and 0 <= columns <= 50) or rows == 0:
                raise ValueError("each block is [n, 0], [-n, 0] or [rows, columns], sizes ≤ 50")
        return blocks


# -- synthesis -----------------------------------------------------------------------------

Iterations = Annotated[int, Field(ge=1, le=200)]


class MusynOptions(_Model):
    """Options of :func:`magrobust.musyn`."""

    max_iter: Iterations = 20
    rel_tol: Fraction = 1e-3
    max_fit_order: Annotated[int, Field(ge=0, le=20)] = 5
    hinf_rel_tol: Fraction = 1e-3
    hinf_backoff: Annotated[float, Field(ge=0, lt=1)] = 0.002
    d_extrapolation: Annotated[float, Field(ge=0, le=10)] = 1.0


class HinfOptions(_Model):
    """Options of :func:`magrobust.hinfsyn`."""

    solver: Literal["auto", "riccati", "lmi"] = "auto"
    rel_tol: Fraction = 1e-3
    backoff: Annotated[float, Field(ge=0, lt=1)] = 0.01


class PdOptions(_Model):
    """Classical PD on the error quaternion and the relative rate, eq. (29).

    Either the gains ``kp_N_m`` and ``kd_N_m_s`` (per axis, positive), or ``zeta`` and
    ``omega_n_rad_s``: the gains ``Kp_i = 2 I_i ωn²``, ``Kd_i = 2 ζ ωn I_i`` with the same
    linearized closed loop as the quasi-PD law of those ζ, ωn
    (``magrobust.sim.fsw.pd.ClassicalPDController.matched``).
    """

    kp_N_m: Vector3 | Positive | None = Field(
        default=None, description="proportional gains Kp (N m per unit quaternion)"
    )
    kd_N_m_s: Vector3 | Positive | None = Field(
        default=None, description="rate gains Kd (N m s/rad)"
    )
    zeta: Positive | None = None
    omega_n_rad_s: Positive | None = None

    @model_validator(mode="after")
    def _one_form(self):
        gains = (self.kp_N_m is not None, self.kd_N_m_s is not None)
        matched = (self.zeta is not None, self.omega_n_rad_s is not None)
        if not ((all(gains) and not any(matched)) or (all(matched) and not any(gains))):
            raise ValueError("give kp_N_m and kd_N_m_s, or zeta and omega_n_rad_s")
        for gain in (self.kp_N_m, self.kd_N_m_s):
            if isinstance(gain, list) and min(gain) <= 0:
                raise ValueError("PD gains must be positive")
        return self


class QuasiPdOptions(_Model):
    """Quasi-PD of eq. (28): feedback linearization with damping ζ and natural frequency ωn."""

    zeta: Positive = Field(description="damping ratio ζ")
    omega_n_rad_s: Positive = Field(description="natural frequency ωn (rad/s)")


class PidOptions(_Model):
    """Ideal-form PID Kp (1 + 1/(Ti s) + Td s) in unity negative feedback."""

    Kp: Real
    Ti_s: Positive
    Td_s: NonNegative
    derivative_filter_N: Positive | None = None


class MusynSynthesis(_Model):
    method: Literal["musyn"]
    options: MusynOptions = Field(default_factory=MusynOptions)


class HinfSynthesis(_Model):
    method: Literal["hinf"]
    options: HinfOptions = Field(default_factory=HinfOptions)


class PdSynthesis(_Model):
    method: Literal["pd"]
    options: PdOptions


class QuasiPdSynthesis(_Model):
    method: Literal["quasi_pd"]
    options: QuasiPdOptions


class PidSynthesis(_Model):
    method: Literal["pid"]
    options: PidOptions


Synthesis = Annotated[
    MusynSynthesis | HinfSynthesis | PdSynthesis | QuasiPdSynthesis | PidSynthesis,
    Field(discriminator="method"),
]


class Discretization(_Model):
    """K(s) → K(z) with :func:`magrobust.c2d`."""

    Ts_s: Annotated[float, Field(gt=0, le=3600)] = 0.1
    method: Literal["zoh", "foh", "tustin", "matched"] = "zoh"
    prewarp_rad_s: Positive | None = None


# -- validation ----------------------------------------------------------------------------


class SpacecraftSpec(_Model):
    """Truth-model spacecraft (magrobust.sim.Spacecraft); unset keys keep Chen 2009's values."""

    mass_kg: Positive | None = None
    inertia_B_kg_m2: Annotated[list[Vector3], Field(min_length=3, max_length=3)] | None = Field(
        default=None, description="full 3×3 tensor, I = [[Ix, −Ixy, −Ixz], ...]"
    )
    max_dipole_A_m2: Positive | None = None
    residual_dipole_B_A_m2: Vector3 | None = None
    wheel_nominal_momentum_N_m_s: Real | None = Field(
        default=None, description="signed bias momentum along +y_B (N m s)"
    )
    wheel_max_momentum_N_m_s: Positive | None = None
    wheel_max_torque_N_m: Positive | None = None
    drag_area_m2: Positive | None = None
    drag_coefficient: Positive | None = None
    center_of_pressure_B_m: Vector3 | None = None

    @field_validator("inertia_B_kg_m2")
    @classmethod
    def _physical_inertia(cls, inertia):
        if inertia is not None:
            _check_inertia(inertia)
        return inertia

    @model_validator(mode="after")
    def _wheel_limits(self):
        from magrobust.sim.spacecraft import Spacecraft

        nominal, limit = self.wheel_nominal_momentum_N_m_s, self.wheel_max_momentum_N_m_s
        limit = Spacecraft.wheel_max_momentum_N_m_s if limit is None else limit
        if nominal is not None and abs(nominal) > limit:
            raise at(
                ".wheel_nominal_momentum_N_m_s",
                f"must lie within ±wheel_max_momentum_N_m_s = ±{limit} (got {nominal}); "
                "lower it or raise wheel_max_momentum_N_m_s",
            )
        return self


def _check_inertia(inertia) -> None:
    """Refuse what no rigid body has: an inertia that is not symmetric, not positive definite, or
    whose principal moments break the triangle inequality I1 + I2 ≥ I3 (every ordering; it
    follows from I = ∫ (|r|² 1 − r rᵀ) dm)."""
    tensor = np.array(inertia, dtype=float)
    scale = float(np.max(np.abs(tensor)))
    if not np.allclose(tensor, tensor.T, rtol=0.0, atol=1e-9 * scale):
        raise ValueError(
            "must be symmetric; give Ixy, Ixz, Iyz alike on both sides of the diagonal "
            "(I = [[Ix, −Ixy, −Ixz], [−Ixy, Iy, −Iyz], [−Ixz, −Iyz, Iz]])"
        )
    moments = np.linalg.eigvalsh((tensor + tensor.T) / 2)
    if scale == 0.0 or moments[0] <= 1e-12 * scale:
        raise ValueError(
            f"must be positive definite (principal moments {_moments(moments)} kg m²); every "
            "principal moment of inertia of a body is positive"
        )
    if moments[0] + moments[1] < moments[2] * (1 - 1e-9):
        raise ValueError(
            f"principal moments {_moments(moments)} kg m² break the triangle inequality "
            f"I1 + I2 ≥ I3 ({moments[0]:.6g} + {moments[1]:.6g} < {moments[2]:.6g}): no mass "
            "distribution has them; check the values and units"
        )


def _moments(moments) -> str:
    return "[" + ", ".join(f"{m:.6g}" for m in moments) + "]"


class Orbit(_Model):
    a_m: Annotated[float, Field(gt=6.4e6, le=1e9)]
    e: Annotated[float, Field(ge=0, lt=1)]
    i_deg: Annotated[float, Field(ge=0, le=180)]
    raan_deg: Annotated[float, Field(ge=-360, le=360)]
    argp_deg: Annotated[float, Field(ge=-360, le=360)]
    nu_deg: Annotated[float, Field(ge=-360, le=360)]
    epoch: Annotated[float, Field(ge=1900, le=2100, description="decimal year")]

    @model_validator(mode="after")
    def _above_the_atmosphere(self):
        from magrobust.sim.orbit.elements import R_EARTH_M
        from magrobust.sim.scenario import MIN_PERIGEE_ALTITUDE_M

        perigee_km = (self.a_m * (1.0 - self.e) - R_EARTH_M) / 1e3
        if perigee_km < MIN_PERIGEE_ALTITUDE_M / 1e3:
            raise at(
                ".a_m",
                f"gives a perigee altitude a_m (1 − e) − R_E = {perigee_km:.1f} km, below "
                f"{MIN_PERIGEE_ALTITUDE_M / 1e3:.0f} km where the orbit and atmosphere models "
                f"hold; raise a_m above {(R_EARTH_M + MIN_PERIGEE_ALTITUDE_M) / (1 - self.e):.0f}"
                " m or lower e",
            )
        return self


class Storm(_Model):
    """Magnetic storm: the field seen on each body axis is scaled by a factor in [min, max]."""

    mode: Literal["constant", "random", "none"] = "random"
    min_factor: Annotated[float, Field(gt=0, le=1)] = 0.4
    max_factor: Annotated[float, Field(gt=0, le=1)] = 0.8
    factors: Vector3 | None = Field(default=None, description="per-axis factors (constant mode)")
    correlation_time_s: Positive | None = None

    @model_validator(mode="after")
    def _ordered(self):
        if self.min_factor > self.max_factor:
            raise ValueError("min_factor must not exceed max_factor")
        return self


class DisturbanceSpec(_Model):
    gravity_gradient: bool = True
    aerodynamic: bool = True
    residual_dipole: bool = True


class SensorSpec(_Model):
    attitude_3sigma_deg: NonNegative = 0.05
    rate_3sigma_deg_s: NonNegative = 0.005
    magnetometer_3sigma_T: NonNegative = 20e-9


class InitialStateSpec(_Model):
    """Initial attitude (Euler 3-2-1 angles of B w.r.t. O, or q_BO) and body rate w.r.t. O."""

    euler_BO_deg: Vector3 | None = None
    q_BO: Annotated[list[Real], Field(min_length=4, max_length=4)] | None = None
    omega_BO_B_deg_s: Vector3 = [0.0, 0.0, 0.0]
    h_wheel_N_m_s: Real = 0.0

    @model_validator(mode="after")
    def _one_attitude(self):
        if self.euler_BO_deg is not None and self.q_BO is not None:
            raise ValueError("give euler_BO_deg or q_BO, not both")
        if self.q_BO is not None and not 0.5 < math.sqrt(sum(q * q for q in self.q_BO)) < 2:
            raise ValueError("q_BO must be (close to) a unit quaternion")
        return self


class RecoverySpec(_Model):
    """When the attitude counts as recovered: pitch axis and rates within tolerance, dwelling."""

    pitch_axis_tolerance_deg: Annotated[float, Field(gt=0, le=180)] = 20.0
    rate_tolerance_deg_s: Positive = 0.05
    min_dwell_s: NonNegative = 600.0


Perturbation = Literal["J2", "J3", "J4", "drag", "sun", "moon"]


class ScenarioSpec(_Model):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")]
    orbit: Orbit
    duration_s: Annotated[float, Field(gt=0, le=1e7)]
    control_period_s: Annotated[float, Field(gt=0, le=60)] = 0.1
    integrator_step_s: Annotated[float, Field(gt=0, le=60)] = 0.1
    environment_step_s: Annotated[float, Field(gt=0, le=600)] = 1.0
    field_model: Literal["igrf", "dipole"] = "igrf"
    igrf_degree: Annotated[int, Field(ge=1, le=13)] = 10
    perturbations: list[Perturbation] | None = None
    storm: Storm = Field(default_factory=Storm)
    disturbances: DisturbanceSpec = Field(default_factory=DisturbanceSpec)
    sensors: SensorSpec = Field(default_factory=SensorSpec)
    initial: InitialStateSpec = Field(default_factory=InitialStateSpec)
    recovery: RecoverySpec = Field(default_factory=RecoverySpec)
    seeds: list[Seed] = Field(default=[0], min_length=1, max_length=100)
    decimation: Annotated[int, Field(ge=1, le=100000)] = 10

    @model_validator(mode="after")
    def _integer_ticks(self):
        # The simulator runs on integer ticks (DESIGN.md): the same tests as sim.Scenario,
        # here with the key path and before the synthesis runs.
        period, step = self.control_period_s, self.integrator_step_s
        substeps = period / step
        if abs(substeps - round(substeps)) > 1e-9 * substeps or round(substeps) < 1:
            raise at(
                ".integrator_step_s",
                f"{step} does not divide control_period_s {period} (the simulator runs on "
                f"integer ticks); use {period} / n, e.g. {period / max(1, math.ceil(substeps)):g}",
            )
        ratio = self.environment_step_s / period
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise at(
                ".environment_step_s",
                f"{self.environment_step_s} must be a whole multiple of control_period_s "
                f"{period}, e.g. {period * max(1, round(ratio)):g}",
            )
        if self.duration_s < 2 * period:
            raise at(
                ".duration_s",
                f"{self.duration_s} is shorter than two control periods ({2 * period} s)",
            )
        if self.field_model == "igrf":
            from magrobust.sim.environment.igrf import igrf_coefficients

            epochs = igrf_coefficients().epochs
            end_year = self.orbit.epoch + self.duration_s / (365.25 * 86400.0)
            if not epochs[0] <= self.orbit.epoch <= epochs[-1] or end_year > epochs[-1]:
                raise at(
                    ".orbit.epoch",
                    f"{self.orbit.epoch} (to {end_year:.4f} at the end of the run) is outside "
                    f"the IGRF-14 range {epochs[0]:.0f}-{epochs[-1]:.0f}; choose an epoch in "
                    "that range or field_model: dipole",
                )
        return self


class SequenceSpec(_Model):
    """The recovery sequence of Chen 2009 §II around the design's acquisition controller:
    wheel spin-up, B-dot detumbling, then acquisition (magrobust.sim.fsw.RecoverySequence)."""

    enabled: bool = True
    bdot_gain_A_m2_s_T: Positive = 5.0e6
    wheel_gain_per_s: Positive = 0.2
    max_wheel_torque_N_m: Positive = 0.01
    spin_up_tolerance: Annotated[float, Field(gt=0, lt=1)] = 0.01
    detumble_rate_threshold_deg_s: Positive = 0.5
    detumble_dwell_s: NonNegative = 300.0
    max_detumble_s: Positive | None = None


class Validation(_Model):
    """The nonlinear simulations of the design (each scenario × seed)."""

    spacecraft: SpacecraftSpec = Field(default_factory=SpacecraftSpec)
    sequence: SequenceSpec = Field(default_factory=SequenceSpec)
    frequency_scale: Positive = Field(
        default=1.0,
        description=(
            "σ: the flight controller is the design with s → s/σ (K(s/σ), transform "
            "a0σ², a1σ, b0σ², PD/quasi-PD ωn σ); μ and γ are unchanged when the weights "
            "scale alike, so this moves the design to the bandwidth the actuators deliver"
        ),
    )
    scenarios: list[ScenarioSpec] = Field(min_length=1, max_length=20)

    @model_validator(mode="after")
    def _wheel_for_the_sequence(self):
        nominal = self.spacecraft.wheel_nominal_momentum_N_m_s
        if self.sequence.enabled and nominal == 0.0:
            raise at(
                "validation.spacecraft.wheel_nominal_momentum_N_m_s",
                "must be non-zero: the recovery sequence (validation.sequence) spins the wheel "
                "up to this bias momentum; give it (Chen 2009: 0.4) or set "
                "validation.sequence.enabled: false",
            )
        return self

    @model_validator(mode="after")
    def _unique(self):
        names = [scenario.name for scenario in self.scenarios]
        if len(set(names)) != len(names):
            raise ValueError("scenario names must be unique")
        return self


# -- gate, quick mode, report, export -------------------------------------------------------


class SimulationGate(_Model):
    """Bounds on every simulation of the validation stage: the mission criterion.

    By default (a recipe with a ``validation`` section) each simulation must meet its
    mission: **recovered** (the scenario's recovery criterion: pitch axis and rates, held to
    the end) **and** the attitude inside the box: roll, pitch and yaw of B from O each within
    ±``attitude_box_deg`` from some instant to the end of the run without leaving it, for at
    least ``attitude_box_dwell_s``. Set a key to null (``require_recovery: false``) to drop
    that part of the criterion; the report lists the defaults a recipe left in force.
    """

    require_recovery: bool = True
    attitude_box_deg: Annotated[float, Field(gt=0, le=180)] | None = Field(
        default=20.0,
        description="half-width of the roll/pitch/yaw box (deg) the attitude must end in and"
        " stay in; 20° is the box Chen, Jing & Li (2009) Table I implies",
    )
    attitude_box_dwell_s: NonNegative = Field(
        default=600.0,
        description="the final stay inside the box must last at least this long (s)",
    )
    recovery_time_s_max: Positive | None = None
    energy_max: Positive | None = Field(
        default=None, description="J of eq. (35) up to recovery, A² m² s"
    )
    energy_total_max: Positive | None = Field(
        default=None, description="J of eq. (35) over the whole run, A² m² s"
    )
    saturation_duty_max: Annotated[float, Field(ge=0, le=1)] | None = Field(
        default=None,
        description="bound on each torquer's fraction of driven ticks spent at its limit",
    )
    terminal_attitude_error_deg_max: Positive | None = Field(
        default=None, description="bound on each component of the terminal attitude error"
    )
    terminal_rate_error_deg_s_max: Positive | None = None

    def names_a_metric(self) -> bool:
        return self.require_recovery or any(
            value is not None
            for key, value in self
            if key not in ("require_recovery", "attitude_box_dwell_s")
        )


class Gate(_Model):
    """CI gate. γ and μ must stay below 1 unless set here (null disables a bound); a recipe
    with a validation section is also judged by its simulations (:class:`SimulationGate`).

    ``gamma_max`` bounds ``synthesis.gamma``, the H∞ norm of the unscaled closed loop
    P.lft(K); by default it applies to ``hinf`` designs only (a D-K design promises the
    certified μ below 1, not its unscaled norm: set ``gamma_max`` to gate it as well).
    ``mu_peak_max`` bounds ``synthesis.mu_peak``, the certified μ bound (default: ``musyn``).
    """

    gamma_max: Positive | None = 1.0
    mu_peak_max: Positive | None = 1.0
    discrete_mu_peak_max: Positive | None = None
    gain_margin_min: Positive | None = None
    phase_margin_deg_min: Annotated[float, Field(gt=0, lt=180)] | None = None
    disk_margin_min: Positive | None = None
    overshoot_percent_max: NonNegative | None = None
    settling_time_s_max: Positive | None = None
    simulations: SimulationGate = Field(default_factory=SimulationGate)


class Quick(_Model):
    """What ``--quick`` shortens (the test suite runs every shipped design this way).

    ``start: acquisition`` skips the recovery sequence's spin-up and detumbling: each scenario
    starts from ``initial`` (the state the sequence hands over: wheel at its bias momentum,
    rates small) with the design's acquisition controller alone, so that a short run still
    flies the designed controller.  ``start: sequence`` (the default) runs the scenario as
    written, cut to ``duration_s``.
    """

    max_iter: Iterations = 4
    duration_s: Annotated[float, Field(gt=0, le=1e7)] = 600.0
    seeds: Annotated[int, Field(ge=1, le=100)] = 1
    start: Literal["sequence", "acquisition"] = "sequence"
    initial: InitialStateSpec | None = Field(
        default=None, description="the initial state of every scenario with start: acquisition"
    )

    @model_validator(mode="after")
    def _initial_with_acquisition(self):
        if (self.start == "acquisition") != (self.initial is not None):
            raise ValueError("give initial exactly when start is acquisition")
        return self


class Report(_Model):
    title: Annotated[str, Field(max_length=200)] | None = None
    formats: list[Literal["html", "pdf"]] = Field(default=["html", "pdf"], max_length=2)
    paper_comparison: Literal["chen2009_table1", "madhana_mohan2023_table4", "none"] = "none"


def _check_relative_path(value: str) -> str:
    if "\x00" in value:
        raise ValueError("must not contain NUL characters")
    posix, windows = PurePosixPath(value), PureWindowsPath(value)
    if posix.is_absolute() or windows.is_absolute() or windows.drive:
        raise ValueError("must be a path relative to the report folder")
    depth = 0
    for part in posix.parts:
        depth += -1 if part == ".." else 0 if part == "." else 1
        if depth < 0:
            raise ValueError("escapes the report folder")
    if depth == 0:
        raise ValueError("must name a file inside the report folder")
    return value


RelativePath = Annotated[
    str, Field(min_length=1, max_length=200), AfterValidator(_check_relative_path)
]


MANIFEST_FILE = ".magrobust-manifest.json"
"""The list of magrobust's own files (with SHA-256) in every report folder it writes."""

REPORT_FOLDER_FILES = (
    "summary.json",
    "recipe.yaml",
    "report.html",
    "report.pdf",
    "design_run.json",
    "design_run.npz",
    "design_run.pkl",
    "simulations",
    MANIFEST_FILE,
)
"""Names magrobust writes (or wrote, ``design_run.pkl``) at the top of a report folder."""


def _normalized(path: str) -> tuple[str, ...]:
    """The parts of a relative path with '.' and '..' resolved, case-folded."""
    parts: list[str] = []
    for part in PurePosixPath(path.replace("\\", "/")).parts:
        if part == "..":
            parts.pop()
        elif part != ".":
            parts.append(part.casefold())
    return tuple(parts)


class Export(_Model):
    """Controller exports, paths relative to the report folder (null: not written).

    An export may not name one of magrobust's own report files (:data:`REPORT_FOLDER_FILES`)
    nor the path of another export (``c99_dir`` is a folder: no file export inside it).
    """

    controller_json: RelativePath | None = "controller.json"
    controller_mat: RelativePath | None = "controller.mat"
    c99_dir: RelativePath | None = "flight_code"

    @model_validator(mode="after")
    def _distinct(self):
        reserved = {name.casefold() for name in REPORT_FOLDER_FILES}
        given = {key: value for key, value in self if value is not None}
        for key, value in given.items():
            parts = _normalized(value)
            if parts[0] in reserved:
                raise at(
                    f"export.{key}",
                    f"names magrobust's own report file {parts[0]!r} (got {value!r}); "
                    "choose another name",
                )
        for key, value in given.items():
            for other, other_value in given.items():
                if other == key:
                    continue
                mine, theirs = _normalized(value), _normalized(other_value)
                shorter = min(len(mine), len(theirs))
                if mine[:shorter] == theirs[:shorter]:  # the same path, or one inside the other
                    raise at(
                        f"export.{key}",
                        f"collides with export.{other} = {other_value!r} (got {value!r}); "
                        "give each export its own path",
                    )
        return self


# -- assumptions and the recipe ------------------------------------------------------------


class AssumptionSpec(_Model):
    """A choice where the source is silent: about one recipe value (key) or a topic."""

    key: Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_\[\]]+)*$")] | None = (
        None
    )
    topic: Annotated[str, Field(min_length=1, max_length=100)] | None = None
    value: Any = None
    reason: Annotated[str, Field(min_length=1, max_length=2000)]

    @model_validator(mode="after")
    def _key_or_topic(self):
        if (self.key is None) == (self.topic is None):
            raise ValueError("give exactly one of key (a recipe value) or topic")
        return self


class Recipe(_Model):
    """A magrobust design recipe (see the module docstring for the sections)."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")]
    description: Annotated[str, Field(max_length=5000)] = ""
    source: Annotated[str, Field(max_length=500)] = ""
    assumptions: list[AssumptionSpec] = Field(default_factory=list, max_length=200)
    plant: Plant
    interconnection: Literal["chen2009_fig1", "skogestad_input_uncertainty"] | None = None
    weights: Weights = Field(default_factory=Weights)
    uncertainty: Uncertainty = Field(default_factory=Uncertainty)
    synthesis: Synthesis
    discretization: Discretization | None = Field(default_factory=Discretization)
    validation: Validation | None = None
    gate: Gate = Field(default_factory=Gate)
    quick: Quick = Field(default_factory=Quick)
    report: Report = Field(default_factory=Report)
    export: Export = Field(default_factory=Export)

    @model_validator(mode="after")
    def _consistent(self):
        kind, method = self.plant.kind, self.synthesis.method
        skogestad = kind == "skogestad_distillation"
        if skogestad and method not in ("hinf", "musyn"):
            raise at(
                "synthesis.method", f"must be hinf or musyn for the {kind} plant (got {method})"
            )
        if method in ("pd", "quasi_pd") and kind != "chen2009":
            raise at("plant.kind", f"must be chen2009 for synthesis.method {method} (got {kind})")
        given = set(self.weights.given())
        allowed = {"Wi", "Wp"} if skogestad else {"W0", "Wn", "W1", "W2", "Wact", "Wunc"}
        for key in sorted(given - allowed):
            raise at(
                f"weights.{key}", f"is not a weight of the {kind} plant (use {sorted(allowed)})"
            )
        if self.validation is not None and kind != "chen2009":
            raise at("validation", f"simulates the Chen 2009 attitude loop, not a {kind} plant")
        if self.validation is not None and method == "pid":
            raise at("validation", "is not available for the pid method (a loop design)")
        if self.validation is not None and method in ("hinf", "musyn"):
            if self.discretization is None:
                raise at("discretization", "is required: the flight software runs K(z)")
            for index, scenario in enumerate(self.validation.scenarios):
                if abs(scenario.control_period_s - self.discretization.Ts_s) > 1e-12:
                    raise at(
                        f"validation.scenarios[{index}].control_period_s",
                        f"must equal discretization.Ts_s = {self.discretization.Ts_s} "
                        f"(got {scenario.control_period_s})",
                    )
        for index, assumption in enumerate(self.assumptions):
            if assumption.key is None:
                continue
            found, value = _lookup(self, assumption.key)
            if not found:
                raise at(
                    f"assumptions[{index}].key",
                    f"names no value of this recipe (got {assumption.key})",
                )
            if assumption.value is None:
                object.__setattr__(assumption, "value", value)
            elif assumption.value != value:
                raise at(
                    f"assumptions[{index}].value",
                    f"differs from {assumption.key} = {value!r} (got {assumption.value!r})",
                )
        return self

    @model_validator(mode="after")
    def _solvable_size(self):
        _check_augmented_order(self)
        return self


def _plant_order(plant) -> int:
    """Number of states of the recipe's plant G (before any weight)."""
    if plant.kind == "chen2009":
        return 2
    if plant.kind == "ss":
        return len(plant.A)
    if plant.kind == "zpk":
        return len(plant.poles)
    if plant.kind == "tf":
        texts = plant.tf if isinstance(plant.tf, list) else [plant.tf]
        return sum(len(_weight_polynomials(text)[1]) - 1 for text in texts)
    from magrobust.lti.examples import skogestad_distillation_plant

    return skogestad_distillation_plant().nstates


def _check_augmented_order(recipe) -> None:
    """Refuse an H∞ / μ problem larger than synthesis is measured to solve (see
    MAX_AUGMENTED_ORDER), naming the weight that contributes most."""
    if recipe.synthesis.method not in ("hinf", "musyn"):
        return
    orders = {
        name: weight_system(spec, name).nstates for name, spec in recipe.weights.given().items()
    }
    plant = _plant_order(recipe.plant)
    total = plant + sum(orders.values())
    if total > MAX_AUGMENTED_ORDER:
        largest = max(orders, key=orders.get) if orders else None
        parts = ", ".join(f"{name} {order}" for name, order in orders.items() if order)
        raise at(
            f"weights.{largest}" if largest and orders[largest] else "plant",
            f"makes the augmented plant at least {total} states (plant {plant}"
            f"{', ' + parts if parts else ''}), above the {MAX_AUGMENTED_ORDER} up to which "
            f"{recipe.synthesis.method} is measured to give a verified answer; lower the order"
            " of the weights (or reduce the plant)",
        )


def _lookup(model, dotted: str):
    """(found, JSON value) of a dotted key path such as ``plant.b0`` or ``scenarios[0].seeds``."""
    current: Any = model.model_dump(mode="json")
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", dotted):
        if part.startswith("["):
            index = int(part[1:-1])
            if not isinstance(current, list) or index >= len(current):
                return False, None
            current = current[index]
        elif isinstance(current, dict) and part in current:
            current = current[part]
        else:
            return False, None
    return True, current
