"""ParaView export of a recorded run: one .vtp per snapshot (a capsule polygon per rod, per-rod
data as cell data) and a .pvd collection to open in ParaView.

    rods-export-vtk RUN_DIR      (or /usr/bin/python3 analysis/export_vtk.py RUN_DIR): RUN_DIR/paraview/rods.pvd
    /usr/bin/python3 analysis/export_vtk.py RUN_DIR -o out/ --frames 0:100:5
"""

import argparse
import os
import sys

from . import picture, reader, vtk_export


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="run directory (rodd --data-dir)")
    ap.add_argument("-o", "--out-dir", help="output directory (default RUN/paraview)")
    ap.add_argument("--frames", default="0:", help="snapshots START:STOP[:EVERY] (default all)")
    args = ap.parse_args(argv)
    try:
        start, stop, every = picture.frame_range(args.frames)
        with reader.open_run(args.run) as run:
            out = args.out_dir or os.path.join(args.run, "paraview")
            pvd = vtk_export.export_run(run, out, start, stop, every)
            print(f"{pvd} ({len(vtk_export.check_pvd(pvd)) // 2} time steps)")
    except (reader.RecordError, ValueError) as err:
        print(f"export_vtk: {err}", file=sys.stderr)
        return 1
    return 0
