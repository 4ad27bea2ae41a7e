"""Recipe synthesis and discretization sections: the method and its options."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from magrobust.recipes.schema._base import Fraction, NonNegative, Positive, Real, Vector3, _Model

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
