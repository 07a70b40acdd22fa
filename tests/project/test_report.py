"""scripts/report.py: its analytic reference of the ideal surface, and a quick run."""

import csv
import os
import subprocess
import sys

import numpy as np

import report
from classic_shading.addon import gather
from harness import measure

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _ideal_and_mesh(spec, segments, rings, width=64):
    scene = report.build_scene(spec, width)
    report.set_surface(spec, segments, rings)
    state = gather.gather(scene).state
    ideal = report.ideal_image(state, "Surface", spec.centre, spec.radii)
    mesh = measure.reference_of(scene, mode="PIXEL")
    return ideal, mesh


def test_ideal_sphere_agrees_with_a_fine_mesh_and_not_with_a_coarse_one(bpy_clean):
    spec = report.SPECS["sphere"]
    ideal, mesh = _ideal_and_mesh(spec, 256, 128)
    both = (ideal.coverage >= 1.0) & mesh.mask
    assert both.sum() > 0.9 * mesh.mask.sum() > 2000
    assert ((ideal.coverage >= 1.0) != mesh.mask).sum() <= 4  # silhouette pixels at most
    d = np.abs(ideal.color - mesh.color)[both]
    inner = np.abs(ideal.color - mesh.color)[both & mesh.interior()]
    print(f"\nideal sphere against the 256x128 mesh: max {d.max():.2e} "
          f"(interior {inner.max():.2e}), RMSE {np.sqrt(np.mean(d * d)):.2e}")
    assert d.max() <= 1e-3
    assert np.sqrt(np.mean(d * d)) <= 1e-4

    ideal8, coarse = _ideal_and_mesh(spec, 8, 4)
    both = (ideal8.coverage >= 1.0) & coarse.mask
    assert np.abs(ideal8.color - coarse.color)[both].max() > 0.05
    assert np.array_equal(ideal8.color, ideal.color)  # the ideal knows nothing of the mesh


def test_ideal_area_average_is_the_mean_of_finer_pixel_centres(bpy_clean):
    spec = report.SPECS["ellipsoid"]
    scene = report.build_scene(spec, 24)
    report.set_surface(spec, 16, 8)
    state = gather.gather(scene).state
    area = report.ideal_image(state, "Surface", spec.centre, spec.radii, supersample=4)
    scene.render.resolution_x, scene.render.resolution_y = 96, 64
    fine = report.ideal_image(gather.gather(scene).state, "Surface", spec.centre, spec.radii)
    h, w = area.coverage.shape
    assert np.allclose(area.color, fine.color.reshape(h, 4, w, 4, 3).mean(axis=(1, 3)),
                       atol=1e-12, rtol=0)
    assert ((area.coverage > 0) & (area.coverage < 1)).any()  # the silhouette, partly


def test_highlight_finds_a_subpixel_peak_and_a_plateau_centre():
    h, w = 40, 50
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    lum = np.exp(-((xx - 20.3) ** 2 + (yy - 15.7) ** 2) / 8.0)
    valid = np.ones((h, w), bool)
    peak, (x, y) = report.highlight(lum, valid, (21.0, 15.0), 8.0)
    assert abs(x - 20.3) < 0.3 and abs(y - 15.7) < 0.3 and 0.9 < peak <= 1.0
    plateau = np.where((abs(xx - 30) < 4) & (abs(yy - 20) < 3), 0.8, 0.1)
    peak, (x, y) = report.highlight(plateau, valid, (29.0, 21.0), 10.0)
    assert peak == 0.8 and abs(x - 30.0) < 1e-9 and abs(y - 20.0) < 1e-9


def test_quick_report_writes_the_table_the_csv_and_the_plot(tmp_path):
    out = tmp_path / "report"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "report.py"), "--quick",
                        "--levels", "2", "--size", "48", "--out", str(out)],
                       capture_output=True, text=True, timeout=240, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    md = (out / "report.md").read_text()
    with open(out / "report.csv") as fh:
        rows = list(csv.DictReader(fh))
    # 2 scenes x 2 levels x (flat, Gouraud, per-pixel 1 and 4 spp), Cycles only
    assert len(rows) == 16
    assert {r["engine"] for r in rows} == {"cycles"}
    assert {(r["segments"], r["rings"]) for r in rows} == {("8", "4"), ("128", "64")}
    for row in rows:
        assert float(row["time_s"]) > 0 and int(row["pixels"]) > 100
        assert np.isfinite(float(row["rmse"])) and float(row["max_abs"]) >= float(row["rmse"])
    assert (out / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| mode | tessellation | spp | engine | triangles | time (s)" in md
    assert "## Conclusions" in md and "![error against time](report.png)" in md
    assert "EEVEE: not run" in md
    assert md.count("\n| flat | 8x4 | 1 | cycles |") == 2
