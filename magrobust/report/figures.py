"""Report figures: one function per figure, each taking result objects and returning a Figure.

The functions only draw what the result objects hold; evaluating the frequency response of a
stored system (a weight, K(s), K(z)) on a plotting grid is the only computation done here.
Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot state, no GUI
backend), so they are safe to make from any thread and never open a window.

:func:`to_svg` turns a figure into an inline ``<svg>`` string for the HTML report (with a
per-figure id salt, so several figures can live in one page without clashing ids), and
:func:`save_png` writes one to a PNG file (e.g. for the README).
"""

from __future__ import annotations

import io
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib import ticker
from matplotlib.figure import Figure

from magrobust.errors import InvalidInputError

__all__ = [
    "closed_loop_figure",
    "controller_bode_figure",
    "dscale_figure",
    "mu_bounds_figure",
    "pole_zero_figure",
    "save_png",
    "simulation_figure",
    "to_svg",
    "weights_figure",
]

_WIDTH_IN = 7.0
_MAX_POINTS = 2000  # per plotted time series; min/max decimation keeps the peaks
_RC = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "svg.fonttype": "none",  # text stays text: smaller files, searchable
    "path.simplify": True,
}


def _figure(
    nrows: int = 1, ncols: int = 1, height_in: float = 3.4, *, top_in: float = 0.3, **kwargs
):
    """A figure with fixed margins in inches (constrained layout costs a third of the time)."""
    left, right, top, bottom, gap_x, gap_y = 0.8, 0.15, top_in, 0.5, 0.8, 0.3
    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(_WIDTH_IN, height_in))
        axes = fig.subplots(nrows, ncols, squeeze=False, **kwargs)
    panel_w = (_WIDTH_IN - left - right - gap_x * (ncols - 1)) / ncols
    panel_h = (height_in - top - bottom - gap_y * (nrows - 1)) / nrows
    fig.subplots_adjust(
        left=left / _WIDTH_IN,
        right=1 - right / _WIDTH_IN,
        top=1 - top / height_in,
        bottom=bottom / height_in,
        wspace=gap_x / panel_w,
        hspace=gap_y / panel_h,
    )
    return fig, axes


_ID_OR_REFERENCE = re.compile(r'(\bid="|href="#|url\(#)([^")]+)')


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _power_of_ten_label(value, _position=None) -> str:
    """``10⁻⁴`` in plain Unicode (mathtext parsing costs a third of a figure's time)."""
    if value <= 0:
        return ""
    exponent = math.log10(value)
    if abs(exponent - round(exponent)) > 1e-9:
        return ""
    return "10" + str(round(exponent)).translate(_SUPERSCRIPT)


def _finish(fig: Figure) -> None:
    """Log axes: Unicode decade labels, unlabelled minor ticks at 2 and 5 of each decade."""
    for ax in fig.axes:
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            low, high = sorted(axis.get_view_interval())
            # Under two decades too few powers of ten show: keep matplotlib's own labels.
            if scale == "log" and low > 0 and high / low >= 100.0:
                axis.set_major_formatter(ticker.FuncFormatter(_power_of_ten_label))
                axis.set_minor_locator(ticker.LogLocator(subs=(2.0, 5.0), numticks=40))
                axis.set_minor_formatter(ticker.NullFormatter())


def to_svg(fig: Figure, *, salt: str = "fig") -> str:
    """The figure as an inline ``<svg>`` element (no XML prolog), text kept as text.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    salt : str
        Prefix of every element id in the SVG (and salt of matplotlib's clip-path and marker
        hashes); give each figure of a page its own so the ids do not collide.  The same
        figure and salt give the same bytes.
    """
    buffer = io.StringIO()
    _finish(fig)
    with matplotlib.rc_context({**_RC, "svg.hashsalt": salt}):
        fig.savefig(buffer, format="svg", metadata={"Date": None})
    svg = buffer.getvalue()
    svg = svg[svg.index("<svg") :]
    # matplotlib names its groups figure_1, axes_1, ... in every figure: prefix every id and
    # every reference to one, so ids stay unique in a page that holds many figures.
    prefix = re.sub(r"[^A-Za-z0-9_-]", "_", salt)
    return _ID_OR_REFERENCE.sub(lambda m: f"{m.group(1)}{prefix}-{m.group(2)}", svg)


def save_png(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Write the figure to a PNG file (``dpi`` pixels per inch) and return its path."""
    path = Path(path)
    _finish(fig)
    with matplotlib.rc_context(_RC):
        fig.savefig(path, format="png", dpi=dpi, metadata={"Software": None})
    return path


def _siso_magnitude(sys, omega_rad_s: np.ndarray) -> np.ndarray:
    """Largest singular value of sys on the grid (|·| for SISO); z = e^{jωTs} for discrete."""
    points = 1j * omega_rad_s if not sys.isdtime(strict=True) else np.exp(1j * omega_rad_s * sys.dt)
    values = np.asarray(sys(points)).reshape(sys.noutputs, sys.ninputs, len(points))
    return np.linalg.norm(values.transpose(2, 0, 1), ord=2, axis=(1, 2))


def _decibels(magnitude: np.ndarray) -> np.ndarray:
    """20 log10 |·|; an exact zero (a zero controller or weight) is −inf, drawn as a gap."""
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(magnitude)


def _decade_grid(systems: Sequence, points: int = 400, top: float | None = None) -> np.ndarray:
    """Log grid two decades around the poles and zeros of the systems."""
    roots = []
    for sys in systems:
        roots.extend(np.atleast_1d(sys.poles()))
        roots.extend(np.atleast_1d(sys.zeros()))
    magnitudes = np.abs(np.asarray(roots, dtype=complex))
    magnitudes = magnitudes[np.isfinite(magnitudes) & (magnitudes > 1e-9)]
    low, high = (1e-3, 1e2) if magnitudes.size == 0 else (magnitudes.min(), magnitudes.max())
    # Two decades beyond the roots, at most nine decades in all: a root that is zero up to
    # rounding (an integrator cancelled numerically) must not stretch the axis to 1e-9 rad/s.
    low, high = max(low / 100.0, high * 100.0 / 1e9), high * 100.0
    if top is not None:
        high = min(high, top)
        low = min(low, high / 1e3)
    return np.logspace(math.log10(low), math.log10(high), points)


def weights_figure(weights: Mapping[str, object]) -> Figure:
    """Bode magnitude of each weight (σ̄ for MIMO weights), in dB.

    Parameters
    ----------
    weights : mapping of str to control.StateSpace or TransferFunction
        The design's weights by name (e.g. ``{"W1": ..., "W2": ...}``).
    """
    if not weights:
        raise InvalidInputError("weights_figure needs at least one weight")
    omega = _decade_grid(list(weights.values()))
    fig, axes = _figure()
    ax = axes[0, 0]
    for name, weight in weights.items():
        ax.semilogx(omega, _decibels(_siso_magnitude(weight, omega)), label=str(name))
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("magnitude (dB)")
    ax.set_title("Weights")
    ax.legend(ncols=min(3, len(weights)), fontsize=8)
    return fig


def mu_bounds_figure(result) -> Figure:
    """μ upper and lower bounds of a :class:`~magrobust.MusynResult` against frequency.

    The certified peak (``mu_peak``, the H∞ norm of the D-scaled loop, which bounds μ over
    all frequencies) is drawn as a horizontal line and the grid peak is marked.
    """
    omega = np.asarray(result.omega_rad_s)
    fig, axes = _figure()
    ax = axes[0, 0]
    ax.semilogx(omega, result.mu_upper, label="μ upper bound (grid)")
    ax.semilogx(omega, result.mu_lower, "--", label="μ lower bound (grid)")
    ax.axhline(result.mu_peak, color="k", lw=0.8, label=f"certified peak {result.mu_peak:.4g}")
    ax.plot(
        [result.peak_frequency_rad_s],
        [result.mu_upper_grid_peak],
        "v",
        color="C3",
        label=f"grid peak at {result.peak_frequency_rad_s:.3g} rad/s",
    )
    ax.axhline(1.0, color="C3", lw=0.6, ls=":", label="μ = 1 (robust performance)")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("μ")
    ax.set_title("Structured singular value of the closed loop")
    ax.legend(fontsize=8)
    return fig


def dscale_figure(result) -> Figure:
    """The certifying fitted scalings ``D_i(s)`` against the computed ones.

    Each fit is drawn with the data it was fitted to (``MagnitudeFit.magnitude``) and with
    the optimal scalings of the final closed loop (``d_data``), which can differ where μ is
    far below its peak (there the fit's weight is small).

    Parameters
    ----------
    result : MusynResult
        Uses ``omega_rad_s``, ``d_data`` (one column per block, the last fixed to 1) and
        ``d_scalings`` (the fits, one per block except the last).
    """
    omega = np.asarray(result.omega_rad_s)
    fits = tuple(result.d_scalings)
    if not fits:
        raise InvalidInputError("the μ-synthesis result has no fitted D scalings to plot")
    fig, axes = _figure()
    ax = axes[0, 0]
    for index, fit in enumerate(fits):
        color = f"C{index % 10}"
        ax.loglog(
            fit.omega_rad_s,
            fit.magnitude,
            ".",
            ms=4,
            color=color,
            label=f"d{index + 1}(ω) the fit was made to",
        )
        ax.loglog(
            omega,
            np.abs(result.d_data[:, index]),
            "+",
            ms=4,
            mew=0.6,
            color="0.45",
            label=f"d{index + 1}(ω) of the final loop",
        )
        ax.loglog(
            omega,
            _siso_magnitude(fit.system, omega),
            "-",
            color=color,
            label=f"|D{index + 1}(jω)| fit, order {fit.order}",
        )
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("scaling magnitude")
    ax.set_title("D scalings: computed and fitted")
    ax.legend(fontsize=8)
    return fig


def pole_zero_figure(K, K_discrete=None) -> Figure:
    """Pole-zero map of K(s) (s-plane) and, when given, of K(z) (z-plane with unit circle)."""
    panels = [("K(s)", K)] + ([] if K_discrete is None else [("K(z)", K_discrete)])
    fig, axes = _figure(1, len(panels), height_in=3.2)
    for ax, (label, sys) in zip(axes[0], panels, strict=True):
        poles, zeros = np.atleast_1d(sys.poles()), np.atleast_1d(sys.zeros())
        if sys.isdtime(strict=True):
            theta = np.linspace(0, 2 * np.pi, 361)
            ax.plot(np.cos(theta), np.sin(theta), color="0.6", lw=0.7)
            ax.set_aspect("equal", adjustable="datalim")
        ax.plot(poles.real, poles.imag, "x", color="C3", ms=7, label="poles")
        ax.plot(zeros.real, zeros.imag, "o", mfc="none", color="C0", ms=7, label="zeros")
        ax.axhline(0, color="0.5", lw=0.5)
        ax.axvline(0, color="0.5", lw=0.5)
        ax.set_xlabel("real part (rad/s)" if not sys.isdtime(strict=True) else "real part")
        ax.set_ylabel("imaginary part")
        ax.set_title(f"Poles and zeros of {label}")
        ax.legend(fontsize=8)
    return fig


def controller_bode_figure(K, K_discrete=None, discretization=None) -> Figure:
    """Bode magnitude and phase of K(s) and K(z), with the discretization error below.

    Parameters
    ----------
    K : control.StateSpace
        The continuous controller.
    K_discrete : control.StateSpace, optional
        Its discretization; drawn up to the Nyquist frequency π/Ts.
    discretization : DiscretizationReport, optional
        Its stored relative error ``relative_error`` on ``omega_rad_s`` is drawn as a third
        panel, with the maximum marked.
    """
    siso = K.ninputs == 1 and K.noutputs == 1
    nrows = (2 if siso else 1) + (discretization is not None)
    fig, axes = _figure(nrows, 1, height_in=2.0 + 1.6 * nrows, sharex=True)
    axes = axes[:, 0]
    omega = _decade_grid([K])
    curves = [("K(s)", K, omega)]
    if K_discrete is not None:
        nyquist = math.pi / K_discrete.dt
        curves.append(("K(z)", K_discrete, omega[omega < nyquist]))
    for label, sys, grid in curves:
        axes[0].semilogx(grid, _decibels(_siso_magnitude(sys, grid)), label=label)
        if siso:
            points = 1j * grid if not sys.isdtime(strict=True) else np.exp(1j * grid * sys.dt)
            response = np.asarray(sys(points)).ravel()
            axes[1].semilogx(grid, np.degrees(np.unwrap(np.angle(response))), label=label)
    if K_discrete is not None:
        for ax in axes[: 2 if siso else 1]:
            ax.axvline(math.pi / K_discrete.dt, color="0.5", lw=0.7, ls=":")
    axes[0].set_ylabel("magnitude (dB)" if siso else "σ̄ (dB)")
    axes[0].set_title("Controller frequency response")
    axes[0].legend(fontsize=8)
    if siso:
        axes[1].set_ylabel("phase (deg)")
    if discretization is not None:
        ax = axes[-1]
        ax.loglog(discretization.omega_rad_s, discretization.relative_error, color="C2")
        ax.plot(
            [discretization.max_error_frequency_rad_s],
            [discretization.max_relative_error],
            "v",
            color="C3",
            label=f"max {discretization.max_relative_error:.3g}",
        )
        ax.set_ylabel("relative error")
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("frequency (rad/s)")
    return fig


def closed_loop_figure(loops: Mapping[str, object], bounds: Mapping[str, tuple[str, object]]):
    """σ̄ of closed-loop transfer functions (S, T, KS, ...) against the inverse of their weights.

    Parameters
    ----------
    loops : mapping of str to LTI system
        The closed-loop functions by name, e.g. ``{"S": S, "T": T, "KS": KS}``.
    bounds : mapping of str to (str, LTI system)
        For some of the names in ``loops``, the weight that bounds it, as ``(label, W)``;
        ``1/|W(jω)|`` is drawn dashed in the same colour.
    """
    if not loops:
        raise InvalidInputError("closed_loop_figure needs at least one closed-loop function")
    omega = _decade_grid(list(loops.values()) + [w for _, w in bounds.values()])
    fig, axes = _figure()
    ax = axes[0, 0]
    for index, (name, sys) in enumerate(loops.items()):
        color = f"C{index % 10}"
        ax.semilogx(omega, _decibels(_siso_magnitude(sys, omega)), color=color, label=name)
        if name in bounds:
            label, weight = bounds[name]
            with np.errstate(divide="ignore"):
                inverse_db = -_decibels(_siso_magnitude(weight, omega))
            ax.semilogx(omega, inverse_db, "--", color=color, label=f"1/|{label}|")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("σ̄ (dB)")
    ax.set_title("Closed loop against the inverse weights")
    ax.legend(fontsize=8, ncols=2)
    return fig


def weighted_channels_figure(channels) -> Figure:
    """Magnitude (dB) of each weighted closed-loop channel that μ bounds, with the 0 dB line.

    Parameters
    ----------
    channels : sequence of (str, LTI system)
        ``("z ← w", SISO system)`` pairs (:func:`magrobust.report.selection.weighted_channels`).
    """
    if not channels:
        raise InvalidInputError("weighted_channels_figure needs at least one channel")
    omega = _decade_grid([sys for _, sys in channels])
    fig, axes = _figure()
    ax = axes[0, 0]
    top = 0.0
    for index, (label, sys) in enumerate(channels):
        with np.errstate(divide="ignore"):
            magnitude_db = 20 * np.log10(_siso_magnitude(sys, omega))
        top = max(top, float(np.max(magnitude_db[np.isfinite(magnitude_db)], initial=top)))
        ax.semilogx(omega, magnitude_db, color=f"C{index % 10}", label=label)
    ax.axhline(0.0, color="k", lw=0.8, ls="--", label="0 dB: the bound μ < 1 implies")
    ax.set_ylim(top - 80.0, top + 10.0)  # the 80 dB below the peak, where the bound matters
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("|z/w| (dB)")
    ax.set_title("Weighted closed-loop channels bounded by μ")
    ax.legend(fontsize=8, ncols=2)
    return fig


def _decimate(t: np.ndarray, y: np.ndarray, max_points: int = _MAX_POINTS):
    """Keep each bucket's first, minimum and maximum sample so peaks survive the thinning."""
    n = len(t)
    if n <= max_points:
        return t, y
    buckets = max_points // 3
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = set()
    for start, stop in itertools.pairwise(edges):
        if stop <= start:
            continue
        segment = y[start:stop]
        keep.update((start, start + int(np.argmin(segment)), start + int(np.argmax(segment))))
    keep.add(n - 1)
    index = np.fromiter(sorted(keep), dtype=int)
    return t[index], y[index]


_SIM_PANELS = (
    ("euler_BO_deg", "attitude angle (deg)", 1.0, ("roll φ", "pitch θ", "yaw ψ")),
    ("omega_BO_B_rad_s", "body rate w.r.t. O (deg/s)", 180.0 / math.pi, ("x", "y", "z")),
    ("dipole_B_A_m2", "dipole moment (A·m²)", 1.0, ("x", "y", "z")),
    ("B_B_T", "magnetic field, body (μT)", 1e6, ("x", "y", "z")),
)


def simulation_figure(simulation, *, box_deg: float | None = None) -> Figure:
    """Time histories of one nonlinear run, as in Chen, Jing & Li (2009) Figs 2-4.

    Four panels over time: attitude angles of B w.r.t. O (``euler_BO_deg``), body rates
    (``omega_BO_B_rad_s``, drawn in deg/s), commanded dipole (``dipole_B_A_m2``) and the body
    field (``B_B_T``, in μT).  Long runs are thinned for drawing (min/max per bucket); the
    recovery time, if any, is marked (dashed), and so are the flight software's phase
    changes (``events``: spin-up, detumbling, ...; dotted, named on the top panel).  Every
    marker is labelled: the recovery line in the top panel's legend and by name, and the
    ±``box_deg`` attitude box (shaded, when given) in the legend.
    """
    t = np.asarray(simulation.t_s, dtype=float)
    events = tuple(getattr(simulation, "events", ()) or ())
    fig, axes = _figure(len(_SIM_PANELS), 1, height_in=8.4, top_in=0.75, sharex=True)
    recovery = getattr(simulation, "recovery_time_s", None)
    for row, (ax, (key, ylabel, scale, labels)) in enumerate(
        zip(axes[:, 0], _SIM_PANELS, strict=True)
    ):
        data = np.asarray(getattr(simulation, key), dtype=float) * scale
        for column, label in enumerate(labels):
            t_kept, y_kept = _decimate(t, data[:, column])
            if key == "euler_BO_deg":  # no vertical strokes where an angle wraps at ±180°
                wraps = np.flatnonzero(np.abs(np.diff(y_kept)) > 180.0) + 1
                t_kept = np.insert(t_kept, wraps, np.nan)
                y_kept = np.insert(y_kept, wraps, np.nan)
            ax.plot(t_kept, y_kept, lw=0.8, label=label)
        ax.set_ylabel(ylabel)
        if key == "euler_BO_deg" and box_deg is not None:
            ax.axhspan(-box_deg, box_deg, color="C2", alpha=0.12, lw=0, label=f"±{box_deg:g}° box")
        if recovery is not None:
            label = f"recovered at {recovery:.5g} s" if row == 0 else None
            ax.axvline(recovery, color="k", lw=0.7, ls="--", label=label)
        for time_s, _phase in events:
            ax.axvline(time_s, color="0.5", lw=0.6, ls=":")
        if row == 0:  # above the panel, clear of the markers and their names
            ax.legend(fontsize=7, ncols=6, loc="lower center", bbox_to_anchor=(0.5, 1.0))
        else:
            ax.legend(fontsize=7, ncols=3, loc="upper right")
    marks = list(events)
    if recovery is not None:
        marks.append((recovery, "recovered"))
    for time_s, phase in marks:  # phase changes and the recovery, named on top
        axes[0, 0].annotate(
            str(phase),
            (time_s, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -2),
            textcoords="offset points",
            va="top",
            fontsize=7,
            color="0.3",
            rotation=90,
            bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0},
        )
    title = (
        f"{getattr(simulation, 'controller_name', '')} — {getattr(simulation, 'scenario_name', '')}"
    )
    fig.suptitle(title.strip(" —") or "Nonlinear simulation", y=1 - 0.05 / 8.4, va="top")
    axes[-1, 0].set_xlabel("time (s)")
    return fig
