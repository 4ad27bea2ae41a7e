"""``connect``: interconnect certain and uncertain systems by signal names.

Conventions follow python-control's ``interconnect``: every signal is addressed as
``"system.label"``; a connection is a list ``[destination_input, source_output, ...]`` whose
sources are summed (a leading ``"-"`` subtracts one); ``inputs`` lists the external inputs
(each a list of the system inputs it drives, or one ``"system.label"``) and ``outputs`` the
returned outputs (``"system.label"`` or ``"-system.label"``).  python-control systems keep
their own ``name`` and labels; an :class:`UncertainSystem` is named by :func:`named`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain.system import UncertainSystem, as_uncertain, combine


@dataclass(frozen=True)
class NamedSystem:
    """A system with a name and input/output labels for :func:`connect`."""

    system: UncertainSystem
    name: str
    inputs: tuple
    outputs: tuple


def _labels(labels, count: int, default: str, what: str) -> tuple:
    if labels is None:
        return tuple(f"{default}[{i}]" for i in range(count))
    labels = (labels,) if isinstance(labels, str) else tuple(labels)
    if len(labels) != count or len(set(labels)) != count:
        raise InvalidInputError(f"{what}: need {count} distinct labels, got {list(labels)}")
    return labels


def named(system, name: str, inputs=None, outputs=None) -> NamedSystem:
    """Give a system (certain or uncertain) a name and signal labels for :func:`connect`."""
    usys = as_uncertain(system)
    return NamedSystem(
        usys,
        name,
        _labels(inputs, usys.ninputs, "u", f"inputs of {name!r}"),
        _labels(outputs, usys.noutputs, "y", f"outputs of {name!r}"),
    )


def _as_named(system) -> NamedSystem:
    if isinstance(system, NamedSystem):
        return system
    if isinstance(system, control.InputOutputSystem):
        return named(system, system.name, system.input_labels, system.output_labels)
    raise InvalidInputError(
        f"connect needs python-control systems or named(...) systems, got {type(system).__name__}"
    )


def _split_sign(signal) -> tuple[float, str]:
    if not isinstance(signal, str):
        raise InvalidInputError(f"a signal must be named 'system.label', got {signal!r}")
    return (-1.0, signal[1:].strip()) if signal.startswith("-") else (1.0, signal.strip())


def connect(systems, connections, inputs, outputs) -> UncertainSystem:
    """Interconnect systems by signal names (python-control ``interconnect`` conventions).

    Parameters
    ----------
    systems : list
        python-control systems (named by their ``name`` and labels) and :func:`named`
        uncertain systems.
    connections : list of list of str
        ``[destination_input, source_output, ...]``; sources are summed, ``"-"`` negates.
    inputs : list
        External inputs in order; each is ``"system.label"`` or a list of them (one external
        signal driving several system inputs).
    outputs : list of str
        Returned outputs in order, ``"system.label"`` or ``"-system.label"``.

    Returns
    -------
    UncertainSystem

    Raises
    ------
    InvalidInputError
        An unknown signal, a system input driven twice or left undriven, duplicate system
        names, or an algebraic loop that is not well posed.
    """
    parts = [_as_named(s) for s in systems]
    names = [p.name for p in parts]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"connect: system names must be distinct, got {names}")
    in_index, out_index = {}, {}
    for p in parts:
        for label in p.inputs:
            in_index[f"{p.name}.{label}"] = len(in_index)
        for label in p.outputs:
            out_index[f"{p.name}.{label}"] = len(out_index)

    def lookup(table, signal, what):
        if signal not in table:
            raise InvalidInputError(f"connect: unknown {what} signal {signal!r}")
        return table[signal]

    n_u, n_y = len(in_index), len(out_index)
    K = np.zeros((n_u, n_y))
    L = np.zeros((n_u, len(inputs)))
    driven: dict = {}
    for entry in connections:
        if isinstance(entry, str) or len(entry) < 2:
            raise InvalidInputError(
                f"connect: a connection is [destination_input, source_output, ...], got {entry!r}"
            )
        sign, destination = _split_sign(entry[0])
        if sign < 0:
            raise InvalidInputError(f"connect: a destination cannot be negated: {entry[0]!r}")
        row = lookup(in_index, destination, "input")
        if row in driven:
            raise InvalidInputError(f"connect: input {destination!r} is driven twice")
        driven[row] = destination
        for source in entry[1:]:
            sign, signal = _split_sign(source)
            K[row, lookup(out_index, signal, "output")] += sign
    for column, external in enumerate(inputs):
        for signal in [external] if isinstance(external, str) else list(external):
            sign, destination = _split_sign(signal)
            row = lookup(in_index, destination, "input")
            if row in driven:
                raise InvalidInputError(f"connect: input {destination!r} is driven twice")
            driven[row] = destination
            L[row, column] = sign
    undriven = [s for s, i in in_index.items() if i not in driven]
    if undriven:
        raise InvalidInputError(f"connect: input(s) {undriven} are not connected to anything")
    P = np.zeros((len(outputs), n_y))
    for row, signal in enumerate(outputs):
        sign, name = _split_sign(signal)
        P[row, lookup(out_index, name, "output")] = sign
    return combine([p.system for p in parts], K, L, P, np.zeros((len(outputs), len(inputs))))
