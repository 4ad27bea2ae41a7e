"""Generalized (partitioned) plants with named channels, built by named-signal interconnection.

The generalized plant is the object every synthesis routine consumes.  Its inputs are ordered
``[w..., u...]`` and its outputs ``[z..., y...]``, which is python-control's and MATLAB's
convention (``P.lft(K, nu=ncon, ny=nmeas)`` closes the loop ``u = K y``).  The class below keeps
the channel names and, for μ-synthesis, the uncertainty block structure next to the system, in
the spirit of RobustAndOptimalControl.jl's ``ExtendedStateSpace``.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.plant_checks import minimal_keeping_unstable

__all__ = ["PartitionedPlant", "build_plant", "normalize_blocks"]


@dataclass(frozen=True)
class PartitionedPlant:
    """A generalized plant ``P`` with named exogenous, control, performance and measured channels.

    ::

                        +-----------+
                 w_Δ    |           |   z_Δ
            +---------->|           |-----------+      Δ: the uncertainty blocks
            |           |           |           |         (when delta_w/delta_z are set)
            |  +-----+  |           |           |
            +--|  Δ  |<-------------------------+
               +-----+  |     P     |
           w (perf.) -->|           |--> z (performance)
                        |           |
                  +---->|           |-----+
                  |  u  +-----------+  y  |
                  |                       |
                  |      +---------+      |
                  +------|    K    |<-----+       u = K y
                         +---------+

        [z]   [P11  P12] [w]        w = (w_Δ, w_perf),  z = (z_Δ, z_perf)
        [y] = [P21  P22] [u]

    Parameters
    ----------
    system : control.StateSpace
        The plant, inputs ordered ``w + u`` and outputs ``z + y``.  It is stored with these
        channel names as its input and output labels.
    w, u, z, y : tuple of str
        Names of the exogenous inputs, control inputs, performance outputs and measured
        outputs, in order.
    blocks : tuple of (int, int), optional
        Block structure in MATLAB's ``mussv`` format that partitions all of ``w`` and ``z``,
        uncertainty blocks first and the performance block(s) last: ``(n, 0)`` a repeated
        complex scalar of size n, ``(-n, 0)`` a repeated real scalar, ``(r, c)`` with ``c > 0``
        a full complex r×c block (mapping c channels of ``z`` to r channels of ``w``).
    delta_w, delta_z : tuple of str, optional
        The uncertainty channels: the leading part of ``w`` that the Δ blocks drive and the
        leading part of ``z`` that feeds them.  With ``blocks`` set, they must end on a block
        boundary.

    Notes
    -----
    The blocks ``P11`` … ``P22`` are sub-systems of ``system`` sharing all of its states.
    """

    system: control.StateSpace = field(repr=False)
    w: tuple[str, ...]
    u: tuple[str, ...]
    z: tuple[str, ...]
    y: tuple[str, ...]
    blocks: tuple[tuple[int, int], ...] | None = None
    delta_w: tuple[str, ...] = ()
    delta_z: tuple[str, ...] = ()

    def __post_init__(self):
        if not isinstance(self.system, control.StateSpace):
            raise InvalidInputError(
                f"a partitioned plant needs a control.StateSpace, not {type(self.system).__name__}"
            )
        groups = {}
        for key in ("w", "u", "z", "y", "delta_w", "delta_z"):
            names = getattr(self, key)
            if isinstance(names, str):
                raise InvalidInputError(f"plant channel names {key} must be a sequence of names")
            names = tuple(names)
            for entry in names:
                if not isinstance(entry, str) or not entry or "." in entry:
                    raise InvalidInputError(
                        f"plant channel name {entry!r} in {key} must be a non-empty str without '.'"
                    )
            groups[key] = names
            object.__setattr__(self, key, names)
        for side, keys, count in (
            ("inputs", ("w", "u"), self.system.ninputs),
            ("outputs", ("z", "y"), self.system.noutputs),
        ):
            names = groups[keys[0]] + groups[keys[1]]
            if len(names) != count:
                raise InvalidInputError(
                    f"the plant has {count} {side} but {len(names)} names were given "
                    f"({len(groups[keys[0]])} {keys[0]} + {len(groups[keys[1]])} {keys[1]})"
                )
            duplicates = sorted({name for name in names if names.count(name) > 1})
            if duplicates:
                raise InvalidInputError(f"plant {side} names are not unique: {duplicates}")
        for key, group in (("delta_w", "w"), ("delta_z", "z")):
            if groups[key] != groups[group][: len(groups[key])]:
                raise InvalidInputError(
                    f"{key} must be the leading channels of {group}, got {groups[key]} for "
                    f"{group} = {groups[group]}"
                )
        if self.blocks is not None:
            blocks = normalize_blocks(self.blocks)
            rows, cols = _block_sizes(blocks)
            if sum(rows) != len(self.w) or sum(cols) != len(self.z):
                raise InvalidInputError(
                    f"blocks {blocks} cover {sum(rows)} w and {sum(cols)} z channels, but the "
                    f"plant has {len(self.w)} w and {len(self.z)} z channels"
                )
            if self.delta_w or self.delta_z:
                boundaries = set(zip(np.cumsum([0, *rows]), np.cumsum([0, *cols]), strict=True))
                if (len(self.delta_w), len(self.delta_z)) not in boundaries:
                    raise InvalidInputError(
                        f"the uncertainty channels ({len(self.delta_w)} w, {len(self.delta_z)} z) "
                        f"do not end on a boundary of the blocks {blocks}"
                    )
            object.__setattr__(self, "blocks", blocks)
        system = self.system
        labelled = control.StateSpace(
            system.A,
            system.B,
            system.C,
            system.D,
            system.dt,
            inputs=list(self.w + self.u),
            outputs=list(self.z + self.y),
            states=system.nstates,
            name=system.name,
        )
        object.__setattr__(self, "system", labelled)

    @classmethod
    def from_system(cls, system, nmeas: int, ncon: int, **kwargs) -> PartitionedPlant:
        """Partition an existing system by counts, keeping its signal names.

        Parameters
        ----------
        system : control.StateSpace
            The plant, inputs ``[w, u]`` and outputs ``[z, y]``.
        nmeas, ncon : int
            Number of measured outputs (the last outputs) and control inputs (the last inputs).
        **kwargs
            ``blocks``, ``delta_w``, ``delta_z`` as in the class.
        """
        if not isinstance(system, control.StateSpace):
            raise InvalidInputError(f"system must be a control.StateSpace, not {type(system)}")
        for label, count, total in (
            ("nmeas", nmeas, system.noutputs),
            ("ncon", ncon, system.ninputs),
        ):
            if isinstance(count, bool) or not isinstance(count, int | np.integer):
                raise InvalidInputError(f"{label} must be an integer, not {count!r}")
            if not 0 <= count <= total:
                raise InvalidInputError(f"{label} = {count} is outside 0..{total}")
        inputs, outputs = list(system.input_labels), list(system.output_labels)
        nw, nz = system.ninputs - ncon, system.noutputs - nmeas
        return cls(
            system,
            w=tuple(inputs[:nw]),
            u=tuple(inputs[nw:]),
            z=tuple(outputs[:nz]),
            y=tuple(outputs[nz:]),
            **kwargs,
        )

    # -- sizes ------------------------------------------------------------------------------
    @property
    def nw(self) -> int:
        """Number of exogenous inputs (uncertainty channels included)."""
        return len(self.w)

    @property
    def ncon(self) -> int:
        """Number of control inputs ``u``."""
        return len(self.u)

    @property
    def nz(self) -> int:
        """Number of performance outputs (uncertainty channels included)."""
        return len(self.z)

    @property
    def nmeas(self) -> int:
        """Number of measured outputs ``y``."""
        return len(self.y)

    @property
    def nstates(self) -> int:
        """Number of states of the plant."""
        return self.system.nstates

    @property
    def performance_w(self) -> tuple[str, ...]:
        """The exogenous inputs that are not uncertainty channels."""
        return self.w[len(self.delta_w) :]

    @property
    def performance_z(self) -> tuple[str, ...]:
        """The performance outputs that are not uncertainty channels."""
        return self.z[len(self.delta_z) :]

    # -- partition blocks ---------------------------------------------------------------------
    @property
    def P11(self) -> control.StateSpace:
        """Sub-system from ``w`` to ``z``."""
        return self._block(slice(0, self.nz), slice(0, self.nw))

    @property
    def P12(self) -> control.StateSpace:
        """Sub-system from ``u`` to ``z``."""
        return self._block(slice(0, self.nz), slice(self.nw, None))

    @property
    def P21(self) -> control.StateSpace:
        """Sub-system from ``w`` to ``y``."""
        return self._block(slice(self.nz, None), slice(0, self.nw))

    @property
    def P22(self) -> control.StateSpace:
        """Sub-system from ``u`` to ``y``."""
        return self._block(slice(self.nz, None), slice(self.nw, None))

    def _block(self, rows: slice, cols: slice) -> control.StateSpace:
        return self.system[rows, cols]

    def lft(self, controller) -> control.StateSpace:
        """Close the loop ``u = K y`` and return the closed loop from ``w`` to ``z``.

        Parameters
        ----------
        controller : control.StateSpace or control.TransferFunction
            ``K`` with ``nmeas`` inputs and ``ncon`` outputs.
        """
        controller = control.ss(controller)
        if controller.ninputs != self.nmeas or controller.noutputs != self.ncon:
            raise InvalidInputError(
                f"the controller is {controller.noutputs}x{controller.ninputs} but the plant "
                f"needs {self.ncon}x{self.nmeas} (outputs x inputs)"
            )
        return self.system.lft(controller, nu=self.ncon, ny=self.nmeas)


def normalize_blocks(blocks) -> tuple[tuple[int, int], ...]:
    """Check a block structure in MATLAB's ``mussv`` format and return it as a tuple of pairs.

    Parameters
    ----------
    blocks : sequence of (int, int)
        Rows ``(n, 0)`` (repeated complex scalar, n ≥ 1), ``(-n, 0)`` (repeated real
        scalar) or ``(r, c)`` with ``r, c ≥ 1`` (full complex r×c block).

    Raises
    ------
    InvalidInputError
        If a row is not one of these forms.
    """
    try:
        rows = [tuple(row) for row in blocks]
    except TypeError:
        raise InvalidInputError("blocks must be a sequence of (rows, columns) pairs") from None
    if not rows:
        raise InvalidInputError("blocks must contain at least one block")
    result = []
    for index, row in enumerate(rows):
        valid = len(row) == 2 and all(
            not isinstance(v, bool) and isinstance(v, int | np.integer) for v in row
        )
        if valid:
            first, second = int(row[0]), int(row[1])
            valid = (second == 0 and first != 0) or (first > 0 and second > 0)
        if not valid:
            raise InvalidInputError(
                f"block {index} = {row!r} is not (n, 0), (-n, 0) or (r, c) with r, c >= 1"
            )
        result.append((first, second))
    return tuple(result)


def _block_sizes(blocks) -> tuple[list[int], list[int]]:
    """Numbers of w (rows of Δ) and z (columns of Δ) channels of each block."""
    rows, cols = [], []
    for first, second in blocks:
        if second == 0:
            rows.append(abs(first))
            cols.append(abs(first))
        else:
            rows.append(first)
            cols.append(second)
    return rows, cols


def build_plant(
    systems: Sequence,
    *,
    w: Sequence[str],
    u: Sequence[str],
    z: Sequence[str],
    y: Sequence[str],
    connections=None,
    inplist=None,
    outlist=None,
    blocks=None,
    delta_w: Sequence[str] = (),
    delta_z: Sequence[str] = (),
    minimal: bool = True,
    name: str | None = None,
) -> PartitionedPlant:
    """Interconnect named systems into a partitioned plant, as MATLAB's ``connect``.

    Signals are matched by name with :func:`control.interconnect`: an external input feeds
    every subsystem input with its name, a subsystem input is fed by the subsystem output of
    the same name (summed when several subsystems have it), and an external output is the
    subsystem output of its name.  Sums and differences are built with
    :func:`control.summing_junction`.

    Parameters
    ----------
    systems : sequence of control.StateSpace or control.TransferFunction
        The blocks (plant, weights, summing junctions), each with named inputs and outputs.
    w, u, z, y : sequence of str
        Names of the exogenous inputs, control inputs, performance outputs and measured
        outputs.  A base name such as ``"d"`` stands for all of ``"d[0]"``, ``"d[1]"``, ...
    connections : list, optional
        Explicit connections in :func:`control.interconnect`'s format, instead of matching by
        name.
    inplist, outlist : list, optional
        Explicit input and output specs in :func:`control.interconnect`'s format (for example
        ``"sum.u_del"`` or ``"-G.y"``), one entry per channel of ``w + u`` and ``z + y``; the
        names in ``w, u, z, y`` then only name those channels, one name per scalar channel.
    blocks : sequence of (int, int), optional
        μ block structure (see :class:`PartitionedPlant`).
    delta_w, delta_z : sequence of str, optional
        The uncertainty channels, leading parts of ``w`` and ``z`` (base names allowed).
    minimal : bool, optional
        Remove stable uncontrollable and unobservable modes (default); unstable or marginal
        ones are always kept.  The reduction is kept only when the frequency response is
        unchanged.
    name : str, optional
        Name of the resulting system.

    Returns
    -------
    PartitionedPlant

    Raises
    ------
    InvalidInputError
        If a signal is not found, a subsystem input is left unconnected, or the groups do not
        partition the channels.
    """
    blocks_list = []
    for index, system in enumerate(systems):
        if isinstance(system, control.TransferFunction):
            system = _named_statespace(system)
        if not isinstance(system, control.StateSpace):
            raise InvalidInputError(
                f"system {index} must be a StateSpace or TransferFunction, "
                f"not {type(system).__name__}"
            )
        blocks_list.append(system)
    groups = {"w": w, "u": u, "z": z, "y": y}
    for key, names in groups.items():
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise InvalidInputError(f"build_plant {key} must be a sequence of signal names")
    inputs, outputs = [*w, *u], [*z, *y]
    options = {} if name is None else {"name": name}
    explicit = {}
    if inplist is not None:
        explicit["inplist"] = inplist
    if outlist is not None:
        explicit["outlist"] = outlist
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            system = control.interconnect(
                blocks_list,
                connections=connections,
                inputs=inputs,
                outputs=outputs,
                **explicit,
                **options,
            )
        except (ValueError, TypeError, KeyError) as error:
            raise InvalidInputError(f"cannot interconnect the systems: {error}") from None
    for warning in caught:
        message = str(warning.message)
        if message.startswith("Unused input"):
            raise InvalidInputError(
                f"a subsystem input is not connected to anything ({message.split(': ', 1)[-1]})"
            )
        if not message.startswith("Unused output"):
            warnings.warn(message, type(warning.message), stacklevel=2)
    input_labels, output_labels = list(system.input_labels), list(system.output_labels)
    expanded = {
        "w": _expand(w, input_labels[: _count(w, input_labels)]),
        "u": _expand(u, input_labels[_count(w, input_labels) :]),
        "z": _expand(z, output_labels[: _count(z, output_labels)]),
        "y": _expand(y, output_labels[_count(z, output_labels) :]),
    }
    delta_w = _expand(delta_w, expanded["w"][: _count(delta_w, expanded["w"])])
    delta_z = _expand(delta_z, expanded["z"][: _count(delta_z, expanded["z"])])
    system = control.StateSpace(system.A, system.B, system.C, system.D, system.dt, **options)
    if minimal:
        system = _minimal(system)
    return PartitionedPlant(
        system,
        w=tuple(expanded["w"]),
        u=tuple(expanded["u"]),
        z=tuple(expanded["z"]),
        y=tuple(expanded["y"]),
        blocks=blocks,
        delta_w=tuple(delta_w),
        delta_z=tuple(delta_z),
    )


def _named_statespace(tf: control.TransferFunction) -> control.StateSpace:
    realization = control.ss(tf)
    return control.StateSpace(
        realization.A,
        realization.B,
        realization.C,
        realization.D,
        realization.dt,
        inputs=list(tf.input_labels),
        outputs=list(tf.output_labels),
        name=tf.name,
    )


def _matches(name: str, label: str) -> bool:
    return label == name or re.fullmatch(re.escape(name) + r"\[\d+\]", label) is not None


def _count(names: Sequence[str], labels: list[str]) -> int:
    """Number of leading labels that the names (exact or base names) stand for."""
    position = 0
    for name in names:
        if position < len(labels) and labels[position] == name:
            position += 1
            continue
        start = position
        while position < len(labels) and _matches(name, labels[position]):
            position += 1
        if position == start:
            raise InvalidInputError(f"signal {name!r} is not one of the plant channels")
    return position


def _expand(names: Sequence[str], labels: list[str]) -> list[str]:
    if _count(names, labels) != len(labels):
        raise InvalidInputError(f"signals {list(names)} do not match the channels {labels}")
    return labels


def _minimal(system: control.StateSpace) -> control.StateSpace:
    """Remove stable uncontrollable/unobservable modes if the frequency response is unchanged.

    An unstable or marginal mode is never removed (see
    :func:`~magrobust.lti.plant_checks.minimal_keeping_unstable`): it stays in the plant, where
    the stabilizability and detectability checks of the synthesis refuse it.
    """
    if system.nstates == 0:
        return system
    reduced = minimal_keeping_unstable(system)
    if reduced.nstates == system.nstates:
        return system
    magnitudes = np.abs(system.poles())
    magnitudes = magnitudes[magnitudes > 0]
    grid = np.concatenate([np.logspace(-6, 6, 49), magnitudes * 1.01, magnitudes * 0.99])
    if system.isctime():
        points = 1j * grid
    else:
        points = np.exp(1j * np.linspace(0.0, np.pi, 97))
    full = system(points, squeeze=False)
    small = reduced(points, squeeze=False)
    scale = np.maximum(np.abs(full).max(axis=(0, 1)), 1e-300)
    if np.max(np.abs(full - small).max(axis=(0, 1)) / scale) > 1e-6:
        return system
    return control.StateSpace(
        reduced.A, reduced.B, reduced.C, reduced.D, system.dt, name=system.name
    )
