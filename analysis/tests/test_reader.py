"""The reader on constructed segment files: stitching of segments after restarts (including a
fallback to an older checkpoint), rows of a file cut mid-block, padded frames, lineage and
journal, errors; pictures and the ParaView export of a constructed run.

The files are written here with h5py in the recorder's layout (engine/rods/recorder.hpp), so
each rule is tested with known answers; test_recording_e2e.py (tests/recording) reads files
the real rodd wrote.
"""

import os
import shutil
import tempfile
import unittest

import h5py
import numpy as np

from rods_analysis import picture, reader, vtk_export

DT = 2e-4
SAMPLE_STEPS = 500  # Δt_s = 0.1


def _rows(group, name, data, fill, unit=None):
    data = np.asarray(data)
    ds = group.create_dataset(name, data=data, maxshape=(None,) + data.shape[1:],
                              chunks=True, fillvalue=fill)
    if unit is not None:
        ds.attrs["unit"] = unit
    return ds


def write_segment(path, index, start_step, steps, frames=(), lineage=(), journal=(),
                  q_of=lambda s: s * 1e-6, params=None):
    """A segment in the recorder's layout. `steps`: sample steps; `frames`: (step, ids,
    positions, thetas, lengths); `lineage`: (id, parent, birth, death_step, fate)."""
    params = dict(Lx=20.0, Lz=20.0, ell0=4.0, length_includes_caps=True, snapshot_interval=1.0,
                  **(params or {}))
    steps = np.asarray(steps, dtype=np.int64)
    with h5py.File(path, "w", libver="latest") as f:
        f.create_group("h5md").attrs["version"] = [1, 1]
        seg = f.create_group("segment")
        seg.attrs["index"] = index
        seg.attrs["start_step"] = start_step
        seg.attrs["start_time"] = start_step * DT
        seg.attrs["restart_from"] = "" if index == 0 else f"ckpt-{start_step}"
        par = f.create_group("parameters")
        par.attrs["toml"] = "Lx = 20.0\n"
        for k, v in params.items():
            par.create_dataset(k, data=v)
        obs = f.create_group("observables")
        for name, values, unit in (("Q", [q_of(s) for s in steps], "1"),
                                   ("n_rods", [s // SAMPLE_STEPS for s in steps], "1")):
            g = obs.create_group(name)
            _rows(g, "step", steps, -1)
            _rows(g, "time", steps * DT, np.nan, "time")
            _rows(g, "value", np.asarray(values), -1 if name == "n_rods" else np.nan, unit)
        obs.create_dataset("stress_grid_x", data=np.arange(3.0))
        rods = f.create_group("particles/rods")
        width = max([len(fr[1]) for fr in frames], default=0)
        cols = {k: [] for k in ("id", "parent_id", "position", "orientation", "velocity", "length",
                                "angular_velocity", "growth_rate", "division_length",
                                "birth_time", "virial")}
        for _, ids, pos, theta, length in frames:
            n, pad = len(ids), width - len(ids)
            u = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
            cols["id"].append(np.concatenate([ids, -np.ones(pad, np.int64)]))
            cols["parent_id"].append(-np.ones(width, np.int64))
            for k, v in (("position", pos), ("orientation", u), ("velocity", np.zeros((n, 2)))):
                cols[k].append(np.concatenate([v, np.full((pad, 2), np.nan)]))
            for k, v in (("length", length), ("angular_velocity", np.zeros(n)),
                         ("growth_rate", np.ones(n)), ("division_length", 2 * length),
                         ("birth_time", np.zeros(n))):
                cols[k].append(np.concatenate([v, np.full(pad, np.nan)]))
            cols["virial"].append(np.concatenate([np.zeros((n, 2, 2)), np.full((pad, 2, 2), np.nan)]))
        fsteps = np.array([fr[0] for fr in frames], dtype=np.int64)
        inner = {"position": (2,), "orientation": (2,), "velocity": (2,), "virial": (2, 2)}
        for k, v in cols.items():
            g = rods.create_group(k)
            data = np.array(v) if v else np.empty((0, 0) + inner.get(k, ()),
                                                  dtype=np.int64 if "id" in k else float)
            _rows(g, "value", data, -1 if "id" in k else np.nan, "1")
            _rows(g, "step", fsteps, -1)
            _rows(g, "time", fsteps * DT, np.nan, "time")
        lin = f.create_group("lineage")
        cols_l = list(zip(*lineage)) if lineage else [[], [], [], [], []]
        _rows(lin, "id", np.array(cols_l[0], np.int64), -1)
        _rows(lin, "parent_id", np.array(cols_l[1], np.int64), -1)
        _rows(lin, "birth_time", np.array(cols_l[2], float), np.nan)
        _rows(lin, "death_step", np.array(cols_l[3], np.int64), -1)
        _rows(lin, "death_time", np.array(cols_l[3], float) * DT, np.nan)
        _rows(lin, "fate", np.array(cols_l[4], np.int8), 0)
        jr = f.create_group("journal")
        _rows(jr, "step", np.array([j[0] for j in journal], np.int64), -1)
        _rows(jr, "time", np.array([j[0] * DT for j in journal]), np.nan)
        _rows(jr, "value", np.array([j[1].encode() for j in journal], dtype="S64"), b"")


def frame_at(step, n, rng):
    ids = np.arange(n, dtype=np.int64) + step
    pos = np.column_stack([rng.uniform(-8, 8, n), rng.uniform(-8, 8, n)])
    return (step, ids, pos, rng.uniform(-np.pi, np.pi, n), rng.uniform(4, 8, n))


class RunDir(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="rods-reader-test-")
        self.rng = np.random.default_rng(5)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def seg(self, k, *args, **kw):
        write_segment(os.path.join(self.dir, f"run-{k:04d}.h5"), k, *args, **kw)


class StitchingTest(RunDir):
    def test_one_segment_is_read_as_written(self):
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS)
        with reader.open_run(self.dir) as run:
            q = run.observable("Q")
            np.testing.assert_array_equal(q.step, np.arange(1, 11) * SAMPLE_STEPS)
            np.testing.assert_allclose(q.time, q.step * DT)
            self.assertEqual(q.unit, "1")
            self.assertEqual(len(run.segments), 1)

    def test_restart_supersedes_rows_written_after_the_checkpoint(self):
        # Segment 0 ran to step 5000 but was killed; the restart resumed from the checkpoint at
        # step 3000, so segment 0's rows 3500..5000 are superseded by segment 1's.
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS, q_of=lambda s: -1.0)
        self.seg(1, 3000, np.arange(7, 13) * SAMPLE_STEPS, q_of=lambda s: 1.0)
        with reader.open_run(self.dir) as run:
            q = run.observable("Q")
            np.testing.assert_array_equal(q.step, np.arange(1, 13) * SAMPLE_STEPS)
            np.testing.assert_array_equal(q.value, [-1.0] * 6 + [1.0] * 6)
            self.assertEqual(run.segments[0].keep_until, 3000)
            self.assertIsNone(run.segments[1].keep_until)

    def test_fallback_to_an_older_checkpoint_drops_both_later_pieces(self):
        # seg 1 resumed from 4000 and was killed; its newest checkpoint was damaged, so seg 2
        # resumed from 2000: seg 0 keeps ≤ 2000, seg 1 nothing, seg 2 everything.
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS, q_of=lambda s: 0.0)
        self.seg(1, 4000, np.arange(9, 12) * SAMPLE_STEPS, q_of=lambda s: 1.0)
        self.seg(2, 2000, np.arange(5, 9) * SAMPLE_STEPS, q_of=lambda s: 2.0)
        with reader.open_run(self.dir) as run:
            q = run.observable("Q")
            np.testing.assert_array_equal(q.step, np.arange(1, 9) * SAMPLE_STEPS)
            np.testing.assert_array_equal(q.value, [0.0] * 4 + [2.0] * 4)

    def test_a_cut_block_contributes_only_complete_rows(self):
        # As after a kill mid-block: `step` is ahead of `value` by two rows, and its last row
        # is still the fill value.
        path = os.path.join(self.dir, "run-0000.h5")
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS)
        with h5py.File(path, "a") as f:
            g = f["observables/Q"]
            g["value"].resize((8,))
            g["step"].resize((11,))
            g["time"].resize((11,))
        with reader.open_run(self.dir) as run:
            q = run.observable("Q")
            np.testing.assert_array_equal(q.step, np.arange(1, 9) * SAMPLE_STEPS)

    def test_rows_with_the_fill_step_are_dropped(self):
        path = os.path.join(self.dir, "run-0000.h5")
        self.seg(0, 0, np.arange(1, 6) * SAMPLE_STEPS)
        with h5py.File(path, "a") as f:
            for k in ("step", "time", "value"):
                f[f"observables/Q/{k}"].resize((6,))
        with reader.open_run(self.dir) as run:
            self.assertEqual(len(run.observable("Q")), 5)


class SnapshotTest(RunDir):
    def test_frames_have_their_own_number_of_rods(self):
        frames = [frame_at(5000 * k, n, self.rng) for k, n in ((1, 3), (2, 7), (3, 5))]
        self.seg(0, 0, np.arange(1, 31) * SAMPLE_STEPS, frames=frames)
        with reader.open_run(self.dir) as run:
            self.assertEqual(run.snapshot_count(), 3)
            got = list(run.snapshots())
            self.assertEqual([f.n for f in got], [3, 7, 5])
            for f, (step, ids, pos, theta, length) in zip(got, frames):
                self.assertEqual(f.step, step)
                np.testing.assert_array_equal(f.id, ids)
                np.testing.assert_array_equal(f.position, pos)
                np.testing.assert_allclose(f.theta, theta, atol=1e-12)
                self.assertEqual(f.virial.shape, (f.n, 2, 2))
            self.assertEqual(run.snapshot(-1).step, 15000)
            np.testing.assert_array_equal(run.snapshot_steps(), [5000, 10000, 15000])

    def test_frames_are_stitched_like_series(self):
        self.seg(0, 0, np.arange(1, 31) * SAMPLE_STEPS,
                 frames=[frame_at(5000 * k, 4, self.rng) for k in (1, 2, 3)])
        self.seg(1, 10000, np.arange(21, 41) * SAMPLE_STEPS,
                 frames=[frame_at(5000 * k, 6, self.rng) for k in (3, 4)])
        with reader.open_run(self.dir) as run:
            np.testing.assert_array_equal(run.snapshot_steps(), [5000, 10000, 15000, 20000])
            self.assertEqual([f.n for f in run.snapshots()], [4, 4, 6, 6])
            self.assertEqual([f.index for f in run.snapshots(1, None, 2)], [1, 3])


class LineageJournalTest(RunDir):
    def test_lineage_and_journal(self):
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS,
                 lineage=[(1, -1, 0.0, 900, 1), (2, -1, 0.0, 2500, 2), (7, 1, 0.18, 4000, 3)],
                 journal=[(1000, '{"command":"set"}'), (4500, '{"command":"late"}')])
        self.seg(1, 3000, np.arange(7, 13) * SAMPLE_STEPS,
                 lineage=[(7, 1, 0.18, 4000, 3)])
        with reader.open_run(self.dir) as run:
            lin = run.lineage()
            np.testing.assert_array_equal(lin["id"], [1, 2, 7])
            self.assertEqual(list(lin["fate"]), ["divided", "exited_low", "exited_high"])
            journal = run.journal()
            self.assertEqual([j["step"] for j in journal], [1000])
            self.assertEqual(journal[0]["command"], '{"command":"set"}')


class ListingAndErrorsTest(RunDir):
    def test_summary_names_what_the_run_holds(self):
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS, frames=[frame_at(5000, 3, self.rng)])
        with reader.open_run(self.dir) as run:
            text = run.summary()
            self.assertIn("Q", text)
            self.assertIn("n_rods", text)
            self.assertIn("snapshots: 1", text)
            self.assertEqual(sorted(run.observable_names()), sorted(["Q", "n_rods", ] + [
                n for n in run.observable_names() if n not in ("Q", "n_rods")]))
            self.assertEqual(run.parameters()["Lx"], 20.0)
            np.testing.assert_array_equal(run.static("stress_grid_x"), [0, 1, 2])

    def test_an_empty_directory_says_what_is_missing(self):
        with self.assertRaises(reader.RecordError) as ctx:
            reader.open_run(self.dir)
        self.assertIn("run-0000.h5", str(ctx.exception))

    def test_an_unknown_observable_lists_the_known_ones(self):
        self.seg(0, 0, np.arange(1, 4) * SAMPLE_STEPS)
        with reader.open_run(self.dir) as run:
            with self.assertRaises(KeyError) as ctx:
                run.observable("Qq")
            self.assertIn("n_rods", str(ctx.exception))

    def test_a_foreign_file_is_rejected_by_name(self):
        with h5py.File(os.path.join(self.dir, "run-0000.h5"), "w") as f:
            f.create_group("something")
        with self.assertRaises(reader.RecordError) as ctx:
            reader.open_run(self.dir)
        self.assertIn("not a rods record", str(ctx.exception))


class PictureTest(RunDir):
    def test_capsule_outline_spans_the_rod(self):
        # A rod of length 5 along z at the origin: caps at z = ±2, tips at z = ±2.5.
        out = picture.capsule_outlines([[0.0, 0.0]], [[0.0, 1.0]], picture.half_lengths([5.0]))
        self.assertEqual(out.shape, (1, 2 * picture.ARC_POINTS, 2))
        self.assertAlmostEqual(out[0, :, 1].max(), 2.5, places=12)
        self.assertAlmostEqual(out[0, :, 1].min(), -2.5, places=12)
        self.assertAlmostEqual(out[0, :, 0].max(), 0.5, places=2)

    def test_orientation_angle_is_headless(self):
        phi = picture.axis_angle_to_z([[0, 1], [0, -1], [1, 0], [-1, 0], [1, 1]])
        np.testing.assert_allclose(phi, [0, 0, 90, 90, 45], atol=1e-12)
        self.assertAlmostEqual(picture.nematic_q([[0, 1], [0, -1]]), 1.0)
        self.assertAlmostEqual(picture.nematic_q([[0, 1], [1, 0]]), 0.0)

    def test_a_snapshot_renders_at_the_requested_size(self):
        self.seg(0, 0, np.arange(1, 11) * SAMPLE_STEPS, frames=[frame_at(5000, 12, self.rng)])
        out = os.path.join(self.dir, "pic.png")
        with reader.open_run(self.dir) as run:
            picture.render_snapshot(run, -1, out, size=(640, 400))
            self.assertEqual(picture.png_size(out), (640, 400))
            self.assertGreater(os.path.getsize(out), 5000)
            paths = picture.render_frames(run, os.path.join(self.dir, "frames"), size=(320, 200))
            self.assertEqual(len(paths), 1)
            self.assertEqual(picture.png_size(paths[0]), (320, 200))

    def test_argument_parsing(self):
        self.assertEqual(picture.parse_size("800x600"), (800, 600))
        with self.assertRaises(ValueError):
            picture.parse_size("800")
        self.assertEqual(picture.frame_range("0:"), (0, None, 1))
        self.assertEqual(picture.frame_range("2:10:3"), (2, 10, 3))
        self.assertEqual(picture.frame_range("-1"), (-1, None, 1))


@unittest.skipIf(vtk_export._vtk_missing is not None, "python3-vtk9 is not installed (deploy/setup.sh installs it)")
class VtkExportTest(RunDir):
    def test_export_is_binary_compressed_and_small(self):
        # Issue 14 item 25: ASCII with 17 digits was 17 MB for 30 frames of 550 rods.
        frames = [frame_at(5000 * (k + 1), 550, self.rng) for k in range(3)]
        self.seg(0, 0, np.arange(1, 41) * SAMPLE_STEPS, frames=frames)
        out = os.path.join(self.dir, "pv")
        with reader.open_run(self.dir) as run:
            vtk_export.export_run(run, out)
        info = vtk_export.check_vtp(os.path.join(out, "rods_00002.vtp"))
        self.assertTrue(info["compressed"])
        self.assertEqual(info["polys"], 550)
        size = os.path.getsize(os.path.join(out, "rods_00002.vtp"))
        self.assertLess(size, 17e6 / 30 / 3, f"{size} bytes for one frame of 550 rods")

    def test_export_is_consistent_and_opens(self):
        frames = [frame_at(5000, 5, self.rng), frame_at(10000, 9, self.rng)]
        self.seg(0, 0, np.arange(1, 21) * SAMPLE_STEPS, frames=frames)
        out = os.path.join(self.dir, "pv")
        with reader.open_run(self.dir) as run:
            pvd = vtk_export.export_run(run, out)
        entries = vtk_export.check_pvd(pvd)
        self.assertEqual(len(entries), 4)  # two time steps, two parts each
        info = vtk_export.check_vtp(os.path.join(out, "rods_00001.vtp"))
        self.assertEqual(info["polys"], 9)
        self.assertEqual(info["points"], 9 * 2 * vtk_export.ARC_POINTS)
        self.assertIn("phi", info["cell_arrays"])
        self.assertIn("virial_xx", info["cell_arrays"])
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
        r = vtkXMLPolyDataReader()
        r.SetFileName(os.path.join(out, "rods_00001.vtp"))
        r.Update()
        self.assertEqual(r.GetOutput().GetNumberOfCells(), 9)
        self.assertEqual(r.GetOutput().GetCellData().GetArray("velocity").GetNumberOfComponents(), 3)


if __name__ == "__main__":
    unittest.main()
