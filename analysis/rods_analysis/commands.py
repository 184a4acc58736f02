"""The console commands of the analysis package (pyproject.toml's [project.scripts]) and of the
scripts beside it. This module uses the standard library only, so that a Python without numpy
gets a one-line hint instead of an ImportError traceback:

    rods-read RUN            the run's segments, observables, snapshots, lineage and journal
    rods-render RUN ...      a snapshot as a PNG, or movie frames (render_tool.py)
    rods-export-vtk RUN ...  ParaView files (export_tool.py)
    rods-client ...          the protocol client (proto/python/rods_client.py)
"""

import argparse
import importlib
import os
import sys

kScientificStack = ("numpy", "h5py", "matplotlib")
kDebianPackage = {"numpy": "python3-numpy", "scipy": "python3-scipy", "h5py": "python3-h5py",
                  "matplotlib": "python3-matplotlib", "vtkmodules": "python3-vtk9"}


def require(modules=kScientificStack) -> None:
    """Exits with a one-line hint when a module the command needs is missing."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            tool = os.path.basename(sys.argv[0]) or "rods"
            sys.exit(f"{tool}: {sys.executable} has no {name}; run it with /usr/bin/python3 (deploy/setup.sh "
                     f"installs {kDebianPackage.get(name, name)}), or install the package into a venv made "
                     "with --system-site-packages (analysis/README.md)")


def read(argv=None) -> int:
    require(("numpy", "h5py"))
    from . import reader

    ap = argparse.ArgumentParser(description="What a recorded run holds (the HDF5 record of rodd).")
    ap.add_argument("run", help="run directory (rodd --data-dir)")
    args = ap.parse_args(argv)
    try:
        with reader.open_run(args.run) as run:
            print(run.summary())
    except reader.RecordError as err:
        print(f"rods-read: {err}", file=sys.stderr)
        return 1
    return 0


def render(argv=None) -> int:
    require()
    from . import render_tool

    return render_tool.main(argv)


def export_vtk(argv=None) -> int:
    require(kScientificStack + ("vtkmodules",))
    from . import export_tool

    return export_tool.main(argv)


def client(argv=None) -> int:
    import rods_client  # stdlib only; a top-level module of the package (analysis/rods_client.py)

    return rods_client.main(argv)
