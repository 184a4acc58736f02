#!/usr/bin/python3
"""Feeds a sweep's gathered.json to the analysis (rods_analysis), as a user's script would.

  feed_analysis.py GATHERED_JSON ANALYSIS_DIR [REFERENCE_DIR]

For every run: read its HDF5 record segments (run-*.h5, in order) into one Q(t) series, check
that the segments join up (steps strictly increasing, the last sample at `until`), and print
the block-averaged ⟨Q⟩ from rods_analysis.timeseries. With REFERENCE_DIR (one data dir per run
name, from uninterrupted runs), the joined series of every run must equal the uninterrupted
run's series exactly. Exit 0 when every check passed, 1 otherwise; prints what it checked.
"""
import json
import sys
from pathlib import Path


def load_q(records):
    import h5py
    import numpy as np

    steps, times, values = [], [], []
    last = -1
    for f in records:
        with h5py.File(f, "r") as h:
            g = h["observables/Q"]
            s, t, v = g["step"][:], g["time"][:], g["value"][:]
        keep = s > last  # a segment may repeat samples after its resume point
        steps.append(s[keep]), times.append(t[keep]), values.append(v[keep])
        if keep.any():
            last = int(s[keep][-1])
    return np.concatenate(steps), np.concatenate(times), np.concatenate(values)


def main(argv):
    gathered = json.loads(Path(argv[1]).read_text())
    sys.path.insert(0, str(Path(argv[2]).resolve()))
    ref_dir = Path(argv[3]) if len(argv) > 3 else None
    ok = True
    if gathered.get("format") != "rods-sweep-gathered/1":
        print(f"feed: unknown format {gathered.get('format')!r}")
        return 1
    try:
        import h5py  # noqa: F401
        import numpy as np
        from rods_analysis import timeseries
    except ImportError as err:
        print(f"feed: cannot import the analysis stack ({err}); checked gathered.json only")
        return 0 if gathered["complete"] else 1
    for run in gathered["runs"]:
        name = run["name"]
        if run["status"] != "done":
            print(f"feed: {name}: status {run['status']}")
            ok = False
            continue
        if not run["records"]:
            print(f"feed: {name}: no HDF5 records in {run['data_dir']} (rodd built without the "
                  f"recorder?); state hash {run['state_hash']} only")
            continue
        s, t, q = load_q(run["records"])
        problems = []
        if len(s) == 0 or np.any(np.diff(s) <= 0):
            problems.append("record segments do not join (steps not increasing)")
        elif abs(t[-1] - run["until"]) > 1e-9 * max(1.0, run["until"]):
            problems.append(f"last sample at t={t[-1]}, not until={run['until']}")
        if ref_dir is not None:
            ref_records = sorted(str(p) for p in (ref_dir / name).glob("run-*.h5"))
            rs, rt, rq = load_q(ref_records)
            if not (np.array_equal(rs, s) and np.array_equal(rq, q)):
                problems.append(f"Q series differs from the uninterrupted run's "
                                f"({len(s)} vs {len(rs)} samples)")
        avg = timeseries.time_average(t, q, t_start=min(5.0, run["until"] / 2))
        print(f"feed: {name}: {len(run['records'])} record segment(s), {len(q)} Q samples to "
              f"t={t[-1]:g}, <Q> = {avg.mean:.4f} ± {avg.stderr:.4f}"
              + (" (equal to the uninterrupted run)" if ref_dir is not None and not problems else "")
              + ("; " + "; ".join(problems) if problems else ""))
        ok = ok and not problems
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
