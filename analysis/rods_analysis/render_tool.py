"""Pictures of a recorded run: a snapshot as a PNG, or movie frames for a range of snapshots.

    rods-render RUN_DIR          (or /usr/bin/python3 analysis/render.py RUN_DIR): the last snapshot -> RUN_DIR/snapshot.png
    /usr/bin/python3 analysis/render.py RUN_DIR -s 10 -o t10.png      # snapshot 10
    /usr/bin/python3 analysis/render.py RUN_DIR --frames 0: --out-dir frames/   # every snapshot
    ffmpeg -framerate 10 -i frames/frame_%05d.png -pix_fmt yuv420p movie.mp4

Rods are capsules coloured by the angle of their axis to the channel axis (a cyclic map, with a
colour key); walls solid, open ends dashed; time, N and Q in the title.
"""

import argparse
import os
import sys

from . import picture, reader


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="run directory (rodd --data-dir)")
    ap.add_argument("-s", "--snapshot", type=int, default=-1, help="snapshot index (default -1: the last)")
    ap.add_argument("-o", "--output", help="PNG to write (default RUN/snapshot.png)")
    ap.add_argument("--frames", help="movie frames for snapshots START:STOP[:EVERY] (e.g. 0: for all)")
    ap.add_argument("--out-dir", help="directory of the movie frames (default RUN/frames)")
    ap.add_argument("--size", default="1200x800", help="picture size in pixels, WIDTHxHEIGHT")
    ap.add_argument("--dpi", type=int, default=100)
    args = ap.parse_args(argv)
    try:
        size = picture.parse_size(args.size)
        with reader.open_run(args.run) as run:
            count = run.snapshot_count()
            if count == 0:
                print(f"render: {args.run} holds no snapshots yet (snapshot_interval = "
                      f"{run.parameters(-1).get('snapshot_interval')})", file=sys.stderr)
                return 1
            if args.frames:
                start, stop, every = picture.frame_range(args.frames)
                out_dir = args.out_dir or os.path.join(args.run, "frames")
                paths = picture.render_frames(run, out_dir, start, stop, every, size, args.dpi)
                print(f"{len(paths)} frames in {out_dir} ({paths[0] if paths else '-'} ...)")
            else:
                if not -count <= args.snapshot < count:
                    print(f"render: snapshot {args.snapshot} out of range; the run holds {count}",
                          file=sys.stderr)
                    return 1
                out = args.output or os.path.join(args.run, "snapshot.png")
                print(picture.render_snapshot(run, args.snapshot, out, size, args.dpi))
    except (reader.RecordError, ValueError) as err:
        print(f"render: {err}", file=sys.stderr)
        return 1
    return 0
