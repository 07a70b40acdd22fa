"""What each node of the Classic Shading modifier costs at 1,000,000 points, and what the
modifier's tree adds up to. Prints figures; asserts nothing.

    python scripts/bench_nodes.py [--vertices N] [--chain K] [--repeat N]

1. The modifier of bench.py's scene (a 1M-vertex grid, 8 attenuated point lights, Blinn-Phong,
   shininess 30): its field nodes (those evaluated per point, groups inlined) counted by
   kind, and its evaluation after a light moved (median of ``--repeat``).
2. Each kind's own cost: a Nodes modifier on the same grid whose tree is a chain of
   ``--chain`` copies of one node (each fed by the one before and by a second field, the
   position, as the modifier's nodes are), stored as one attribute, against the same tree
   without the chain; the difference over the chain's length, per million points. A kind
   that turns a vector into a float (Dot Product, Length) is chained through a Scale,
   whose own cost is taken off. Timed in alternating runs (chain, none, chain, none, ...).
3. The modifier's nodes times their kinds' costs, against its measured evaluation: where the
   time goes, which kinds the equation could do without.

Written to out/bench/nodes.md.
"""

import collections
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader
from harness.bench_host import counts_at_least_one, machine, out_option, write_report

# (node, operation, what flows in and out): the kinds the modifier's Gouraud tree is made of,
# and the alternatives to its rewrites (Power, Normalize, Inverse Square Root)
KINDS = (("ShaderNodeMath", "MULTIPLY", "float"), ("ShaderNodeMath", "ADD", "float"),
         ("ShaderNodeMath", "DIVIDE", "float"), ("ShaderNodeMath", "MAXIMUM", "float"),
         ("ShaderNodeMath", "MULTIPLY_ADD", "float"), ("ShaderNodeMath", "GREATER_THAN", "float"),
         ("ShaderNodeMath", "POWER", "float"), ("ShaderNodeMath", "INVERSE_SQRT", "float"),
         ("ShaderNodeVectorMath", "ADD", "vector"), ("ShaderNodeVectorMath", "SUBTRACT", "vector"),
         ("ShaderNodeVectorMath", "MULTIPLY", "vector"),
         ("ShaderNodeVectorMath", "MULTIPLY_ADD", "vector"),
         ("ShaderNodeVectorMath", "SCALE", "vector"),
         ("ShaderNodeVectorMath", "NORMALIZE", "vector"),
         ("ShaderNodeVectorMath", "MAXIMUM", "vector"),
         ("ShaderNodeVectorMath", "MINIMUM", "vector"),
         ("ShaderNodeVectorMath", "DOT_PRODUCT", "reduce"),
         ("ShaderNodeVectorMath", "LENGTH", "reduce"))
FIELD_SOURCES = ("GeometryNodeInputPosition", "GeometryNodeInputNormal",
                 "GeometryNodeInputIndex", "GeometryNodeInputNamedAttribute",
                 "GeometryNodeInputMeshFaceArea", "GeometryNodeInputEdgeVertices")
WRAPPERS = ("NodeGroupInput", "NodeGroupOutput", "GeometryNodeGroup", "NodeReroute",
            "NodeFrame")


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_nodes.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_argument("--vertices", type=int, default=1_000_000,
                   help="the grid's vertices (about; a square grid), default 1,000,000")
    p.add_argument("--chain", type=int, default=16, help="nodes in a kind's chain (default 16)")
    p.add_argument("--repeat", type=int, default=7,
                   help="timed evaluations per tree (alternating), default 7")
    out_option(p, "nodes.md")
    args = p.parse_args(argv)
    counts_at_least_one(p, args, ("vertices", "chain", "repeat"))
    return args


def field_nodes(tree):
    """{(bl_idname, operation): count} of the nodes evaluated per point (an input depends on
    a field source: position, normal, ...), groups inlined (a group used twice counts twice),
    wrappers not counted. Single values (Object Info, the camera, matrices) are left out."""
    memo, counts = {}, collections.Counter()

    def feed(sock, path):
        return any(source(link.from_socket, path) for link in sock.links
                   if link.is_valid and not link.is_muted)

    def source(sock, path):
        node = sock.node
        if node.bl_idname == "NodeReroute":
            return feed(node.inputs[0], path)
        if node.bl_idname == "NodeGroupInput":
            if not path:
                return False  # the modifier's input: the geometry, no field
            outer = path[-1]
            return feed(next(s for s in outer.inputs if s.identifier == sock.identifier),
                        path[:-1])
        if node.bl_idname == "GeometryNodeGroup":
            out = next(n for n in node.node_tree.nodes if n.bl_idname == "NodeGroupOutput")
            return feed(next(s for s in out.inputs if s.identifier == sock.identifier),
                        path + (node,))
        key = (tuple(g.name for g in path), node.id_data.name, node.name)
        if key not in memo:
            memo[key] = False
            varying = node.bl_idname in FIELD_SOURCES
            for inp in node.inputs:
                if inp.enabled and feed(inp, path):
                    varying = True
            memo[key] = varying
            if varying and node.bl_idname not in WRAPPERS:
                counts[node.bl_idname, getattr(node, "operation", "")] += 1
        return memo[key]

    out = next(n for n in tree.nodes if n.bl_idname == "NodeGroupOutput")
    for inp in out.inputs:
        feed(inp, ())
    return counts


def chain_tree(bpy, kind, length):
    """Position -> ``length`` copies of ``kind`` -> Store Named Attribute (POINT). Each copy
    takes the one before and a second field: the position (vectors) or its x (floats; a
    Scale's factor). Power (a constant exponent near 1) and Inverse Square Root take a positive
    chain (from |position|), so their values stay finite and away from their special cases."""
    idname, op, flow = kind
    tree = bpy.data.node_groups.new(f"bench {op} x {length}", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    gin, gout = tree.nodes.new("NodeGroupInput"), tree.nodes.new("NodeGroupOutput")
    link = tree.links.new
    pos = tree.nodes.new("GeometryNodeInputPosition").outputs[0]
    sep = tree.nodes.new("ShaderNodeSeparateXYZ")
    link(pos, sep.inputs[0])
    x = sep.outputs[0]

    def vector_node(operation):
        node = tree.nodes.new("ShaderNodeVectorMath")
        node.operation = operation
        return node

    if flow == "float" and op in ("POWER", "INVERSE_SQRT"):
        start = vector_node("LENGTH")
        link(pos, start.inputs[0])
        prev = start.outputs["Value"]
    else:
        prev = sep.outputs[1] if flow == "float" else pos
    for _ in range(length):
        node = tree.nodes.new(idname)
        node.operation = op
        link(prev, node.inputs[0])
        if op == "POWER":
            node.inputs[1].default_value = 1.0001
        elif op == "SCALE":
            link(x, node.inputs["Scale"])
        elif op != "NORMALIZE":
            link(x if flow == "float" else pos, node.inputs[1])
        if op == "MULTIPLY_ADD":
            node.inputs[2].default_value = 0.5 if flow == "float" else (0.5, 0.5, 0.5)
        if flow == "float":
            prev = node.outputs[0]
        elif flow == "vector":
            prev = node.outputs["Vector"]
        else:  # vector -> float, back to a vector through a Scale
            scale = vector_node("SCALE")
            link(pos, scale.inputs[0])
            link(node.outputs["Value"], scale.inputs["Scale"])
            prev = scale.outputs["Vector"]
    store = tree.nodes.new("GeometryNodeStoreNamedAttribute")
    store.data_type = "FLOAT" if flow == "float" else "FLOAT_VECTOR"
    store.domain = "POINT"
    store.inputs["Name"].default_value = "bench_chain"
    link(gin.outputs[0], store.inputs["Geometry"])
    link(prev, store.inputs["Value"])
    link(store.outputs[0], gout.inputs[0])
    return tree


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out_path = classic_loader.check_output(args.out, "bench_nodes.py")
    classic_loader.ensure_registered()
    import bpy

    import bench
    from classic_shading.addon import live, shading_modifier

    load0 = bench.load_average()
    side = max(2, round(args.vertices ** 0.5))
    with live.suspended():
        scene, obj, mat, lights = bench.build_scene(side)
        bpy.ops.classic_shading.update_materials()
        layer = bpy.context.view_layer
        layer.update()
        mod = obj.modifiers.get(shading_modifier.MODIFIER)
        if mod is None:
            raise SystemExit("bench_nodes.py: error: the Classic Shading modifier was not added")
        V = len(obj.data.vertices)
        counts = field_nodes(mod.node_group)
        light = lights[0]
        step = [0]

        def moved():
            step[0] += 1
            light.location.x += 1e-3 if step[0] % 2 else -1e-3
            t0 = time.perf_counter()
            layer.update()
            return time.perf_counter() - t0

        moved()
        modifier_s = statistics.median(moved() for _ in range(args.repeat))
        ours = mod.node_group

        def evaluated(tree):
            mod.node_group = tree
            obj.data.update_tag()  # the mesh re-evaluated: the modifier runs
            t0 = time.perf_counter()
            layer.update()
            return time.perf_counter() - t0

        costs = {}
        for kind in KINDS:
            print(f"bench_nodes.py: {kind[1]} ({kind[0]})", file=sys.stderr, flush=True)
            with_chain, without = chain_tree(bpy, kind, args.chain), chain_tree(bpy, kind, 0)
            evaluated(with_chain), evaluated(without)  # first evaluations, not timed
            a, b = [], []
            for _ in range(args.repeat):
                a.append(evaluated(with_chain))
                b.append(evaluated(without))
            costs[kind[:2]] = (statistics.median(a) - statistics.median(b)) / args.chain
            for t in (with_chain, without):
                mod.node_group = ours
                bpy.data.node_groups.remove(t)
        scale_cost = costs["ShaderNodeVectorMath", "SCALE"]
        for idname, op, flow in KINDS:
            if flow == "reduce":
                costs[idname, op] -= scale_cost
        mod.node_group = ours
        layer.update()

    write_report(page({"machine": machine(), "load": (load0, bench.load_average()),
                       "vertices": V, "lights": len(lights), "chain": args.chain,
                       "repeat": args.repeat, "costs": costs, "counts": counts,
                       "modifier_s": modifier_s}), out_path)


def page(f):
    """The report's Markdown lines from the figures ``main`` measured: {(node idname,
    operation): seconds per node per point} in "costs", {(idname, operation): nodes in the
    modifier's tree} in "counts", the modifier's evaluation in "modifier_s"."""
    V, costs, counts = f["vertices"], f["costs"], f["counts"]
    per_m = 1e6 / V
    short = {"ShaderNodeMath": "Math", "ShaderNodeVectorMath": "Vector Math"}
    lines = ["# Classic Shading: the modifier node by node", "",
             f"Machine: {f['machine']}. Load average (1 min) {f['load'][0]} at the start, "
             f"{f['load'][1]} at the end.", "",
             f"bench.py's scene: {V:,} vertices, {f['lights']} attenuated point lights, "
             "Blinn-Phong (shininess 30). A kind's cost: a chain of "
             f"{f['chain']} of its nodes on the same grid against none (medians of "
             f"{f['repeat']}, alternating; see the docstring), per million points.", ""]
    lines += ["| node kind | cost per node, ms per 1M points | in the modifier's tree "
              "(per point) | their estimated share, ms |", "|---|---|---|---|"]
    total, unknown = 0.0, 0
    kinds = sorted(set(costs) | set(counts), key=lambda k: -counts.get(k, 0))
    for k in kinds:
        c, n = costs.get(k), counts.get(k, 0)
        share = "" if c is None or not n else f"{1e3 * c * n:.1f}"
        if c is not None and n:
            total += c * n
        elif n:
            unknown += n
        lines.append(f"| {short.get(k[0], k[0])} {k[1]} | "
                     f"{'n/a' if c is None else f'{1e3 * c * per_m:.2f}'} | {n} | {share} |")
    lines += ["", f"Field nodes in the modifier's tree: {sum(counts.values())} "
              f"({unknown} of kinds not measured). Their estimated sum: {1e3 * total:.1f} ms; "
              f"the modifier's evaluation after a light moved: {1e3 * f['modifier_s']:.1f} ms "
              f"(median of {f['repeat']}).", ""]
    return lines


if __name__ == "__main__":
    classic_loader.run_main(main)
