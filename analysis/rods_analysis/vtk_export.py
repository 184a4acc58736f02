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

Written by VTK's own XML writer (python3-vtk9): binary, appended and zlib-compressed, about 125
KB per frame of 550 rods where ASCII with 17 digits per value took 570 KB (17 MB for 30
frames), and exactly what ParaView reads. The .pvd collection is plain XML.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import List, Optional, Sequence

import numpy as np

from . import picture

try:
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLPolyDataWriter
except ImportError as _err:  # reported when an export is asked for, with the fix
    _vtk_missing = _err
else:
    _vtk_missing = None

ARC_POINTS = 9  # per cap (odd: the tip is one of them), 18 points per rod


def _require_vtk() -> None:
    if _vtk_missing is not None:
        raise ValueError(f"the ParaView export needs VTK's Python modules ({_vtk_missing}): install "
                         "python3-vtk9 (deploy/setup.sh does) and run with /usr/bin/python3")


def _add_array(data, name: str, values: np.ndarray, components: int = 1, integer: bool = False) -> None:
    flat = np.ascontiguousarray(np.asarray(values, dtype=np.int64 if integer else np.float64).reshape(-1, components))
    arr = numpy_support.numpy_to_vtk(flat, deep=True)
    arr.SetName(name)
    data.AddArray(arr)


def _cells(cells: List[np.ndarray]):
    """A vtkCellArray from a list of point-index arrays (offsets + connectivity)."""
    offsets = np.concatenate([[0], np.cumsum([len(c) for c in cells])]).astype(np.int64)
    conn = np.concatenate(cells).astype(np.int64) if cells else np.empty(0, dtype=np.int64)
    array = vtkCellArray()
    array.SetData(numpy_support.numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_support.numpy_to_vtkIdTypeArray(conn, deep=True))
    return array


def _polydata(points: np.ndarray, polys: Optional[List[np.ndarray]] = None,
              lines: Optional[List[np.ndarray]] = None):
    _require_vtk()
    poly = vtkPolyData()
    pts = vtkPoints()
    # The outline points are for drawing: float32 (1e-5 d at the walls of a 55 d channel) halves
    # the largest array; the rods' own data stay float64, exact.
    pts.SetData(numpy_support.numpy_to_vtk(np.ascontiguousarray(points, dtype=np.float32), deep=True))
    poly.SetPoints(pts)
    poly.SetPolys(_cells(polys or []))
    poly.SetLines(_cells(lines or []))
    return poly


def frame_polydata(frame, length_includes_caps: bool = True):
    """The vtkPolyData of one snapshot (a reader.Frame): a capsule polygon per rod."""
    n = frame.n
    outline = picture.capsule_outlines(frame.position, frame.orientation,
                                       picture.half_lengths(frame.length, length_includes_caps),
                                       arc_points=ARC_POINTS)
    per = outline.shape[1] if n else 2 * ARC_POINTS
    points = np.zeros((n * per, 3))
    if n:
        points[:, :2] = outline.reshape(-1, 2)
    poly = _polydata(points, polys=[np.arange(i * per, (i + 1) * per) for i in range(n)])
    cell = poly.GetCellData()

    def vec3(a):
        out = np.zeros((n, 3))
        out[:, :2] = np.asarray(a).reshape(n, 2)
        return out

    _add_array(cell, "id", frame.id, integer=True)
    _add_array(cell, "parent_id", frame.parent_id, integer=True)
    _add_array(cell, "phi", picture.axis_angle_to_z(frame.orientation))
    _add_array(cell, "length", frame.length)
    _add_array(cell, "orientation", vec3(frame.orientation), 3)
    _add_array(cell, "velocity", vec3(frame.velocity), 3)
    _add_array(cell, "speed", np.hypot(frame.velocity[:, 0], frame.velocity[:, 1]) if n else np.empty(0))
    _add_array(cell, "angular_velocity", frame.angular_velocity)
    _add_array(cell, "growth_rate", frame.growth_rate)
    _add_array(cell, "division_length", frame.division_length)
    _add_array(cell, "birth_time", frame.birth_time)
    w = np.asarray(frame.virial).reshape(n, 2, 2)
    for a, ai in (("x", 0), ("z", 1)):
        for b, bi in (("x", 0), ("z", 1)):
            _add_array(cell, f"virial_{a}{b}", w[:, ai, bi])
    cell.SetActiveScalars("phi")
    cell.SetActiveVectors("velocity")
    return poly


def channel_polydata(Lx: float, Lz: float):
    """Side walls and open ends of the channel as four lines."""
    hx, L = 0.5 * Lx, 0.5 * Lz
    points = np.array([[-hx, -L, 0], [-hx, L, 0], [hx, -L, 0], [hx, L, 0]], dtype=float)
    lines = [np.array([0, 1]), np.array([2, 3]), np.array([0, 2]), np.array([1, 3])]
    poly = _polydata(points, lines=lines)
    _add_array(poly.GetCellData(), "kind", np.array([0, 0, 1, 1]), integer=True)  # 0 wall, 1 open end
    return poly


def _write_vtp(poly, path: str) -> None:
    writer = vtkXMLPolyDataWriter()
    writer.SetFileName(path)
    writer.SetInputData(poly)
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()  # raw binary, not base64
    writer.SetCompressorTypeToZLib()
    writer.SetHeaderTypeToUInt64()
    if writer.Write() != 1:
        raise ValueError(f"VTK could not write {path}")


def _write_xml(tree: ET.ElementTree, path: str) -> None:
    ET.indent(tree, space=" ")
    tree.write(path, encoding="utf-8", xml_declaration=True)


def export_run(run, directory: str, start: int = 0, stop: Optional[int] = None, every: int = 1,
               name: str = "rods") -> str:
    """Writes <directory>/<name>_NNNNN.vtp for snapshots [start, stop) with a stride, the
    channel and <directory>/<name>.pvd; returns the .pvd path."""
    os.makedirs(directory, exist_ok=True)
    p = run.parameters(-1)
    caps = bool(p.get("length_includes_caps", True))
    _require_vtk()
    _write_vtp(channel_polydata(p["Lx"], p["Lz"]), os.path.join(directory, "channel.vtp"))
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for k, frame in enumerate(run.snapshots(start, stop, every)):
        file_name = f"{name}_{k:05d}.vtp"
        _write_vtp(frame_polydata(frame, caps), os.path.join(directory, file_name))
        for part, f in ((0, file_name), (1, "channel.vtp")):
            ET.SubElement(coll, "DataSet", timestep=repr(float(frame.time)), group="",
                          part=str(part), file=f)
    pvd = os.path.join(directory, f"{name}.pvd")
    _write_xml(ET.ElementTree(root), pvd)
    return pvd


def check_vtp(path: str) -> dict:
    """Reads a .vtp back with VTK's reader and checks it: cells against their point indices,
    every cell array one tuple per cell. Returns {'points': P, 'polys': C, 'cell_arrays':
    [names], 'compressed': bool}; raises ValueError naming what is wrong."""
    _require_vtk()
    with open(path, "rb") as f:
        head = f.read(1 << 16).decode("latin-1").split("<AppendedData", 1)[0]
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    poly = reader.GetOutput()
    if reader.GetErrorCode() != 0 or poly is None:
        raise ValueError(f"{path}: VTK cannot read it")
    n_points, n_cells = poly.GetNumberOfPoints(), poly.GetNumberOfCells()
    for cells in (poly.GetPolys(), poly.GetLines()):
        conn = numpy_support.vtk_to_numpy(cells.GetConnectivityArray())
        if conn.size and conn.max() >= n_points:
            raise ValueError(f"{path}: a cell refers to a point beyond the {n_points} there are")
    data = poly.GetCellData()
    names = []
    for k in range(data.GetNumberOfArrays()):
        arr = data.GetArray(k)
        if arr.GetNumberOfTuples() != n_cells:
            raise ValueError(f"{path}: cell array {arr.GetName()} has {arr.GetNumberOfTuples()} "
                             f"tuples for {n_cells} cells")
        names.append(arr.GetName())
    return {"points": n_points, "polys": poly.GetNumberOfPolys(), "cell_arrays": names,
            "compressed": 'compressor="vtkZLibDataCompressor"' in head and 'format="appended"' in head}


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
