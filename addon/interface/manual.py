"""The manual offline: the Markdown pages shipped in ``docs/`` turned into small HTML pages a
browser opens from disk (no bpy here; ``manual_ops`` is the button).

Blender shows an extension's manifest ``website`` as a link and has no offline help of its
own, and a browser shows a ``.md`` file as plain text; so the extension writes HTML from the
pages it ships, once per version, into a folder of its own. The Markdown understood is the
subset the manual is written in: headings, paragraphs, lists, tables, fenced code, block
quotes, links, images, code spans, bold and italics. Heading anchors are GitHub's, so a link
``page.md#a-heading`` works on GitHub and offline alike (``tests/project/test_docs.py`` checks every
link of the pages against these anchors).
"""

import html
import os
import re
import shutil

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOCS = os.path.join(ROOT, "docs")
START = "index.md"

_INLINE = re.compile(
    r"(?P<code>`+)(?P<code_text>.+?)(?P=code)"
    r"|!\[(?P<alt>[^\]]*)\]\((?P<src>[^)\s]+)\)"
    r"|\[(?P<text>(?:[^\[\]]|\[[^\]]*\])*)\]\((?P<href>[^)\s]+)\)"
    r"|<(?P<auto>https?://[^>\s]+)>"
    r"|(?P<tag></?span(?:\s+style=\"[^\"<>]*\")?>)"
    r"|\*\*(?P<bold>.+?)\*\*"
    r"|(?<![\w*])\*(?P<em>[^*\s](?:[^*]*[^*\s])?)\*(?![\w*])"
    r"|\\(?P<escaped>[\\`*_{}\[\]()#+\-.!|<>])")


def slug(heading, seen=None):
    """GitHub's anchor of a heading: lower case, punctuation dropped (not ``-`` or ``_``),
    spaces as ``-``; a repeated one gets ``-1``, ``-2``... (``seen`` counts them)."""
    text = re.sub(r"!\[[^\]]*\]\([^)]*\)", "", heading)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text).replace(" ", "-")
    if seen is not None:
        count = seen.get(text, 0)
        seen[text] = count + 1
        if count:
            text = f"{text}-{count}"
    return text


def headings(markdown):
    """The headings of a page outside code blocks: [(level, text, anchor)]."""
    found, seen, fenced = [], {}, False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"(#{1,6})\s+(.*?)\s*#*\s*$", line)):
            found.append((len(m.group(1)), m.group(2), slug(m.group(2), seen)))
    return found


def links(markdown):
    """Every link and image target of a page outside code (spans and blocks)."""
    targets, fenced = [], False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced:
            continue
        for m in _INLINE.finditer(line):
            if m.group("src") or m.group("href"):
                targets.append(m.group("src") or m.group("href"))
    return targets


def _target(url):
    """A link as the HTML copy needs it: another page ``x.md`` becomes ``x.html``."""
    if re.match(r"[a-z]+:", url) or url.startswith("#"):
        return url
    path, _, anchor = url.partition("#")
    if path.endswith(".md"):
        path = path[:-3] + ".html"
    return path + ("#" + anchor if anchor else "")


def inline(text):
    """One line's inline Markdown as HTML (everything else escaped)."""
    out, last = [], 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[last:m.start()], quote=False))
        last = m.end()
        if m.group("code"):
            out.append(f"<code>{html.escape(m.group('code_text').strip())}</code>")
        elif m.group("src"):
            out.append(f'<img src="{html.escape(_target(m.group("src")))}" '
                       f'alt="{html.escape(m.group("alt"))}">')
        elif m.group("href"):
            out.append(f'<a href="{html.escape(_target(m.group("href")))}">'
                       f"{inline(m.group('text'))}</a>")
        elif m.group("auto"):
            url = html.escape(m.group("auto"))
            out.append(f'<a href="{url}">{url}</a>')
        elif m.group("tag"):
            out.append(m.group("tag"))
        elif m.group("bold"):
            out.append(f"<strong>{inline(m.group('bold'))}</strong>")
        elif m.group("em"):
            out.append(f"<em>{inline(m.group('em'))}</em>")
        else:
            out.append(html.escape(m.group("escaped")))
    out.append(html.escape(text[last:], quote=False))
    return "".join(out)


def _cells(row):
    row = row.strip()
    row = row[1:] if row.startswith("|") else row
    row = row[:-1] if row.endswith("|") and not row.endswith("\\|") else row
    return [c.strip() for c in re.split(r"(?<!\\)\|", row)]


def _list_item(line):
    return re.match(r"(\s*)([-*]|\d+\.)\s+(.*)", line)


def to_html(markdown, title):
    """A whole HTML page of one Markdown page."""
    lines = markdown.splitlines()
    body, seen, i = [], {}, 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if not stripped or re.fullmatch(r"<!--.*-->", stripped):
            i += 1
        elif stripped.startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith("```"):
                j += 1
            code = "\n".join(lines[i + 1:j])
            body.append(f"<pre><code>{html.escape(code)}</code></pre>")
            i = j + 1
        elif m := re.match(r"(#{1,6})\s+(.*?)\s*#*\s*$", line):
            level, text = len(m.group(1)), m.group(2)
            body.append(f'<h{level} id="{slug(text, seen)}">{inline(text)}</h{level}>')
            i += 1
        elif (stripped.startswith("|") and i + 1 < len(lines)
              and re.fullmatch(r"\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?", lines[i + 1].strip())):
            head = "".join(f"<th>{inline(c)}</th>" for c in _cells(line))
            rows, j = [], i + 2
            while j < len(lines) and lines[j].strip().startswith("|"):
                rows.append("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in _cells(lines[j]))
                            + "</tr>")
                j += 1
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}"
                        "</tbody></table>")
            i = j
        elif stripped.startswith(">"):
            j, quoted = i, []
            while j < len(lines) and lines[j].strip().startswith(">"):
                quoted.append(lines[j].strip()[1:].strip())
                j += 1
            body.append(f"<blockquote><p>{inline(' '.join(quoted))}</p></blockquote>")
            i = j
        elif _list_item(line):
            i = _list(lines, i, body)
        else:
            j, para = i + 1, [line.strip()]  # a paragraph holds at least its first line
            while (j < len(lines) and lines[j].strip() and not _list_item(lines[j])
                   and not lines[j].lstrip().startswith(("#", "```", "|", ">"))):
                para.append(lines[j].strip())
                j += 1
            body.append(f"<p>{inline(' '.join(para))}</p>")
            i = j
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>\n<body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def _list(lines, i, body):
    """A list starting at line ``i`` (items, their continuation lines, nested lists); the
    index of the first line after it."""
    first = _list_item(lines[i])
    indent, ordered = len(first.group(1)), first.group(2)[0].isdigit()
    items = []
    while i < len(lines):
        m = _list_item(lines[i])
        if m and len(m.group(1)) == indent:
            items.append([m.group(3)])
            i += 1
        elif m and len(m.group(1)) > indent:
            nested = []
            i = _list(lines, i, nested)
            items[-1].append("\n".join(nested))
        elif lines[i].strip() and len(lines[i]) - len(lines[i].lstrip()) > indent:
            if lines[i].strip().startswith("```") or (  # code or a table inside an item
                    lines[i].strip().startswith("|") and i + 1 < len(lines)
                    and re.fullmatch(r"\|?[\s:|-]*-[\s:|-]*", lines[i + 1].strip())):
                j = i
                while j < len(lines) and (lines[j].strip() or j == i):
                    j += 1
                items[-1].append(to_html("\n".join(s.strip() for s in lines[i:j]), "")
                                 .split("<body>\n", 1)[1].rsplit("\n</body>", 1)[0])
                i = j
            else:
                items[-1][-1] += " " + lines[i].strip()
                i += 1
        elif not lines[i].strip() and i + 1 < len(lines) and (
                len(lines[i + 1]) - len(lines[i + 1].lstrip()) > indent):
            i += 1  # a blank line inside an item
        else:
            break
    tag = "ol" if ordered else "ul"
    parts = []
    for item in items:
        text = inline(item[0]) + "".join(
            part if part.startswith("<") else " " + inline(part) for part in item[1:])
        parts.append(f"<li>{text}</li>")
    body.append(f"<{tag}>{''.join(parts)}</{tag}>")
    return i


_STYLE = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;"
          "line-height:1.45}code,pre{background:#f3f3f3}pre{padding:.6em;overflow-x:auto}"
          "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em;"
          "vertical-align:top}img{max-width:100%}")


def pages(source=DOCS):
    """The manual's Markdown pages, as paths relative to ``source``."""
    found = []
    for folder, dirs, files in os.walk(source):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        found += [os.path.relpath(os.path.join(folder, f), source)
                  for f in sorted(files) if f.endswith(".md")]
    return found


def build(out, source=DOCS):
    """Write every page of ``source`` as HTML into ``out`` (pictures and other files copied
    beside them); the start page's path."""
    for folder, dirs, files in os.walk(source):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        rel = os.path.relpath(folder, source)
        os.makedirs(os.path.join(out, rel), exist_ok=True)
        for name in files:
            src = os.path.join(folder, name)
            if name.endswith(".md"):
                with open(src, encoding="utf-8") as f:
                    text = f.read()
                title = next((t for level, t, _ in headings(text) if level == 1), name[:-3])
                dst = os.path.join(out, rel, name[:-3] + ".html")
                with open(dst + ".part", "w", encoding="utf-8") as f:
                    f.write(to_html(text, re.sub(r"[`*]", "", title)))
                os.replace(dst + ".part", dst)
            elif not name.startswith("."):
                shutil.copyfile(src, os.path.join(out, rel, name))
    return os.path.join(out, START[:-3] + ".html")
