"""Two published μ-synthesis problems, built as :class:`~magrobust.lti.plant.PartitionedPlant`.

* :func:`chen2009_plant`: the single-axis attitude-recovery problem of Chen, Jing & Li (2009),
  *Attitude Recovery for Microsatellite via Magnetic Torque* (the paper's Fig. 1).
* :func:`skogestad_distillation_plant`: the distillation-column DK-iteration example of
  Skogestad & Postlethwaite, *Multivariable Feedback Control*, 2nd ed. (2005), §8.12.4, also
  shipped as ``dkpy.example_skogestad2006_p325``.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.plant import PartitionedPlant, build_plant
from magrobust.lti.weights import as_weight

__all__ = [
    "CHEN2009_WEIGHTS",
    "FIG1_WEIGHT_SIGNALS",
    "SKOGESTAD_DISTILLATION_GAIN",
    "SKOGESTAD_DISTILLATION_WEIGHTS",
    "chen2009_plant",
    "fig1_plant",
    "skogestad_distillation_plant",
]

CHEN2009_WEIGHTS = MappingProxyType(
    {
        "W0": "0.3",
        "Wn": "0.001",
        "W1": "(67.003*s + 0.2680)/(s + 0.4)",
        "Wact": "0.5",
        "W2": "(356*s + 0.356)/(s + 0.12)",
        "Wunc": "0.3/(50*s + 1)",
    }
)
"""The weights printed in Chen, Jing & Li (2009), §V.A, as :func:`as_weight` specs."""

FIG1_WEIGHT_SIGNALS = MappingProxyType(
    {
        "W0": ("w", "d"),
        "Wn": ("n", "n_w"),
        "W1": ("u", "z1"),
        "Wact": ("u_pert", "u_act"),
        "W2": ("y_plant", "z2"),
        "Wunc": ("u", "z_unc"),
    }
)
"""(input signal, output signal) of each weight in the assumed Fig. 1 interconnection."""

SKOGESTAD_DISTILLATION_GAIN = ((87.8, -86.4), (108.2, -109.6))
"""Steady-state gain matrix G0 of the distillation column, S&P (2005) eq. (8.143)."""

SKOGESTAD_DISTILLATION_WEIGHTS = MappingProxyType(
    {"Wi": "(s + 0.2)/(0.5*s + 1)", "Wp": "0.5*(10*s + 1)/(10*s + 1e-5)"}
)
"""Scalar weights of S&P (2005) §8.12.4, in the form of the book's MATLAB code (Table 8.2)."""


def chen2009_plant(a0: float, a1: float, b0: float, weights: Mapping | None = None):
    """Generalized plant of Chen, Jing & Li (2009), Fig. 1, for one attitude axis.

    The nominal axis model is eq. (32), ``G(s) = b0 / (s² + a1·s + a0)``, the double
    integrator after the paper's linear-combination transform (31).  The paper prints the
    weights but not the figure; this interconnection was chosen because it reproduces the
    published controller's structure: the paper's ``K(s)`` has order 5 = 2 (G) + 1 (W1) +
    1 (W2) + 1 (Wunc), and its zeros and poles at −0.4, ≈ −0.001 and ≈ −0.02 are the poles and
    zeros of W1, W2 and Wunc.  The actuator (magnetic torquers) carries a multiplicative input
    uncertainty ``u_act = Wact·(1 + Wunc·Δunc)·u``::

                 w_unc (from Δunc)          w             n
                    |                       |             |
                    v                       v             v
        u --+----->(+)--> Wact --> u_act   W0 --> d      Wn --> n_w
            |                        |             |            |
            |                        +---->(+)<----+            |
            |                               | u_act + d         |
            |                               v                   v
            |                               G ----+--> y_plant-->(+)--> y (measured)
            |                                     |
            +--> Wunc --> z_unc (to Δunc)         +--> W2 --> z2 (attitude performance)
            +--> W1   --> z1 (control weighting)

    Channels: ``w = (w_unc, w, n)``, ``u = (u,)``, ``z = (z_unc, z1, z2)``, ``y = (y,)``;
    blocks ``((1, 1), (2, 2))``: Δunc a 1×1 complex block from ``z_unc`` to ``w_unc``, then
    the 2×2 performance block from ``(z1, z2)`` to ``(w, n)``.  The plant has 5 states.

    Parameters
    ----------
    a0, a1 : float
        Coefficients of the denominator of G, in 1/s² and 1/s.
    b0 : float
        Gain of G (non-zero), in rad/s² per unit of control.
    weights : mapping, optional
        Replacements for any of ``"W0", "Wn", "W1", "Wact", "W2", "Wunc"`` as
        :func:`~magrobust.lti.weights.as_weight` specs; the others keep the paper's values
        (:data:`CHEN2009_WEIGHTS`).  Each must be SISO.

    Returns
    -------
    PartitionedPlant
    """
    for label, value in (("a0", a0), ("a1", a1), ("b0", b0)):
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
            raise InvalidInputError(f"{label} must be a real number, not {value!r}")
        if not np.isfinite(value):
            raise InvalidInputError(f"{label} must be finite, not {value!r}")
    if b0 == 0:
        raise InvalidInputError("b0 must be non-zero, otherwise the control has no effect")
    specs = dict(CHEN2009_WEIGHTS)
    if weights is not None:
        if not isinstance(weights, Mapping):
            raise InvalidInputError("weights must be a mapping from weight name to spec")
        unknown = sorted(set(map(str, weights)) - set(specs))
        if unknown:
            raise InvalidInputError(f"unknown weights {unknown}; expected some of {sorted(specs)}")
        specs.update(weights)
    plant = control.ss(control.tf([float(b0)], [1.0, float(a1), float(a0)]))
    return fig1_plant(plant, specs, name="chen2009")


def fig1_plant(G, weights, *, name: str = "fig1") -> PartitionedPlant:
    """The Fig. 1 interconnection of Chen, Jing & Li (2009) around any SISO plant ``G``.

    The wiring, channels and blocks are those of :func:`chen2009_plant`.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        The nominal SISO plant (``u_plant`` to ``y_plant``).
    weights : mapping
        ``"W0", "Wn", "W1", "Wact", "W2", "Wunc"`` as :func:`~magrobust.lti.weights.as_weight`
        specs or systems, each SISO.
    name : str, optional
        Name of the generalized plant.

    Returns
    -------
    PartitionedPlant
    """
    wiring = FIG1_WEIGHT_SIGNALS
    missing = sorted(set(wiring) - set(map(str, weights)))
    if missing:
        raise InvalidInputError(f"weights {missing} are missing for the Fig. 1 interconnection")
    plant = control.ss(G)
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise InvalidInputError("the Fig. 1 interconnection needs a SISO plant G")
    systems = []
    for key, (signal_in, signal_out) in wiring.items():
        weight = as_weight(weights[key], name=key)
        if weight.ninputs != 1 or weight.noutputs != 1:
            raise InvalidInputError(f"weight {key} must be SISO for the Chen et al. plant")
        systems.append(_relabel(weight, key, [signal_in], [signal_out]))
    systems += [
        _relabel(plant, "G", ["u_plant"], ["y_plant"]),
        control.summing_junction(["u", "w_unc"], "u_pert", name="sum_actuator"),
        control.summing_junction(["u_act", "d"], "u_plant", name="sum_disturbance"),
        control.summing_junction(["y_plant", "n_w"], "y", name="sum_noise"),
    ]
    return build_plant(
        systems,
        w=["w_unc", "w", "n"],
        u=["u"],
        z=["z_unc", "z1", "z2"],
        y=["y"],
        blocks=((1, 1), (2, 2)),
        delta_w=["w_unc"],
        delta_z=["z_unc"],
        name=name,
    )


def skogestad_distillation_plant() -> PartitionedPlant:
    """Generalized plant of the distillation-column μ-synthesis example, S&P (2005) §8.12.4.

    Plant (8.143) ``G(s) = 1/(75s + 1) · [[87.8, −86.4], [108.2, −109.6]]`` with input
    uncertainty ``G_p = G (I + Wi Δ)``, ``Δ = diag(δ1, δ2)``, and the performance weight on the
    sensitivity.  The interconnection is the book's MATLAB code (its Table 8.2, also
    ``dkpy.example_skogestad2006_p325``)::

        inputvar = '[udel(2); w(2); u(2)]';  outputvar = '[Wi; Wp; -G-w]';
        input_to_G = '[u+udel]';  input_to_Wp = '[G+w]';  input_to_Wi = '[u]';

    that is, with ``e = G (u + w_del) + w``::

        z_del = Wi u,    z_p = Wp e,    v = −e   (the controller input, u = K v)

    Weights, per channel (``Wi·I₂`` and ``Wp·I₂``)::

        Wi(s) = (s + 0.2) / (0.5 s + 1)
        Wp(s) = 0.5 (10 s + 1) / (10 s + 1e-5) = (s/2 + 0.05) / (s + 1e-6)

    This is the form of the book's MATLAB code for the example (Table 8.2:
    ``wp = nd2sys([10 1], [10 1.e-5], 0.5)``, commented "approximated integrator") and of
    ``dkpy.example_skogestad2006_p325``; it is the usual performance weight
    ``(s/M + ωB*) / (s + ωB*·A)`` with ``M = 2``, ``ωB* = 0.05`` rad/s and ``A = 2e-5``, an
    integrator moved to −1e-6 rad/s because weights must be stable for the H∞ step.  It is
    used exactly, so that the plant is the same system as in those reference
    implementations (the benchmark compares with them).

    Channels: ``w = (w_del[0], w_del[1], w[0], w[1])``, ``u = (u[0], u[1])``,
    ``z = (z_del[0], z_del[1], z_p[0], z_p[1])``, ``y = (v[0], v[1])``; blocks
    ``((1, 1), (1, 1), (2, 2))``: two 1×1 complex input-uncertainty blocks and the 2×2
    performance block.  The plant has 6 states (2 of G, 2 of Wi, 2 of Wp).

    Returns
    -------
    PartitionedPlant
    """
    gain = np.array(SKOGESTAD_DISTILLATION_GAIN)
    # G0/(75s + 1) realized with 2 states: x' = −x/75 + G0 u/75, y = x.
    plant = control.StateSpace(-np.eye(2) / 75.0, gain / 75.0, np.eye(2), np.zeros((2, 2)))
    wi = as_weight(SKOGESTAD_DISTILLATION_WEIGHTS["Wi"], name="Wi")
    wp = as_weight(SKOGESTAD_DISTILLATION_WEIGHTS["Wp"], name="Wp")
    systems = [
        _relabel(plant, "G", _vector("u_G"), _vector("y_G")),
        _relabel(control.append(wi, wi), "Wi", _vector("u"), _vector("z_del")),
        _relabel(control.append(wp, wp), "Wp", _vector("e"), _vector("z_p")),
        control.summing_junction(["u", "w_del"], "u_G", dimension=2, name="sum_input"),
        control.summing_junction(["y_G", "w"], "e", dimension=2, name="sum_output"),
        control.summing_junction(["-e"], "v", dimension=2, name="negate"),
    ]
    return build_plant(
        systems,
        w=["w_del", "w"],
        u=["u"],
        z=["z_del", "z_p"],
        y=["v"],
        blocks=((1, 1), (1, 1), (2, 2)),
        delta_w=["w_del"],
        delta_z=["z_del"],
        name="skogestad_distillation",
    )


def _vector(name: str, size: int = 2) -> list[str]:
    return [f"{name}[{i}]" for i in range(size)]


def _relabel(system, name: str, inputs: list[str], outputs: list[str]) -> control.StateSpace:
    return control.StateSpace(
        system.A, system.B, system.C, system.D, system.dt, inputs=inputs, outputs=outputs, name=name
    )


# Madhana Mohan et al. (2023), Tables 1, 2 and 5: the CubeSat reaction-wheel PID design.
MADHANA_MOHAN2023_PID = {"Kp": 20.0, "Ti": 5.0, "Td": 0.5}


def madhana_mohan2023_plant() -> control.TransferFunction:
    """Actuator and CubeSat of Madhana Mohan et al. (2023) in series (a SISO plant).

    Hpa(s) = 10/(0.005 s² + 0.685 s + 11.7) is the DC motor and reaction wheel (Table 1:
    gain 10, R = 10 Ω, L = 0.5 H, J = 0.01 kg m², b = 1.17 N m s), and
    Hpc(s) = 1/(0.00222 s² + 2.2 s) the CubeSat (Table 2: I = 2.22e-3 kg m², B = 2.2).
    """
    actuator = control.tf([10.0], [0.005, 0.685, 11.7])
    cubesat = control.tf([1.0], [0.00222, 2.2, 0.0])
    return control.series(actuator, cubesat)
