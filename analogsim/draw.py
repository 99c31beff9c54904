"""A patch drawn as a block diagram in analog-computer notation.

Symbols (signal flows left to right):

* summer, inverter, high-gain amplifier: a triangle pointing right; the gain of each wired
  input (1 or 10) is written at the input; a high-gain amplifier is marked ``HG``;
* integrator: a triangle with a rectangle on its input side; the initial condition enters the
  rectangle from below and is marked ``IC`` (with its volts when set by a number);
* coefficient potentiometer: a circle with the dial setting;
* servo multiplier ``SM``, servo resolver ``SR``, squarer ``x²``, function generator ``FG``,
  limiter ``LIM``, comparator ``CMP`` and the sources (``STEP``, ``RAMP``, ``SIN/COS``): boxes,
  their ports labelled where there are several;
* the reference: not a block but a ``+REF`` / ``-REF`` label at each input it feeds.

Every block carries its machine name (``A012``, ``P003``) above it.

Layout (a layered, Sugiyama-style drawing built with networkx):

1. the signal-flow graph of the wires (the reference left out);
2. cycles broken by a depth-first search started at the integrators, so that each loop is cut
   at a wire entering an integrator (those become *feedback* wires);
3. layers by longest path in the remaining acyclic graph; blocks fed by nothing (pots on the
   reference) are pulled next to the block they feed; wires spanning several layers get
   invisible way-points, one per layer;
4. the order within each layer by the barycentre heuristic (alternating down and up sweeps,
   the order with the fewest crossings kept);
5. heights by repeated averaging of each block's neighbours, with the order and a minimum
   spacing kept exactly (an isotonic regression per layer);
6. forward wires are drawn as gentle curves with arrow heads; feedback wires are routed
   around below: from the source's output down a track in the gap after its column, along
   a lane below the blocks they pass, up a track in the gap before the target's column,
   each in its own colour.

The figure grows with the number of layers and rows (half an inch per layout unit), so labels
keep their size for patches of 150 and more blocks.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx
import numpy as np

#: Inches per layout unit.
UNIT_IN = 0.5
#: Gap between blocks in a layer, and around way-points (layout units).
ROW_GAP = 0.35
DUMMY_GAP = 0.12
#: Width of the gap between columns before feedback tracks are added, and per track.
CHANNEL_BASE = 1.5
TRACK = 0.16
LANE = 0.2
CHAR_W = 0.105  # width of a character of the small labels, layout units
NAME_H = 0.3
TEXT_H = 0.26
MAX_TEXT = 18
#: Fraction of a layer's mean offset from the centre line removed at each relaxation pass.
CENTRE_PULL = 0.25

AMPLIFIERS = {"summer", "inverter", "highgain"}
BOX_SYMBOL = {
    "servo_multiplier": "SM", "resolver": "SR", "squarer": "x\u00b2",
    "function_generator": "FG", "comparator": "CMP", "limiter": "LIM", "step": "STEP",
    "ramp": "RAMP", "sine_cosine": "SIN/COS",
}
SOURCES = {"step", "ramp", "sine_cosine"}
REF_NAMES = {"REF", "+REF", "-REF"}
FEEDBACK_COLOURS = ["#c0392b", "#1f77b4", "#2ca02c", "#9467bd", "#d35400", "#17becf",
                    "#8c564b", "#e377c2", "#7f7f00", "#34495e"]
WIRE = "#333333"


def _natural(text):
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", str(text))]


@dataclass
class NodeBox:
    """A placed block: shape centre ``(x, y)`` (y grows downwards), shape size, labels."""

    name: str
    kind: str  # type name, "dummy" for a way-point
    layer: int
    w: float
    h: float
    top: float = 0.0  # label room above the shape
    bottom: float = 0.0  # label room below the shape
    label_w: float = 0.0  # widest label
    in_ports: list = field(default_factory=list)  # wired inputs on the left side
    bottom_ports: list = field(default_factory=list)  # the integrator's ic
    out_ports: list = field(default_factory=list)
    x: float = 0.0
    y: float = 0.0
    comp: object = None

    @property
    def dummy(self):
        return self.kind == "dummy"

    @property
    def width(self):
        return max(self.w, self.label_w)

    def bbox(self):
        """``(x0, y0, x1, y1)`` of the block with its labels (y0 the top)."""
        hw = self.width / 2.0
        return (self.x - hw, self.y - self.h / 2.0 - self.top, self.x + hw,
                self.y + self.h / 2.0 + self.bottom)

    def above(self):
        return self.h / 2.0 + self.top

    def below(self):
        return self.h / 2.0 + self.bottom

    def in_offset(self, port):
        """``(dx, dy)`` of an input port from the centre."""
        if port in self.bottom_ports:
            dx = -self.w / 2.0 + 0.18 if self.kind == "integrator" else 0.0
            if port == "mc":  # the mode-control terminal: right of the IC's
                dx = 0.1
            return dx, self.h / 2.0
        ports = self.in_ports or [port]
        k = ports.index(port) if port in ports else 0
        dy = -self.h / 2.0 + (k + 1) * self.h / (len(ports) + 1)
        dx = -self.w / 2.0
        if self.kind == "pot":
            r = self.w / 2.0
            dy = max(-0.8 * r, min(0.8 * r, dy))
            dx = -math.sqrt(max(r * r - dy * dy, 0.0))
        return dx, dy

    def out_offset(self, port):
        ports = self.out_ports or [port]
        k = ports.index(port) if port in ports else 0
        dy = -self.h / 2.0 + (k + 1) * self.h / (len(ports) + 1)
        return self.w / 2.0, dy

    def in_point(self, port):
        dx, dy = self.in_offset(port)
        return self.x + dx, self.y + dy

    def out_point(self, port):
        dx, dy = self.out_offset(port)
        return self.x + dx, self.y + dy


@dataclass
class Edge:
    """One wire between two blocks (the reference's wires are ``RefStub``-s)."""

    index: int
    src: str
    src_port: str
    dst: str
    dst_port: str
    feedback: bool = False
    chain: list = field(default_factory=list)  # way-point node names, in order
    points: list = field(default_factory=list)  # feedback route (orthogonal polyline)
    colour: str = WIRE


@dataclass
class RefStub:
    dst: str
    dst_port: str
    sign: str  # "+" or "-"


@dataclass
class Layout:
    nodes: dict  # name -> NodeBox (way-points included, kind "dummy")
    edges: list  # [Edge]
    refs: list  # [RefStub]
    layers: list  # [[names top to bottom]]
    width: float
    height: float
    crossings: int = 0

    def blocks(self):
        """The real blocks (no way-points)."""
        return {k: v for k, v in self.nodes.items() if not v.dummy}


# -- building the graph ---------------------------------------------------------------------------
def _is_ref(name, comps):
    comp = comps.get(name)
    if comp is not None:
        return getattr(comp, "type_name", "") == "reference"
    return name in REF_NAMES


def _ref_sign(name, port):
    if name.startswith("-") or port in ("neg", "-"):
        return "-"
    return "+"


def _wire_ports(w, comps):
    src, dst = str(w.src), str(w.dst)
    sp, dp = getattr(w, "src_port", None), getattr(w, "dst_port", None)
    if not sp:
        sp = getattr(comps.get(src), "default_output", "out") or "out"
    if not dp:
        comp = comps.get(dst)
        dp = getattr(comp, "default_input", None) or (comp.inputs[0] if comp is not None and
                                                      getattr(comp, "inputs", None) else "in")
    return src, str(sp), dst, str(dp)


def _text_w(text, size=6.0):
    return len(text) * CHAR_W * size / 6.0


def _short(text):
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT - 1] + "\u2026"


def _gains(comp):
    g = getattr(comp, "gains", None)
    if isinstance(g, dict):
        return g
    params = getattr(comp, "params", None) or {}
    return params.get("gains") or {}


def _ic_text(comp):
    ic = getattr(comp, "ic", None)
    if ic is None:
        ic = (getattr(comp, "params", None) or {}).get("ic")
    if isinstance(ic, (int, float)) and not isinstance(ic, bool):
        return f"IC {ic:g}"
    return "IC"


def _static(comp):
    try:
        return str(comp.static_values() or "")
    except Exception:
        return ""


def _pot_setting(comp):
    params = getattr(comp, "params", None) or {}
    s = getattr(comp, "setting", params.get("setting"))
    if isinstance(s, (int, float)) and not isinstance(s, bool):
        return f"{s:.4f}"
    text = _static(comp)
    return text.split()[0] if text else "?"


def _below_text(kind, comp):
    """The settings line under a block."""
    if kind in ("summer", "inverter"):
        return ""
    if kind == "highgain":
        return "HG"
    if kind == "integrator":
        parts = [_ic_text(comp)]
        k = getattr(comp, "time_scale", None)
        mctx = getattr(comp, "machine", None)
        if k is not None and mctx is not None and abs(k - getattr(mctx, "time_scale", k)) > 1e-12:
            parts.append(f"k={k:g}")
        mc = getattr(comp, "mc_modes", None)  # electronic mode control: high / low modes
        if mc:
            parts.append(f"MC {mc[0][0]}/{mc[1][0]}")
        return "  ".join(parts)
    if kind in ("squarer", "servo_multiplier"):
        return ""  # the symbol says it all
    if kind == "pot":
        grounded = getattr(comp, "grounded", (getattr(comp, "params", None) or {}).get(
            "grounded", True))
        return "" if grounded is not False else "ungrounded"
    return _short(_static(comp))


def _make_node(name, comp, in_ports, out_ports, layer):
    kind = getattr(comp, "type_name", "") or "block"
    bottom_ports = []
    if kind == "integrator" and ("ic" in in_ports or "mc" in in_ports):
        bottom_ports = [p for p in ("ic", "mc") if p in in_ports]
        in_ports = [p for p in in_ports if p not in bottom_ports]
    nin, nout = len(in_ports), len(out_ports)
    if kind in AMPLIFIERS:
        w, h = 1.0, max(0.9, 0.3 * (nin + 1))
    elif kind == "integrator":
        w, h = 1.3, max(0.9, 0.3 * (nin + 1))
    elif kind == "pot":
        w = h = 0.8
    else:
        many = max(nin, nout) > 1 or kind in ("sine_cosine", "resolver", "comparator")
        w, h = (1.3 if many else 1.1), max(0.9, 0.3 * (max(nin, nout) + 1))
        sym = BOX_SYMBOL.get(kind, (kind or "?")[:4].upper())
        lab_in = max((len(_port_label(kind, q)) for q in in_ports), default=0) if many else 0
        lab_out = max((len(_port_label(kind, q)) for q in out_ports), default=0) if many else 0
        need = _text_w(sym, 8.0 if len(sym) <= 4 else 6.5) + (lab_in + lab_out) * CHAR_W * 0.8
        w = max(w, need + 0.35)
    below = _below_text(kind, comp)
    node = NodeBox(name=name, kind=kind, layer=layer, w=w, h=h, in_ports=list(in_ports),
                   bottom_ports=bottom_ports, out_ports=list(out_ports), comp=comp)
    node.top = NAME_H
    if kind == "integrator":
        node.bottom = 0.34  # the IC stub with its mark beside it
    else:
        node.bottom = 0.04 + (TEXT_H if below else 0.0)
    node.label_w = max(_text_w(name, 7.5), _text_w(below, 6.0))
    return node


def _graph(patch):
    comps = dict(getattr(patch, "components", None) or {})
    edges, refs = [], []
    used_in, used_out = {}, {}
    names = [n for n in comps if not _is_ref(n, comps)]
    for i, w in enumerate(getattr(patch, "wires", None) or []):
        src, sp, dst, dp = _wire_ports(w, comps)
        if _is_ref(dst, comps):
            continue
        if dst not in comps and dst not in names:
            names.append(dst)
        used_in.setdefault(dst, set()).add(dp)
        if _is_ref(src, comps):
            refs.append(RefStub(dst, dp, _ref_sign(src, sp)))
            continue
        if src not in comps and src not in names:
            names.append(src)
        used_out.setdefault(src, set()).add(sp)
        edges.append(Edge(i, src, sp, dst, dp))
    return comps, names, edges, refs, used_in, used_out


def _port_order(comp, ports):
    order = list(getattr(comp, "inputs", ()) or ()) + list(getattr(comp, "outputs", ()) or ())
    pos = {p: k for k, p in enumerate(order)}
    return sorted(ports, key=lambda p: (pos.get(p, len(pos)), _natural(p)))


def _break_cycles(names, edges, comps):
    """Mark feedback edges: the back edges of a DFS rooted at the integrators first."""
    succ = {n: [] for n in names}
    for e in edges:
        succ[e.src].append(e)
    for n in succ:
        succ[n].sort(key=lambda e: (_natural(e.dst), e.index))
    indeg = {n: 0 for n in names}
    for e in edges:
        if e.src != e.dst:
            indeg[e.dst] += 1

    def kind(n):
        return getattr(comps.get(n), "type_name", "")

    roots = sorted([n for n in names if kind(n) == "integrator"], key=_natural)
    roots += sorted([n for n in names if indeg[n] == 0 and kind(n) != "integrator"],
                    key=_natural)
    roots += sorted(names, key=_natural)
    state = {n: 0 for n in names}  # 0 new, 1 on stack, 2 done
    order = []
    for r in roots:
        if state[r]:
            continue
        state[r] = 1
        order.append(r)
        stack = [(r, iter(succ[r]))]
        while stack:
            node, it = stack[-1]
            e = next(it, None)
            if e is None:
                state[node] = 2
                stack.pop()
                continue
            if state[e.dst] == 1:
                e.feedback = True
            elif state[e.dst] == 0:
                state[e.dst] = 1
                order.append(e.dst)
                stack.append((e.dst, iter(succ[e.dst])))
    return order


def _layers(names, edges):
    g = nx.DiGraph()
    g.add_nodes_from(names)
    g.add_edges_from((e.src, e.dst) for e in edges if not e.feedback)
    topo = list(nx.topological_sort(g))
    layer = {}
    for n in topo:
        preds = list(g.predecessors(n))
        layer[n] = max((layer[p] + 1 for p in preds), default=0)
    # blocks fed by nothing sit just before the first block they feed
    for n in reversed(topo):
        if g.in_degree(n) == 0 and g.out_degree(n) > 0:
            layer[n] = max(0, min(layer[s] for s in g.successors(n)) - 1)
    return layer


def _count_crossings(layers, nodes, links):
    """Crossings between adjacent layers, ports taken into account."""
    pos = {}
    for lay in layers:
        for i, n in enumerate(lay):
            pos[n] = i
    total = 0
    by_layer = {}
    for (u, uo, v, vo) in links:
        by_layer.setdefault(nodes[u].layer, []).append((pos[u] + uo, pos[v] + vo))
    for pairs in by_layer.values():
        if len(pairs) < 2:
            continue
        a = np.array(pairs)
        da = a[:, 0][:, None] - a[:, 0][None, :]
        db = a[:, 1][:, None] - a[:, 1][None, :]
        total += int(np.sum((da * db) < 0) // 2)
    return total


def _isotonic(target, weight):
    """Weighted least-squares non-decreasing fit (pool adjacent violators)."""
    blocks = []  # [value, weight, count]
    for t, w in zip(target, weight):
        blocks.append([t, w, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v2, w2, c2 = blocks.pop()
            v1, w1, c1 = blocks.pop()
            ww = w1 + w2
            blocks.append([(v1 * w1 + v2 * w2) / ww, ww, c1 + c2])
    out = []
    for v, _, c in blocks:
        out.extend([v] * c)
    return out


def _place_layer(lay, nodes, desired):
    """Put the blocks of a layer as near ``desired`` as the order and spacing allow."""
    if not lay:
        return
    seps = [0.0]
    for a, b in zip(lay[:-1], lay[1:]):
        na, nb = nodes[a], nodes[b]
        gap = DUMMY_GAP if (na.dummy or nb.dummy) else ROW_GAP
        seps.append(seps[-1] + na.below() + nb.above() + gap)
    weight = [0.3 if nodes[n].dummy else 1.0 for n in lay]
    z = _isotonic([desired[n] - c for n, c in zip(lay, seps)], weight)
    for n, zi, c in zip(lay, z, seps):
        nodes[n].y = zi + c


def layout_patch(patch, *, sweeps=12):
    """Place every block of ``patch``: the :class:`Layout` that ``draw_patch`` draws."""
    comps, names, edges, refs, used_in, used_out = _graph(patch)
    dfs_order = _break_cycles(names, edges, comps)
    layer = _layers(names, edges)

    nodes = {}
    for n in names:
        comp = comps.get(n)
        ins = _port_order(comp, used_in.get(n, set()))
        outs = _port_order(comp, used_out.get(n, set()))
        if not outs and comp is not None:
            d = getattr(comp, "default_output", None)
            outs = [d] if d in (getattr(comp, "outputs", ()) or ()) else []
        nodes[n] = _make_node(n, comp, ins, outs, layer[n])

    # way-points for forward wires that span several layers
    links = []  # (u, u_port_frac, v, v_port_frac) between adjacent layers
    for e in edges:
        if e.feedback:
            continue
        lu, lv = layer[e.src], layer[e.dst]
        prev, prev_off = e.src, _frac(nodes[e.src], e.src_port, out=True)
        for L in range(lu + 1, lv):
            d = f"~{e.index}~{L}"
            nodes[d] = NodeBox(name=d, kind="dummy", layer=L, w=0.0, h=0.14)
            e.chain.append(d)
            links.append((prev, prev_off, d, 0.0))
            prev, prev_off = d, 0.0
        links.append((prev, prev_off, e.dst, _frac(nodes[e.dst], e.dst_port, out=False)))

    nlayers = max((nd.layer for nd in nodes.values()), default=-1) + 1
    rank = {n: i for i, n in enumerate(dfs_order)}
    layers = [[] for _ in range(nlayers)]
    for n, nd in nodes.items():
        layers[nd.layer].append(n)
    for e in edges:  # way-points follow their source in the initial order
        for d in e.chain:
            rank[d] = rank.get(e.src, 0) + 0.5
    for lay in layers:
        lay.sort(key=lambda n: (rank.get(n, 1e9), _natural(n)))

    preds, succs = {n: [] for n in nodes}, {n: [] for n in nodes}
    for (u, uo, v, vo) in links:
        succs[u].append((v, vo, uo))
        preds[v].append((u, uo, vo))

    def sweep(direction):
        rng = range(1, nlayers) if direction == "down" else range(nlayers - 2, -1, -1)
        for L in rng:
            ref = layers[L - 1] if direction == "down" else layers[L + 1]
            p = {n: i for i, n in enumerate(ref)}
            nb = preds if direction == "down" else succs
            keyed = []
            for i, n in enumerate(layers[L]):
                vals = [p[m] + mo for (m, mo, _) in nb[n] if m in p]
                keyed.append((sum(vals) / len(vals) if vals else float(i), i, n))
            keyed.sort(key=lambda k: (k[0], k[1]))
            layers[L] = [k[2] for k in keyed]

    best = [list(lay) for lay in layers]
    best_c = _count_crossings(layers, nodes, links)
    for it in range(sweeps):
        sweep("down" if it % 2 == 0 else "up")
        c = _count_crossings(layers, nodes, links)
        if c < best_c:
            best, best_c = [list(lay) for lay in layers], c
    layers = best

    # heights: stack, then relax towards the neighbours' ports
    for lay in layers:
        _place_layer(lay, nodes, {n: 0.0 for n in lay})
        if lay:
            mid = (nodes[lay[0]].y + nodes[lay[-1]].y) / 2.0
            for n in lay:
                nodes[n].y -= mid
    edges_by_pair = {}
    for e in edges:
        if e.feedback:
            continue
        seq = [e.src, *e.chain, e.dst]
        for a, b in zip(seq[:-1], seq[1:]):
            edges_by_pair.setdefault((a, b), []).append(e)

    def desired_from(nb_map, L_nodes):
        want = {}
        for n in L_nodes:
            vals = []
            for (m, _, _) in nb_map[n]:
                vals.append(_link_y(nodes, m, n, edges_by_pair))
            want[n] = sum(vals) / len(vals) if vals else nodes[n].y
        # a gentle pull towards the centre line keeps long chains from drifting downhill
        mean = sum(want.values()) / len(want) if want else 0.0
        return {n: v - CENTRE_PULL * mean for n, v in want.items()}

    for it in range(10):
        order = range(1, nlayers) if it % 2 == 0 else range(nlayers - 2, -1, -1)
        for L in order:
            nb_map = preds if it % 2 == 0 else succs
            _place_layer(layers[L], nodes, desired_from(nb_map, layers[L]))
    for L in range(nlayers):  # a last pass from both sides
        both = {n: preds[n] + succs[n] for n in layers[L]}
        _place_layer(layers[L], nodes, desired_from(both, layers[L]))

    # feedback routes: lanes below the blocks they pass, tracks in the column gaps
    fb = [e for e in edges if e.feedback]
    col_bottom = {}
    for L, lay in enumerate(layers):
        col_bottom[L] = max((nodes[n].bbox()[3] for n in lay), default=0.0)
    lanes = []  # (lo_layer, hi_layer, y)
    fb.sort(key=lambda e: (layer[e.src] - layer[e.dst], e.index))
    for e in fb:
        lo, hi = min(layer[e.dst], layer[e.src]), max(layer[e.dst], layer[e.src])
        base = max(col_bottom[L] for L in range(lo, hi + 1)) + 0.3
        y = base
        while any(not (h2 < lo - 1 or l2 > hi + 1) and abs(y - y2) < LANE * 0.99
                  for (l2, h2, y2) in lanes):
            y += LANE
        lanes.append((lo, hi, y))
        e.points = [y]  # completed once x is known
    # tracks: channel c lies right of layer c (c = -1 is the margin before layer 0)
    out_tracks, in_tracks = {}, {}

    def take(tracks, c, y0, y1):
        lo_, hi_ = min(y0, y1), max(y0, y1)
        used = tracks.setdefault(c, [])
        k = 0
        while any(kk == k and not (h2 < lo_ - 0.05 or l2 > hi_ + 0.05) for kk, l2, h2 in used):
            k += 1
        used.append((k, lo_, hi_))
        return k

    fb_tracks = []
    for e in fb:
        y_lane = e.points[0]
        yo = nodes[e.src].out_point(e.src_port)[1]
        yi = nodes[e.dst].in_point(e.dst_port)[1]
        if e.dst_port in nodes[e.dst].bottom_ports:
            yi = nodes[e.dst].y + nodes[e.dst].h / 2.0 + 0.25
        ko = take(out_tracks, layer[e.src], yo, y_lane)
        ki = take(in_tracks, layer[e.dst] - 1, yi, y_lane)
        fb_tracks.append((e, ko, ki, y_lane))

    # columns
    col_w = [max((nodes[n].width for n in lay if not nodes[n].dummy), default=0.6)
             for lay in layers]
    n_out = {c: 1 + max((k for k, _, _ in v), default=-1) for c, v in out_tracks.items()}
    n_in = {c: 1 + max((k for k, _, _ in v), default=-1) for c, v in in_tracks.items()}
    refs_in = {}
    for r in refs:
        refs_in.setdefault(layer.get(r.dst, 0) - 1, True)

    def chan_w(c):
        return CHANNEL_BASE + TRACK * (n_out.get(c, 0) + n_in.get(c, 0)) + \
            (0.4 if refs_in.get(c) and n_in.get(c) else 0.0)

    x = chan_w(-1) if (n_in.get(-1) or refs_in.get(-1)) else 0.9
    col_x = []
    for L in range(nlayers):
        col_x.append(x + col_w[L] / 2.0)
        x += col_w[L] + chan_w(L)
    width = (x - chan_w(nlayers - 1) + 0.6 + TRACK * n_out.get(nlayers - 1, 0)) \
        if nlayers else 2.0
    for n, nd in nodes.items():
        nd.x = col_x[nd.layer]

    for e, ko, ki, y_lane in fb_tracks:
        s, d = nodes[e.src], nodes[e.dst]
        xo, yo = s.out_point(e.src_port)
        right_edge = col_x[layer[e.src]] + col_w[layer[e.src]] / 2.0
        xa = right_edge + 0.25 + ko * TRACK
        left_edge = col_x[layer[e.dst]] - col_w[layer[e.dst]] / 2.0
        xb = left_edge - (0.95 if refs_in.get(layer[e.dst] - 1) else 0.3) - ki * TRACK
        xi, yi = d.in_point(e.dst_port)
        if e.dst_port in d.bottom_ports:
            e.points = [(xo, yo), (xa, yo), (xa, y_lane), (xi, y_lane), (xi, yi)]
        else:
            e.points = [(xo, yo), (xa, yo), (xa, y_lane), (xb, y_lane), (xb, yi), (xi, yi)]
    for k, e in enumerate(sorted(fb, key=lambda e: e.index)):
        e.colour = FEEDBACK_COLOURS[k % len(FEEDBACK_COLOURS)]

    # shift everything to start at y = 0 with a margin
    ys = [nd.bbox()[1] for nd in nodes.values()] or [0.0]
    ye = [nd.bbox()[3] for nd in nodes.values()] + [y for (_, _, y) in lanes] or [1.0]
    top = min(ys) - 0.4
    for nd in nodes.values():
        nd.y -= top
    for e in fb:
        e.points = [(px, py - top) for (px, py) in e.points]
    height = max(ye) - top + 0.5
    return Layout(nodes=nodes, edges=edges, refs=refs, layers=layers, width=max(width, 2.0),
                  height=max(height, 1.5), crossings=best_c)


def _frac(node, port, out):
    """A port's place along the block's side, as a fraction of a row (for ordering)."""
    ports = node.out_ports if out else node.in_ports
    if port not in ports or len(ports) < 2:
        return 0.0
    return 0.4 * (ports.index(port) / (len(ports) - 1) - 0.5)


def _link_y(nodes, m, n, edges_by_pair):
    """Where block ``n`` would sit to meet its neighbour ``m`` level (ports taken in)."""
    es = edges_by_pair.get((m, n)) or edges_by_pair.get((n, m)) or []
    ys = []
    for e in es:
        if (m, n) in edges_by_pair and e in edges_by_pair[(m, n)]:
            # m feeds n
            my = nodes[m].y + (nodes[m].out_offset(e.src_port)[1] if m == e.src else 0.0)
            off = nodes[n].in_offset(e.dst_port)[1] if n == e.dst else 0.0
        else:
            my = nodes[m].y + (nodes[m].in_offset(e.dst_port)[1] if m == e.dst else 0.0)
            off = nodes[n].out_offset(e.src_port)[1] if n == e.src else 0.0
        ys.append(my - off)
    return sum(ys) / len(ys) if ys else nodes[m].y


# -- drawing -----------------------------------------------------------------------------------
def _port_label(kind, port):
    if kind in AMPLIFIERS or kind in ("integrator", "pot", "squarer", "function_generator",
                                      "limiter"):
        return ""
    if kind == "servo_multiplier":
        return {"shaft": "S"}.get(port, port.replace("in", "").replace("out", ""))
    if kind == "resolver":
        return {"theta": "\u03b8"}.get(port, port.replace("_", " "))
    if kind == "sine_cosine":
        return port
    return port


def _draw_node(ax, nd, fontsize=7.5):
    from matplotlib.patches import Circle, FancyBboxPatch, Polygon, Rectangle

    x, y, w, h = nd.x, nd.y, nd.w, nd.h
    kind, comp = nd.kind, nd.comp
    face, edge = "white", "black"
    x0, x1, y0, y1 = x - w / 2, x + w / 2, y - h / 2, y + h / 2
    if kind in AMPLIFIERS:
        ax.add_patch(Polygon([(x0, y0), (x0, y1), (x1, y)], closed=True, fc=face, ec=edge,
                             lw=1.0, zorder=3))
        if kind in ("summer", "highgain", "integrator"):
            _gain_marks(ax, nd, x0 + 0.06)
    elif kind == "integrator":
        xr = x0 + 0.36
        ax.add_patch(Rectangle((x0, y0), 0.36, h, fc=face, ec=edge, lw=1.0, zorder=3))
        ax.add_patch(Polygon([(xr, y0), (xr, y1), (x1, y)], closed=True, fc=face, ec=edge,
                             lw=1.0, zorder=3))
        _gain_marks(ax, nd, x0 + 0.05)
        xi = x0 + 0.18
        if "ic" not in nd.bottom_ports:  # an IC set by volts: a short stub
            ax.plot([xi, xi], [y1, y1 + 0.2], color=edge, lw=0.9, zorder=3)
    elif kind == "pot":
        ax.add_patch(Circle((x, y), w / 2, fc=face, ec=edge, lw=1.0, zorder=3))
        ax.text(x, y, _pot_setting(comp), ha="center", va="center", fontsize=6, zorder=4)
    else:
        sym = BOX_SYMBOL.get(kind, (kind or "?")[:4].upper())
        if kind == "squarer" and getattr(comp, "params", {}).get("function") == "abs_square":
            sym = "x|x|"
        style = "round,pad=0,rounding_size=0.12" if kind in SOURCES else "square,pad=0"
        ax.add_patch(FancyBboxPatch((x0, y0), w, h, boxstyle=style, fc=face, ec=edge, lw=1.0,
                                    zorder=3))
        ax.text(x, y, sym, ha="center", va="center", fontsize=8 if len(sym) <= 4 else 6.5,
                fontweight="bold", zorder=4)
        if len(nd.in_ports) > 1 or kind in ("servo_multiplier", "resolver", "comparator"):
            for p in nd.in_ports:
                lab = _port_label(kind, p)
                if lab:
                    px, py = nd.in_point(p)
                    ax.text(px + 0.05, py, lab, ha="left", va="center", fontsize=4.8,
                            color="#555555", zorder=4)
        if len(nd.out_ports) > 1 or kind in ("resolver", "sine_cosine", "comparator"):
            for p in nd.out_ports:
                lab = _port_label(kind, p)
                if lab:
                    px, py = nd.out_point(p)
                    ax.text(px - 0.05, py, lab, ha="right", va="center", fontsize=4.8,
                            color="#555555", zorder=4)
    ax.text(x, y - h / 2 - 0.06, nd.name, ha="center", va="bottom", fontsize=fontsize,
            fontweight="bold", zorder=4)
    below = _below_text(kind, comp)
    if below and kind == "integrator":
        ax.text(x0 + 0.24, y1 + 0.03, below, ha="left", va="top", fontsize=6,
                color="#333333", zorder=4)
    elif below:
        ax.text(x, y1 + 0.03, below, ha="center", va="top", fontsize=6, color="#333333",
                zorder=4)


def _gain_marks(ax, nd, xt):
    gains = _gains(nd.comp)
    for p in nd.in_ports:
        g = gains.get(p, 1.0)
        try:
            g = float(g)
        except (TypeError, ValueError):
            continue
        _, py = nd.in_point(p)
        ax.text(xt, py, f"{g:g}", ha="left", va="center", fontsize=5.5,
                color="#7a1f1f" if g != 1 else "#555555", zorder=4)


def _bezier(p, q, dx_min=0.3):
    from matplotlib.path import Path as MPath
    dx = max((q[0] - p[0]) * 0.5, dx_min)
    verts = [p, (p[0] + dx, p[1]), (q[0] - dx, q[1]), q]
    return verts, [MPath.MOVETO, MPath.CURVE4, MPath.CURVE4, MPath.CURVE4]


def _forward_path(lay, e):
    from matplotlib.path import Path as MPath
    nodes = lay.nodes
    s, d = nodes[e.src], nodes[e.dst]
    pts = [s.out_point(e.src_port)]
    for name in e.chain:
        nd = nodes[name]
        col = max((nodes[m].width for m in lay.layers[nd.layer] if not nodes[m].dummy),
                  default=0.6)
        pts.append((nd.x - col / 2, nd.y))
        pts.append((nd.x + col / 2, nd.y))
    bottom_entry = e.dst_port in d.bottom_ports
    end = d.in_point(e.dst_port)
    verts, codes = [pts[0]], [MPath.MOVETO]
    chain_pts = pts[1:]
    seq = [pts[0], *chain_pts]
    # pairs: curve from a right-going point to the next left point; straight across columns
    k = 0
    cur = seq[0]
    rest = chain_pts
    while rest:
        nxt = rest[0]
        v, c = _bezier(cur, nxt)
        verts += v[1:]
        codes += c[1:]
        across = rest[1]
        verts.append(across)
        codes.append(MPath.LINETO)
        cur = across
        rest = rest[2:]
        k += 1
    if bottom_entry:
        below = (end[0], end[1] + 0.26)  # come up into the IC network from below
        dx = max((end[0] - cur[0]) * 0.5, 0.3)
        verts += [(cur[0] + dx, cur[1]), (below[0], below[1] + 0.08), below]
        codes += [MPath.CURVE4] * 3
        verts.append(end)
        codes.append(MPath.LINETO)
    else:
        v, c = _bezier(cur, end)
        verts += v[1:]
        codes += c[1:]
    return MPath(verts, codes)


def draw_patch(patch, path, *, title=None, dpi=None):
    """Draw ``patch`` as a block diagram into ``path`` (``.svg`` or ``.png`` by suffix).

    Written whole or not at all. Returns the :class:`Layout` used."""
    import matplotlib
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrowPatch
    from matplotlib.path import Path as MPath

    from .recorders import save_figure

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("svg", "png"):
        raise ValueError(f"draw_patch writes .svg or .png, not {path.suffix or 'no suffix'}")
    lay = layout_patch(patch)
    head = 0.9
    W, H = lay.width, lay.height + head
    fig = Figure(figsize=(max(W * UNIT_IN, 4.0), max(H * UNIT_IN, 2.5)), facecolor="white")
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, max(W, 4.0 / UNIT_IN))
    ax.set_ylim(max(H, 2.5 / UNIT_IN) - head, -head)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()
    t = title or getattr(patch, "title", None) or ""
    pf = getattr(patch, "file", None)
    heading = " \u2014 ".join([s for s in (str(t), Path(str(pf)).name if pf else "") if s])
    ncomp = len(lay.blocks())
    nfb = sum(1 for e in lay.edges if e.feedback)
    ax.text(0.3, -head + 0.25, heading or "patch", ha="left", va="top", fontsize=11,
            fontweight="bold")
    ax.text(0.3, -head + 0.62, f"{ncomp} blocks, {len(lay.edges) + len(lay.refs)} wires "
            f"({nfb} feedback, drawn in colour below the blocks)", ha="left", va="top",
            fontsize=7, color="#555555")

    for e in lay.edges:
        if e.feedback:
            p = MPath(e.points, [MPath.MOVETO] + [MPath.LINETO] * (len(e.points) - 1))
            colour, lw = e.colour, 0.9
        else:
            p = _forward_path(lay, e)
            colour, lw = WIRE, 0.8
        ax.add_patch(FancyArrowPatch(path=p, arrowstyle="-|>", mutation_scale=7, lw=lw,
                                     color=colour, zorder=2, shrinkA=0, shrinkB=0))
    for r in lay.refs:
        nd = lay.nodes[r.dst]
        px, py = nd.in_point(r.dst_port)
        label = f"{r.sign}REF"
        if r.dst_port in nd.bottom_ports:
            y0 = py + 0.3
            ax.add_patch(FancyArrowPatch((px, y0), (px, py), arrowstyle="-|>",
                                         mutation_scale=6, lw=0.8, color="#6b3e00", zorder=2,
                                         shrinkA=0, shrinkB=0))
            ax.text(px - 0.04, y0, label, ha="right", va="center", fontsize=6,
                    color="#6b3e00", fontweight="bold")
        else:
            x0 = px - 0.45
            ax.add_patch(FancyArrowPatch((x0, py), (px, py), arrowstyle="-|>",
                                         mutation_scale=6, lw=0.8, color="#6b3e00", zorder=2,
                                         shrinkA=0, shrinkB=0))
            ax.text(x0 - 0.03, py, label, ha="right", va="center", fontsize=6,
                    color="#6b3e00", fontweight="bold")
    for nd in lay.nodes.values():
        if not nd.dummy:
            _draw_node(ax, nd)

    if dpi is None:  # labels stay >= 10 px high; PNGs stay under 12000 px a side
        longest = max(W, H) * UNIT_IN
        dpi = max(100, min(150, int(12000 / longest)))
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        save_figure(fig, path, fmt=fmt, dpi=dpi)
    return lay
