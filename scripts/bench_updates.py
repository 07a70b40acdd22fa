"""Updates as scenes grow: a big scene against a small one in alternating runs, with Blender's
own floor beside each figure. Prints figures; asserts nothing.

    python scripts/bench_updates.py [--rounds N] [--moves N] [--small 10x8] [--big 40x32]

The scenes are ``scenes/scaling.py``'s (4 small spheres a material, per-pixel classic
materials, lights cycling point / spot / sun): by default 40 objects, 10 materials, 8 lights
(``--small 10x8``) and 160 / 40 / 32 (``--big 40x32``), built afresh each round in the order
small, big, small, big, ... so that drift of the machine's load falls on both alike. In
each round and scene:

- the update: ``classic_shading.update_materials(scope='ALL')`` on the fresh scene, beside
  the nodes and links it made (every tree of the file, groups once) and Blender's own floor
  for making them: a copy of every one of those trees (``NodeTree.copy``, in C);
- a light moved: ``view_layer.update()`` after moving one light, with the extension's
  depsgraph handler, and with an empty handler in its place (Blender's re-evaluation of the
  move: drivers, materials; the floor), the two interleaved move by move (median of
  ``--moves`` each, after one move unmeasured).

Reported: medians over the rounds, the ratio big / small of each figure, and each figure's
ratio to its floor. Written to out/bench/updates.md.
"""

import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader
from harness.bench_host import counts_at_least_one, machine, out_option, write_report


def cell(text):
    m, _, l = text.partition("x")
    try:
        m, l = int(m), int(l)
    except ValueError:
        raise ValueError(f"not MATERIALSxLIGHTS: {text!r}") from None
    if m < 1 or l < 1:
        raise ValueError(f"counts are at least 1: {text!r}")
    return m, l


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_updates.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=5,
                   help="alternating rounds: each builds and measures both scenes (default 5)")
    p.add_argument("--moves", type=int, default=15,
                   help="light moves a round, with each handler (default 15)")
    p.add_argument("--small", default="10x8", help="MATERIALSxLIGHTS (default 10x8)")
    p.add_argument("--big", default="40x32", help="MATERIALSxLIGHTS (default 40x32)")
    out_option(p, "updates.md")
    args = p.parse_args(argv)
    counts_at_least_one(p, args, ("rounds", "moves"))
    try:
        args.cells = (cell(args.small), cell(args.big))
    except ValueError as e:
        p.error(f"--small, --big: {e}")
    return args


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def tree_size(bpy):
    """(nodes, links) of every node tree in the file: materials' trees and groups."""
    trees = list(bpy.data.node_groups) + [m.node_tree for m in bpy.data.materials
                                          if m.node_tree is not None]
    return sum(len(t.nodes) for t in trees), sum(len(t.links) for t in trees)


def copy_floor(bpy):
    """Seconds Blender takes to make every node tree of the file again (a copy of each, in C;
    the copies removed after)."""
    groups = list(bpy.data.node_groups)
    mats = [m for m in bpy.data.materials if m.node_tree is not None]
    t0 = time.perf_counter()
    copies = [g.copy() for g in groups]
    mat_copies = [m.copy() for m in mats]  # a material's tree is copied with it
    seconds = time.perf_counter() - t0
    for m in mat_copies:
        bpy.data.materials.remove(m)
    for g in copies:
        bpy.data.node_groups.remove(g)
    return seconds


def measure(materials, lights, moves):
    """One fresh scene: {figure: seconds or count}."""
    import bpy
    from bpy.app.handlers import persistent

    from classic_shading.addon.refresh import live
    from scenes import scaling

    with live.suspended():
        scaling.build(materials, lights)
        bpy.context.view_layer.update()
    before = tree_size(bpy)
    row = {"update": _timed(lambda: bpy.ops.classic_shading.update_materials(scope="ALL"))}
    nodes, links = tree_size(bpy)
    row["nodes"], row["links"] = nodes - before[0], links - before[1]
    with live.suspended():
        row["copy_floor"] = copy_floor(bpy)

    light = bpy.data.objects["L000"]
    home = tuple(light.location)
    layer = bpy.context.view_layer
    handlers = bpy.app.handlers.depsgraph_update_post

    @persistent
    def empty(scene, depsgraph=None):
        pass

    def move(i):
        light.location = (home[0] + 0.3 * (i % 2 + 1), home[1], home[2])
        return _timed(layer.update)

    def with_empty(i):
        at = handlers.index(live._on_depsgraph_update)
        handlers[at] = empty
        try:
            return move(i)
        finally:
            handlers[handlers.index(empty)] = live._on_depsgraph_update

    move(0)  # the first move after the update: a refresh records what is baked
    with_empty(1)
    ours, floor = [], []
    for i in range(moves):
        ours.append(move(i))
        floor.append(with_empty(i))
    row["move"], row["move_floor"] = statistics.median(ours), statistics.median(floor)
    light.location = home
    with live.suspended():
        layer.update()
    return row


FIGURES = (("update", "update s", "{:.3f}", 1), ("nodes", "nodes made", "{:.0f}", 1),
           ("links", "links made", "{:.0f}", 1),
           ("copy_floor", "floor: Blender copying those trees s", "{:.3f}", 1),
           ("move", "light moved, our handler ms", "{:.3f}", 1e3),
           ("move_floor", "light moved, an empty handler ms (floor)", "{:.3f}", 1e3))


def report(args, runs, loads):
    (sm, sl), (bm, bl) = args.cells
    small, big = runs[args.cells[0]], runs[args.cells[1]]

    def med(rows, key):
        return statistics.median(r[key] for r in rows)

    header = ("figure", f"{4 * sm} / {sm} / {sl}", f"{4 * bm} / {bm} / {bl}", "ratio big / small",
              "big runs")
    rows = []
    for key, label, fmt, scale in FIGURES:
        a, b = med(small, key), med(big, key)
        rows.append((label, fmt.format(scale * a), fmt.format(scale * b),
                     f"**{b / a:.2f}x**" if a else "n/a",
                     ", ".join(fmt.format(scale * r[key]) for r in big)))
    per = []
    for name, rs in (("small", small), ("big", big)):
        update, nodes = med(rs, "update"), med(rs, "nodes") + med(rs, "links")
        per.append((name, 1e6 * update / nodes, update / med(rs, "copy_floor"),
                    med(rs, "move") / med(rs, "move_floor")))
    lines = ["# Classic Shading: updates as scenes grow", "",
             f"Machine: {machine()}. Load average (1 min) {loads[0]} at the start, "
             f"{loads[1]} at the end.", "",
             f"Scenes of `scenes/scaling.py` (objects / materials / lights), built afresh in "
             f"{args.rounds} alternating rounds (small, big, small, big, ...); medians over "
             f"the rounds. A light move: median of {args.moves} moves a round, ours and the "
             "empty handler's interleaved. See the docstring of `scripts/bench_updates.py`.",
             "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    lines += ["", "| scene | update: us per node or link made | update / its floor | "
              "light move / its floor |", "|---|---|---|---|"]
    lines += [f"| {n} | {us:.1f} | {u:.1f}x | {m:.2f}x |" for n, us, u, m in per]
    return lines + [""]


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out = classic_loader.check_output(args.out, "bench_updates.py")
    classic_loader.ensure_registered()
    from bench import load_average

    loads = [load_average()]
    runs = {c: [] for c in args.cells}
    for r in range(args.rounds):
        for m, l in args.cells:
            t = time.perf_counter()
            runs[m, l].append(measure(m, l, args.moves))
            print(f"bench_updates.py: round {r + 1}: {m}x{l}: update "
                  f"{runs[m, l][-1]['update']:.3f} s (scene {time.perf_counter() - t:.1f} s)",
                  file=sys.stderr, flush=True)
    loads.append(load_average())
    write_report(report(args, runs, loads), out)


if __name__ == "__main__":
    classic_loader.run_main(main)
