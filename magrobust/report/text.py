"""Numbers, roots and transfer functions as report text (plain strings, escaped later)."""

from __future__ import annotations

import control
import numpy as np

from magrobust.pipeline.display import fmt  # one formatter for the CLI, report and gate

__all__ = ["fmt", "order_of", "roots_text", "transfer_text"]


def roots_text(values) -> str:
    """Roots sorted by real part, 4 significant digits, comma separated (``none`` if empty)."""
    values = np.sort_complex(np.atleast_1d(np.asarray(values, dtype=complex)))
    return ", ".join(fmt(v, 4) for v in values) if values.size else "none"


def _polynomial(coefficients, variable: str) -> str:
    coefficients = np.trim_zeros(np.asarray(coefficients, dtype=float), "f")
    degree = len(coefficients) - 1
    terms = []
    for power, c in zip(range(degree, -1, -1), coefficients, strict=True):
        if c == 0:
            continue
        magnitude = abs(c)
        body = "" if (magnitude == 1 and power > 0) else f"{magnitude:.5g}"
        if power > 0:
            body += (" " if body else "") + variable + (f"^{power}" if power > 1 else "")
        terms.append(("−" if c < 0 else "+", body))
    if not terms:
        return "0"
    text = ("−" if terms[0][0] == "−" else "") + terms[0][1]
    return text + "".join(f" {sign} {body}" for sign, body in terms[1:])


def transfer_text(sys) -> str:
    """``num / den`` of a SISO system (s or z), or its dimensions for a MIMO one."""
    if sys.ninputs != 1 or sys.noutputs != 1:
        states = getattr(sys, "nstates", None)
        return f"{sys.noutputs}×{sys.ninputs} system" + (f", {states} states" if states else "")
    tf = control.tf(sys)
    variable = "z" if tf.isdtime(strict=True) else "s"
    num = _polynomial(tf.num[0][0], variable)
    den = _polynomial(tf.den[0][0], variable)
    if den == "1":
        return num
    wrap = lambda text: f"({text})" if " " in text.lstrip("−") else text  # noqa: E731
    return f"{wrap(num)} / {wrap(den)}"


def order_of(sys) -> int:
    """Number of states of a state-space system, else number of poles (transfer function)."""
    return getattr(sys, "nstates", None) or len(np.atleast_1d(control.poles(sys)))
