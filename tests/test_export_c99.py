"""Tests of the C99 code generator and of the flight realization it prints.

Sources:
- The discrete μ controller of Chen, Jing & Li (2009) §V, Ts = 0.1 s,
  K(z) = −0.77307 (z−1)(z−0.9978)(z−0.9608)(z−0.6065) /
  ((z−0.998)(z−0.99)(z−0.9697)(z−0.9439)(z−0.6072)), taken as exact decimal coefficients.
- The exact step response of that K(z) is computed here independently with Python's
  ``decimal`` module at 50 significant digits (the difference equation of the expanded
  polynomials, whose coefficients are exact in decimal), so it is a reference free of the
  float64 realization question.
- The generated code is compiled with the system C compiler (``gcc -std=c99 -pedantic-errors
  -Wall -Wextra -Werror -O2``) and compared with a float64 loop over the printed realization,
  written here, to 1e-12 of the output's scale (double) and 1e-5 (float), the tolerances of
  issue 3.
"""

from __future__ import annotations

import decimal
import re
import shutil
import subprocess

import control
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from magrobust.errors import InvalidInputError, SolverError
from magrobust.export import generate_c99
from magrobust.lti.realization import flight_realization

PAPER_ZEROS = ["1", "0.9978", "0.9608", "0.6065"]
PAPER_POLES = ["0.998", "0.99", "0.9697", "0.9439", "0.6072"]
PAPER_GAIN = "-0.77307"
TS = 0.1

COMPILER = shutil.which("gcc") or shutil.which("cc")
needs_compiler = pytest.mark.skipif(COMPILER is None, reason="no C compiler (gcc or cc) on PATH")
CFLAGS = ["-std=c99", "-pedantic-errors", "-Wall", "-Wextra", "-Werror", "-O2"]

DRIVER = r"""
#include <stdio.h>
#include "{name}.h"

int main(void)
{{
    long steps, k, use_x0;
    size_t i;
    {name}_state state;
    {name}_real x0[{nx}], u[{nu}], y[{ny}];
    double value;
    if (scanf("%ld %ld", &steps, &use_x0) != 2) return 1;
    {name}_init(&state);
    if (use_x0) {{
        for (i = 0; i < {nx}; ++i) {{
            if (scanf("%lf", &value) != 1) return 1;
            x0[i] = ({name}_real)value;
        }}
        {name}_reset(&state, x0);
    }}
    for (k = 0; k < steps; ++k) {{
        for (i = 0; i < {nu}; ++i) {{
            if (scanf("%lf", &value) != 1) return 1;
            u[i] = ({name}_real)value;
        }}
        {name}_step(&state, u, y);
        for (i = 0; i < {ny}; ++i) printf("%.17g%c", (double)y[i], i + 1 < {ny} ? ' ' : '\n');
    }}
    return 0;
}}
"""


def paper_tf():
    """The printed K(z) as a (double-coefficient) transfer function."""
    numerator = float(PAPER_GAIN) * np.poly([float(z) for z in PAPER_ZEROS])
    return control.tf(numerator, np.poly([float(p) for p in PAPER_POLES]), TS)


def paper_cascade():
    """The printed K(z) as a cascade of first-order sections, built from its zeros and poles
    without expanding polynomials (whose double coefficients already blur the poles near 1)."""
    sections = [
        control.ss([[float(p)]], [[1.0]], [[float(p) - float(z)]], [[1.0]], TS)
        for z, p in zip(PAPER_ZEROS, PAPER_POLES, strict=False)
    ]
    last = float(PAPER_POLES[-1])
    sections.append(control.ss([[last]], [[1.0]], [[float(PAPER_GAIN)]], [[0.0]], TS))
    return control.series(*sections)


def paper_response(z):
    """K(z) evaluated from the printed factors."""
    value = float(PAPER_GAIN) * np.ones_like(z)
    for zero in PAPER_ZEROS:
        value = value * (z - float(zero))
    for pole in PAPER_POLES:
        value = value / (z - float(pole))
    return value


def companion_form(tf):
    """Controllable canonical (companion) form of a SISO discrete transfer function."""
    numerator, denominator = tf.num[0][0], tf.den[0][0]
    numerator = np.r_[np.zeros(len(denominator) - len(numerator)), numerator] / denominator[0]
    denominator = denominator / denominator[0]
    n = len(denominator) - 1
    a = np.zeros((n, n))
    a[0, :] = -denominator[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = (numerator[1:] - numerator[0] * denominator[1:]).reshape(1, n)
    return control.ss(a, b, c, [[numerator[0]]], tf.dt)


def exact_step_response(steps: int) -> np.ndarray:
    """Step response of the printed K(z), direct-form difference equation in 50-digit decimal."""
    decimal.getcontext().prec = 50

    def expand(roots):
        coefficients = [decimal.Decimal(1)]
        for root in roots:
            root = decimal.Decimal(root)
            shifted = [*coefficients, decimal.Decimal(0)]
            coefficients = [shifted[0]] + [
                shifted[i] - root * coefficients[i - 1] for i in range(1, len(shifted))
            ]
        return coefficients

    gain = decimal.Decimal(PAPER_GAIN)
    numerator = [decimal.Decimal(0)] + [gain * c for c in expand(PAPER_ZEROS)]
    denominator = expand(PAPER_POLES)
    order = len(denominator) - 1
    u_history = [decimal.Decimal(0)] * (order + 1)
    y_history = [decimal.Decimal(0)] * (order + 1)
    outputs = []
    for _ in range(steps):
        u_history = [decimal.Decimal(1), *u_history[:-1]]
        y = sum(numerator[i] * u_history[i] for i in range(order + 1)) - sum(
            denominator[i] * y_history[i - 1] for i in range(1, order + 1)
        )
        y_history = [y, *y_history[:-1]]
        outputs.append(float(y))
    return np.array(outputs)


def simulate(sys, u, *, dtype=np.float64, x0=None, saturation=None, anti_windup=True):
    """The documented algorithm of magrobust.export.c99, as a plain loop in ``dtype``."""
    a, b, c, d = (np.asarray(getattr(sys, label), dtype=dtype) for label in "ABCD")
    x = np.zeros(a.shape[0], dtype) if x0 is None else np.asarray(x0, dtype)
    outputs = []
    for u_k in np.asarray(u, dtype):
        y = c @ x + d @ u_k
        x_next = a @ x + b @ u_k
        hold = False
        if saturation is not None:
            low, high = np.array(saturation, dtype).T
            change = c @ (x_next - x)
            above, below = y > high, y < low
            hold = anti_windup and bool(np.any(above & (change > 0) | below & (change < 0)))
            y = np.clip(y, low, high)
        if not hold:
            x = x_next
        outputs.append(y)
    return np.array(outputs)


def run_c(code, u, tmp_path, *, x0=None) -> np.ndarray:
    code.write(tmp_path)
    sys = code.realization
    driver = DRIVER.format(name=code.name, nx=max(sys.nstates, 1), nu=sys.ninputs, ny=sys.noutputs)
    (tmp_path / "driver.c").write_text(driver)
    executable = tmp_path / "driver"
    sources = [str(tmp_path / f"{code.name}.c"), str(tmp_path / "driver.c")]
    build = subprocess.run(
        [COMPILER, *CFLAGS, "-o", str(executable), *sources], capture_output=True, text=True
    )
    assert build.returncode == 0, build.stderr
    u = np.atleast_2d(np.asarray(u, dtype=float).T).T
    lines = [f"{len(u)} {0 if x0 is None else 1}"]
    if x0 is not None:
        lines.append(" ".join(repr(float(v)) for v in x0))
    lines += [" ".join(repr(float(v)) for v in row) for row in u]
    run = subprocess.run(
        [str(executable)], input="\n".join(lines) + "\n", capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    return np.array([[float(v) for v in line.split()] for line in run.stdout.splitlines()])


def scaled_error(result, reference) -> float:
    return float(np.max(np.abs(result - reference)) / np.max(np.abs(reference)))


def random_stable_mimo(rng, pairs=2, reals=2, inputs=2, outputs=3):
    """Seeded stable discrete system with complex pairs (2×2 modal blocks) and real poles."""
    blocks = []
    for _ in range(pairs):
        radius, angle = rng.uniform(0.5, 0.98), rng.uniform(0.1, 2.5)
        sigma, omega = radius * np.cos(angle), radius * np.sin(angle)
        blocks.append(np.array([[sigma, omega], [-omega, sigma]]))
    blocks += [np.array([[rng.uniform(-0.9, 0.99)]]) for _ in range(reals)]
    n = 2 * pairs + reals
    modal = np.zeros((n, n))
    start = 0
    for block in blocks:
        modal[start : start + len(block), start : start + len(block)] = block
        start += len(block)
    basis = np.eye(n) + 0.3 * rng.standard_normal((n, n))
    a = basis @ modal @ np.linalg.inv(basis)
    return control.ss(
        a,
        rng.standard_normal((n, inputs)),
        rng.standard_normal((outputs, n)),
        rng.standard_normal((outputs, inputs)),
        0.05,
    )


# --- realization -------------------------------------------------------------------------


def test_modal_realization_of_paper_controller_is_diagonal_with_printed_poles():
    modal = flight_realization(paper_cascade())
    a = np.asarray(modal.A)
    assert np.count_nonzero(a - np.diag(np.diag(a))) == 0
    np.testing.assert_allclose(
        np.sort(np.diag(a)), np.sort([float(p) for p in PAPER_POLES]), rtol=0, atol=1e-15
    )
    frequencies = np.exp(1j * np.linspace(1e-3, np.pi, 200))
    assert scaled_error(modal(frequencies), paper_response(frequencies)) < 1e-12


def test_modal_realization_has_two_by_two_blocks_for_complex_pairs():
    system = random_stable_mimo(np.random.default_rng(7))
    modal = flight_realization(system)
    a = np.asarray(modal.A)
    mask, start, pairs = np.zeros_like(a, dtype=bool), 0, 0
    while start < len(a):  # walk the diagonal: a non-zero superdiagonal entry opens a 2×2 block
        size = 2 if start + 1 < len(a) and a[start, start + 1] != 0 else 1
        block = a[start : start + size, start : start + size]
        if size == 2:  # [[σ, ω], [−ω, σ]]
            assert block[0, 0] == block[1, 1] and block[0, 1] == -block[1, 0]
            pairs += 1
        mask[start : start + size, start : start + size] = True
        start += size
    assert pairs == 2
    assert np.all(a[~mask] == 0.0)
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(a)), np.sort_complex(system.poles()), atol=1e-10
    )
    frequencies = np.exp(1j * np.linspace(1e-3, np.pi, 50))
    assert scaled_error(modal(frequencies), system(frequencies)) < 1e-9


def test_balanced_realization_has_equal_diagonal_gramians():
    balanced = flight_realization(paper_cascade(), form="balanced")
    a, b, c = (np.asarray(getattr(balanced, label)) for label in "ABC")
    controllability = scipy.linalg.solve_discrete_lyapunov(a, b @ b.T)
    observability = scipy.linalg.solve_discrete_lyapunov(a.T, c.T @ c)
    scale = np.max(np.abs(controllability))
    np.testing.assert_allclose(controllability, observability, atol=1e-8 * scale)
    off_diagonal = controllability - np.diag(np.diag(controllability))
    assert np.max(np.abs(off_diagonal)) < 1e-8 * scale
    frequencies = np.exp(1j * np.linspace(1e-3, np.pi, 200))
    assert scaled_error(balanced(frequencies), paper_response(frequencies)) < 1e-12


def test_float32_modal_form_stays_accurate_where_companion_form_fails():
    # 3000 steps (300 s) of a unit step: long enough for the z = 0.998 mode (time constant 50 s).
    steps = 3000
    reference = exact_step_response(steps)
    u = np.ones((steps, 1))
    modal = flight_realization(paper_cascade())
    companion = companion_form(paper_tf())  # what a user gets from the printed polynomials
    errors = {
        "modal float64": scaled_error(simulate(modal, u)[:, 0], reference),
        "modal float32": scaled_error(simulate(modal, u, dtype=np.float32)[:, 0], reference),
        "companion float64": scaled_error(simulate(companion, u)[:, 0], reference),
        "companion float32": scaled_error(
            simulate(companion, u, dtype=np.float32)[:, 0], reference
        ),
    }
    print({key: f"{value:.2e}" for key, value in errors.items()})
    # Measured: modal 2.0e-14 (float64), 5.4e-6 (float32); companion 5.1e-8 (float64, the
    # double polynomial coefficients already blur the poles near 1), 1.4e19 (float32).
    assert errors["modal float64"] < 1e-12
    assert errors["modal float32"] < 1e-5
    # Rounded to float, the companion coefficients put a pole outside the unit circle.
    companion_poles = np.linalg.eigvals(np.asarray(companion.A, dtype=np.float32).astype(float))
    assert np.max(np.abs(companion_poles)) > 1.0
    assert errors["companion float32"] > 1.0
    modal_poles = np.linalg.eigvals(np.asarray(modal.A, dtype=np.float32).astype(float))
    assert np.max(np.abs(modal_poles)) < 1.0


def test_defective_matrix_is_refused_in_modal_form_but_balanced_works():
    jordan = control.ss([[0.9, 1.0], [0.0, 0.9]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]], 0.1)
    with pytest.raises(SolverError, match="balanced"):
        flight_realization(jordan)
    balanced = flight_realization(jordan, form="balanced")
    frequencies = np.exp(1j * np.linspace(1e-3, np.pi, 50))
    assert scaled_error(balanced(frequencies), jordan(frequencies)) < 1e-9


def test_realization_rejects_bad_input():
    with pytest.raises(InvalidInputError, match="discrete"):
        flight_realization(control.tf([1], [1, 1]))
    with pytest.raises(InvalidInputError, match="form"):
        flight_realization(paper_tf(), form="companion")
    with pytest.raises(InvalidInputError, match="non-finite"):
        flight_realization(control.ss([[np.inf]], [[1.0]], [[1.0]], [[0.0]], 0.1))
    with pytest.raises(InvalidInputError, match="stable"):
        flight_realization(control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]], 0.1), form="balanced")


# --- generated C ---------------------------------------------------------------------------


def test_printed_constants_read_back_exactly():
    for precision, dtype in (("double", np.float64), ("float", np.float32)):
        code = generate_c99(paper_tf(), precision=precision)
        table = re.search(r"A\[5\]\[5\] = \{(.*?)\};", code.source, re.S).group(1)
        literals = re.findall(r"[-+0-9.eE]+f?", table)
        if precision == "float":
            assert all(text.endswith("f") for text in literals)
        printed = np.array([dtype(text.rstrip("f")) for text in literals], dtype=dtype)
        assert np.array_equal(printed, np.asarray(code.realization.A, dtype=dtype).ravel())


@needs_compiler
@pytest.mark.parametrize(("precision", "tolerance"), [("double", 1e-12), ("float", 1e-5)])
def test_paper_controller_step_and_random_response(tmp_path, precision, tolerance):
    code = generate_c99(paper_cascade(), precision=precision)
    rng = np.random.default_rng(20260101)
    step = np.ones((1500, 1))
    noise = rng.standard_normal((500, 1))
    for label, u in (("step", step), ("random", noise)):
        reference = simulate(code.realization, u)
        result = run_c(code, u, tmp_path / label)
        assert scaled_error(result, reference) < tolerance, label
    # And against python-control's simulation of the cascade of printed factors.
    reference = control.forced_response(paper_cascade(), U=step[:, 0]).outputs
    assert scaled_error(run_c(code, step, tmp_path / "pc")[:, 0], reference) < tolerance


@needs_compiler
@pytest.mark.parametrize(("precision", "tolerance"), [("double", 1e-12), ("float", 1e-5)])
def test_mimo_controller_with_complex_modes_and_reset(tmp_path, precision, tolerance):
    system = random_stable_mimo(np.random.default_rng(3))
    code = generate_c99(system, "mimo_k", precision=precision)
    rng = np.random.default_rng(11)
    u = rng.standard_normal((300, 2))
    x0 = rng.standard_normal(system.nstates)
    reference = simulate(code.realization, u, x0=x0)
    assert scaled_error(run_c(code, u, tmp_path, x0=x0), reference) < tolerance


@needs_compiler
def test_static_gain_controller(tmp_path):
    static = control.ss([], [], [], [[2.0, -0.5]], 0.1)
    code = generate_c99(static, "gain_only", saturation=[(-1.0, 1.0)])
    u = np.random.default_rng(5).standard_normal((50, 2))
    gain = np.array([[2.0], [-0.5]])
    expected = np.clip(u @ gain, -1.0, 1.0)
    # a fused multiply-add (gcc contracts by default on some targets) changes the last bit:
    # a few ulps of the summed magnitudes
    ulps = 4 * np.finfo(float).eps * (np.abs(u) @ np.abs(gain))
    np.testing.assert_array_less(np.abs(run_c(code, u, tmp_path) - expected), ulps + 1e-300)


def pi_controller():
    """Discrete PI, u = 0.5 e + 0.05 Σe (integrator pole at z = 1), Ts = 0.1 s."""
    return control.ss([[1.0]], [[1.0]], [[0.05]], [[0.5]], TS)


@needs_compiler
@pytest.mark.parametrize("anti_windup", [True, False])
def test_saturation_matches_documented_algorithm(tmp_path, anti_windup):
    limits = [(-1.0, 1.0)]
    code = generate_c99(pi_controller(), "pi", saturation=limits, anti_windup=anti_windup)
    u = np.r_[np.ones(200), -np.ones(200), 0.3 * np.random.default_rng(2).standard_normal(200)]
    reference = simulate(code.realization, u[:, None], saturation=limits, anti_windup=anti_windup)
    result = run_c(code, u[:, None], tmp_path)
    assert np.max(np.abs(result)) <= 1.0
    np.testing.assert_allclose(result, reference, rtol=1e-12, atol=1e-12)


@needs_compiler
def test_anti_windup_releases_the_saturation_sooner(tmp_path):
    # 200 steps of e = 1 saturate the PI at +1; after e flips to −1 the wound-up integrator
    # (Σe = 200 → 0.05·200 = 10 without clamping) keeps the output at +1 for ~170 more steps.
    limits = [(-1.0, 1.0)]
    u = np.r_[np.ones(200), -np.ones(300)][:, None]
    release = {}
    for anti_windup in (True, False):
        code = generate_c99(pi_controller(), "pi", saturation=limits, anti_windup=anti_windup)
        y = run_c(code, u, tmp_path / str(anti_windup))[200:, 0]
        release[anti_windup] = int(np.argmax(y < 1.0))
    assert release[True] <= 1
    assert release[False] > 100


@needs_compiler
def test_float_companion_form_diverges_in_c(tmp_path):
    steps = 3000
    reference = exact_step_response(steps)
    u = np.ones((steps, 1))
    modal = generate_c99(paper_cascade(), precision="float")
    companion = generate_c99(companion_form(paper_tf()), precision="float", form="as_given")
    modal_error = scaled_error(run_c(modal, u, tmp_path / "modal")[:, 0], reference)
    companion_error = scaled_error(run_c(companion, u, tmp_path / "companion")[:, 0], reference)
    print(f"float C, 300 s step: modal {modal_error:.2e}, companion {companion_error:.2e}")
    assert modal_error < 1e-5
    assert companion_error > 1.0


def test_generated_header_and_source_are_self_contained():
    code = generate_c99(paper_tf(), saturation=[(-2.0, 2.0)])
    includes = re.findall(r"#include\s+(\S+)", code.header + code.source)
    assert set(includes) <= {"<stddef.h>", "<math.h>", '"mu_controller.h"'}
    for forbidden in ("malloc", "calloc", "free(", "static double x", "printf"):
        assert forbidden not in code.source
    for symbol in ("mu_controller_init", "mu_controller_reset", "mu_controller_step"):
        assert symbol in code.header and symbol in code.source


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"precision": "half"}, "precision"),
        ({"saturation": [(1.0, -1.0)]}, "low > high"),
        ({"saturation": [(-1.0, 1.0), (-1.0, 1.0)]}, "2 .* pairs"),
        ({"saturation": [(-1.0, np.nan)]}, "finite"),
        ({"saturation": [1.0, 2.0]}, "pairs"),
        ({"form": "companion"}, "form"),
        ({"name": "1abc"}, "identifier"),
        ({"name": "float"}, "identifier"),
    ],
)
def test_generator_rejects_bad_options(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        generate_c99(paper_tf(), **kwargs)


def test_generator_rejects_bad_systems():
    with pytest.raises(InvalidInputError, match="discrete"):
        generate_c99(control.tf([1.0], [1.0, 1.0]))
    with pytest.raises(InvalidInputError, match="non-finite"):
        generate_c99(control.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]], 0.1))
    with pytest.raises(InvalidInputError, match="float range"):
        generate_c99(control.ss([[0.5]], [[1.0]], [[1.0]], [[1e39]], 0.1), precision="float")


@needs_compiler
@pytest.mark.parametrize(("precision", "tolerance"), [("double", 1e-12), ("float", 1e-5)])
def test_paper_continuous_controller_through_c2d_to_c(tmp_path, precision, tolerance):
    # Chen et al. (2009) K(s) = −7.9542 (s+5)(s+0.4)(s+0.02247)(s+9.971e−4) /
    # ((s+4.989)(s+0.577)(s+0.3081)(s+0.1)(s+0.02001)), ZOH at Ts = 0.1 s: the flight chain.
    from magrobust.lti.discretize import c2d

    k_s = control.ss(
        control.zpk(
            [-5, -0.4, -0.02247, -9.971e-4], [-4.989, -0.577, -0.3081, -0.1, -0.02001], -7.9542
        ),
        inputs="theta_error",
        outputs="dipole_cmd",
    )
    k_z = c2d(k_s, TS, "zoh")
    code = generate_c99(k_z, "k_chen", precision=precision)
    assert "theta_error" in code.header and "dipole_cmd" in code.header
    u = np.r_[np.ones(800), np.random.default_rng(9).standard_normal(400)][:, None]
    reference = simulate(k_z, u)  # the c2d matrices as given, float64
    assert scaled_error(run_c(code, u, tmp_path), reference) < tolerance


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), pairs=st.integers(0, 3), reals=st.integers(1, 3))
def test_realizations_preserve_the_transfer_function(seed, pairs, reals):
    system = random_stable_mimo(np.random.default_rng(seed), pairs=pairs, reals=reals)
    frequencies = np.exp(1j * np.linspace(1e-3, np.pi, 40))
    reference = system(frequencies)
    for form in ("modal", "balanced"):
        realization = flight_realization(system, form=form)
        assert realization.dt == system.dt
        assert scaled_error(realization(frequencies), reference) < 1e-8, form


@needs_compiler
@pytest.mark.parametrize("precision", ["double", "float"])
def test_mimo_saturation_with_anti_windup_matches_documented_algorithm(tmp_path, precision):
    system = random_stable_mimo(np.random.default_rng(4))
    limits = [(-0.5, 0.8), (-1.0, 0.2), (-0.3, 0.3)]
    code = generate_c99(system, "mimo_sat", precision=precision, saturation=limits)
    u = 2.0 * np.random.default_rng(8).standard_normal((400, 2))
    dtype = np.float64 if precision == "double" else np.float32
    reference = simulate(code.realization, u, dtype=dtype, saturation=limits)
    result = run_c(code, u, tmp_path)
    low, high = np.array(limits, dtype=dtype).astype(float).T  # the limits as the C type holds them
    assert np.all((result >= low) & (result <= high))
    assert np.mean((result == low) | (result == high)) > 0.2  # the limits are really active
    # The same algorithm in the same precision; float's hold decisions can only differ where
    # C_j(x⁺ − x) is within rounding of 0, which this seeded run does not hit.
    # Measured: 2.0e-15 (double), 2.6e-6 (float).
    tolerance = 1e-12 if precision == "double" else 1e-5
    assert scaled_error(result, reference) < tolerance
