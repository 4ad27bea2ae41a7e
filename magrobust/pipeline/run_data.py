"""A DesignRun as plain data: ``design_run.json`` (structure) + ``design_run.npz`` (arrays).

``magrobust report DIR`` re-renders a report from these files, so they must be safe to open
when the folder came from someone else: nothing in them is executed.  The JSON holds only
numbers, strings, lists and mappings, with a few tagged forms::

    {"$array": "a12"}                       an array of design_run.npz (allow_pickle=False)
    {"$dataclass": "magrobust.sim.result.SimulationResult", "fields": {...}}
    {"$ss": {"A": ..., "B": ..., "C": ..., "D": ..., "dt": ..., "inputs": [...], ...}}
    {"$tf": {"num": ..., "den": ..., "dt": ..., "inputs": [...], ...}}
    {"$tuple": [...]}   {"$dict": [[key, value], ...]}   {"$complex": [re, im]}   {"$path": str}

A ``$dataclass`` is rebuilt only when it names a dataclass defined in a ``magrobust`` module
(the class is looked up by name, its constructor receives the decoded fields); every other
tag or type is refused.  The recipe is not stored here: it is re-read from ``recipe.yaml``
after its SHA-256 is checked against the one recorded in the data.
"""

from __future__ import annotations

import dataclasses
import importlib
import io
import json
import math
import zipfile
from pathlib import Path, PurePath

import numpy as np

from magrobust.errors import InvalidInputError, MagrobustError

__all__ = ["RUN_DATA_FILES", "decode_run", "encode_run"]

RUN_DATA_FILES = ("design_run.json", "design_run.npz")
_FORMAT = 1
_SKIPPED_FIELDS = ("recipe", "out_dir")  # rebuilt from recipe.yaml / the folder itself
_MAX_JSON_BYTES = 200_000_000


class _Encoder:
    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}

    def array(self, value) -> dict:
        value = np.asarray(value)
        if value.dtype.hasobject:
            raise MagrobustError(f"cannot store an array of Python objects ({value.dtype})")
        key = f"a{len(self.arrays)}"
        self.arrays[key] = value
        return {"$array": key}

    def __call__(self, value):
        import control

        if value is None or isinstance(value, bool | str):
            return value
        if isinstance(value, int | np.integer):
            return int(value)
        if isinstance(value, float | np.floating):
            return float(value) if math.isfinite(value) else {"$float": repr(float(value))}
        if isinstance(value, complex | np.complexfloating):
            return {"$complex": [self(float(value.real)), self(float(value.imag))]}
        if isinstance(value, np.bool_):
            return bool(value)
        if isinstance(value, np.ndarray):
            return self.array(value)
        if isinstance(value, PurePath):
            return {"$path": str(value)}
        if isinstance(value, control.StateSpace):
            return {"$ss": self(_system_fields(value, ("A", "B", "C", "D")))}
        if isinstance(value, control.TransferFunction):
            return {"$tf": self(_system_fields(value, ()))}
        if isinstance(value, tuple):
            return {"$tuple": [self(item) for item in value]}
        if isinstance(value, list):
            return [self(item) for item in value]
        if isinstance(value, dict):
            if all(isinstance(key, str) and not key.startswith("$") for key in value):
                return {key: self(item) for key, item in value.items()}
            return {"$dict": [[self(key), self(item)] for key, item in value.items()]}
        cls = type(value)
        if dataclasses.is_dataclass(value) and cls.__module__.startswith("magrobust."):
            fields = {
                f.name: self(getattr(value, f.name))
                for f in dataclasses.fields(value)
                if f.init and not (cls.__name__ == "DesignRun" and f.name in _SKIPPED_FIELDS)
            }
            return {"$dataclass": f"{cls.__module__}.{cls.__qualname__}", "fields": fields}
        raise MagrobustError(f"cannot store a {cls.__module__}.{cls.__qualname__} as data")


def _system_fields(system, matrices) -> dict:
    fields = {name: np.asarray(getattr(system, name)) for name in matrices}
    if not matrices:  # transfer function: ragged coefficient lists per (output, input)
        fields["num"] = [[np.asarray(c) for c in row] for row in system.num]
        fields["den"] = [[np.asarray(c) for c in row] for row in system.den]
    fields.update(
        dt=system.dt,
        inputs=list(system.input_labels),
        outputs=list(system.output_labels),
        name=system.name,
    )
    if matrices:
        fields["states"] = list(system.state_labels)
    return fields


def encode_run(run) -> tuple[bytes, bytes]:
    """``(design_run.json, design_run.npz)`` contents of a DesignRun."""
    encoder = _Encoder()
    document = {"format": _FORMAT, "run": encoder(run)}
    text = json.dumps(document, ensure_ascii=False, allow_nan=False).encode("utf-8")
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **encoder.arrays)
    return text, buffer.getvalue()


class _Decoder:
    def __init__(self, arrays, extra):
        self.arrays = arrays
        self.extra = extra  # qualified class name -> fields not stored (the recipe)

    def __call__(self, value):
        if value is None or isinstance(value, bool | int | float | str):
            return value
        if isinstance(value, list):
            return [self(item) for item in value]
        if not isinstance(value, dict):
            raise ValueError(f"unexpected {type(value).__name__}")
        tags = [key for key in value if key.startswith("$")]
        if not tags:
            return {key: self(item) for key, item in value.items()}
        tag = tags[0]
        if tag == "$array":
            return self.arrays[value[tag]]
        if tag == "$float":
            text = value[tag]
            if text not in ("nan", "inf", "-inf"):
                raise ValueError(f"bad float {text!r}")
            return float(text)
        if tag == "$complex":
            real, imag = (float(self(part)) for part in value[tag])
            return complex(real, imag)
        if tag == "$path":
            return Path(str(value[tag]))
        if tag == "$tuple":
            return tuple(self(item) for item in value[tag])
        if tag == "$dict":
            return {_hashable(self(k)): self(v) for k, v in value[tag]}
        if tag == "$ss":
            return _statespace(self(value[tag]))
        if tag == "$tf":
            return _transfer_function(self(value[tag]))
        if tag == "$dataclass":
            cls = _dataclass(value[tag])
            fields = {str(k): self(v) for k, v in value["fields"].items()}
            return cls(**fields, **self.extra.get(value[tag], {}))
        raise ValueError(f"unknown tag {tag}")


def _hashable(key):
    return tuple(_hashable(k) for k in key) if isinstance(key, list | tuple) else key


def _dataclass(qualified: str):
    module_name, _, name = str(qualified).rpartition(".")
    if not module_name.startswith("magrobust.") or not name.isidentifier():
        raise ValueError(f"refused type {qualified!r}")
    cls = getattr(importlib.import_module(module_name), name, None)
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise ValueError(f"{qualified!r} is not a magrobust result type")
    return cls


def _float_matrix(value):
    array = np.asarray(value)
    if array.dtype.kind not in "fiu" or array.ndim != 2:
        raise ValueError("a state-space matrix must be a 2-D real array")
    return array.astype(float)


def _dt(value):
    if value is None or isinstance(value, bool) or isinstance(value, int | float):
        return value
    raise ValueError("bad dt")


def _statespace(fields: dict):
    import control

    return control.StateSpace(
        *(_float_matrix(fields[name]) for name in ("A", "B", "C", "D")),
        _dt(fields["dt"]),
        inputs=[str(s) for s in fields["inputs"]],
        outputs=[str(s) for s in fields["outputs"]],
        states=[str(s) for s in fields["states"]],
        name=str(fields["name"]),
    )


def _transfer_function(fields: dict):
    import control

    def coefficients(rows):
        return [[np.asarray(c, dtype=float).ravel() for c in row] for row in rows]

    return control.TransferFunction(
        coefficients(fields["num"]),
        coefficients(fields["den"]),
        _dt(fields["dt"]),
        inputs=[str(s) for s in fields["inputs"]],
        outputs=[str(s) for s in fields["outputs"]],
        name=str(fields["name"]),
    )


def decode_run(folder: Path, *, recipe_text: str, parse_recipe):
    """Rebuild the DesignRun stored in ``folder`` (see the module docstring).

    Parameters
    ----------
    folder : pathlib.Path
        A report folder with ``design_run.json`` and ``design_run.npz``.
    recipe_text : str
        The text of the folder's ``recipe.yaml`` (its SHA-256 already checked).
    parse_recipe : callable
        ``parse_recipe(text) -> Recipe`` (passed in: the pipeline does not import the CLI).

    Raises
    ------
    InvalidInputError
        When a file is missing, corrupt or holds anything but the data described above.
    """
    from magrobust.pipeline.design_run import DesignRun

    recipe = parse_recipe(recipe_text)
    extra = {f"{DesignRun.__module__}.DesignRun": {"recipe": recipe, "out_dir": folder}}
    json_path, npz_path = (folder / name for name in RUN_DATA_FILES)
    try:
        if json_path.stat().st_size > _MAX_JSON_BYTES:
            raise ValueError("too large")
        document = json.loads(json_path.read_bytes().decode("utf-8"))
        with np.load(npz_path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
        if not isinstance(document, dict) or document.get("format") != _FORMAT:
            raise InvalidInputError(
                f"{json_path}: written by another magrobust version; re-run the design"
            )
        run = _Decoder(arrays, extra)(document["run"])
    except InvalidInputError:
        raise
    except FileNotFoundError as error:
        raise InvalidInputError(
            f"{folder}: no {Path(error.filename).name} (not a report folder of this magrobust"
            " version; re-run the design)"
        ) from None
    except (OSError, ValueError, TypeError, KeyError, AttributeError, IndexError) as error:
        raise _corrupt(folder, error) from None
    except (RecursionError, zipfile.BadZipFile, MagrobustError, ArithmeticError) as error:
        raise _corrupt(folder, error) from None
    except Exception as error:  # a crafted file can make any constructor fail: still bad input
        raise _corrupt(folder, error) from None
    if not isinstance(run, DesignRun):
        raise InvalidInputError(f"{json_path}: does not hold a design run")
    return run


def _corrupt(folder, error) -> InvalidInputError:
    detail = " ".join(str(error).split())[:120]
    return InvalidInputError(
        f"{folder}: design_run.json/.npz cannot be read ({type(error).__name__}: {detail}); "
        "re-run the design"
    )
