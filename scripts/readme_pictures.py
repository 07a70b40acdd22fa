"""Make the README's pictures and copy them into docs/img/, where git keeps them.

    python scripts/readme_pictures.py [--report] [--out DIR] [--docs DIR]

Renders are not kept in git, except these few small PNGs the README shows (so that a clone,
or the repository's web page, shows them). This runs the demo (scripts/demo.py: the demo
render and the course's pictures) and, with ``--report``, the error-against-run-time sweep
(scripts/report.py, about 5 minutes), each as its own process, then copies the PNGs the
README names into docs/img/ and says which changed. A picture over 400 KB is refused.
"""

import argparse
import filecmp
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MAX_BYTES = 400_000
# README picture -> where the scripts write it, relative to --out
PICTURES = {
    "demo.png": "demo.png",
    "flat_gouraud_pixel.png": "course/flat_gouraud_pixel.png",
    "highlight_missed.png": "course/highlight_missed.png",
    "mach_bands.png": "course/mach_bands.png",
    "perspective_vs_affine.png": "course/perspective_vs_affine.png",
    "vertex_normals.png": "course/vertex_normals.png",
    "gouraud_error.png": "course/gouraud_error.png",
    "converted_texture.png": "course/converted_texture.png",
}
REPORT_PICTURES = {"report.png": "report/report.png"}


def main(argv=None):
    p = argparse.ArgumentParser(prog="readme_pictures.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--report", action="store_true",
                   help="also run the error-against-run-time sweep for its plot (minutes)")
    p.add_argument("--out", default=os.path.join(ROOT, "out"), help="where the scripts write")
    p.add_argument("--docs", default=os.path.join(ROOT, "docs", "img"),
                   help="where the README's copies go")
    args = p.parse_args(argv)
    out = os.path.abspath(args.out)
    steps = [[sys.executable, os.path.join(HERE, "demo.py"), "--out", out]]
    pictures = dict(PICTURES)
    if args.report:
        steps.append([sys.executable, os.path.join(HERE, "report.py"),
                      "--out", os.path.join(out, "report")])
        pictures.update(REPORT_PICTURES)
    for cmd in steps:
        if subprocess.run(cmd).returncode != 0:
            raise SystemExit(f"readme_pictures.py: error: {os.path.basename(cmd[1])} failed")
    os.makedirs(args.docs, exist_ok=True)
    for name, made in pictures.items():
        src, dst = os.path.join(out, made), os.path.join(args.docs, name)
        size = os.path.getsize(src)
        if size > MAX_BYTES:
            raise SystemExit(f"readme_pictures.py: error: {src} is {size} bytes "
                             f"(over {MAX_BYTES}): too big to keep in git")
        same = os.path.exists(dst) and filecmp.cmp(src, dst, shallow=False)
        if not same:
            shutil.copyfile(src, dst)
        print(f"{'unchanged' if same else 'updated  '} {os.path.relpath(dst, ROOT)} "
              f"({size // 1000} KB)")


if __name__ == "__main__":
    main()
