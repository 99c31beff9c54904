"""Compile step: a checked patch becomes a Program (slots, graph, loops, order, state).

What happens here is what an analog programmer does before pressing RESET: follow every cord
(signal slots), find which amplifiers see each other within the same instant (the feedthrough
graph), find the implicit loops patched on purpose (strongly connected components of that
graph), put the rest in an order where each part's inputs are ready before it, and give every
integrator capacitor its place in the state vector. Nothing here integrates; see ``runner``.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import networkx as nx
import numpy as np

from .. import defaults
from ..errors import LoopError, PatchError, RunError


@dataclass
class Block:
    """One component bound to the program: where its inputs, outputs and states live."""

    comp: object
    in_slots: np.ndarray  # signal slot read by each input port (0 = ground)
    out_slots: np.ndarray  # signal slot written by each output port
    limits: np.ndarray  # per output: limit volts (inf where the output does not limit)
    x0: int  # first state index
    nx: int  # number of states

    @property
    def name(self):
        return self.comp.name

    @property
    def xs(self):
        return slice(self.x0, self.x0 + self.nx)


@dataclass
class Group:
    """One step of the evaluation order: a single block, or an algebraic loop of blocks."""

    blocks: list
    loop: bool

    @property
    def names(self):
        return [b.name for b in self.blocks]


def compile_patch(patch):
    """Turn a loaded (validated) patch into a Program ready to run."""
    from ..budget import check_bounds
    from .runner import Program
    check_bounds(patch)  # the hard bounds of a run (step, duration, tolerances): no hang

    comps = patch.components
    # -- signal slots: 0 is ground, then every output port of every component --------------
    outputs = [(comp.name, port) for comp in comps.values() for port in comp.outputs]
    slot_of = {key: slot for slot, key in enumerate(outputs, 1)}
    names = ["GND"] + [f"{name}.{port}" for name, port in outputs]

    driven = {}
    for w in patch.wires:
        key = (w.dst, w.dst_port)
        if key in driven:
            raise PatchError(f"input {w.dst}.{w.dst_port} is driven by two cords",
                             file=patch.file, line=getattr(w, "line", None), component=w.dst,
                             field=w.dst_port)
        if (w.src, w.src_port) not in slot_of:
            raise PatchError(f"no output {w.src}.{w.src_port}", file=patch.file,
                             line=getattr(w, "line", None), component=w.src, field=w.src_port)
        driven[key] = slot_of[(w.src, w.src_port)]

    # -- blocks and state binding ------------------------------------------------------------
    blocks = {}
    nstate = 0
    for comp in comps.values():
        connected = {p for p in comp.inputs if (comp.name, p) in driven}
        comp.bind_wiring(connected)
        in_slots = np.array([driven.get((comp.name, p), 0) for p in comp.inputs], dtype=np.intp)
        out_slots = np.array([slot_of[(comp.name, p)] for p in comp.outputs], dtype=np.intp)
        limits = np.array([comp.limits.get(p, np.inf) for p in comp.outputs], dtype=float)
        blocks[comp.name] = Block(comp, in_slots, out_slots, limits, nstate, comp.nstates)
        nstate += comp.nstates

    # -- electronic mode control: a logic input read from a comparator's relay --------------
    for comp in comps.values():
        if getattr(comp, "mc_modes", None) is not None:
            src = next((w for w in patch.wires if w.dst == comp.name and w.dst_port == "mc"))
            relay = comps[src.src]
            if not getattr(relay, "relay_states", ()) or src.src_port != "state":
                raise PatchError(f"mode control .mc must be wired from a comparator's state "
                                 f"(its relay), not from {src.src}.{src.src_port}",
                                 file=patch.file, line=getattr(src, "line", None),
                                 component=comp.name, field="mode_control")

    # -- loads: each output sees the input conductances of the ports it drives ---------------
    for comp in comps.values():
        comp.loads = {}  # compiled afresh: a patch checked, then run, is not loaded twice
    for w in patch.wires:
        gains = comps[w.dst].params.get("gains")
        gain = float(gains.get(w.dst_port, 1.0)) if isinstance(gains, dict) else 1.0
        loads = comps[w.src].loads
        loads[w.src_port] = loads.get(w.src_port, 0.0) + gain
    for comp in comps.values():
        comp.invalidate()  # a loaded output's arithmetic depends on its loads (realism)

    # -- feedthrough graph, loops, order -----------------------------------------------------
    graph = nx.DiGraph()
    graph.add_nodes_from(comps)
    for w in patch.wires:
        if w.dst_port in comps[w.dst].feedthrough:
            graph.add_edge(w.src, w.dst, port=w.dst_port)
    cond = nx.condensation(graph)
    groups = []
    for node in nx.topological_sort(cond):
        members = cond.nodes[node]["members"]
        is_loop = len(members) > 1 or any(graph.has_edge(m, m) for m in members)
        # keep patch order inside a group, for repeatable reports
        ordered = [blocks[n] for n in comps if n in members]
        groups.append(Group(ordered, is_loop))

    from .stability import attach  # the loop-stability hook: regenerative high-gain loops
    return attach(Program(patch=patch, blocks=list(blocks.values()), groups=groups,
                          slot_names=names, nstate=nstate, graph=graph))


#: loops up to this many members get an exhaustive (smallest) tear set, larger ones a greedy one
TEAR_EXHAUSTIVE = 14


def tear(group):
    """Where to cut an algebraic loop: a smallest set of members (a minimum feedback vertex set
    of the members' dependency graph) whose outputs, taken as the unknowns, leave the other
    members in an order where each is computed from values already known. The analog
    programmer's view: the mass-matrix loop Ay -> inverter -> pot -> Ax -> inverter -> pot -> Ay
    has one unknown (Ay), not six.

    Returns ``(torn, rest)``: indices into ``group.blocks``; ``rest`` in evaluation order.
    Exhaustive for loops of up to TEAR_EXHAUSTIVE members (the first smallest set in patch
    order), greedy (largest in x out degree first) beyond."""
    blocks = group.blocks
    owner = {int(s): i for i, b in enumerate(blocks) for s in b.out_slots}
    g = nx.DiGraph()
    g.add_nodes_from(range(len(blocks)))
    g.add_edges_from((owner[int(s)], j) for j, b in enumerate(blocks) for s in b.in_slots
                     if int(s) in owner)

    def uncut(cut):
        return g.subgraph([v for v in g if v not in cut])

    n = len(blocks)
    if n <= TEAR_EXHAUSTIVE:  # every member cut leaves no cycle: one is found
        torn = next(set(c) for k in range(1, n + 1) for c in itertools.combinations(range(n), k)
                    if nx.is_directed_acyclic_graph(uncut(c)))
    else:
        torn = set()
        while not nx.is_directed_acyclic_graph(h := uncut(torn)):
            cyc = [v for comp in nx.strongly_connected_components(h)
                   if len(comp) > 1 or h.has_edge(*(next(iter(comp)),) * 2) for v in comp]
            torn.add(max(cyc, key=lambda v: (h.in_degree(v) * h.out_degree(v), -v)))
    return sorted(torn), list(nx.lexicographical_topological_sort(uncut(torn)))


def describe_loops(program):
    """One line per algebraic loop: its members (for check and error messages)."""
    return [", ".join(g.names) for g in program.groups if g.loop]


def loop_error(group, t, residual):
    return LoopError(f"algebraic loop did not converge at t={t:.6g} s "
                     f"(residual {residual:.3g} V after {defaults.LOOP_MAX_ITER} iterations); "
                     f"members: {', '.join(group.names)}", component=group.names[0])


def reset_error(program):
    """RESET did not settle: name a comparator whose relay throw changes its own switching
    function at once (a loop through the relay: it buzzes), else the IC networks."""
    comps = program.patch.components
    relay = [name for name, comp in comps.items() if getattr(comp, "relay_states", ())]
    graph = program.graph.copy()
    graph.add_edges_from((w.src, w.dst) for name in relay for w in program.patch.wires
                         if w.dst == name and w.dst_port not in comps[name].feedthrough)
    for members in nx.strongly_connected_components(graph):
        relays = [n for n in members if n in relay]
        if relays and len(members) > 1:
            names = [n for n in comps if n in members]
            return LoopError(f"RESET: the relay of {relays[0]} does not settle: its throw changes "
                             f"its own switching function at once (an algebraic loop through "
                             f"the relay); members: {', '.join(names)}", component=relays[0])
    return RunError("RESET: the integrator initial conditions did not settle (an IC network"
                    " depends on an integrator output in a loop)")
