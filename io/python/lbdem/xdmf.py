"""The XDMF files (snapshot_STEP.xmf, series.xmf, particles.xmf, bonds.xmf) that ParaView opens."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Tuple

from .errors import PathLike, ReadError


@dataclass
class DataItem:
    """An HDF DataItem: the HDF5 file (resolved against the .xmf's folder), the dataset path in it,
    the stated dimensions and number type."""

    file: Path
    dataset: str
    dims: Tuple[int, ...]
    number_type: str


@dataclass
class Grid:
    """One uniform grid: its name ("fluid", "particles", "bonds"), time (s; None if it has none),
    topology type, attribute names, and every HDF data item it names."""

    name: str
    time: Optional[float]
    topology: str
    attributes: List[str] = field(default_factory=list)
    items: List[DataItem] = field(default_factory=list)


def read_xdmf(path: PathLike) -> List[Grid]:
    """The uniform grids of an lbdem .xmf file in file order (a series.xmf: one per snapshot)."""
    p = Path(path)
    if not p.exists():
        raise ReadError(p, "no such file")
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as e:
        raise ReadError(p, f"is not XML: {e}") from None
    except OSError as e:
        raise ReadError(p, f"does not read: {e}") from None
    if root.tag != "Xdmf":
        raise ReadError(p, f"root element is <{root.tag}>, not <Xdmf>")
    grids = []
    for g in root.iter("Grid"):
        if g.get("GridType", "Uniform") != "Uniform":
            continue
        t = g.find("Time")
        topo = g.find("Topology")
        grid = Grid(g.get("Name", ""), float(t.get("Value")) if t is not None else None,
                    topo.get("TopologyType", "") if topo is not None else "",
                    [a.get("Name", "") for a in g.findall("Attribute")])
        for item in g.iter("DataItem"):
            if item.get("Format") != "HDF":
                continue
            ref = (item.text or "").strip()
            if ":" not in ref:
                raise ReadError(p, f"grid {grid.name}: HDF item '{ref}' is not FILE:/DATASET")
            name, dataset = ref.split(":", 1)
            grid.items.append(DataItem(p.parent / name, dataset.lstrip("/"),
                                       tuple(int(d) for d in item.get("Dimensions", "").split()),
                                       item.get("NumberType", "Float")))
        grids.append(grid)
    return grids
