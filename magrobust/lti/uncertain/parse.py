"""Transfer-function text naming uncertain parameters, such as
``"k/(m1*m2*s^4 + k*(m1 + m2)*s^2)"``.

The text is read by the safe parser of :mod:`magrobust.lti.tfstring` (never evaluated): this
module only extends it, through a subclass, so that identifiers naming declared parameters
become tokens whose value is the parameter, and so that polynomial coefficients may be
uncertain.  The rational function ``num(s)/den(s)`` is then realized proper: with ``p = 1/s``
and n the degree of den, ``num(s)/den(s) = N(p)/D(p)`` with ``N = Σ β_k p^k`` and
``D = Σ α_k p^k``.  It is realized in observer form with n integrators (a minimal order)::

    y = α_0⁻¹ (β_0 u + p (β_1 u − α_1 y + p (β_2 u − α_2 y + ...)))

by Horner's scheme in p on the row ``[β_k, −α_k]`` acting on ``[u; y]``, the loop through y
closed statically; so each coefficient (and with it each parameter in it) enters once, and
the nominal leading denominator coefficient α_0 must be nonzero.  (``N · D⁻¹`` would need 2n
states, n of them hidden at s = 0, which synthesis cannot accept.)
"""

from __future__ import annotations

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti import tfstring
from magrobust.lti.uncertain.system import UncertainSystem, as_uncertain, combine, inverse

_INTEGRATOR = control.tf([1.0], [1.0, 0.0])


def _is_zero(c) -> bool:
    return not isinstance(c, UncertainSystem) and c == 0


def _poly(values) -> np.ndarray:
    out = np.empty(len(values), dtype=object)
    out[:] = list(values)
    return out


def _trim(poly: np.ndarray) -> np.ndarray:
    keep = len(poly)
    while keep > 1 and _is_zero(poly[keep - 1]):
        keep -= 1
    return poly[:keep]


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if _is_zero(x):
            continue
        for j, y in enumerate(b):
            if not _is_zero(y):
                out[i + j] = x * y if _is_zero(out[i + j]) else out[i + j] + x * y
    return _trim(_poly(out))


def _add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = [0.0] * max(len(a), len(b))
    for poly in (a, b):
        for i, x in enumerate(poly):
            if not _is_zero(x):
                out[i] = x if _is_zero(out[i]) else out[i] + x
    return _trim(_poly(out))


class _UncertainParser(tfstring._Parser):
    """The tfstring parser with declared parameter names as atoms and object coefficients."""

    def __init__(self, text: str, variable: str, parameters: dict):
        self.parameters = parameters
        super().__init__(text, variable)

    def _tokenize(self):
        # Find the parameter names with the parent's own regexes, blank them out, let the
        # parent tokenize the rest, and put the names back in as "par" tokens.
        text, found, i = self.text, [], 0
        masked = list(text)
        while i < len(text):
            if text.startswith("**", i) or text[i] in tfstring._WHITESPACE + "+-*/^()":
                i += 2 if text.startswith("**", i) else 1
                continue
            number = tfstring._NUMBER.match(text, i)
            if number:
                i = number.end()
                continue
            name = tfstring._NAME.match(text, i)
            if name and name.group() in self.parameters and name.group() != self.variable:
                found.append(tfstring._Token("par", name.group(), i + 1))
                masked[i : name.end()] = " " * (name.end() - i)
                i = name.end()
                continue
            i = name.end() if name else i + 1
        self.text = "".join(masked)
        try:
            tokens = super()._tokenize()
        finally:
            self.text = text
        return sorted(tokens + found, key=lambda t: t.position)

    def atom(self):
        token = self.current
        if token.kind == "par":
            self.advance()
            return tfstring._Ratio(_poly([self.parameters[token.text]]), _poly([1.0]))
        ratio = super().atom()
        return tfstring._Ratio(_poly(ratio.num), _poly(ratio.den))

    def add(self, a, b, sign, position):
        b_num = b.num if sign > 0 else _poly([-x for x in b.num])
        return tfstring._Ratio(_add(_mul(a.num, b.den), _mul(b_num, a.den)), _mul(a.den, b.den))

    def multiply(self, a, b, position):
        if len(a.num) + len(b.num) - 2 > tfstring.MAX_DEGREE or (
            len(a.den) + len(b.den) - 2 > tfstring.MAX_DEGREE
        ):
            raise self.fail(f"a polynomial degree exceeds {tfstring.MAX_DEGREE}", position)
        return tfstring._Ratio(_mul(a.num, b.num), _mul(a.den, b.den))

    def divide(self, a, b, position):
        if all(_is_zero(x) for x in b.num):
            raise self.fail("division by a zero polynomial", position)
        return self.multiply(a, tfstring._Ratio(b.den, b.num), position)

    def raise_to(self, base, exponent, position):
        if exponent < 0:
            base, exponent = tfstring._Ratio(base.den, base.num), -exponent
        result = tfstring._Ratio(_poly([1.0]), _poly([1.0]))
        for _ in range(exponent):
            result = self.multiply(result, base, position)
        return result


def _horner_in_inverse_s(coefficients: np.ndarray, degree: int) -> UncertainSystem:
    """``Σ c_i p^(degree - i)`` with ``p = 1/s`` (c ascending in s), by Horner: each c_i once."""
    padded = list(coefficients) + [0.0] * (degree + 1 - len(coefficients))
    acc = as_uncertain(padded[0])
    for c in padded[1:]:
        acc = _INTEGRATOR * acc
        if not _is_zero(c):
            acc = acc + c
    return acc


def _row(a, b) -> UncertainSystem:
    """The 1×2 static row ``[a, b]`` of two (possibly uncertain) scalars."""
    return combine(
        [as_uncertain(a), as_uncertain(b)],
        np.zeros((2, 2)),
        np.eye(2),
        np.ones((1, 2)),
        np.zeros((1, 2)),
    )


def _observer_form(num: np.ndarray, den: np.ndarray, degree: int) -> UncertainSystem:
    """``num(s)/den(s)`` (coefficients ascending in s) with ``degree`` states (module doc)."""
    beta = list(num) + [0.0] * (degree + 1 - len(num))  # beta[i]: coefficient of s^i
    alpha = list(den)
    acc = None
    for k in range(degree, 0, -1):  # p^k carries the coefficients of s^(degree - k)
        i = degree - k
        term = _row(beta[i], -alpha[i] if not _is_zero(alpha[i]) else 0.0)
        acc = term if acc is None else term + _INTEGRATOR * acc
    head = _row(beta[degree], 0.0)
    chain = head if acc is None else head + _INTEGRATOR * acc
    scaled = inverse(as_uncertain(alpha[degree])) * chain
    # close y (the chain's second input) onto the output: y = Q_u u + Q_y y, Q_y strictly proper
    return combine(
        [scaled], np.array([[0.0], [1.0]]), np.array([[1.0], [0.0]]), np.eye(1), np.zeros((1, 1))
    )


def parse_utf(text: str, parameters: dict) -> UncertainSystem:
    """Parse a rational function of s whose coefficients name uncertain parameters.

    Parameters
    ----------
    text : str
        For example ``"k/(m1*m2*s^4 + k*(m1 + m2)*s^2)"``; the grammar of
        :func:`magrobust.parse_tf` with parameter names as additional atoms (write ``*``
        between factors, ``2*k`` rather than ``2k``).
    parameters : dict of str to UncertainSystem or float
        The declared names, e.g. ``{"k": ureal("k", 1, percent=10), ...}``; a name not
        listed here is an error, as in parse_tf.

    Returns
    -------
    UncertainSystem
        A proper SISO uncertain system.

    Raises
    ------
    InvalidInputError
        Unreadable text, an unknown name, an improper function, or a leading denominator
        coefficient that is zero at the nominal parameters.
    """
    if not isinstance(text, str):
        raise InvalidInputError(f"a transfer function must be text, not {type(text).__name__}")
    if len(text) > tfstring.MAX_TEXT_LENGTH:
        raise InvalidInputError(
            f"transfer-function text is longer than {tfstring.MAX_TEXT_LENGTH} characters"
        )
    for name, value in parameters.items():
        if isinstance(value, UncertainSystem) and (value.ninputs, value.noutputs) != (1, 1):
            raise InvalidInputError(f"parameter {name!r} must be a scalar, not a system")
    ratio = _UncertainParser(text, "s", dict(parameters)).parse()
    num, den = _trim(ratio.num), _trim(ratio.den)
    degree = len(den) - 1
    if len(num) - 1 > degree:
        raise InvalidInputError(
            f"transfer function {text!r} is improper (numerator degree {len(num) - 1} > "
            f"denominator degree {degree}); a state-space model needs a proper one"
        )
    try:
        return _observer_form(num, den, degree)
    except InvalidInputError:
        raise InvalidInputError(
            f"transfer function {text!r}: the leading denominator coefficient is zero at the "
            "nominal parameters, so the model is not proper there"
        ) from None
