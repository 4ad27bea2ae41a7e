"""How a number, a missing number and a verdict are written: one place for CLI, report, JSON.

The terminal summary (``magrobust design``), the report and the gate's messages in
``summary.json`` all format through :func:`fmt`, so the three show the same digits; a value
that is missing is written ``n/a (reason)`` (:func:`not_available`), and one that does not
apply to the method ``not applicable (reason)`` (:func:`not_applicable`), never a bare dash.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "DIGITS",
    "fmt",
    "gate_passed",
    "headline_rows",
    "margin_text",
    "not_applicable",
    "not_available",
    "synthesis_rows",
]

DIGITS = 5
"""Significant digits of every number in the CLI summary, the report and the gate messages."""

_CLASSICAL = ("pd", "quasi_pd", "pid")


def not_available(reason: str = "") -> str:
    """The text of a value that should exist but was not computed: ``n/a (reason)``."""
    return f"n/a ({reason})" if reason else "n/a"


def not_applicable(reason: str) -> str:
    """The text of a value the method does not have: ``not applicable (reason)``."""
    return f"not applicable ({reason})"


def fmt(value, digits: int = DIGITS) -> str:
    """A number as text: ``digits`` significant digits, ``n/a`` for None, complex as a±bj."""
    if value is None:
        return not_available()
    if isinstance(value, bool | str):
        return str(value)
    if isinstance(value, complex | np.complexfloating):
        if abs(value.imag) < 1e-12 * max(1.0, abs(value.real)):
            return fmt(value.real, digits)
        sign = "+" if value.imag >= 0 else "−"
        return f"{fmt(value.real, digits)} {sign} {fmt(abs(value.imag), digits)}j"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        return f"{value:.{digits}g}"
    if isinstance(value, list | tuple | np.ndarray):
        return "(" + ", ".join(fmt(v, digits) for v in value) + ")"
    if isinstance(value, dict):
        return "; ".join(f"{key} = {fmt(item, digits)}" for key, item in value.items())
    return str(value)


def margin_text(value, crossover: bool | None, unit: str = "") -> str:
    """A classical margin: its value, or ``∞ (no crossover)`` when the loop never crosses.

    ``crossover`` is the summary's ``gain_crossover`` (for the phase margin) or
    ``phase_crossover`` (for the gain margin) flag.
    """
    if crossover is False:
        return "∞ (no crossover)"
    if value is None:
        return not_available("not computed")
    return f"{fmt(value)}{unit}"


def synthesis_rows(summary: dict) -> list[tuple[str, str]]:
    """γ (unscaled H∞ norm) and the certified μ bound with their meaning, as (label, text)."""
    synthesis = summary.get("synthesis") or {}
    method = synthesis.get("method")
    if method in _CLASSICAL:
        na = not_applicable(f"{method}: no generalized plant")
        return [
            ("γ (H∞ norm of the unscaled closed loop)", na),
            ("μ peak (certified upper bound)", na),
        ]
    gamma = synthesis.get("gamma")
    mu = synthesis.get("mu_peak")
    lower = synthesis.get("mu_lower_peak")
    gamma_text = fmt(gamma) if gamma is not None else not_available("not computed")
    if mu is None:
        mu_text = not_applicable("no uncertainty block structure")
    else:
        mu_text = fmt(mu)
        if lower is not None:
            mu_text += f" (lower bound {fmt(lower)})"
        certificate = synthesis.get("mu_peak_certificate")
        if certificate:
            mu_text += f"; certificate: {certificate}"
    return [
        ("γ (H∞ norm of the unscaled closed loop)", gamma_text),
        ("μ peak (certified upper bound)", mu_text),
    ]


def gate_passed(summary: dict) -> bool:
    """The gate's verdict as the report and CLI print it: passed only when the gate says so
    *and* no simulation failed its criterion (a summary that claims otherwise is not
    believed)."""
    gate = summary.get("gate") or {}
    simulations = summary.get("simulations") or []
    failed = any((s.get("verdict") or {}).get("met") is False for s in simulations)
    return bool(gate.get("passed", True)) and not failed


def headline_rows(summary: dict) -> list[tuple[str, str]]:
    """The first lines of the report and of the CLI summary: each simulation's verdict in
    words with its terminal errors, then the gate (from the summary document only)."""
    rows = []
    for simulation in summary.get("simulations") or []:
        verdict = simulation.get("verdict")
        label = f"simulation {simulation.get('scenario')}"
        if simulation.get("seed") is not None:
            label += f", seed {simulation['seed']}"
        rows.append((label, verdict["text"] if verdict else not_available("not judged")))
    gate = summary.get("gate") or {}
    if "passed" in gate:
        text = "PASSED" if gate_passed(summary) else "FAILED"
        reasons = list(gate.get("reasons") or ())
        if gate["passed"] and text == "FAILED":
            reasons.append("a simulation did not meet its criterion")
        if reasons:
            text += ": " + "; ".join(reasons)
        rows.append(("gate", text))
    return rows
