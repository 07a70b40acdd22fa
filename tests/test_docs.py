"""What a newcomer reads is in the repository: the README's pictures are tracked files, the
format and design notes are documents of the project, nothing points outside the checkout,
and the license the manifest names is there."""

import os
import re
import subprocess
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def tracked():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:  # not a git checkout (an unpacked copy): walk the tree instead
        return sorted(os.path.relpath(os.path.join(d, f), ROOT)
                      for d, _, files in os.walk(ROOT) if "/." not in d for f in files)
    return out.stdout.split()


def readme():
    with open(os.path.join(ROOT, "README.md")) as f:
        return f.read()


def test_every_readme_picture_is_a_small_tracked_file():
    files = set(tracked())
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", readme())
    assert len(pictures) >= 7, pictures
    for path in pictures:
        assert path in files, f"README shows {path}, which git does not keep"
        assert path.startswith("docs/img/"), path
        assert os.path.getsize(os.path.join(ROOT, path)) < 400_000, path


def test_nothing_points_outside_the_repository():
    offenders = []
    for path in tracked():
        if path.endswith((".png", ".blend", ".exr")) or path == "tests/test_docs.py":
            continue
        with open(os.path.join(ROOT, path), errors="replace") as f:
            text = f.read()
        if "../shared" in text or "shared/spec" in text or "shared/DESIGN" in text:
            offenders.append(path)
    assert not offenders, f"these point into ../shared/, which is not part of the project: " \
                          f"{offenders}"


def test_format_and_design_documents_are_linked():
    text = readme()
    for doc in ("docs/gl-lighting-json.md", "docs/DESIGN.md"):
        assert os.path.isfile(os.path.join(ROOT, doc)), doc
        assert f"({doc})" in text, f"README does not link {doc}"
    with open(os.path.join(ROOT, "docs", "gl-lighting-json.md")) as f:
        spec = f.read()
    assert "## Version 2" in spec and '`schema` | string | always `"classic-shading.gl-lighting"`' \
        in spec


def test_license_and_website_match_the_manifest():
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    with open(os.path.join(ROOT, "LICENSE")) as f:
        head = f.read(200)
    assert "GNU GENERAL PUBLIC LICENSE" in head and "Version 3" in head
    assert manifest["website"].startswith("https://")
