"""scripts/report.py: its analytic reference of the ideal surface, a quick run, and its page
(harness/report_page.py) written from given figures."""

import csv
import os
import subprocess
import sys

import numpy as np

import report
from classic_shading.addon.scene import gather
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


def _row(mode, segments, time_s, rmse, max_abs):
    err = report.Errors(pixels=500, rmse=rmse, max_abs=max_abs, peak_value=0.01,
                        peak_position=0.5, coverage=3.0, rmse_area=2 * rmse)
    return report.Row("sphere", "cycles", mode, segments, segments // 2, 6 * segments, 1, 48,
                      48, 1, build_s=0.02, render_s=time_s - 0.02, time_s=time_s,
                      first_s=time_s, min_s=time_s, err=err)


def test_report_page_is_written_from_the_given_figures(tmp_path):
    from harness import report_page

    rows = [_row("flat", 8, 0.10, 5e-2, 2e-1), _row("gouraud", 8, 0.12, 2e-2, 8e-2),
            _row("pixel", 8, 0.15, 5e-3, 2e-2), _row("flat", 32, 0.20, 1.5e-2, 5e-2),
            _row("gouraud", 32, 0.25, 2e-3, 9e-3), _row("pixel", 32, 0.30, 5e-4, 2e-3)]
    run = report_page.Run(machine="TEST MACHINE", bpy="9.9.9", command="python x --quick",
                          repeat=1, supersample=8, seconds=12.0, load=(1.5, 2.25),
                          eevee=False)
    report_page.write(str(tmp_path), run, rows, [report.SPECS["sphere"]])
    md = (tmp_path / "report.md").read_text()
    lines = md.splitlines()
    assert lines[0] == "# Classic Shading: accuracy against cost"
    assert "Machine: TEST MACHINE. Load average 1.50 at the start, 2.25 at the end" in md
    assert "the whole sweep took 12 s" in md and "EEVEE: not run" in md
    # the numbers, worked out by hand from the rows above (the cheapest row under a level)
    assert "| 0.1 | flat 8x4: 0.100 s | Gouraud 8x4: 0.120 s | flat 8x4: 0.100 s | " \
           "Gouraud 8x4: 0.120 s |" in lines
    assert "| 0.003 | Gouraud 32x16: 0.250 s | Gouraud 32x16: 0.250 s | not reached | " \
           "per-pixel 32x16, 1 spp: 0.300 s |" in lines
    assert "| 0.0003 | not reached | not reached | not reached | not reached |" in lines
    assert "| flat | 8x4 | 1 | cycles | 48 | 0.100 | 0.020 | 0.080 | 5.00e-02 | 2.00e-01 | " \
           "+0.0100 | 0.50 | 3.0 |" in lines
    assert "- RMSE below 0.03: the cheapest is Gouraud 8x4: 0.120 s; flat needs 32x16 " \
           "(0.200 s)." in lines
    assert "## sphere: semi-axes 1 x 1 x 1, shininess 40, 48x48 px" in lines
    assert lines[-1] == "CSV: `report.csv` (the same rows). Made by `python x --quick` on " \
                        "bpy 9.9.9."
    with open(tmp_path / "report.csv") as fh:
        got = list(csv.DictReader(fh))
    assert [(r["mode"], r["segments"], r["time_s"]) for r in got] == [
        ("flat", "8", "0.1000"), ("gouraud", "8", "0.1200"), ("pixel", "8", "0.1500"),
        ("flat", "32", "0.2000"), ("gouraud", "32", "0.2500"), ("pixel", "32", "0.3000")]
    assert (tmp_path / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
