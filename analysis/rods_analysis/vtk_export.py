"""ParaView export: one ``.vtp`` (VTK XML PolyData) per snapshot and a ``.pvd`` collection.

Each rod is one polygon cell, its capsule outline (``picture.capsule_outlines``), with the
per-rod data as cell data: id, parent_id, length, phi (angle of the axis to z, degrees),
orientation, velocity, speed, angular_velocity, growth_rate, division_length, birth_time, and
the virial components. The channel (side walls as lines, open ends as lines) is a separate
``channel.vtp`` listed as part 1 of every time step. Coordinates: VTK (X, Y, Z) = (x, z, 0),
so vectors are (v_x, v_z, 0).

    from rods_analysis import reader, vtk_export
    with reader.open_run("D") as run:
        pvd = vtk_export.export_run(run, "D/paraview")   # open D/paraview/rods.pvd in ParaView

ASCII XML, written with the standard library only (no VTK needed to write).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import List, Optional, Sequence

import numpy as np

from . import picture

ARC_POINTS = 9  # per cap (odd: the tip is one of them), 18 points per rod


def _data_array(parent: ET.Element, name: str, values: np.ndarray, components: int = 1,
                vtk_type: str = "Float64") -> None:
    arr = ET.SubElement(parent, "DataArray", type=vtk_type, Name=name, format="ascii")
    if components > 1:
        arr.set("NumberOfComponents", str(components))
    flat = np.asarray(values).reshape(-1)
    if vtk_type.startswith("Int"):
        arr.text = " ".join(str(int(v)) for v in flat)
    else:
        arr.text = " ".join(repr(float(v)) for v in flat)


def _polydata(points: np.ndarray, polys: Optional[List[np.ndarray]] = None,
              lines: Optional[List[np.ndarray]] = None) -> ET.ElementTree:
    root = ET.Element("VTKFile", type="PolyData", version="1.0", byte_order="LittleEndian",
                      header_type="UInt64")
    pd = ET.SubElement(root, "PolyData")
    polys = polys or []
    lines = lines or []
    piece = ET.SubElement(pd, "Piece", NumberOfPoints=str(len(points)), NumberOfVerts="0",
                          NumberOfLines=str(len(lines)), NumberOfStrips="0",
                          NumberOfPolys=str(len(polys)))
    pts = ET.SubElement(piece, "Points")
    _data_array(pts, "Points", points, 3)
    for tag, cells in (("Lines", lines), ("Polys", polys)):
        el = ET.SubElement(piece, tag)
        conn = np.concatenate(cells) if cells else np.empty(0, dtype=np.int64)
        offsets = np.cumsum([len(c) for c in cells]) if cells else np.empty(0, dtype=np.int64)
        _data_array(el, "connectivity", conn, vtk_type="Int64")
        _data_array(el, "offsets", offsets, vtk_type="Int64")
    ET.SubElement(piece, "PointData")
    ET.SubElement(piece, "CellData")
    return ET.ElementTree(root)


def frame_polydata(frame, length_includes_caps: bool = True) -> ET.ElementTree:
    """The VTK XML tree of one snapshot (a reader.Frame)."""
    n = frame.n
    outline = picture.capsule_outlines(frame.position, frame.orientation,
                                       picture.half_lengths(frame.length, length_includes_caps),
                                       arc_points=ARC_POINTS)
    per = outline.shape[1] if n else 2 * ARC_POINTS
    points = np.zeros((n * per, 3))
    if n:
        points[:, :2] = outline.reshape(-1, 2)
    polys = [np.arange(i * per, (i + 1) * per) for i in range(n)]
    tree = _polydata(points, polys=polys)
    cell = tree.getroot().find("PolyData/Piece/CellData")
    cell.set("Scalars", "phi")
    cell.set("Vectors", "velocity")

    def vec3(a):
        out = np.zeros((n, 3))
        out[:, :2] = np.asarray(a).reshape(n, 2)
        return out

    _data_array(cell, "id", frame.id, vtk_type="Int64")
    _data_array(cell, "parent_id", frame.parent_id, vtk_type="Int64")
    _data_array(cell, "phi", picture.axis_angle_to_z(frame.orientation))
    _data_array(cell, "length", frame.length)
    _data_array(cell, "orientation", vec3(frame.orientation), 3)
    _data_array(cell, "velocity", vec3(frame.velocity), 3)
    _data_array(cell, "speed", np.hypot(frame.velocity[:, 0], frame.velocity[:, 1]) if n else np.empty(0))
    _data_array(cell, "angular_velocity", frame.angular_velocity)
    _data_array(cell, "growth_rate", frame.growth_rate)
    _data_array(cell, "division_length", frame.division_length)
    _data_array(cell, "birth_time", frame.birth_time)
    w = np.asarray(frame.virial).reshape(n, 2, 2)
    for a, ai in (("x", 0), ("z", 1)):
        for b, bi in (("x", 0), ("z", 1)):
            _data_array(cell, f"virial_{a}{b}", w[:, ai, bi])
    return tree


def channel_polydata(Lx: float, Lz: float) -> ET.ElementTree:
    """Side walls and open ends of the channel as four lines."""
    hx, L = 0.5 * Lx, 0.5 * Lz
    points = np.array([[-hx, -L, 0], [-hx, L, 0], [hx, -L, 0], [hx, L, 0]], dtype=float)
    lines = [np.array([0, 1]), np.array([2, 3]), np.array([0, 2]), np.array([1, 3])]
    tree = _polydata(points, lines=lines)
    cell = tree.getroot().find("PolyData/Piece/CellData")
    _data_array(cell, "kind", np.array([0, 0, 1, 1]), vtk_type="Int64")  # 0 wall, 1 open end
    return tree


def _write(tree: ET.ElementTree, path: str) -> None:
    ET.indent(tree, space=" ")
    tree.write(path, encoding="utf-8", xml_declaration=True)


def export_run(run, directory: str, start: int = 0, stop: Optional[int] = None, every: int = 1,
               name: str = "rods") -> str:
    """Writes <directory>/<name>_NNNNN.vtp for snapshots [start, stop) with a stride, the
    channel and <directory>/<name>.pvd; returns the .pvd path."""
    os.makedirs(directory, exist_ok=True)
    p = run.parameters(-1)
    caps = bool(p.get("length_includes_caps", True))
    _write(channel_polydata(p["Lx"], p["Lz"]), os.path.join(directory, "channel.vtp"))
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for k, frame in enumerate(run.snapshots(start, stop, every)):
        file_name = f"{name}_{k:05d}.vtp"
        _write(frame_polydata(frame, caps), os.path.join(directory, file_name))
        for part, f in ((0, file_name), (1, "channel.vtp")):
            ET.SubElement(coll, "DataSet", timestep=repr(float(frame.time)), group="",
                          part=str(part), file=f)
    pvd = os.path.join(directory, f"{name}.pvd")
    _write(ET.ElementTree(root), pvd)
    return pvd


def check_vtp(path: str) -> dict:
    """Schema-level check of a .vtp written here: parses the XML, checks the piece's counts
    against its arrays. Returns {'points': P, 'polys': C, 'cell_arrays': [names]}; raises
    ValueError naming what is inconsistent."""
    root = ET.parse(path).getroot()
    if root.get("type") != "PolyData":
        raise ValueError(f"{path}: VTKFile type is {root.get('type')!r}, not 'PolyData'")
    piece = root.find("PolyData/Piece")
    n_points, n_polys = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfPolys"))
    n_lines = int(piece.get("NumberOfLines"))
    pts = piece.find("Points/DataArray")
    if len((pts.text or "").split()) != 3 * n_points:
        raise ValueError(f"{path}: {n_points} points declared, coordinates do not match")
    for tag, count in (("Polys", n_polys), ("Lines", n_lines)):
        offsets = piece.find(f"{tag}/DataArray[@Name='offsets']")
        conn = piece.find(f"{tag}/DataArray[@Name='connectivity']")
        off = [int(v) for v in (offsets.text or "").split()]
        cn = [int(v) for v in (conn.text or "").split()]
        if len(off) != count or (off and off[-1] != len(cn)) or any(c >= n_points for c in cn):
            raise ValueError(f"{path}: {tag} offsets/connectivity do not match {count} cells")
    names = []
    for arr in piece.findall("CellData/DataArray"):
        comps = int(arr.get("NumberOfComponents", "1"))
        if len((arr.text or "").split()) != comps * (n_polys + n_lines):
            raise ValueError(f"{path}: cell array {arr.get('Name')} has the wrong length")
        names.append(arr.get("Name"))
    return {"points": n_points, "polys": n_polys, "cell_arrays": names}


def check_pvd(path: str) -> List[dict]:
    """Parses a .pvd; every referenced file must exist. Returns the DataSet entries."""
    root = ET.parse(path).getroot()
    if root.get("type") != "Collection":
        raise ValueError(f"{path}: VTKFile type is {root.get('type')!r}, not 'Collection'")
    out = []
    for ds in root.findall("Collection/DataSet"):
        f = os.path.join(os.path.dirname(path), ds.get("file"))
        if not os.path.isfile(f):
            raise ValueError(f"{path}: {ds.get('file')} is missing")
        out.append(dict(ds.attrib))
    return out


__all__: Sequence[str] = ["export_run", "frame_polydata", "channel_polydata", "check_vtp", "check_pvd"]
