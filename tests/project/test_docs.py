"""What a newcomer reads is in the repository and true to it: the README is short and points
into the manual; every link and picture of the README, the changelog and the manual resolves
(files and anchors), in the Markdown and in the offline HTML the extension writes; the manual
links only inside docs/ (the copy that ships is whole); every measurement page says where it
came from; the figures on the accuracy page are held by tests and the README's summary is
that page's; nothing points outside the checkout; the license is the manifest's."""

import ast
import os
import re
import subprocess
import tomllib

import pytest

from classic_shading.addon.interface import manual
from harness import figures_table

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOCS = os.path.join(ROOT, "docs")
MEASUREMENTS = os.path.join(DOCS, "measurements")


def tracked():
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:  # not a git checkout (an unpacked copy): walk the tree instead
        return sorted(os.path.relpath(os.path.join(d, f), ROOT)
                      for d, _, files in os.walk(ROOT) if "/." not in d for f in files)
    return out.stdout.split()


def read(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        return f.read()


def readme():
    return read("README.md")


def documents():
    """The Markdown a reader follows: the README, the changelog and every page of docs/."""
    return ["README.md", "CHANGELOG.md"] + [f"docs/{p}" for p in manual.pages()]


def test_the_readme_is_short_with_a_picture_and_the_two_set_up_commands():
    text = readme()
    lines = text.count("\n")
    print(f"\nREADME.md: {lines} lines")
    assert lines <= 250, lines
    assert re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text) == ["docs/img/demo.png"]
    commands = [line.split("#")[0].strip() for block in re.findall(r"```sh\n(.*?)```", text, re.S)
                for line in block.splitlines() if line.startswith("./dev")]
    assert commands == ["./dev demo", "./dev test"], commands
    assert "blender --command extension build" in text and "Install\nfrom Disk" in text
    assert "./dev build" in text


def test_every_picture_is_a_small_tracked_file():
    files = set(tracked())
    shown = 0
    for doc in documents():
        for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", read(doc)):
            path = os.path.normpath(os.path.join(os.path.dirname(doc), target))
            assert path in files, f"{doc} shows {target}, which git does not keep"
            assert path.startswith(("docs/img/", "docs/measurements/")), (doc, path)
            assert os.path.getsize(os.path.join(ROOT, path)) < 400_000, path
            shown += 1
    assert shown >= 10, shown


def _anchors(path):
    return {anchor for _, _, anchor in manual.headings(read(path))}


def test_every_link_resolves_files_and_anchors():
    """Every relative link and image of the README, the changelog and the manual names a
    file git keeps (or a folder of them), and every #anchor a heading of its page."""
    files = set(tracked())
    folders = {os.path.dirname(f) for f in files}
    broken, checked = [], 0
    for doc in documents():
        for target in manual.links(read(doc)):
            if re.match(r"[a-z]+:", target):
                continue  # an address outside the repository: not checked here
            checked += 1
            path, _, anchor = target.partition("#")
            path = os.path.normpath(os.path.join(os.path.dirname(doc), path)) if path else doc
            if path not in files and path not in folders:
                broken.append(f"{doc}: {target} (no {path})")
            elif anchor and anchor not in _anchors(path):
                broken.append(f"{doc}: {target} (no heading #{anchor} in {path})")
    print(f"\n{checked} relative links in {len(documents())} documents")
    assert not broken, "\n".join(broken)
    assert checked > 50


def test_the_manual_links_only_inside_docs():
    """The pages ship in the zip without the rest of the repository: a link out of docs/
    would be broken in the offline manual."""
    outside = []
    for page in manual.pages():
        for target in manual.links(read(f"docs/{page}")):
            path = target.partition("#")[0]
            if path and not re.match(r"[a-z]+:", path):
                resolved = os.path.normpath(os.path.join("docs", os.path.dirname(page), path))
                if not resolved.startswith("docs/"):
                    outside.append(f"docs/{page}: {target}")
    assert not outside, outside


def test_the_offline_manual_links_resolve(tmp_path):
    """The HTML the Documentation button opens: every page, every picture, every link and
    anchor of it resolves inside the folder it was written to."""
    start = manual.build(str(tmp_path))
    assert os.path.basename(start) == "index.html" and os.path.isfile(start)
    ids, refs = {}, []
    for page in manual.pages():
        html_path = os.path.join(tmp_path, page[:-3] + ".html")
        with open(html_path, encoding="utf-8") as f:
            text = f.read()
        ids[os.path.normpath(html_path)] = set(re.findall(r' id="([^"]+)"', text))
        refs += [(html_path, r) for r in re.findall(r'(?:href|src)="([^"]+)"', text)]
    broken = []
    for html_path, ref in refs:
        if re.match(r"[a-z]+:", ref):
            continue
        path, _, anchor = ref.partition("#")
        target = os.path.normpath(os.path.join(os.path.dirname(html_path), path)) if path \
            else os.path.normpath(html_path)
        if not os.path.exists(target):
            broken.append(f"{html_path}: {ref}")
        elif anchor and anchor not in ids.get(target, set()):
            broken.append(f"{html_path}: {ref} (no id)")
    assert not broken, "\n".join(broken)
    assert len(refs) > 50


def test_markdown_subset_to_html():
    """The converter on the constructs the manual uses, against HTML written by hand."""
    page = manual.to_html(
        "# A `title`\n\nSome **bold**, *em*, `a|b` and [a link](x.md#y), \\|x\\|.\n\n"
        "- one\n  continued\n  - nested\n- two\n\n| h1 | h2 |\n|---|---|\n| a \\| b | `c` |\n\n"
        "```sh\n<cmd> & more\n```\n\n## A `title`\n", "T")
    assert '<h1 id="a-title">A <code>title</code></h1>' in page
    assert '<p>Some <strong>bold</strong>, <em>em</em>, <code>a|b</code> and ' \
           '<a href="x.html#y">a link</a>, |x|.</p>' in page
    assert "<ul><li>one continued<ul><li>nested</li></ul></li><li>two</li></ul>" in page
    assert "<td>a | b</td><td><code>c</code></td>" in page
    assert "<pre><code>&lt;cmd&gt; &amp; more</code></pre>" in page
    assert '<h2 id="a-title-1">' in page  # a repeated heading, as GitHub numbers it


@pytest.mark.parametrize("heading, anchor", [
    ("Where Gouraud misses", "where-gouraud-misses"),
    ("The Classic Shading modifier: Blender lights them itself",
     "the-classic-shading-modifier-blender-lights-them-itself"),
    ("Stability (stiff and extreme cases)", "stability-stiff-and-extreme-cases"),
    ("Blender's quirks, version by version", "blenders-quirks-version-by-version"),
    ("`tests/renders/test_demo.py`", "testsrenderstest_demopy"),
])
def test_anchors_are_githubs(heading, anchor):
    assert manual.slug(heading) == anchor


def measurement_pages():
    return sorted(f for f in os.listdir(MEASUREMENTS) if f.endswith(".md"))


def test_every_measurement_page_says_where_it_came_from():
    """Each generated page starts with the command, commit, date and machine that made it,
    and whether the run was quick; each page scripts/pages.py makes is there."""
    import pages

    assert sorted(f"{name}.md" for name in {**pages.PAGES, **pages.WRITTEN_ELSEWHERE}) == \
        measurement_pages()
    for name, script in pages.WRITTEN_ELSEWHERE.items():
        text = read(f"docs/measurements/{name}.md")
        assert f"Written by `{script}`" in text.split("\n")[2], name
        facts = dict(re.findall(r"^- (\w+): (.+)$", text.split("\n| ")[0], re.M))
        assert {"command", "commit", "date", "machine"} <= set(facts), (name, facts)
        assert re.search(r"`[0-9a-f]{7,}`", facts["commit"]), (name, facts["commit"])
        assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", facts["date"]), name
        assert "cores" in facts["machine"], name
    for name in (f"{page}.md" for page in pages.PAGES):
        text = read(f"docs/measurements/{name}")
        assert text.startswith(pages.GENERATED), name
        rows = dict(re.findall(r"^\| (\w+) \| (.+) \|$", text.split("\n## ")[0], re.M))
        assert set(pages.HEADER_KEYS) <= set(rows), (name, rows)
        assert re.search(r"`[0-9a-f]{7,}`", rows["commit"]), (name, rows["commit"])
        assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", rows["date"]), (name, rows["date"])
        assert "cores" in rows["machine"] and "bpy " in rows["machine"], name
        assert rows["command"].startswith("`python3 scripts/pages.py "), name
        assert rows["run"].startswith(("quick", "the script's whole run")), name


def with_helpers(path):
    """The source of the test file at ``path`` and of the helpers (tests/NAME.py) it imports."""
    source = read(path)
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    helpers = [f"tests/{name}.py" for name in sorted(names)
               if os.path.isfile(os.path.join(ROOT, "tests", f"{name}.py"))]
    return "\n".join([source] + [read(helper) for helper in helpers])


def test_every_figure_of_the_accuracy_page_is_held_by_a_test():
    """A row of the accuracy page names a test file of the page's set that holds figures
    (tests/figures.py; itself or through a helper it imports, such as
    tests/pixel_checks.py), and every figure on it satisfies the relation to its bound."""
    import pages

    rows = figures_table.parse(read("docs/measurements/accuracy.md"))
    assert len(rows) >= 20, len(rows)
    for claim, row in rows.items():
        assert row["test"] in pages.ACCURACY_TESTS, (claim, row["test"])
        source = with_helpers(row["test"])
        assert "hold(" in source and claim.split(".")[0] in source, (claim, row["test"])
        for version, cell in row["cells"].items():
            if cell is None:
                continue
            value, sign, bound = cell
            holds = {"≤": value <= bound, ">": value > bound, "=": value == bound}[sign]
            assert holds, (claim, version, cell)
    assert all(claim in rows for claim in figures_table.SUMMARY), \
        [c for c in figures_table.SUMMARY if c not in rows]


def test_the_readme_summary_is_the_accuracy_pages():
    import pages

    page = read("docs/measurements/accuracy.md")
    assert pages.readme_with_summary(readme(), page) == readme(), \
        "README.md's accuracy summary is stale: run python3 scripts/pages.py --readme"


def test_nothing_points_outside_the_repository():
    offenders = []
    for path in tracked():
        if path.endswith((".png", ".blend", ".exr")) or path == "tests/project/test_docs.py":
            continue
        with open(os.path.join(ROOT, path), errors="replace") as f:
            text = f.read()
        if "../shared" in text or "shared/spec" in text or "shared/DESIGN" in text:
            offenders.append(path)
    assert not offenders, f"these point into ../shared/, which is not part of the project: " \
                          f"{offenders}"


def test_format_and_design_documents_are_linked():
    text = readme()
    for doc in ("docs/gl-lighting-json.md", "docs/DESIGN.md", "docs/index.md", "CHANGELOG.md"):
        assert os.path.isfile(os.path.join(ROOT, doc)), doc
        assert f"({doc})" in text, f"README does not link {doc}"
    spec = read("docs/gl-lighting-json.md")
    assert "## Version 2" in spec and '`schema` | string | always `"classic-shading.gl-lighting"`' \
        in spec


def test_the_changelog_has_this_version():
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    text = read("CHANGELOG.md")
    assert re.search(rf"^## \[{re.escape(version)}\] - \d{{4}}-\d\d-\d\d$", text, re.M), version
    assert "Keep a Changelog" in text and "## [0.1.0] - " in text
    for section in ("### Added", "### Changed", "### Fixed"):
        assert section in text, section


def test_license_and_manifest():
    """The license is the manifest's; the manifest names no website (the one it named did
    not exist: the manual ships with the extension instead)."""
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    with open(os.path.join(ROOT, "LICENSE")) as f:
        head = f.read(200)
    assert "GNU GENERAL PUBLIC LICENSE" in head and "Version 3" in head
    assert "website" not in manifest, manifest.get("website")
