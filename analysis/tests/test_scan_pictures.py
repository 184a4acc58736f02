"""The scan's pictures from constructed data: sizes, layout, rods drawn where their panel is."""

import os
import tempfile
import unittest

import matplotlib.image
import numpy as np

from rods_analysis import picture, reader, scan_pictures as sp


def frame(n, angle_to_z_deg):
    """n rods of length 4 in a column along x, all at one angle to the z axis."""
    phi = np.radians(angle_to_z_deg)
    u = np.tile([np.sin(phi), np.cos(phi)], (n, 1))   # (x, z): φ from +z towards +x
    x = np.linspace(-20, 20, n)
    pos = np.stack([x, np.zeros(n)], axis=1)
    zeros = np.zeros(n)
    return reader.Frame(0, 100, 150.0, np.arange(n), -np.ones(n, int), pos, u, np.zeros((n, 2)),
                        np.full(n, 4.0), zeros, np.ones(n), np.full(n, 8.0), zeros,
                        np.zeros((n, 2, 2)))


def panel(variant, ell0, mu, seed, f, warn=False):
    return sp.Panel(variant, ell0, mu, seed, f, 55.0, 55.0, True, "⟨Q⟩ 1 − 3.0e-05   N_c 55.0", warn)


class PicturesTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_q_timeseries(self):
        t = np.arange(1, 1501) * 0.1
        q = 1 - 1e-5 * (1 + np.sin(t))
        path = sp.q_timeseries(os.path.join(self.dir, "q_t", "r.png"), "r: done", t, q, (75, 150),
                               float(np.mean(q)))
        self.assertEqual(picture.png_size(path), sp.kQtSize)
        np.testing.assert_array_equal(sp.one_minus([1.0, 0.5, 1.5]), [sp.kFloor, 0.5, sp.kFloor])

    def test_overlay(self):
        t = np.arange(1, 101) * 0.1
        curves = [sp.Curve("v", ell0, mu, s, t, np.full(t.size, 0.9)) for ell0 in (2, 4)
                  for mu in (0, 0.8) for s in (1, 2)]
        path = sp.variant_overlay(os.path.join(self.dir, "v.png"), "v", curves)
        w, h = picture.png_size(path)
        self.assertEqual((w, h), (1200, int(100 * (2.8 * 2 + 0.7))))

    def test_contact_sheet_layout_size_and_rods(self):
        panels = [
            panel("b", 4.0, 0.45, 1, frame(30, 0.0)),      # along the channel axis: cyan
            panel("a", 2.0, 0.0, 1, frame(30, 90.0)),      # across it: red
            panel("a", 4.0, 0.8, 2, None, warn=True),      # no snapshot
        ]
        rows, cols = sp.sheet_layout(panels)
        self.assertEqual(rows, [("a", 2.0), ("a", 4.0), ("b", 4.0)])
        self.assertEqual(cols, [(0.0, 1), (0.45, 1), (0.8, 2)])
        path = sp.contact_sheet(os.path.join(self.dir, "sheet.png"), panels, "title", "note")
        size = sp.contact_sheet_size(3, 3)
        self.assertEqual(size, (2 * sp.kPadPx + 3 * sp.kPanelPx, sp.kHeaderPx + 3 * sp.kPanelPx
                                + sp.kFooterPx))
        self.assertEqual(picture.png_size(path), size)
        img = matplotlib.image.imread(path)[:, :, :3]

        def cell(r, c):
            top = sp.kHeaderPx + r * sp.kPanelPx + sp.kLabelPx
            left = sp.kPadPx + c * sp.kPanelPx
            return img[top:top + sp.kPanelPx - sp.kLabelPx, left:left + sp.kPanelPx]

        def count(block, rgb):
            return int(np.sum(np.all(np.abs(block - np.array(rgb)) < 0.1, axis=-1)))

        cyan, red = (0.0, 1.0, 1.0), (1.0, 0.0, 0.0)
        self.assertGreater(count(cell(2, 1), cyan), 500)   # b, ℓ0 = 4 | μ = 0.45, seed 1
        self.assertEqual(count(cell(2, 1), red), 0)
        self.assertGreater(count(cell(0, 0), red), 500)    # a, ℓ0 = 2 | μ = 0, seed 1
        self.assertEqual(count(cell(0, 0), cyan), 0)
        for r, c in ((1, 2), (0, 1), (1, 0)):               # no snapshot, and empty cells
            self.assertEqual(count(cell(r, c), cyan) + count(cell(r, c), red), 0)


if __name__ == "__main__":
    unittest.main()
