"""The signal graph of a general interconnection: sources, readers, sizes, algebraic loops.

Used by :mod:`magrobust.recipes.loop` before anything is connected, so that each problem is
reported with the recipe key path of its cause (:class:`LoopError`).
"""

from __future__ import annotations

import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain import UncertainSystem

__all__ = ["PATH", "LoopError", "check_signals"]

PATH = "interconnection"


class LoopError(InvalidInputError):
    """A general interconnection that cannot be built; ``path`` is the recipe key path."""

    def __init__(self, path: str, problem: str):
        self.path, self.problem = path, problem
        super().__init__(f"{path}: {problem}")


def check_signals(spec, systems: dict) -> dict[str, int]:
    """Sources, readers, sizes and algebraic loops of the signals; returns the sizes."""
    sources: dict[str, str] = {}

    def add_source(signal: str, path: str) -> None:
        if signal in sources:
            raise LoopError(
                path,
                f"drives signal {signal!r}, which {sources[signal]} drives already: a signal "
                "has one source",
            )
        sources[signal] = path

    for name, system in spec.systems.items():
        add_source(system.output, f"{PATH}.systems.{name}.output")
    for signal in spec.sums:
        add_source(signal, f"{PATH}.sums.{signal}")
    for key in ("w", "u"):
        for index, signal in enumerate(getattr(spec, key)):
            add_source(signal, f"{PATH}.{key}[{index}]")

    readers: dict[str, list[str]] = {}

    def read(signal: str, path: str) -> None:
        if signal not in sources:
            raise LoopError(
                path, f"names the unknown signal {signal!r} (signals: {sorted(sources)})"
            )
        readers.setdefault(signal, []).append(path)

    for name, system in spec.systems.items():
        read(system.input, f"{PATH}.systems.{name}.input")
    for signal, terms in spec.sums.items():
        for index, term in enumerate(terms):
            read(term.removeprefix("-"), f"{PATH}.sums.{signal}[{index}]")
    listed: dict[str, str] = {}
    for key in ("z", "y"):
        for index, signal in enumerate(getattr(spec, key)):
            path = f"{PATH}.{key}[{index}]"
            if signal in listed:
                raise LoopError(path, f"lists {signal!r} again (also at {listed[signal]})")
            listed[signal] = path
            read(signal, path)
    for signal, path in sources.items():
        if signal not in readers:
            raise LoopError(
                path, f"signal {signal!r} is left unconnected: no system, sum, z or y reads it"
            )
    sizes = _sizes(spec, systems, sources)
    _no_algebraic_loop(spec, systems)
    return sizes


def _sizes(spec, systems: dict, sources: dict) -> dict[str, int]:
    parent: dict[str, str] = {s: s for s in sources}

    def find(s: str) -> str:
        while parent[s] != s:
            parent[s] = parent[parent[s]]
            s = parent[s]
        return s

    for signal, terms in spec.sums.items():
        for term in terms:
            parent[find(term.removeprefix("-"))] = find(signal)
    fixed: dict[str, tuple[int, str]] = {}

    def constrain(signal: str, size: int, what: str, path: str) -> None:
        root = find(signal)
        if root in fixed and fixed[root][0] != size:
            raise LoopError(
                path,
                f"mismatched dimensions: {what} has size {size}, but signal {signal!r} has "
                f"size {fixed[root][0]} ({fixed[root][1]})",
            )
        fixed.setdefault(root, (size, what))

    for name, system in spec.systems.items():
        built = systems[name]
        path = f"{PATH}.systems.{name}"
        constrain(system.output, built.noutputs, f"the output of {name}", f"{path}.output")
        constrain(system.input, built.ninputs, f"the input of {name}", f"{path}.input")
    sizes = {}
    for signal, path in sources.items():
        root = find(signal)
        if root not in fixed:
            raise LoopError(
                path, f"the size of signal {signal!r} follows from no system; connect it to one"
            )
        sizes[signal] = fixed[root][0]
    return sizes


def _feedthrough(system: UncertainSystem) -> bool:
    r = system.realization
    w, z = system.n_w, system.n_z
    direct = np.any(r.D[z:, w:] != 0)
    through_delta = np.any(r.D[z:, :w] != 0) and np.any(r.D[:z, w:] != 0)
    return bool(direct or through_delta)


def _no_algebraic_loop(spec, systems: dict) -> None:
    edges: dict[str, list[tuple[str, str]]] = {}
    for name, system in spec.systems.items():
        if _feedthrough(systems[name]):
            edges.setdefault(system.input, []).append((system.output, f"{PATH}.systems.{name}"))
    for signal, terms in spec.sums.items():
        for term in terms:
            edges.setdefault(term.removeprefix("-"), []).append((signal, f"{PATH}.sums.{signal}"))
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(signal: str) -> None:
        state[signal] = 1
        stack.append(signal)
        for target, path in edges.get(signal, []):
            if state.get(target) == 1:
                cycle = [*stack[stack.index(target) :], target]
                raise LoopError(
                    path,
                    f"closes an algebraic loop {' → '.join(cycle)} (direct feedthrough all the "
                    "way round); put a strictly proper system in the loop or remove it",
                )
            if state.get(target) is None:
                visit(target)
        stack.pop()
        state[signal] = 2

    for signal in sorted(edges):
        if state.get(signal) is None:
            visit(signal)
