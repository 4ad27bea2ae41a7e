"""Tests of magrobust.lti.discretize (c2d, d2c).

Invariance tests follow scipy's ``signal/tests/test_cont2discrete.py``: the truth values are
the continuous responses computed here directly from matrix exponentials (exact formulas,
independent of the discretization code), sampled at t = k Ts.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from magrobust.errors import InvalidInputError
from magrobust.lti.discretize import C2D_METHODS, c2d, d2c

TS = 0.1


def _stable_system(seed: int, n: int = 4, m: int = 2, p: int = 2, with_d: bool = True):
    """Random stable continuous system with named signals (seeded)."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + rng.uniform(0.2, 2.0)) * np.eye(n)
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((p, n))
    D = rng.standard_normal((p, m)) if with_d else np.zeros((p, m))
    return ct.ss(
        A,
        B,
        C,
        D,
        inputs=[f"u{j}" for j in range(m)],
        outputs=[f"y{i}" for i in range(p)],
        states=[f"x{k}" for k in range(n)],
    )


def _discrete_response(sysd, u):
    """y[k] for input samples u[k] (shape (N, m)), zero initial state."""
    x = np.zeros(sysd.nstates)
    y = []
    for uk in u:
        y.append(sysd.C @ x + sysd.D @ uk)
        x = sysd.A @ x + sysd.B @ uk
    return np.array(y)


# ---------------------------------------------------------------- invariance properties


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_zoh_is_step_invariant(seed):
    """ZOH: discrete step response = continuous step response sampled at k Ts."""
    sys = _stable_system(seed)
    n, m = sys.nstates, sys.ninputs
    sysd = c2d(sys, TS, "zoh")
    k = np.arange(40)
    yd = _discrete_response(sysd, np.ones((k.size, m)))
    # x(t) for a unit step on every input: top-right block of expm([[A, B], [0, 0]] t).
    M = np.block([[sys.A, sys.B], [np.zeros((m, n + m))]])
    yc = np.array(
        [sys.C @ sla.expm(M * t)[:n, n:] @ np.ones(m) + sys.D @ np.ones(m) for t in k * TS]
    )
    np.testing.assert_allclose(yd, yc, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_foh_is_ramp_invariant(seed):
    """FOH: discrete response to u[k] = k Ts equals the continuous response to u(t) = t."""
    sys = _stable_system(seed)
    n, m = sys.nstates, sys.ninputs
    sysd = c2d(sys, TS, "foh")
    k = np.arange(40)
    yd = _discrete_response(sysd, np.outer(k * TS, np.ones(m)))
    # States [x, u, du/dt] with du/dt = const: x(t) from expm of the augmented generator.
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n : n + m], M[n : n + m, n + m :] = sys.A, sys.B, np.eye(m)
    z0 = np.concatenate([np.zeros(n + m), np.ones(m)])
    yc = np.array([sys.C @ (sla.expm(M * t) @ z0)[:n] + sys.D @ (t * np.ones(m)) for t in k * TS])
    np.testing.assert_allclose(yd, yc, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_impulse_invariance_convention(seed):
    """impulse: h_d[0] = Ts C B + D and h_d[k] = Ts C e^{A k Ts} B for k >= 1."""
    sys = _stable_system(seed)
    sysd = c2d(sys, TS, "impulse")
    m = sys.ninputs
    u = np.zeros((30, m))
    u[0, 0] = 1.0
    yd = _discrete_response(sysd, u)
    expected = np.array([TS * sys.C @ sla.expm(sys.A * k * TS) @ sys.B[:, 0] for k in range(30)])
    expected[0] += sys.D[:, 0]
    np.testing.assert_allclose(yd, expected, rtol=1e-10, atol=1e-12)


def _freqresp(sys, s_or_z):
    return np.array([np.atleast_2d(sys(x)) for x in s_or_z])


@pytest.mark.parametrize("seed", [0, 3])
def test_tustin_maps_imaginary_axis_to_unit_circle(seed):
    """Tustin: K_d(e^{jωTs}) = K(j (2/Ts) tan(ωTs/2)) for ω below Nyquist."""
    sys = _stable_system(seed)
    sysd = c2d(sys, TS, "tustin")
    w = np.linspace(0.01, 0.99, 25) * math.pi / TS
    Kd = _freqresp(sysd, np.exp(1j * w * TS))
    Kc = _freqresp(sys, 1j * (2.0 / TS) * np.tan(w * TS / 2.0))
    np.testing.assert_allclose(Kd, Kc, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("w0", [0.5, 10.0, 30.0])
def test_tustin_prewarp_exact_at_prewarp_frequency(w0):
    sys = _stable_system(4)
    sysd = c2d(sys, TS, "tustin", prewarp_rad_s=w0)
    np.testing.assert_allclose(
        np.atleast_2d(sysd(np.exp(1j * w0 * TS))), np.atleast_2d(sys(1j * w0)), rtol=1e-10
    )
    # Elsewhere the warped frequency is ω0 tan(ωTs/2) / tan(ω0Ts/2).
    w = 7.0
    wc = w0 * math.tan(w * TS / 2) / math.tan(w0 * TS / 2)
    np.testing.assert_allclose(
        np.atleast_2d(sysd(np.exp(1j * w * TS))), np.atleast_2d(sys(1j * wc)), rtol=1e-10
    )


@pytest.mark.parametrize("method", ["zoh", "foh", "impulse", "matched"])
def test_poles_map_as_exp_p_ts(method):
    sys = _stable_system(5, m=1, p=1)
    sysd = c2d(sys, TS, method)
    expected = np.sort_complex(np.exp(np.linalg.eigvals(sys.A) * TS))
    np.testing.assert_allclose(np.sort_complex(sysd.poles()), expected, rtol=1e-8)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), Ts=st.floats(0.01, 1.0))
def test_zoh_and_tustin_round_trip_property(seed, Ts):
    sys = _stable_system(seed, n=3)
    for method in ("zoh", "tustin"):
        back = d2c(c2d(sys, Ts, method), method)
        for name in "ABCD":
            np.testing.assert_allclose(
                getattr(back, name), getattr(sys, name), rtol=1e-7, atol=1e-9
            )


def test_tustin_prewarp_round_trip():
    sys = _stable_system(6)
    back = d2c(c2d(sys, TS, "tustin", prewarp_rad_s=12.0), "tustin", prewarp_rad_s=12.0)
    np.testing.assert_allclose(back.A, sys.A, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(back.D, sys.D, rtol=1e-9, atol=1e-10)


def test_first_order_zoh_closed_form():
    """a/(s+a) under ZOH is (1 − e^{−aTs})/(z − e^{−aTs}) (Franklin, Powell & Workman,
    *Digital Control of Dynamic Systems*, 3rd ed., table of ZOH equivalents)."""
    a = 2.0
    Kd = c2d(ct.tf([a], [1, a]), TS, "zoh")
    e = math.exp(-a * TS)
    for z in (0.3, 1.0, np.exp(1j * 5 * TS)):
        assert Kd(z) == pytest.approx((1 - e) / (z - e), rel=1e-12)


def test_matched_second_order_closed_form():
    """ab/((s+a)(s+b)) matched: one infinite zero to z = −1, one kept at infinity, DC gain 1
    (Franklin, Powell & Workman, 3rd ed., section 6.3.2)."""
    a, b = 1.0, 3.0
    Kd = c2d(ct.tf([a * b], [1, a + b, a * b]), TS, "matched")
    ea, eb = math.exp(-a * TS), math.exp(-b * TS)
    k = (1 - ea) * (1 - eb) / 2.0
    for z in (0.3, 1.0, np.exp(1j * 5 * TS)):
        assert complex(Kd(z)) == pytest.approx(k * (z + 1) / ((z - ea) * (z - eb)), rel=1e-12)


def test_matched_with_integrator_matches_gain_off_dc():
    """K = (s+1)/s has a pole at 0: the gain is matched at a real point s0 > 0 instead."""
    Kd = c2d(ct.tf([1, 1], [1, 0]), TS, "matched")
    np.testing.assert_allclose(Kd.poles(), [1.0], atol=1e-12)
    np.testing.assert_allclose(Kd.zeros(), [math.exp(-TS)], atol=1e-12)
    s0 = 0.1 / TS  # the first candidate point of the implementation
    assert complex(Kd(math.exp(s0 * TS))) == pytest.approx(complex((s0 + 1) / s0), rel=1e-12)


# ---------------------------------------------------------------- types and names


@pytest.mark.parametrize("method", ["zoh", "foh", "tustin", "impulse"])
def test_statespace_names_survive(method):
    sys = _stable_system(7)
    sysd = c2d(sys, TS, method)
    assert isinstance(sysd, ct.StateSpace)
    assert sysd.dt == TS
    assert sysd.input_labels == sys.input_labels
    assert sysd.output_labels == sys.output_labels
    assert sysd.state_labels == sys.state_labels
    back = d2c(sysd, "tustin" if method == "tustin" else "zoh")
    assert back.isctime(strict=True)
    assert back.input_labels == sys.input_labels and back.output_labels == sys.output_labels
    assert back.state_labels == sys.state_labels  # d2c keeps the state coordinates


@pytest.mark.parametrize("method", ["zoh", "foh", "tustin", "matched", "impulse"])
def test_transfer_function_in_transfer_function_out(method):
    K = ct.tf([1, 2], [1, 3, 5], inputs="e", outputs="u")
    Kd = c2d(K, TS, method)
    assert isinstance(Kd, ct.TransferFunction)
    assert Kd.dt == TS
    assert Kd.input_labels == ["e"] and Kd.output_labels == ["u"]


def test_matched_statespace_in_statespace_out():
    sys = _stable_system(8, m=1, p=1)
    sys = ct.ss(sys.A, sys.B, sys.C, sys.D, inputs="e_pitch", outputs="m_pitch")
    Kd = c2d(sys, TS, "matched")
    assert isinstance(Kd, ct.StateSpace)
    assert Kd.input_labels == ["e_pitch"] and Kd.output_labels == ["m_pitch"]


def test_matched_realizes_a_non_minimal_statespace_minimally():
    # (s+1)/((s+1)(s+2)) as a 2-state realization: the cancelling pair goes (z-domain order 1)
    sys = ct.ss(ct.tf([1.0, 1.0], [1.0, 3.0, 2.0]))
    Kd = c2d(sys, TS, "matched")
    assert Kd.nstates == 1
    e = math.exp(-2 * TS)
    assert complex(Kd(1.0)) == pytest.approx(0.5, rel=1e-9)  # DC gain of 1/(s+2)
    np.testing.assert_allclose(Kd.poles(), [e], rtol=1e-9)


def test_matched_refuses_to_drop_an_unstable_hidden_mode():
    # x1' = x1 (unstable, uncontrollable: B = [0, 1]ᵀ), x2' = -2 x2 + u, y = x1 + x2: the
    # transfer function is 1/(s+2), and a matched K(z) of it would lose the mode at +1.
    sys = ct.ss([[1.0, 0.0], [0.0, -2.0]], [[0.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    with pytest.raises(InvalidInputError, match=r"eigenvalues 1\+0j.*'zoh' or 'tustin'"):
        c2d(sys, TS, "matched")
    assert c2d(sys, TS, "zoh").nstates == 2  # the state-space methods keep it


def test_matched_integrator_and_static_gain():
    # 1/s: pole z = 1, relative degree 1 (no z = -1 zero), gain matched at s0 = 0.1/Ts
    # = 1 rad/s: K(z) = (e^{Ts} - 1)/(z - 1) (matched pole-zero, Franklin-Powell-Workman 6.3.2)
    Kd = c2d(ct.tf([1.0], [1.0, 0.0]), TS, "matched")
    for z in (0.5, np.exp(0.3j)):
        assert complex(Kd(z)) == pytest.approx((math.exp(TS) - 1) / (z - 1), rel=1e-12)
    static = c2d(ct.tf([2.5], [1.0]), TS, "matched")
    assert complex(static(0.3)) == pytest.approx(2.5, rel=1e-15)


def test_matched_gain_point_skips_a_pole_at_the_first_candidate():
    # 1/(s (s - 1)), Ts = 0.1: s = 0 and s0 = 0.1/Ts = 1 rad/s are poles, so the gain is
    # matched at the next candidate, s0 = 0.2/Ts = 2 rad/s.
    K = ct.tf([1.0], [1.0, -1.0, 0.0])
    Kd = c2d(K, TS, "matched")
    assert complex(Kd(math.exp(2.0 * TS))) == pytest.approx(complex(K(2.0)), rel=1e-12)


# ---------------------------------------------------------------- bad input


def _raises_exactly(message, call, *args, **kwargs):
    """The call raises InvalidInputError with exactly this one-line message."""
    with pytest.raises(InvalidInputError) as caught:
        call(*args, **kwargs)
    assert str(caught.value) == message


@pytest.mark.parametrize("Ts", [0.0, -0.1, math.inf, math.nan, "fast", None])
def test_bad_sampling_period(Ts):
    message = f"Ts must be a positive finite number of seconds, got {Ts!r}."
    _raises_exactly(message, c2d, ct.tf([1], [1, 1]), Ts)


def test_unknown_method():
    _raises_exactly(
        f"Unknown c2d method 'bilinear'; choose one of {C2D_METHODS}.",
        c2d, ct.tf([1], [1, 1]), TS, "bilinear",
    )  # fmt: skip
    _raises_exactly(
        "Unknown d2c method 'foh'; choose one of ('zoh', 'tustin').",
        d2c, ct.tf([1], [1, 0.5], TS), "foh",
    )  # fmt: skip


def test_discrete_system_to_c2d_and_continuous_to_d2c():
    _raises_exactly(
        "c2d needs a continuous-time system, but sys is discrete-time.",
        c2d, ct.tf([1], [1, 0.5], TS), TS,
    )  # fmt: skip
    _raises_exactly(
        "d2c needs a discrete-time system, but sysd is continuous-time.",
        d2c, ct.tf([1], [1, 0.5]),
    )  # fmt: skip
    # dt = None is "unspecified" in python-control (continuous or discrete): c2d takes it as
    # continuous, d2c refuses it
    assert c2d(ct.ss([[-1.0]], [[1]], [[1]], [[0]], None), TS).dt == TS
    _raises_exactly(
        "d2c needs a discrete-time system, but sysd is continuous-time.",
        d2c, ct.ss([[0.5]], [[1]], [[1]], [[0]], None),
    )  # fmt: skip


def test_non_proper_transfer_function():
    message = (
        "c2d's sys is not proper: entry (0, 0) has a numerator of higher degree than its "
        "denominator."
    )
    _raises_exactly(message, c2d, ct.tf([1, 0, 1], [1, 1]), TS)
    _raises_exactly(message, c2d, ct.tf([1, 0, 0], [1, 1]), TS)  # s²/(s + 1): trailing zeros
    # a leading zero coefficient does not count: (0 s² + s + 1)/(s + 1) is proper
    assert c2d(ct.tf([0.0, 1.0, 1.0], [1.0, 1.0]), TS).dt == TS
    mimo = ct.tf([[[1.0], [1.0]], [[1.0], [1.0, 0.0, 2.0]]], [[[1.0, 1.0]] * 2] * 2)
    _raises_exactly(message.replace("(0, 0)", "(1, 1)"), c2d, mimo, TS)
    _raises_exactly(
        "d2c's sysd is not proper: entry (0, 0) has a numerator of higher degree than its "
        "denominator.",
        d2c, ct.tf([1, 0, 1], [1, 1], TS),
    )  # fmt: skip


def test_matched_on_mimo():
    _raises_exactly(
        "c2d method 'matched' needs a SISO system, got 2 outputs and 2 inputs.",
        c2d, _stable_system(9), TS, "matched",
    )  # fmt: skip
    _raises_exactly(
        "c2d method 'matched' needs a SISO system, got 2 outputs and 1 inputs.",
        c2d, _stable_system(9, m=1, p=2), TS, "matched",
    )  # fmt: skip


@pytest.mark.parametrize("w0", [0.0, -1.0, math.pi / TS, 100.0, math.inf])
def test_prewarp_outside_range(w0):
    message = f"prewarp_rad_s must lie in (0, pi/Ts) = (0, {math.pi / TS:.6g}) rad/s, got {w0!r}."
    _raises_exactly(message, c2d, ct.tf([1], [1, 1]), TS, "tustin", prewarp_rad_s=w0)


def test_prewarp_with_other_method():
    _raises_exactly(
        "prewarp_rad_s applies to method 'tustin' only, not 'zoh'.",
        c2d, ct.tf([1], [1, 1]), TS, "zoh", prewarp_rad_s=1.0,
    )  # fmt: skip
    Kd = c2d(ct.tf([1], [1, 1]), TS, "zoh")
    _raises_exactly(
        "prewarp_rad_s applies to method 'tustin' only, not 'zoh'.",
        d2c, Kd, "zoh", prewarp_rad_s=1.0,
    )  # fmt: skip


def test_not_a_system():
    _raises_exactly(
        "c2d's sys must be a control.StateSpace or control.TransferFunction, got ndarray.",
        c2d, np.eye(2), TS,
    )  # fmt: skip
    _raises_exactly(
        "d2c's sysd must be a control.StateSpace or control.TransferFunction, got list.",
        d2c, [1.0],
    )  # fmt: skip


def test_d2c_zoh_rejects_pole_on_negative_real_axis():
    message = (
        "d2c 'zoh' needs A_d without eigenvalues at 0 or on the negative real axis "
        "(no real continuous equivalent exists)."
    )
    _raises_exactly(message, d2c, ct.ss([[-0.5]], [[1]], [[1]], [[0]], TS), "zoh")
    _raises_exactly(message, d2c, ct.ss([[0.0]], [[1]], [[1]], [[0]], TS), "zoh")
    # a complex pair near the negative axis is fine: a real logarithm exists
    pair = ct.ss([[-0.5, 0.3], [-0.3, -0.5]], [[1], [0]], [[1, 0]], [[0]], TS)
    assert d2c(pair, "zoh").isctime(strict=True)
    static = d2c(ct.ss([], [], [], [[3.0]], TS), "zoh")  # no states: D kept
    assert static.isctime(strict=True) and static.D[0, 0] == 3.0


def test_d2c_tustin_rejects_pole_at_minus_one():
    _raises_exactly(
        "d2c 'tustin' needs A_d without an eigenvalue at z = -1.",
        d2c, ct.ss([[-1.0]], [[1]], [[1]], [[0]], TS), "tustin",
    )  # fmt: skip


# ---------------------------------------------------------------- Chen, Jing & Li (2009), V.A
#
# Printed K(s) and K(z) of Chen, Jing & Li, "Attitude Recovery for Microsatellite via Magnetic
# Torque" (2009), section V.A (Ts = 0.1 s).  What each method gives from the printed K(s)
# (magrobust c2d; zeros and poles sorted descending, gain = leading coefficient ratio):
#
#   printed  zeros 1,       0.9978,  0.9608,  0.6065            gain -0.77307
#            poles 0.998, 0.99, 0.9697, 0.9439, 0.6072
#   zoh      zeros 0.999900, 0.997756, 0.960790, 0.606518       gain -0.773056  poles = e^{pTs}
#   matched  zeros 0.999900, 0.997756, 0.960789, 0.606531       gain -0.773100  poles = e^{pTs}
#   foh      zeros 0.999900, 0.997756, 0.960789, 0.606531, -0.981   gain -0.39023 (extra zero)
#   tustin   zeros 0.999900, 0.997756, 0.960784, 0.6, -1        gain -0.38661
#            poles 0.998001, 0.990050, 0.969657, 0.943918, 0.600704 (0.6007, not 0.6072)
#   impulse  zeros 0.999712, 0.997736, 0.960848, 0.606359, 0    gain -0.79542
#
# zoh and matched both reproduce every printed digit (within the rounding of the printed
# K(s), propagated below) except the factor (z - 1): every method maps s = -9.971e-4 to
# z = e^{-9.971e-5} = 0.99990, which a 4-significant-digit print shows as 0.9999, not 1.
# The printed digits cannot tell zoh from matched (the gains differ by 6e-5 relative, less
# than the propagated rounding of K(s)); zoh is MATLAB's c2d default, the likelier choice.

PAPER_TS = 0.1
PAPER_ZEROS_S = np.array([-5.0, -0.4, -0.02247, -9.971e-4])
PAPER_POLES_S = np.array([-4.989, -0.577, -0.3081, -0.1, -0.02001])
PAPER_GAIN_S = -7.9542
# Half a unit in the last printed digit of each K(s) number ("5" and "0.1" read as 5.000, 0.1000).
PAPER_ZEROS_S_HALF_ULP = np.array([5e-4, 5e-5, 5e-6, 5e-8])
PAPER_POLES_S_HALF_ULP = np.array([5e-4, 5e-4, 5e-5, 5e-5, 5e-6])
PAPER_GAIN_S_HALF_ULP = 5e-5

PAPER_ZEROS_Z = np.array([1.0, 0.9978, 0.9608, 0.6065])
PAPER_POLES_Z = np.array([0.998, 0.99, 0.9697, 0.9439, 0.6072])
PAPER_GAIN_Z = -0.77307
# Printed to 4 decimals (0.998 and 0.99 read as 0.9980, 0.9900); the gain to 5 decimals.
PAPER_Z_HALF_ULP = 5e-5
PAPER_GAIN_Z_HALF_ULP = 5e-6


def _paper_K(zeros=PAPER_ZEROS_S, poles=PAPER_POLES_S, gain=PAPER_GAIN_S):
    return ct.zpk(zeros, poles, gain)


def _zpk_of(Kd):
    num = np.trim_zeros(np.asarray(Kd.num[0][0], dtype=float), "f")
    den = np.asarray(Kd.den[0][0], dtype=float)
    zeros = np.sort(np.roots(num).real)[::-1]
    poles = np.sort(np.roots(den).real)[::-1]
    return zeros, poles, num[0] / den[0]


def _paper_tolerances(method, Ts):
    """Printed half-ulp of K(z) plus the first-order effect of K(s)'s rounding on K(z)."""
    base_z, base_p, base_k = _zpk_of(c2d(_paper_K(), Ts, method))
    tol_z = np.full(base_z.shape, PAPER_Z_HALF_ULP)
    tol_p = np.full(base_p.shape, PAPER_Z_HALF_ULP)
    tol_k = PAPER_GAIN_Z_HALF_ULP
    params = [("zeros", i, h) for i, h in enumerate(PAPER_ZEROS_S_HALF_ULP)]
    params += [("poles", i, h) for i, h in enumerate(PAPER_POLES_S_HALF_ULP)]
    params += [("gain", 0, PAPER_GAIN_S_HALF_ULP)]
    for kind, i, h in params:
        values = {"zeros": PAPER_ZEROS_S.copy(), "poles": PAPER_POLES_S.copy()}
        gain = PAPER_GAIN_S + (h if kind == "gain" else 0.0)
        if kind != "gain":
            values[kind][i] += h
        z, p, k = _zpk_of(c2d(_paper_K(values["zeros"], values["poles"], gain), Ts, method))
        if z.shape != base_z.shape:
            continue
        tol_z += np.abs(z - base_z)
        tol_p += np.abs(p - base_p)
        tol_k += abs(k - base_k)
    return tol_z, tol_p, tol_k


def _reproduces_paper(method, Ts=PAPER_TS, zero_at_one_half_ulp=5e-4):
    """True when c2d(K(s)) matches the printed K(z) within the tolerances.

    The factor (z - 1) is compared with the half-ulp of "1.000" (4 significant digits).
    """
    zeros, poles, gain = _zpk_of(c2d(_paper_K(), Ts, method))
    if zeros.shape != PAPER_ZEROS_Z.shape or poles.shape != PAPER_POLES_Z.shape:
        return False
    tol_z, tol_p, tol_k = _paper_tolerances(method, Ts)
    tol_z[0] += zero_at_one_half_ulp - PAPER_Z_HALF_ULP
    return bool(
        np.all(np.abs(zeros - PAPER_ZEROS_Z) <= tol_z)
        and np.all(np.abs(poles - PAPER_POLES_Z) <= tol_p)
        and abs(gain - PAPER_GAIN_Z) <= tol_k
    )


def test_chen2009_zoh_reproduces_printed_K_z():
    """Chen, Jing & Li (2009) V.A: c2d(K(s), 0.1, 'zoh') gives the printed K(z)."""
    zeros, poles, gain = _zpk_of(c2d(_paper_K(), PAPER_TS, "zoh"))
    tol_z, tol_p, tol_k = _paper_tolerances("zoh", PAPER_TS)
    tol_z[0] = 5e-4  # "(z - 1)" compared as 1.000 (4 significant digits); see the xfail below
    np.testing.assert_array_less(np.abs(poles - PAPER_POLES_Z), tol_p)
    np.testing.assert_array_less(np.abs(zeros - PAPER_ZEROS_Z), tol_z)
    assert abs(gain - PAPER_GAIN_Z) <= tol_k
    # The gain tolerance stays a few units of the printed fifth digit.
    assert tol_k < 1e-4


@pytest.mark.parametrize(
    ("method", "reproduces"),
    [("zoh", True), ("matched", True), ("foh", False), ("tustin", False), ("impulse", False)],
)
def test_chen2009_which_methods_reproduce(method, reproduces):
    assert _reproduces_paper(method) is reproduces


@pytest.mark.parametrize("Ts", [0.05, 0.099, 0.101, 0.2])
def test_chen2009_other_sampling_periods_do_not_reproduce(Ts):
    assert not _reproduces_paper("zoh", Ts)
    assert not _reproduces_paper("matched", Ts)


@pytest.mark.xfail(
    strict=True,
    reason="Chen 2009 prints (z - 1), but every method maps s = -9.971e-4 to z = 0.99990, "
    "which the 4-decimal rounding of the other factors would print as 0.9999.",
)
def test_chen2009_zero_at_one_to_four_decimals():
    zeros, _, _ = _zpk_of(c2d(_paper_K(), PAPER_TS, "zoh"))
    assert abs(zeros[0] - 1.0) <= PAPER_Z_HALF_ULP + 5e-8 * PAPER_TS


def test_d2c_transfer_function_round_trip():
    K = ct.tf([1.0, 2.0], [1.0, 3.0, 5.0], inputs="e", outputs="u")
    for method in ("zoh", "tustin"):
        back = d2c(c2d(K, TS, method), method)
        assert isinstance(back, ct.TransferFunction) and back.isctime(strict=True)
        assert back.input_labels == ["e"] and back.output_labels == ["u"]
        for s in (0.0, 1j, 3.0 + 2j):
            assert complex(back(s)) == pytest.approx(complex(K(s)), rel=1e-9)


def test_d2c_rejects_prewarp_outside_range_and_unspecified_period():
    Kd = c2d(ct.tf([1.0], [1.0, 1.0]), TS, "tustin")
    with pytest.raises(InvalidInputError, match=r"prewarp_rad_s must lie in \(0, pi/Ts\)"):
        d2c(Kd, "tustin", prewarp_rad_s=math.pi / TS)
    _raises_exactly(
        "d2c needs a numeric sampling period, but sysd.dt is True.",
        d2c, ct.tf([1.0], [1.0, 0.5], True),
    )  # fmt: skip


def test_frequency_scale_stretches_the_frequency_axis():
    # H_σ(jω) = H(jω/σ): poles and zeros times σ, DC gain kept (definition of s → s/σ).
    from magrobust.lti.scaling import frequency_scale

    H = ct.tf([2.0, 3.0], [1.0, 0.5, 4.0])
    sigma = 0.064
    scaled = frequency_scale(H, sigma)
    omega = np.logspace(-3, 2, 40)
    np.testing.assert_allclose(scaled(1j * omega), H(1j * omega / sigma), rtol=1e-12)
    np.testing.assert_allclose(
        np.sort_complex(scaled.poles()), np.sort_complex(sigma * H.poles()), rtol=1e-12
    )
    with pytest.raises(InvalidInputError, match="positive"):
        frequency_scale(H, -1.0)
    with pytest.raises(InvalidInputError, match="continuous"):
        frequency_scale(ct.c2d(H, 0.1), 2.0)
