"""run.json: the record of a run (resolved scene, ranks, derived quantities, timings; SI units)."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict

from .errors import PathLike, ReadError


def read_run(path: PathLike) -> Dict[str, Any]:
    """Reads a run's run.json (the file, or the run folder) as a dict: ``"status"``, ``"scene"``
    (every scene key, flat: ``rec["scene"]["domain.dx"]`` in m), ``"derived"`` (nx, ny, dx m, dt s,
    tau, lattice_speed m/s, mach, ...), ``"ranks"``, ``"wall_seconds"``, ``"mlups"``,
    ``"time_split_rank0_seconds"``... A file that is missing, not JSON or not lbdem's is a ReadError."""
    p = Path(path)
    if p.is_dir():
        p = p / "run.json"
    if not p.exists():
        raise ReadError(p, "no such file")
    if p.is_dir():
        raise ReadError(p, "is a folder, not a run record")
    try:
        record = json.loads(p.read_text())
    except UnicodeDecodeError as e:
        raise ReadError(p, f"is not text: {e}") from None
    except json.JSONDecodeError as e:
        raise ReadError(p, f"is not JSON (line {e.lineno}, column {e.colno}: {e.msg})") from None
    if not isinstance(record, dict):
        raise ReadError(p, "is not a JSON object: not an lbdem run record")
    if record.get("program") != "lbdem":
        raise ReadError(p, f"has program {record.get('program')!r}, not 'lbdem': not an lbdem run record")
    return record
