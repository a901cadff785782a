"""HDF5 access shared by the readers: opening with clear errors, every dataset of a file."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Dict, Iterable, Optional

import h5py
import numpy as np

from .errors import PathLike, ReadError


def open_h5(path: PathLike) -> h5py.File:
    """Opens an HDF5 file for reading; a missing, empty, truncated or non-HDF5 file is a ReadError."""
    p = Path(path)
    if not p.exists():
        raise ReadError(p, "no such file")
    if p.is_dir():
        raise ReadError(p, "is a folder, not an HDF5 file")
    try:
        return h5py.File(p, "r")
    except OSError as e:
        raise ReadError(p, f"not a readable HDF5 file (truncated or corrupt?): {e}") from None


def read_dataset(f: h5py.File, name: str) -> np.ndarray:
    """The whole of dataset ``name`` of an open file as stored (dtype and shape as written)."""
    if name not in f:
        raise ReadError(f.filename, f"/{name} is missing")
    obj = f[name]
    if not isinstance(obj, h5py.Dataset):
        raise ReadError(f.filename, f"/{name} is a group, not a dataset")
    try:
        return np.array(obj)
    except (OSError, ValueError) as e:
        raise ReadError(f.filename, f"/{name} does not read (truncated or corrupt?): {e}") from None


def text(value: object) -> object:
    """An HDF5 attribute as Python: bytes to str, numpy scalars to int/float/bool."""
    if isinstance(value, bytes):
        return value.decode(errors="replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def datasets(path: PathLike, groups: Optional[Iterable[str]] = None, skip: Iterable[str] = (),
             attributes: bool = False) -> Dict[str, np.ndarray]:
    """Every dataset of an lbdem HDF5 file, as ``{"group/name": array}`` (arrays as stored: no unit
    conversion; snapshots and beds are in SI units already).

    groups: only the datasets under these top-level groups (e.g. ``("particles", "bonds")``);
    skip: dataset paths to leave out (e.g. ``("particles/rank",)``); attributes: also every
    attribute, keyed ``"object@name"`` (``"@name"`` for the file's own), as numpy arrays.
    """
    wanted = None if groups is None else tuple(groups)
    skipped = set(skip)
    out: Dict[str, np.ndarray] = {}
    with open_h5(path) as f:
        if attributes:
            for k, v in f.attrs.items():
                out["@" + k] = np.array(v)

        def visit(name: str, obj: object) -> None:
            if wanted is not None and name.split("/")[0] not in wanted:
                return
            if attributes:
                for k, v in obj.attrs.items():  # type: ignore[attr-defined]
                    out[name + "@" + k] = np.array(v)
            if isinstance(obj, h5py.Dataset) and name not in skipped:
                out[name] = read_dataset(f, name)

        try:
            f.visititems(visit)
        except (OSError, RuntimeError, KeyError) as e:
            raise ReadError(path, f"does not read to the end (truncated or corrupt?): {e}") from None
    return out


def readable(path: PathLike) -> bool:
    """Does the file open as HDF5 and every dataset of it read?"""
    try:
        datasets(path)
        return True
    except ReadError:
        return False


def step_of(path: PathLike) -> int:
    """The step in a file name ``snapshot_STEP.h5`` or ``checkpoint_STEP.h5`` (-1 for other names)."""
    stem = os.path.basename(os.fspath(path))
    for prefix in ("snapshot_", "checkpoint_"):
        if stem.startswith(prefix) and stem.endswith(".h5") and stem[len(prefix):-3].isdigit():
            return int(stem[len(prefix):-3])
    return -1
