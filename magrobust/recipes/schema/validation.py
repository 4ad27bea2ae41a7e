"""Recipe validation section: spacecraft, orbit, scenarios of the nonlinear simulation."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from magrobust.recipes.schema._base import NonNegative, Positive, Real, Seed, Vector3, _Model, at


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
    omega_BO_B_deg_s: Vector3 = [0.0, 0.0, 0.0]  # noqa: RUF012 (pydantic copies defaults)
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
