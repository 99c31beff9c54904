"""Build a patch object for engine tests straight from components and wires (no YAML)."""
from types import SimpleNamespace

from analogsim.component import MachineContext, component_class


def make_patch(parts, wires, duration=1.0, method="rk4", record_interval=0.01, step=None,
               modes=None, hold_on=None, repop_cycles=1, repop_vary=None, recorders=None,
               beta=1.0):
    """parts: {name: (type, params)}; wires: ["A.port -> B.port", ...] (ports explicit)."""
    ctx = MachineContext()
    comps = {"REF": component_class("reference")("REF", {}, ctx)}
    for name, (kind, params) in parts.items():
        comps[name] = component_class(kind)(name, params, ctx)
    ws = []
    for text in wires:
        src, dst = [s.strip() for s in text.split("->")]
        s, sp = src.split(".")
        d, dp = dst.split(".")
        ws.append(SimpleNamespace(src=s, src_port=sp, dst=d, dst_port=dp, line=None))
    run = SimpleNamespace(duration=duration, method=method, record_interval=record_interval,
                          step=step, modes=modes or ["IC", "OPERATE", "HOLD"], hold_on=hold_on,
                          repop_cycles=repop_cycles, repop_vary=repop_vary, rtol=None, atol=None)
    return SimpleNamespace(components=comps, wires=ws, run=run, file="test.yaml", beta=beta,
                           recorders=recorders or {}, machine=None, title="test",
                           problem_time_unit="s")
