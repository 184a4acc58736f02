#!/usr/bin/python3
"""Pictures of a recorded run (rods_analysis/render_tool.py; installed as rods-render)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from rods_analysis import commands  # noqa: E402  (standard library only)

if __name__ == "__main__":
    sys.exit(commands.render())
