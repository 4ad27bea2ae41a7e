"""hinfsyn on COMPleib plants (Leibfritz 2004; data and provenance in tests/data/compleib/).

Certificates only (no point value of an optimizer): the returned γ is the verified H∞ norm
of a stable closed loop (against an independent norm), the proved lower bound lies below the
γ of every controller we can build for the plant (ours, and the other method's), and γ is
within 1 % of the plant's LMI optimum or the result says how far it is and why.
"""

import warnings
from pathlib import Path

import control as ct
import numpy as np
import pytest
from _hinf_reference import independent_norm

from magrobust import hinfnorm, hinfsyn
from magrobust.lti.assumptions import PlantPartition, check_hinf_assumptions
from magrobust.synthesis.hinf_compleib import load_compleib
from magrobust.synthesis.hinf_regularized import regularized_plant

DATA = Path(__file__).parent / "data" / "compleib" / "compleib_v1.1_nx60.json"
# Plants named in issue 13 (singular: FS, HF2D10, ROC5 once ended in "no controller could be
# reconstructed"; NN3, ROC10, AC5 were far from the optimum) and a seeded draw of small ones.
NAMED = ("NN3", "ROC10", "AC5", "FS", "HF2D10", "ROC5")


def _subset():
    plants = load_compleib(DATA)
    small = sorted(n for n, p in plants.items() if p.nstates <= 5 and n not in NAMED)
    drawn = np.random.default_rng(13).choice(small, size=2, replace=False)
    return (*NAMED, *sorted(drawn))


PLANTS = load_compleib(DATA, _subset())


def independent_controller_gamma(plant):
    """Norm achieved by python-control's hinfsyn (SLICOT SB10AD) on an ε-regularized plant.

    Independent of magrobust's synthesis paths (SB10FD bisection, LMI); ε = 1e-4…1e-2 of
    the plant data's norm, the closed loop formed with the true plant.
    """
    part = PlantPartition.from_statespace(plant.P, plant.nmeas, plant.ncon)
    scale = max(np.linalg.norm(M, 2) for M in (part.A, part.B1, part.B2, part.C1, part.C2))
    for eps in (1e-4, 1e-3, 1e-2):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                K, *_ = ct.hinfsyn(regularized_plant(part, eps * scale), plant.nmeas, plant.ncon)
        except Exception:  # SB10AD refuses or fails at this ε: try a larger one
            continue
        closed_loop = plant.P.lft(K, nu=plant.ncon, ny=plant.nmeas)
        if np.all(np.linalg.eigvals(closed_loop.A).real < 0):
            return independent_norm(closed_loop)
    return np.inf


@pytest.mark.parametrize("name", sorted(PLANTS))
def test_certificates(name):
    plant = PLANTS[name]
    P, ny, nu = plant.P, plant.nmeas, plant.ncon
    result = hinfsyn(P, ny, nu)
    closed_loop = P.lft(result.K, nu=nu, ny=ny)
    assert np.all(np.linalg.eigvals(closed_loop.A).real < 0)
    assert result.gamma == pytest.approx(hinfnorm(closed_loop).value, rel=1e-9)
    assert result.gamma == pytest.approx(independent_norm(closed_loop), rel=1e-6)
    lower = result.gamma_bounds[0]
    assert lower <= result.gamma
    assert lower <= independent_controller_gamma(plant)
    optimum = result.lmi_optimum
    # The LMI optimum is Clarabel's output (relative gap tolerance 1e-8, and on singular
    # plants often stopped "inaccurate" above the true optimum): 1 % plus 1e-6 of slack.
    if optimum is not None and result.gamma > 1.01 * optimum * (1 + 1e-6):
        assert "above the LMI optimum" in result.note
    if lower == 0 or result.gamma > 1.01 * lower:
        assert result.note


def test_stabilizable_plants_are_not_refused():
    # PAS: entries from 3e-7 to 3e5 (an unbalanced PBH test took a singular value at 1.5e-12
    # of ‖[A B]‖ for zero); EB5: lightly damped stable modes −4e-5 ± 400j.
    for name in ("PAS", "EB5"):
        plant = load_compleib(DATA, [name])[name]
        assumptions = check_hinf_assumptions(plant.P, plant.nmeas, plant.ncon)
        assert assumptions.stabilizing_controller_exists, assumptions.failures


def test_only_rea4_is_refused_and_its_mode_is_uncontrollable():
    # REA4 has the eigenvalue 0.6065 of A with B2's corresponding PBH rank deficient (checked
    # independently here with the controllability matrix rank, 7 of 8).
    plants = load_compleib(DATA)
    refused = [
        n
        for n, p in plants.items()
        if not check_hinf_assumptions(p.P, p.nmeas, p.ncon).stabilizing_controller_exists
    ]
    assert refused == ["REA4"]
    P = plants["REA4"].P
    B2 = P.B[:, -plants["REA4"].ncon :]
    ctrb = np.hstack([np.linalg.matrix_power(P.A, k) @ B2 for k in range(P.nstates)])
    assert np.linalg.matrix_rank(ctrb) < P.nstates
    assert "0.6065" in check_hinf_assumptions(P, plants["REA4"].nmeas, 1).failures[0]
