"""Read COMPleib benchmark plants (Leibfritz 2004) from the JSON extract shipped with the tests.

The file format is that of ``tests/data/compleib/README.md``: ``{NAME: {name, nx, nw, nu,
nz, ny, A, B1, B, C1, C, D11, D12, D21}}``, each matrix ``{shape, data}`` in row-major order,
for the plant dx = A x + B1 w + B u, z = C1 x + D11 w + D12 u, y = C x + D21 w (D22 = 0).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

from magrobust.errors import InvalidInputError

_KEYS = ("A", "B1", "B", "C1", "C", "D11", "D12", "D21")


@dataclass(frozen=True)
class CompleibPlant:
    """One COMPleib problem as a generalized plant for :func:`magrobust.hinfsyn`."""

    name: str
    P: control.StateSpace
    nmeas: int
    ncon: int

    @property
    def nstates(self) -> int:
        return self.P.nstates


def _matrix(path: Path, name: str, key: str, entry) -> np.ndarray:
    try:
        rows, cols = (int(v) for v in entry["shape"])
        return np.asarray(entry["data"], dtype=float).reshape(rows, cols)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"{path}: {name}.{key} is not a {{shape, data}} matrix") from exc


def load_compleib(path: str | Path, names=None) -> dict[str, CompleibPlant]:
    """Plants of a COMPleib JSON file, by name (all of them, or those in ``names``)."""
    path = Path(path)
    with path.open(encoding="utf-8") as stream:
        data = json.load(stream)
    wanted = sorted(data) if names is None else list(names)
    plants = {}
    for name in wanted:
        if name not in data:
            raise InvalidInputError(f"{path}: no plant named {name!r}")
        A, B1, B2, C1, C2, D11, D12, D21 = (
            _matrix(path, name, key, data[name].get(key)) for key in _KEYS
        )
        ny, nu = C2.shape[0], B2.shape[1]
        D = np.block([[D11, D12], [D21, np.zeros((ny, nu))]])
        P = control.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]), D)
        plants[name] = CompleibPlant(name, P, ny, nu)
    return plants
