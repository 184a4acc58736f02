#!/usr/bin/python3
"""ParaView export of a recorded run (rods_analysis/export_tool.py; installed as rods-export-vtk)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from rods_analysis import commands  # noqa: E402  (standard library only)

if __name__ == "__main__":
    sys.exit(commands.export_vtk())
