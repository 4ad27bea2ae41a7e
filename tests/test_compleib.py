"""hinfsyn on COMPleib plants (Leibfritz 2004; data and provenance in tests/data/compleib/).

Certificates only (no point value of an optimizer): the returned γ is the verified H∞ norm
of a stable closed loop (against an independent norm) with its peak frequency, the proved
lower bound lies below the γ of every controller we can build for the plant (ours, and one
from SLICOT SB10FD called directly), its infeasibility certificate re-checks with the LMIs
built here from their formulas, and γ is within 1 % of the plant's LMI optimum or the
result says how far it is and why.
"""

from pathlib import Path

import control as ct
import numpy as np
import pytest
import scipy.linalg
import slycot
from _hinf_reference import gain, independent_norm

from magrobust import hinfnorm, hinfsyn
from magrobust.lti.assumptions import PlantPartition, check_hinf_assumptions
from magrobust.synthesis import hinf_lmi_bound
from magrobust.synthesis.hinf_compleib import load_compleib
from magrobust.synthesis.hinf_regularized import regularized_plant
from magrobust.synthesis.hinf_riccati import balanced

DATA = Path(__file__).parent / "data" / "compleib" / "compleib_v1.1_nx60.json"
# Plants named in issue 13: NN3, ROC10, AC5 far from the optimum; FS, HF2D10, ROC5 ended in
# "no controller could be reconstructed"; PAS and EB5 refused as not stabilizable.  Plus a
# seeded draw of small ones.
NAMED = ("NN3", "ROC10", "AC5", "PAS", "EB5", "FS", "HF2D10", "ROC5")


def _subset():
    plants = load_compleib(DATA)
    small = sorted(n for n, p in plants.items() if p.nstates <= 5 and n not in NAMED)
    drawn = np.random.default_rng(13).choice(small, size=2, replace=False)
    return (*NAMED, *sorted(drawn))


PLANTS = load_compleib(DATA, _subset())


@pytest.fixture(scope="module")
def results():
    return {}


def _result(results, name):
    if name not in results:
        plant = PLANTS[name]
        results[name] = hinfsyn(plant.P, plant.nmeas, plant.ncon)
    return results[name]


def independent_controller_gamma(plant, gamma):
    """Norm achieved by a controller from SLICOT SB10FD called directly (slycot 0.7).

    The plant is ε-regularized (ε = 1e-4 of its data's norm) and SB10FD is asked for the
    levels γ·(1.001, 1.01, 1.1, 2, 10) in turn; the first controller that stabilizes the
    true plant is kept and its loop's norm computed by the independent reference.  This is
    neither magrobust's bisection nor its verification.
    """
    part = PlantPartition.from_statespace(plant.P, plant.nmeas, plant.ncon)
    scale = max(np.linalg.norm(M, 2) for M in (part.A, part.B1, part.B2, part.C1, part.C2))
    Pe = regularized_plant(part, 1e-4 * scale)
    n, m, p = Pe.nstates, Pe.ninputs, Pe.noutputs
    for factor in (1.001, 1.01, 1.1, 2.0, 10.0):
        try:
            Ak, Bk, Ck, Dk, _ = slycot.sb10fd(
                n, m, p, plant.ncon, plant.nmeas, gamma * factor, Pe.A, Pe.B, Pe.C, Pe.D
            )
        except slycot.exceptions.SlycotError:
            continue
        closed_loop = plant.P.lft(ct.ss(Ak, Bk, Ck, Dk), nu=plant.ncon, ny=plant.nmeas)
        if np.all(np.linalg.eigvals(closed_loop.A).real < 0):
            return independent_norm(closed_loop)
    return np.inf


@pytest.mark.parametrize("name", sorted(PLANTS))
def test_certificates(name, results):
    plant = PLANTS[name]
    P, ny, nu = plant.P, plant.nmeas, plant.ncon
    result = _result(results, name)
    closed_loop = P.lft(result.K, nu=nu, ny=ny)
    assert np.all(np.linalg.eigvals(closed_loop.A).real < 0)
    assert result.gamma == pytest.approx(hinfnorm(closed_loop).value, rel=1e-9)
    assert result.gamma == pytest.approx(independent_norm(closed_loop), rel=1e-6)
    # The peak frequency is where the loop attains γ (python-control's response there).
    assert gain(closed_loop, result.peak_frequency_rad_s)[0] == pytest.approx(
        result.gamma, rel=1e-6
    )
    lower = result.gamma_bounds[0]
    assert 0 <= lower <= result.gamma
    if lower > 0:
        assert lower <= independent_controller_gamma(plant, result.gamma)
    optimum = result.lmi_optimum
    if optimum is None:
        assert result.lmi_optimum_gap is None and "not computed" in result.note
    else:
        assert result.lmi_optimum_gap == pytest.approx(result.gamma / optimum - 1, rel=1e-12)
        # The LMI optimum is Clarabel's output: 1 % plus 1e-6 of slack.
        if result.gamma > 1.01 * optimum * (1 + 1e-6):
            assert "above the LMI optimum" in result.note
        if result.gamma < optimum * (1 - 1e-6):
            assert "inaccurate" in result.note
    if lower == 0 or result.gamma > 1.01 * lower:
        assert result.note


def _svec_weights(d):
    j, i = np.tril_indices(d)  # Clarabel's order: upper triangle by columns, √2 off-diagonal
    return i, j, np.where(i == j, 1.0, np.sqrt(2.0))


def _smat(v, d):
    i, j, w = _svec_weights(d)
    M = np.zeros((d, d))
    M[i, j] = M[j, i] = v / w
    return M


def _relaxed_lmis(part, gamma, eta, R, S):
    """The relaxed projected LMIs of Gahinet & Apkarian (1994, Thm 4.3) from their formulas:
    ηI − W_Rᵀ[AR+RAᵀ, RC1ᵀ, B1; C1R, −γI, D11; B1ᵀ, D11ᵀ, −γI]W_R ⪰ 0, the dual one with
    W_S, and [R I; I S] + ηI ⪰ 0."""
    A, B1, B2, C1, C2 = part.A, part.B1, part.B2, part.C1, part.C2
    D11, D12, D21 = part.D11, part.D12, part.D21
    n, m1, p1 = A.shape[0], B1.shape[1], C1.shape[0]
    W_R = scipy.linalg.block_diag(
        scipy.linalg.null_space(np.hstack([B2.T, D12.T]), rcond=1e-10), np.eye(m1)
    )
    W_S = scipy.linalg.block_diag(
        scipy.linalg.null_space(np.hstack([C2, D21]), rcond=1e-10), np.eye(p1)
    )
    L_R = np.block(
        [
            [A @ R + R @ A.T, R @ C1.T, B1],
            [C1 @ R, -gamma * np.eye(p1), D11],
            [B1.T, D11.T, -gamma * np.eye(m1)],
        ]
    )
    L_S = np.block(
        [
            [A.T @ S + S @ A, S @ B1, C1.T],
            [B1.T @ S, -gamma * np.eye(m1), D11.T],
            [C1, D11, -gamma * np.eye(p1)],
        ]
    )
    return [
        eta * np.eye(W_R.shape[1]) - W_R.T @ L_R @ W_R,
        eta * np.eye(W_S.shape[1]) - W_S.T @ L_S @ W_S,
        np.block([[R, np.eye(n)], [np.eye(n), S]]) + eta * np.eye(2 * n),
    ]


@pytest.mark.parametrize("name", sorted(PLANTS))
def test_proved_lower_bound_rechecks(name, results):
    """Σ⟨Z_i, M_i(R, S)⟩ of the certificate is the same negative number for any R, S, with
    every Z_i ⪰ 0, so no (R, S) makes every M_i ⪰ 0: the level is infeasible."""
    plant = PLANTS[name]
    result = _result(results, name)
    lower = result.gamma_bounds[0]
    if lower == 0:
        assert result.note
        return
    part = PlantPartition.from_statespace(balanced(plant.P), plant.nmeas, plant.ncon)
    found = hinf_lmi_bound.infeasibility_certificate(part, lower)
    assert found is not None
    cones, z = found
    eta = hinf_lmi_bound._RELAX * hinf_lmi_bound._data_scale(part)
    blocks = np.split(z, np.cumsum([d * (d + 1) // 2 for d in cones.dims])[:-1])
    Z = [_smat(v, d) for v, d in zip(blocks, cones.dims, strict=True)]
    for Zi in Z:
        assert np.linalg.eigvalsh(Zi)[0] >= -1e-9 * np.linalg.norm(Zi, 2)
    rng = np.random.default_rng(7)
    n = part.A.shape[0]
    values = []
    for scale in (0.0, 1.0, 100.0):
        R, S = (scale * (X + X.T) for X in rng.standard_normal((2, n, n)))
        M = _relaxed_lmis(part, lower, eta, R, S)
        values.append(sum(np.sum(Zi * Mi) for Zi, Mi in zip(Z, M, strict=True)))
    size = sum(np.linalg.norm(Zi) for Zi in Z) * max(np.linalg.norm(part.A), 1.0)
    assert values[0] < 0
    assert values[1] == pytest.approx(values[0], abs=1e-8 * size)
    assert values[2] == pytest.approx(values[0], abs=1e-6 * size)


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
