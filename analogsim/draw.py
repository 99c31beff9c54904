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

Sheets (``draw_sheets``, ``analogsim draw PATCH -o FILE.pdf``): a patch with template
instances is drawn as the analog programmer's patch sheets, each on an A4 / US-letter page:
an overview of how the sheets connect, then one sheet per circuit (the patch's own components,
then each instance: a node circuit of Figure 24 or 29 on one page). A cord between sheets is a
pair of off-sheet connectors (flags) named by the signal, ``to sheet 12`` where it leaves and
``from sheet 3`` at each input it feeds; a sheet too wide for the page is cut into rows the
same way (``from row 1``). A sheet larger than its page is shrunk, never below ``MIN_SCALE``,
its labels never below ``FONT_FLOOR`` of their size; every title is wrapped, never cut.

The patch panel (``draw_panel``, ``analogsim draw --panel``): the board as the user would cord
it, a field of jacks per machine resource (as many as the machine description has), each unit
at the jack of its number, every cord drawn from jack to jack (``PANEL_FIELDS``; the field
layout is the emulator's estimate).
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
#: Off-sheet connectors: a signal arriving from another sheet, a signal leaving for others.
CONNECTORS = {"offsheet_in", "offsheet_out"}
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
    if kind in CONNECTORS:
        return comp.below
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
    if kind in CONNECTORS:
        w, h = _text_w(comp.label, 7.0) + 0.45, 0.42
    elif kind in AMPLIFIERS:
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
    node.top = 0.04 if kind in CONNECTORS else NAME_H
    if kind == "integrator":
        node.bottom = 0.34  # the IC stub with its mark beside it
    else:
        node.bottom = 0.04 + (TEXT_H if below else 0.0)
    node.label_w = max(0.0 if kind in CONNECTORS else _text_w(name, 7.5), _text_w(below, 6.0))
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
    # blocks fed by nothing sit just before the first block they feed; so do blocks fed only
    # by those (a pot on an off-sheet signal), moved right only
    free = {n for n in topo if g.in_degree(n) == 0}
    for n in reversed(topo):
        if g.out_degree(n) == 0 or not all(p in free for p in g.predecessors(n)):
            continue
        target = min(layer[s] for s in g.successors(n)) - 1
        layer[n] = max(0, target) if n in free else max(layer[n], target)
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


def _place_layer(lay, nodes, desired, row_gap=ROW_GAP):
    """Put the blocks of a layer as near ``desired`` as the order and spacing allow."""
    if not lay:
        return
    seps = [0.0]
    for a, b in zip(lay[:-1], lay[1:]):
        na, nb = nodes[a], nodes[b]
        gap = DUMMY_GAP if (na.dummy or nb.dummy) else row_gap
        seps.append(seps[-1] + na.below() + nb.above() + gap)
    weight = [0.3 if nodes[n].dummy else 1.0 for n in lay]
    z = _isotonic([desired[n] - c for n, c in zip(lay, seps)], weight)
    for n, zi, c in zip(lay, z, seps):
        nodes[n].y = zi + c


def layout_patch(patch, *, sweeps=12, channel=CHANNEL_BASE, row_gap=ROW_GAP):
    """Place every block of ``patch``: the :class:`Layout` that ``draw_patch`` draws.
    ``channel``: the gap between columns before feedback tracks, ``row_gap`` between the
    blocks of a column (layout units)."""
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
        _place_layer(lay, nodes, {n: 0.0 for n in lay}, row_gap)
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
            _place_layer(layers[L], nodes, desired_from(nb_map, layers[L]), row_gap)
    for L in range(nlayers):  # a last pass from both sides
        both = {n: preds[n] + succs[n] for n in layers[L]}
        _place_layer(layers[L], nodes, desired_from(both, layers[L]), row_gap)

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
        return channel + TRACK * (n_out.get(c, 0) + n_in.get(c, 0)) + \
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
    if kind in CONNECTORS:  # a flag pointing the way the signal goes
        tip = 0.2
        pts = [(x0, y0), (x1 - tip, y0), (x1, y), (x1 - tip, y1), (x0, y1)]
        ax.add_patch(Polygon(pts, closed=True, fc="#eef3fb", ec="#1f4e8c", lw=1.0, zorder=3))
        ax.text(x - tip / 2, y, comp.label, ha="center", va="center", fontsize=7,
                fontweight="bold", color="#1f4e8c", zorder=4)
        ax.text(x, y1 + 0.03, comp.below, ha="center", va="top", fontsize=6,
                color="#1f4e8c", zorder=4)
        return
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


def _render_layout(ax, lay):
    """Draw a laid-out patch (wires, reference stubs, blocks) on ``ax`` in layout units."""
    from matplotlib.patches import FancyArrowPatch
    from matplotlib.path import Path as MPath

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
    t = title or getattr(patch, "title", None) or ""
    pf = getattr(patch, "file", None)
    heading = " \u2014 ".join([s for s in (str(t), Path(str(pf)).name if pf else "") if s])
    ncomp = len(lay.blocks())
    nfb = sum(1 for e in lay.edges if e.feedback)
    sub = (f"{ncomp} blocks, {len(lay.edges) + len(lay.refs)} wires ({nfb} feedback, drawn "
           f"in colour below the blocks)")
    width_in = max(lay.width * UNIT_IN, 4.0)
    lines = [(ln, 11, "bold") for ln in _wrap(heading or "patch", width_in - 0.4, 11)]
    lines += [(ln, 7, "normal") for ln in _wrap(sub, width_in - 0.4, 7)]
    head = 0.25 + sum(size * 1.35 / 72.0 for _, size, _ in lines) / UNIT_IN
    W, H = lay.width, lay.height + head
    fig = Figure(figsize=(width_in, max(H * UNIT_IN, 2.5)), facecolor="white")
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, max(W, 4.0 / UNIT_IN))
    ax.set_ylim(max(H, 2.5 / UNIT_IN) - head, -head)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()
    y = -head + 0.25
    for text, size, weight in lines:  # the title wrapped to the figure, never cut
        ax.text(0.3, y, text, ha="left", va="top", fontsize=size, fontweight=weight,
                color="black" if weight == "bold" else "#555555")
        y += size * 1.35 / 72.0 / UNIT_IN

    _render_layout(ax, lay)

    if dpi is None:  # labels stay >= 10 px high; PNGs stay under 12000 px a side
        longest = max(W, H) * UNIT_IN
        dpi = max(100, min(150, int(12000 / longest)))
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        save_figure(fig, path, fmt=fmt, dpi=dpi)
    return lay


# -- sheets: a large patch as the programmer's patch sheets ---------------------------------------
#: The page every sheet is drawn on, inches: what an A4 and a US-letter sheet both hold
#: (landscape; a sheet taller than wide is turned to portrait).
PAGE_IN = (11.0, 8.27)
PAGE_MARGIN_IN = 0.35
#: A sheet that does not fit the page at full size is shrunk, never below this scale; its
#: labels shrink less, never below FONT_FLOOR of their size: block names (7.5 pt) stay at
#: 6 pt or more, dial settings and connector names (6-7 pt) at 4.8 pt or more.
MIN_SCALE = 0.65
FONT_FLOOR = 0.8
HEAD_PT = 11.0  # the sheet's title
HEAD_IN = 0.75  # room for the title and two lines under it (inches)
SUB_PT = 7.5  # the lines under it
_ORIGIN_RE = re.compile(r"^template (?P<t>\S+)(?: with (?P<p>.*?))?, instance at line \d+$")


@dataclass
class OffSheet:
    """An off-sheet connector: a signal arriving from another sheet (``offsheet_in``) or
    leaving for others (``offsheet_out``), named by the signal."""

    name: str
    type_name: str
    signal: str  # "I05.out"
    label: str  # "I05" (the port left out when it is the default output)
    below: str = ""  # "from sheet 3" / "to sheets 2, 4"
    sheets: list = field(default_factory=list)
    inputs: tuple = ()
    outputs: tuple = ()
    default_output: str = "out"
    default_input: str = "in"


@dataclass
class Sheet:
    """One page: a circuit (an instance of a template, or the patch's own components) with
    its off-sheet connectors, or the overview of how the circuits connect."""

    number: int
    title: str
    notes: list  # lines under the title (never cut: wrapped to the page)
    names: list  # the components drawn on it
    kind: str = "circuit"  # "circuit" | "overview"
    parts: list = field(default_factory=list)  # [Layout]: the rows, placed one under another
    connectors: dict = field(default_factory=dict)  # name -> OffSheet
    links: dict = field(default_factory=dict)  # overview: (from, to) -> [signals]
    column: str = ""  # its template ("" for the patch's own components)
    entries: list = field(default_factory=list)  # overview: [(number, title, column)]
    scale: float = 1.0  # as drawn on its page
    page: tuple = PAGE_IN

    @property
    def size(self):
        """(width, height) in layout units."""
        if self.kind == "overview":
            return _overview_size(self)
        return (max((p.width for p in self.parts), default=2.0),
                sum(p.height for p in self.parts) + ROW_GAP_SHEET * (len(self.parts) - 1))

    def blocks(self):
        """Every block drawn on the sheet (connectors included), name -> NodeBox."""
        out = {}
        for p in self.parts:
            out.update(p.blocks())
        return out


def _instance_params(origin):
    """``(template, {param: text})`` of an instance's origin, or ``(None, {})``."""
    m = _ORIGIN_RE.match(origin or "")
    if not m:
        return None, {}
    params = {}
    for part in (m.group("p") or "").split(", "):
        key, eq, value = part.partition("=")
        if eq:
            params[key.strip()] = value.strip()
    return m.group("t"), params


def _signal_label(comps, src, port):
    comp = comps.get(src)
    return src if comp is not None and port == getattr(comp, "default_output", "out") \
        else f"{src}.{port}"


def _sheet_list(numbers):
    nums = sorted(set(numbers))
    parts, k = [], 0
    while k < len(nums):
        j = k
        while j + 1 < len(nums) and nums[j + 1] == nums[j] + 1:
            j += 1
        parts.append(f"{nums[k]}" if j == k else (f"{nums[k]}, {nums[j]}" if j == k + 1
                                                  else f"{nums[k]}-{nums[j]}"))
        k = j + 1
    return ", ".join(parts)


def _groups(patch):
    """``[(title, notes, names, template)]``: the patch's own components first, then each
    instance."""
    comps = patch.components
    origins = getattr(patch, "origins", None) or {}
    order, members = [], {}
    for n, comp in comps.items():
        if _is_ref(n, comps):
            continue
        key = origins.get(n, "")
        if key not in members:
            order.append(key)
            members[key] = []
        members[key].append(n)
    parsed = {key: _instance_params(key) for key in order}
    values = {}
    for key, (tname, params) in parsed.items():
        for k, v in params.items():
            values.setdefault((tname, k), set()).add(v)
    counts = {}
    for tname, _ in parsed.values():
        counts[tname] = counts.get(tname, 0) + 1
    out = []
    for i, key in enumerate(order):
        tname, params = parsed[key]
        if not key:
            title = "main circuit" if len(order) > 1 else "the whole patch"
            notes = ["the patch's own components (not from a template)"] if len(order) > 1 else []
        elif tname is None:
            title, notes = f"instance {i}", [key]
        else:
            vary = [f"{k}={v}" for k, v in params.items() if len(values[(tname, k)]) > 1]
            index = [f"{k}={v}" for k, v in params.items() if v.isdigit() and
                     len(values[(tname, k)]) == counts[tname]]
            vary = index[:1] or vary
            title = f"{tname} " + (", ".join(vary[:2]) if vary else f"#{i}")
            notes = [f"instance of template {tname}; its settings are on the pots"]
        out.append((title, notes, members[key], tname or ""))
    return out


def _split(comps, wires, part_of):
    """Cut the cords between parts (sheets, or rows of one sheet) into pairs of connectors
    named by the signal: one outgoing connector per signal and part it leaves, one incoming
    connector per block it feeds. Returns ``(connectors, cords, links)`` per part:
    ``{part: {name: OffSheet}}``, ``{part: [cord]}``, ``{(from, to): [signals]}``."""
    conns = {k: {} for k in dict.fromkeys(part_of.values())}
    cords = {k: [] for k in conns}
    links = {}
    for w in wires:
        src, sp, dst, dp = _wire_ports(w, comps)
        if _is_ref(dst, comps):
            continue
        d_part = part_of[dst]
        if _is_ref(src, comps) or part_of[src] == d_part:
            cords[d_part].append(w)
            continue
        s_part, origin = part_of[src], comps.get(src)
        signal = origin.signal if isinstance(origin, OffSheet) else f"{src}.{sp}"
        label = origin.label if isinstance(origin, OffSheet) else _signal_label(comps, src, sp)
        sigs = links.setdefault((s_part, d_part), [])
        if signal not in sigs:
            sigs.append(signal)
        key = f"<{signal}>{dst}"  # one per block it feeds: the signal named at the input
        cin = conns[d_part].setdefault(key, OffSheet(
            key, "offsheet_in", signal, label, outputs=("out",), sheets=[s_part]))
        cout = conns[s_part].setdefault(f">{signal}", OffSheet(
            f">{signal}", "offsheet_out", signal, label, inputs=("in",)))
        if d_part not in cout.sheets:
            cout.sheets.append(d_part)
            cords[s_part].append(_Cord(src, sp, cout.name, "in"))
        cords[d_part].append(_Cord(cin.name, "out", dst, dp))
    return conns, cords, links


def _where(c, word, notes=None):
    """The line under a connector: where the signal comes from or goes to."""
    if c.type_name == "offsheet_in":
        text = f"from {word} {_sheet_list(c.sheets)}"
        note = (notes or {}).get(c.signal.split(".")[0])
        return _short(f"{text}: {note}") if note else text
    return f"to {word}{'s' if len(c.sheets) > 1 else ''} {_sheet_list(c.sheets)}"


#: Layout units between the columns of a sheet (tighter than a one-page drawing).
SHEET_CHANNEL = 1.0
SHEET_ROW_GAP = 0.12
ROW_GAP_SHEET = 0.6


#: The most rows a wide sheet is cut into.
MAX_ROWS = 4


def _sheet_parts(comps, cords, head_in):
    """Lay a sheet out; when it would show larger on the page so, cut it into rows of whole
    columns of even widths (1 to ``MAX_ROWS``), the cords between rows as connectors
    (``from row 1``). Returns ``(parts, connectors)``: the laid-out rows of the cut that shows
    largest on an A4 / letter page, shifted to their places one under another."""
    whole = layout_patch(_SheetPatch(comps, cords), channel=SHEET_CHANNEL,
                         row_gap=SHEET_ROW_GAP)
    best = ([whole], {}, _fit(whole.width * UNIT_IN, whole.height * UNIT_IN, head_in)[1])
    left, right = {}, {}
    for nd in whole.nodes.values():
        hw = 0.0 if nd.dummy else nd.width / 2.0
        left[nd.layer] = min(left.get(nd.layer, math.inf), nd.x - hw)
        right[nd.layer] = max(right.get(nd.layer, -math.inf), nd.x + hw)
    for rows in range(2, MAX_ROWS + 1):
        if best[2] >= 1.0 or rows > len(left):
            break
        target = whole.width / rows
        row_of = {L: min(rows, 1 + int(((left[L] + right[L]) / 2.0) // target)) for L in left}
        part_of = {n: row_of[nd.layer] for n, nd in whole.blocks().items()}
        part_of.update({n: 1 for n in comps if _is_ref(n, comps)})
        conns, row_cords, _ = _split(comps, cords, part_of)
        parts, y, added = [], 0.0, {}
        for r in sorted(conns):
            for c in conns[r].values():
                c.below = _where(c, "row")
            sub = {n: comps[n] for n in comps if part_of.get(n) == r or _is_ref(n, comps)}
            lay = layout_patch(_SheetPatch({**sub, **conns[r]}, row_cords[r]),
                               channel=SHEET_CHANNEL,
                         row_gap=SHEET_ROW_GAP)
            _shift(lay, 0.0, y)
            y += lay.height + ROW_GAP_SHEET
            parts.append(lay)
            added.update(conns[r])
        w = max(p.width for p in parts)
        scale = _fit(w * UNIT_IN, (y - ROW_GAP_SHEET) * UNIT_IN, head_in)[1]
        if scale > best[2] + 1e-9:
            best = (parts, added, scale)
    return best[0], best[1]


def _shift(lay, dx, dy):
    for nd in lay.nodes.values():
        nd.x += dx
        nd.y += dy
    for e in lay.edges:
        if e.feedback:
            e.points = [(px + dx, py + dy) for (px, py) in e.points]


def has_sheets(patch):
    """True when the patch has template instances: it is drawn as sheets."""
    return len(_groups(patch)) > 1


def patch_sheets(patch, layout=True):
    """The patch as sheets: an overview first when there are several circuits, then one sheet
    per circuit (the patch's own components, each template instance), every cord between
    sheets drawn as a pair of off-sheet connectors named by the signal. A circuit wider than
    the page is cut into rows the same way."""
    comps = dict(patch.components)
    groups = _groups(patch)
    first = 2 if len(groups) > 1 else 1
    part_of = {n: first + i for i, (_, _, names, _) in enumerate(groups) for n in names}
    part_of.update({n: first for n in comps if _is_ref(n, comps)})
    conns, cords, links = _split(comps, patch.wires, part_of)
    notes = getattr(patch, "notes", None) or {}
    refs = {n: c for n, c in comps.items() if _is_ref(n, comps)}
    sheets = []
    for i, (title, sub_notes, names, column) in enumerate(groups):
        sh = Sheet(first + i, title, sub_notes, list(names),
                   connectors=dict(conns.get(first + i, {})), column=column)
        for c in sh.connectors.values():
            c.below = _where(c, "sheet", notes)
        if layout:  # (the overview alone needs none)
            sheet_comps = {**{n: comps[n] for n in names}, **sh.connectors, **refs}
            sh.parts, rows = _sheet_parts(sheet_comps, cords.get(first + i, []), HEAD_IN)
            sh.connectors.update(rows)
        sheets.append(sh)
    if len(groups) > 1:
        over = Sheet(1, "overview: how the sheets connect",
                     [f"{len(sheets)} circuit sheets, a column per template; a line joins two "
                      f"sheets that share signals (their off-sheet connectors name them)"],
                     [], kind="overview", links=links)
        over.entries = [(sh.number, sh.title, sh.column) for sh in sheets]
        sheets.insert(0, over)
    return sheets


@dataclass
class _SheetPatch:
    components: dict
    wires: list


@dataclass
class _Cord:
    src: str
    src_port: str
    dst: str
    dst_port: str


def _wrap(text, width_in, size):
    """Lines of ``text`` no wider than ``width_in`` at ``size`` points (never cut)."""
    import textwrap
    chars = max(20, int(width_in * 72.0 / (0.56 * size)))
    return textwrap.wrap(text, chars) or [""]


def _heading(patch, sheet, total, page_w):
    t = str(getattr(patch, "title", "") or "")
    pf = getattr(patch, "file", None)
    top = f"Sheet {sheet.number} of {total}: {sheet.title}"
    lines = [(ln, HEAD_PT, "bold") for ln in _wrap(top, page_w, HEAD_PT)]
    for text in [" \u2014 ".join(x for x in (t, Path(str(pf)).name if pf else "") if x),
                 *sheet.notes]:
        lines += [(ln, SUB_PT, "normal") for ln in _wrap(text, page_w, SUB_PT)]
    return lines


def _fit(w_in, h_in, head_in):
    """(page size, scale): the orientation that shows the sheet largest, at most full size."""
    best = None
    for page in (PAGE_IN, PAGE_IN[::-1]):
        aw, ah = page[0] - 2 * PAGE_MARGIN_IN, page[1] - 2 * PAGE_MARGIN_IN - head_in
        s = min(1.0, aw / w_in, ah / h_in)
        if best is None or s > best[1] + 1e-9:
            best = (page, s)
    return best


def _scale_artists(ax, s):
    """Shrink every line and arrow head drawn on ``ax`` by ``s``, every label by ``s`` but
    never below ``FONT_FLOOR`` of its size (the layout leaves the room)."""
    if s >= 1.0:
        return
    for t in ax.texts:
        t.set_fontsize(t.get_fontsize() * max(s, FONT_FLOOR))
    for p in ax.patches:
        p.set_linewidth(p.get_linewidth() * s)
        if hasattr(p, "set_mutation_scale"):
            p.set_mutation_scale(p.get_mutation_scale() * s)
    for ln in ax.lines:
        ln.set_linewidth(ln.get_linewidth() * s)


OV_BOX_W, OV_BOX_H, OV_GAP_X, OV_GAP_Y = 5.0, 1.0, 2.2, 0.45


def _overview_columns(sheet):
    """The circuit sheets in columns, one per template (the patch's own components first),
    each column in instance order: ``[[(number, title, sends, receives)]]``."""
    cols = {}
    for number, title, column in sheet.entries:
        sends = sorted({b for (a, b) in sheet.links if a == number})
        gets = sorted({a for (a, b) in sheet.links if b == number})
        cols.setdefault(column, []).append((number, title, sends, gets))
    return list(cols.values())


def _overview_size(sheet):
    cols = _overview_columns(sheet)
    rows = max(len(c) for c in cols)
    return (len(cols) * (OV_BOX_W + OV_GAP_X) - OV_GAP_X + 1.0,
            rows * (OV_BOX_H + OV_GAP_Y) - OV_GAP_Y + 1.0)


def _draw_overview(ax, sheet):
    """A box per circuit sheet, a column per template; each box says which sheets it sends
    signals to and receives them from, and a line joins every two sheets that share any."""
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch
    box = {}
    for c, column in enumerate(_overview_columns(sheet)):
        for r, (number, title, sends, gets) in enumerate(column):
            x, y = 0.5 + c * (OV_BOX_W + OV_GAP_X), 0.5 + r * (OV_BOX_H + OV_GAP_Y)
            box[number] = (x, y)
            ax.add_patch(FancyBboxPatch((x, y), OV_BOX_W, OV_BOX_H,
                                        boxstyle="round,pad=0,rounding_size=0.12",
                                        fc="#eef3fb", ec="#1f4e8c", lw=1.0, zorder=3))
            ax.text(x + 0.15, y + 0.3, f"sheet {number}: {title}", ha="left", va="center",
                    fontsize=7.5, fontweight="bold", zorder=4)
            ax.text(x + 0.15, y + 0.72, f"to {_sheet_list(sends) or '-'}; from "
                    f"{_sheet_list(gets) or '-'}", ha="left", va="center", fontsize=6,
                    color="#333333", zorder=4)
    done = set()
    for (a, b) in sorted(sheet.links):
        if (b, a) in done or a == b:
            continue
        done.add((a, b))
        (xa, ya), (xb, yb) = box[a], box[b]
        if abs(xa - xb) < 1e-9:  # same column: an arc beside it
            p, q, rad = (xa + OV_BOX_W, ya + OV_BOX_H / 2), (xb + OV_BOX_W, yb + OV_BOX_H / 2), -0.4
        else:
            if xa > xb:
                (xa, ya), (xb, yb) = (xb, yb), (xa, ya)
            p, q, rad = (xa + OV_BOX_W, ya + OV_BOX_H / 2), (xb, yb + OV_BOX_H / 2), 0.0
        ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-", lw=0.6, color="#7a8aa6", zorder=2,
                                     connectionstyle=f"arc3,rad={rad}", shrinkA=0, shrinkB=0))


def sheet_figures(patch, overview_only=False):
    """``[(Sheet, Figure)]``: every sheet drawn on its page (A4 / letter); with
    ``overview_only`` the overview sheet alone (of a patch with instances)."""
    from matplotlib.figure import Figure
    sheets = patch_sheets(patch, layout=not overview_only)
    total = len(sheets)
    if overview_only:
        sheets = [sh for sh in sheets if sh.kind == "overview"]
    out = []
    for sh in sheets:
        W, H = sh.size
        w_in, h_in = W * UNIT_IN, H * UNIT_IN
        lines = _heading(patch, sh, total, PAGE_IN[1] - 2 * PAGE_MARGIN_IN)
        head_in = sum(size for _, size, _ in lines) * 1.35 / 72.0 + 0.15
        page, s = _fit(w_in, h_in, head_in)
        lines = _heading(patch, sh, total, page[0] - 2 * PAGE_MARGIN_IN)
        head_in = sum(size for _, size, _ in lines) * 1.35 / 72.0 + 0.15
        s = min(s, (page[1] - 2 * PAGE_MARGIN_IN - head_in) / h_in)
        fig = Figure(figsize=page, facecolor="white")
        y = page[1] - PAGE_MARGIN_IN
        for text, size, weight in lines:
            fig.text(PAGE_MARGIN_IN / page[0], y / page[1], text, ha="left", va="top",
                     fontsize=size, fontweight=weight)
            y -= size * 1.35 / 72.0
        top = page[1] - PAGE_MARGIN_IN - head_in
        ax = fig.add_axes((PAGE_MARGIN_IN / page[0], (top - h_in * s) / page[1],
                           w_in * s / page[0], h_in * s / page[1]))
        ax.set_xlim(0, W)
        ax.set_ylim(H, 0)
        ax.set_axis_off()
        if sh.kind == "overview":
            _draw_overview(ax, sh)
        else:
            for part in sh.parts:
                _render_layout(ax, part)
        _scale_artists(ax, s)
        sh.scale, sh.page = s, page
        out.append((sh, fig))
    return out


def sheet_paths(path, sheets):
    """One file per sheet beside ``path``: ``stem-01-overview.svg``, ``stem-02-node-n-1.svg``."""
    path = Path(path)
    out = []
    for sh in sheets:
        slug = re.sub(r"[^A-Za-z0-9]+", "-", sh.title.split(":")[0]).strip("-").lower()
        out.append(path.with_name(f"{path.stem}-{sh.number:02d}-{slug}{path.suffix}"))
    return out


def draw_sheets(patch, path):
    """Draw ``patch`` as sheets: ``.pdf`` one page per sheet; ``.svg`` / ``.png`` one file per
    sheet (:func:`sheet_paths`). Written whole or not at all. Returns the paths written."""
    import contextlib
    import os

    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages

    from .recorders import atomic_write

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("pdf", "svg", "png"):
        raise ValueError(f"draw_sheets writes .pdf, .svg or .png, not {path.suffix or 'none'}")
    figs = sheet_figures(patch)
    with matplotlib.rc_context({"svg.fonttype": "none", "pdf.fonttype": 42}):
        if fmt == "pdf":
            with atomic_write(path, binary=True) as fh, PdfPages(fh) as pdf:
                for _, fig in figs:
                    FigureCanvasAgg(fig)
                    pdf.savefig(fig)
            return [path]
        targets = sheet_paths(path, [sh for sh, _ in figs])
        done = []
        try:  # every sheet to a temporary name first, then all moved into place
            for (sh, fig), target in zip(figs, targets):
                tmp = target.with_name(f".{target.name}.part")
                FigureCanvasAgg(fig)
                with atomic_write(tmp, binary=True) as fh:
                    fig.savefig(fh, format=fmt, dpi=150)
                done.append((tmp, target))
            for tmp, target in done:
                os.replace(tmp, target)
        finally:
            for tmp, _ in done:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
        return targets


# -- the patch panel: the board as the user would cord it -------------------------------------------
#: The fields of the patch panel, in drawing order: (resource, heading, columns, place). Each
#: field has as many jacks as the machine description has of the resource; ``place`` is the
#: field's top-left corner on the page (inches). [emulator's estimate: the 231-R panel's own
#: layout is in no source read; the fields are grouped as the 231R-V manual lists them]
PANEL_FIELDS = (
    ("amplifier", "amplifiers (summers, inverters, high-gain)", 15, (0.45, 1.05)),
    ("integrator", "integrators", 10, (0.45, 4.55)),
    ("servo_multiplier", "servo multipliers", 10, (0.45, 6.05)),
    ("resolver", "servo resolvers", 10, (0.45, 6.85)),
    ("pot", "coefficient potentiometers", 18, (5.45, 1.05)),
    ("squarer", "diode squarers", 10, (5.45, 4.55)),
    ("function_generator", "diode function generators", 10, (5.45, 5.35)),
    ("limiter", "limiters", 10, (5.45, 6.05)),
    ("comparator", "comparators", 10, (5.45, 6.85)),
)
#: Jack spacing on the panel (inches) and the field of the reference and the sources.
PANEL_PITCH = 0.3
PANEL_SOURCES = ("reference and sources", (8.75, 6.85), 6)
#: The order a component's resources are looked at to find its field (most specific first).
PANEL_PREFERENCE = ("integrator", "servo_multiplier", "resolver", "squarer",
                    "function_generator", "limiter", "comparator", "pot", "amplifier")
PANEL_COLOURS = {"amplifier": "#1f77b4", "integrator": "#2ca02c", "pot": "#d35400",
                 "servo_multiplier": "#9467bd", "resolver": "#8c564b", "squarer": "#17becf",
                 "function_generator": "#7f7f00", "limiter": "#e377c2",
                 "comparator": "#c0392b", "sources": "#6b3e00"}


@dataclass
class Panel:
    """The patch panel as corded: ``jacks`` unit name -> (x, y) inches from the page's top
    left, ``fields`` resource -> (heading, [(slot, x, y)]), ``cords`` one per wire
    ``(src, dst, (x0, y0), (x1, y1))``; ``page`` inches."""

    jacks: dict
    fields: dict
    cords: list
    field_of: dict
    page: tuple = PAGE_IN


def _number(name):
    m = re.search(r"(\d+)$", name)
    return int(m.group(1)) if m else None


def panel_layout(patch):
    """Place every component of ``patch`` on the panel field of its machine resource, at the
    jack of its number when the numbers fit the field (``A012`` at amplifier 12), else in the
    order of its number; every cord from jack to jack."""
    comps = patch.components
    machine = patch.machine
    available = dict(getattr(machine, "resources", {}) or {})
    field_of, members = {}, {}
    for name, comp in comps.items():
        used = machine.usage(comp)
        res = next((r for r in PANEL_PREFERENCE if r in used), "sources")
        field_of[name] = res
        members.setdefault(res, []).append(name)
    fields, jacks = {}, {}
    specs = [(res, head, cols, place, available.get(res, 0)) for res, head, cols, place in
             PANEL_FIELDS]
    head, place, cols = PANEL_SOURCES
    specs.append(("sources", head, cols, place, len(members.get("sources", []))))
    for res, heading, cols, (x0, y0), count in specs:
        names = members.get(res, [])
        count = max(count, len(names))
        nums = [_number(n) for n in names]
        literal = all(n is not None and 1 <= n <= count for n in nums) and \
            len(set(nums)) == len(nums) and res != "sources"
        order = sorted(names, key=lambda n: (_number(n) is None, _number(n) or 0, n))
        slot_of = {n: (_number(n) - 1 if literal else k) for k, n in enumerate(order)}
        slots = []
        for k in range(count):
            r, c = divmod(k, cols)
            slots.append((k + 1, x0 + c * PANEL_PITCH + PANEL_PITCH / 2,
                          y0 + 0.2 + r * PANEL_PITCH + PANEL_PITCH / 2))
        for n in names:
            _, x, y = slots[slot_of[n]]
            jacks[n] = (x, y)
        fields[res] = (heading, slots)
    cords = []
    for w in patch.wires:
        src, _, dst, _ = _wire_ports(w, comps)
        cords.append((src, dst, jacks[src], jacks[dst]))
    return Panel(jacks, fields, cords, field_of)


def draw_panel(patch, path):
    """The PACE 231-R patch panel as the user would cord it: every field of jacks with its
    numbers, the patch's units in their places, every cord drawn (coloured by the field it
    comes from). ``.pdf``, ``.svg`` or ``.png``; one page. Returns ``[path]``."""
    import matplotlib
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyBboxPatch, PathPatch
    from matplotlib.path import Path as MPath

    from .recorders import save_figure

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("pdf", "svg", "png"):
        raise ValueError(f"draw_panel writes .pdf, .svg or .png, not {path.suffix or 'none'}")
    panel = panel_layout(patch)
    W, H = panel.page
    fig = Figure(figsize=(W, H), facecolor="white")
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, W)
    ax.set_ylim(H, 0)
    ax.set_axis_off()
    title = str(getattr(patch, "title", "") or "")
    pf = getattr(patch, "file", None)
    lines = _wrap(f"Patch panel: {title}" + (f" \u2014 {Path(str(pf)).name}" if pf else ""),
                  W - 2 * PAGE_MARGIN_IN, HEAD_PT)
    y = PAGE_MARGIN_IN
    for ln in lines:
        ax.text(PAGE_MARGIN_IN, y, ln, ha="left", va="top", fontsize=HEAD_PT,
                fontweight="bold")
        y += HEAD_PT * 1.35 / 72
    machine = getattr(patch.machine, "title", "") or getattr(patch.machine, "name", "")
    ax.text(PAGE_MARGIN_IN, y, f"{machine}: {len(panel.jacks) - 1} units corded with "
            f"{len(panel.cords)} cords; the field layout is the emulator's estimate",
            ha="left", va="top", fontsize=SUB_PT, color="#333333")
    used = set(panel.jacks)
    at = {xy: n for n, xy in panel.jacks.items()}
    for res, (heading, slots) in panel.fields.items():
        if not slots:
            continue
        colour = PANEL_COLOURS.get(res, "#333333")
        x0 = min(x for _, x, _ in slots) - PANEL_PITCH / 2
        y0 = min(y for _, _, y in slots) - PANEL_PITCH / 2
        ax.text(x0, y0 - 0.04, f"{heading} ({len(slots)})", ha="left", va="bottom",
                fontsize=6.5, fontweight="bold", color=colour)
        for slot, x, y in slots:
            name = at.get((x, y))
            on = name in used
            ax.add_patch(FancyBboxPatch((x - 0.12, y - 0.08), 0.24, 0.16,
                                        boxstyle="round,pad=0,rounding_size=0.03",
                                        fc="white" if on else "#f2f2f2",
                                        ec=colour if on else "#cccccc", lw=0.6, zorder=3))
            ax.text(x, y, name if on else str(slot), ha="center", va="center",
                    fontsize=4.6 if on else 4.0, color="black" if on else "#aaaaaa",
                    zorder=4)
    for k, (src, dst, (xa, ya), (xb, yb)) in enumerate(panel.cords):
        sag = 0.12 + 0.04 * (k % 5)  # cords hang a little, each its own way
        mid = ((xa + xb) / 2, (ya + yb) / 2 + sag)
        cord = MPath([(xa, ya), mid, (xb, yb)], [MPath.MOVETO, MPath.CURVE3, MPath.CURVE3])
        ax.add_patch(PathPatch(cord, fc="none", lw=0.35, alpha=0.55, zorder=2,
                               ec=PANEL_COLOURS.get(panel.field_of.get(src), "#333333")))
    with matplotlib.rc_context({"svg.fonttype": "none", "pdf.fonttype": 42}):
        save_figure(fig, path, fmt=fmt, dpi=200)
    return [path]
