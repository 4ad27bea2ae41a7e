"""The flagship synthesis: Chen, Jing & Li (2009) weights, D-K iteration, printed K(s).

The paper prints its weights, γ = 0.9986310 and K(s) = −7.9542(s+5)(s+0.4)(s+0.02247)
(s+9.971e−4) / ((s+4.989)(s+0.577)(s+0.3081)(s+0.1)(s+0.02001)), but not a0, a1, b0 of its
transform (31) nor its Fig. 1. Our choice (designs/chen2009_mu.yaml): plant poles at the
printed K's zeros −5 and −0.02247 (a1 = 5.02247, a0 = 0.11235) and b0 = 0.006.
"""

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import magrobust as mr

A0, A1, B0 = 0.11235, 5.02247, 0.006
#: The printed K(s), Chen et al. (2009) §V.A.
PRINTED_K = ct.zpk(
    [-5, -0.4, -0.02247, -9.971e-4], [-4.989, -0.577, -0.3081, -0.1, -0.02001], -7.9542
)


@pytest.fixture(scope="module")
def design():
    return mr.musyn(mr.chen2009_plant(A0, A1, B0), rel_tol=1e-3)


def nearest(values, target):
    values = np.asarray(values)
    return values[np.argmin(np.abs(values - target))]


def test_mu_synthesis_meets_robust_performance(design):
    # Chen et al. (2009) §V.A: D-K iteration gives γ = 0.9986 < 1 (robust performance).
    assert design.mu_peak < 1.0
    assert design.mu_lower_peak <= design.mu_peak
    # Two blocks (Δunc 1×1, performance 2×2): the upper bound is exact, the bounds meet.
    assert design.mu_lower_peak == pytest.approx(design.mu_upper_grid_peak, rel=1e-3)


def test_controller_shares_the_printed_order_and_weight_roots(design):
    # Printed K(s) is of 5th order, the generalized plant's; ours has at least those 5 states
    # (more when the best D-K iterate carries D-scale states, a path property). Its roots at
    # the weights' and plant's roots reproduce to 1 % (printed to 4 digits): zero −0.4 (W1
    # pole), zero −5 and pole −4.989 (the plant pole at −5 that K cancels).
    assert design.K.nstates >= 5
    zeros, poles = ct.zeros(design.K), ct.poles(design.K)
    assert nearest(zeros, -0.4) == pytest.approx(-0.4, rel=1e-2)
    assert nearest(zeros, -5.0) == pytest.approx(-5.0, rel=1e-2)
    assert nearest(poles, -4.989) == pytest.approx(-4.989, rel=1e-2)


def test_unscaled_hinf_controller_has_the_printed_wunc_pole():
    # D-K's first iterate is the H∞ design with unit D-scales; H∞ controllers keep the stable
    # weight poles, and the printed K(s) (Chen et al. 2009, eq. 33) has the Wunc pole −0.02001
    # (printed to 4 digits).  Which later iterate musyn returns is its path's choice, so the
    # returned K is not asserted here.
    plant = mr.chen2009_plant(A0, A1, B0)
    K = mr.hinfsyn(plant.system, plant.nmeas, plant.ncon, rel_tol=1e-3).K
    assert nearest(ct.poles(K), -0.02001) == pytest.approx(-0.02001, rel=1e-2)


@pytest.mark.xfail(
    reason="Not reproduced: with our Fig. 1 interconnection and (a0, a1, b0) the μ controller "
    "has a right-half-plane zero (+0.2 to +0.3, by D-K iterate) and a positive DC gain "
    "where the printed K(s) has a zero at −9.971e−4 and DC gain −0.2008; the paper's "
    "interconnection and transform coefficients are not printed, so they could not be "
    "identified",
    strict=True,
)
def test_controller_matches_printed_k(design):
    paper = PRINTED_K
    w = np.logspace(-4, 2, 50)
    relative = np.abs(design.K(1j * w) - paper(1j * w)) / np.abs(paper(1j * w))
    assert np.max(relative) < 0.05


def test_printed_k_attains_the_printed_gamma_near_the_chosen_b0():
    # The paper prints K(s) and γ = 0.9986310 but not b0.  In our Fig. 1 interconnection the
    # printed K's μ peak crosses the printed γ at b0 = 0.00577, 4 % from the b0 = 0.006 that
    # was chosen from magrobust's own D-K iteration alone (designs/chen2009_mu.yaml).
    paper = ct.ss(PRINTED_K)
    w = np.logspace(-4, 2, 300)

    def mu_peak(b0):
        plant = mr.chen2009_plant(A0, A1, b0)
        response = plant.system.lft(paper, 1, 1)(1j * w)
        return float(np.max(mr.mussv(np.moveaxis(response, -1, 0), plant.blocks).upper))

    assert mu_peak(0.004) < 0.9986310 < mu_peak(B0)
    b0_paper = brentq(lambda b0: mu_peak(b0) - 0.9986310, 0.004, B0, xtol=1e-7)
    assert b0_paper == pytest.approx(B0, rel=0.05)
    # Consequence for Table I: the loop gain |G K| stays below 0.18 at every frequency, so the
    # printed K changes the quasi-PD loop (K = 0) by at most |1/(1 − 0.18)| − 1 ≈ 22 %.
    loop_gain = ct.tf([b0_paper], [1.0, A1, A0]) * paper
    assert np.max(np.abs(loop_gain(1j * np.logspace(-5, 3, 2000)))) < 0.18
