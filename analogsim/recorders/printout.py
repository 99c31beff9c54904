"""The digital voltmeter read out on the electric typewriter (TR65-79, Tables 7 and 8).

The report: "The numbers in these columns are expressed as a four-digit decimal followed by a
scaling factor consisting of a multiplier and exponent of 10. Thus 0.2765/2E3 indicates that
0.2765 must be multiplied by 2 x 10^3." The four-digit decimal is the voltmeter's reading as a
fraction of the reference (27.65 V on a 100-V machine reads 0.2765); the factor is the
problem units one machine unit (one reference, 100 V) stands for. Column headings were
"printed in capitals because of machine limitations", and so is everything here.

A print-out page (``format_printout``)::

    EAI PACE 231-R DIGITAL VOLTMETER PRINT-OUT
    ROPE STATICS, NODE 1
    PATCH ROPE.YAML    BETA 1 MACHINE S PER S    REFERENCE 100 V
    READING = FOUR-DIGIT DECIMAL X FACTOR: 0.2765/2E3 = 0.2765 X 2 X 10**3

    T = 62.83 MACHINE S = 62.83 S
      AMP         READING  LABEL
      A067     0.2765/2E3  T SIN THETA (LBS)
      I01     -0.9999/1E2
                                                                    PAGE 1

An amplifier read at an output other than its default one is printed ``NAME.PORT``.
``parse_value`` and ``parse_printout`` are the reduction step (the report's IBM 7040 run).
"""
from __future__ import annotations

import math
import re
from decimal import Decimal
from pathlib import Path

import numpy as np

from . import (Channel, atomic_write, beta_of, printout_spec, recorded_channels,
               recorder_config, time_unit, v_ref_of)

#: Width of the typewriter line.
LINE_WIDTH = 72

_VALUE_RE = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))/([+-]?(?:\d+\.?\d*|\.\d+))E([+-]?\d+)$",
                       re.IGNORECASE)


def _factor_text(factor):
    """2000 -> "2E3", 0.5 -> "5E-1", 2500 -> "2.5E3" (multiplier to four significant digits)."""
    if factor == 0 or not math.isfinite(factor):
        raise ValueError(f"a print-out scale factor must be finite and non-zero, not {factor!r}")
    exp = math.floor(math.log10(abs(factor)))
    mant = round(factor / 10.0 ** exp, 3)
    if abs(mant) >= 10.0:
        exp += 1
        mant = round(factor / 10.0 ** exp, 3)
    elif abs(mant) < 1.0:  # log10 rounding just below a power of ten
        exp -= 1
        mant = round(factor / 10.0 ** exp, 3)
    return f"{mant:.4g}E{exp}"


def _decimal_text(d):
    text = f"{d:.4f}"
    if float(text) == 0.0:
        text = "0.0000"
    return text


def format_value(value, scale=None, *, factor=None, v_ref=100.0):
    """The typewriter's ``0.2765/2E3`` for one reading.

    ``scale`` (problem units per volt, as on a recorder channel): ``value`` is then a problem
    value, the decimal is the voltmeter reading ``value / scale / v_ref`` (the fraction of the
    reference) and the factor is ``scale * v_ref``: ``format_value(553, 20)`` is
    ``"0.2765/2E3"``. ``factor`` gives the factor directly instead (``factor=2000``).

    With neither, ``value`` is a plain number (volts, say) and the factor is the power of ten
    that puts the decimal between 0.1 and 1: ``format_value(27.65)`` is ``"0.2765/1E2"``,
    ``format_value(553)`` is ``"0.5530/1E3"``, ``format_value(0)`` is ``"0.0000/1E0"``.

    ``parse_value(format_value(v, ...))`` gives ``v`` back to the four-digit resolution.
    """
    value = float(value)
    if not math.isfinite(value):
        return str(value).upper()
    if factor is None and scale is not None:
        factor = float(scale) * float(v_ref)
    if factor is not None:
        factor = float(factor)
        ftext = _factor_text(factor)
        fval = float(parse_factor(ftext))
        return f"{_decimal_text(value / fval)}/{ftext}"
    if value == 0.0:
        return "0.0000/1E0"
    exp = math.floor(math.log10(abs(value))) + 1
    if round(abs(value) / 10.0 ** exp, 4) >= 1.0:
        exp += 1
    elif round(abs(value) / 10.0 ** exp, 4) < 0.1:
        exp -= 1
    return f"{_decimal_text(value / 10.0 ** exp)}/1E{exp}"


def parse_factor(text):
    """ "2E3" -> Decimal(2000)."""
    m = re.match(r"^([+-]?(?:\d+\.?\d*|\.\d+))E([+-]?\d+)$", text.strip(), re.IGNORECASE)
    if not m:
        raise ValueError(f"not a print-out scale factor: {text!r}")
    return Decimal(m.group(1)).scaleb(int(m.group(2)))


def parse_value(text):
    """``"0.2765/2E3"`` -> 553.0: the decimal times the multiplier times ten to the exponent.

    Spaces are ignored (``"0. 2765/2E3"`` as the report's copy has it); the arithmetic is done
    in decimal, so the result is the nearest float to the exact product."""
    s = re.sub(r"\s+", "", str(text))
    m = _VALUE_RE.match(s)
    if not m:
        raise ValueError(f"not a print-out reading (like 0.2765/2E3): {text!r}")
    d, mult, exp = m.groups()
    return float(Decimal(d) * Decimal(mult).scaleb(int(exp)))


# -- a page --------------------------------------------------------------------------------------
def _amp_name(result, ref):
    name, _, port = ref.partition(".")
    patch = getattr(result, "patch", None)
    comp = (getattr(patch, "components", None) or {}).get(name) if patch is not None else None
    default = getattr(comp, "default_output", "out") if comp is not None else "out"
    return name if (not port or port == default) else ref


def _num(x):
    return f"{float(x):.6g}"


def printout_readings(result):
    """``[(time, [(ref, volts)])]``: the run's print-outs, or, when the engine left none, the
    patch's ``printout.at`` times read from the recorded traces ("end" = the last sample)."""
    pts = list(getattr(result, "printouts", None) or [])
    if pts:
        return [(float(p.time), [(r, float(v)) for r, v in p.values]) for p in pts]
    if not recorder_config(result).get("printout"):
        return []
    chans, at = printout_spec(result)
    t = np.asarray(result.t, dtype=float)
    out = []
    for a in at:
        if a == "end":
            out.append((float(t[-1]), [(c.ref, float(result.signals[c.ref][-1])) for c in chans]))
        else:
            tm = float(a)
            out.append((tm, [(c.ref, float(np.interp(tm, t, result.signals[c.ref])))
                             for c in chans]))
    return out


def format_printout(result, *, page=1):
    """The print-out page as text: a header, then per print time its readings."""
    v_ref = v_ref_of(result)
    patch = getattr(result, "patch", None)
    unit = time_unit(result)
    beta = beta_of(result)
    info = {}
    try:
        for c in recorded_channels(result, include_printout=False):
            info.setdefault(c.ref, c)
        if recorder_config(result).get("printout"):
            for c in printout_spec(result)[0]:
                info[c.ref] = c
    except Exception:  # a reading with no recorder entry is printed unscaled
        pass

    lines = ["EAI PACE 231-R DIGITAL VOLTMETER PRINT-OUT"]
    title = getattr(patch, "title", None) if patch is not None else None
    if title:
        lines.append(str(title))
    head = []
    pfile = getattr(patch, "file", None) if patch is not None else None
    if pfile:
        head.append(f"PATCH {Path(str(pfile)).name}")
    head.append(f"BETA {_num(beta)} MACHINE S PER {unit}")
    head.append(f"REFERENCE {v_ref:g} V")
    lines.append("    ".join(head))
    lines.append("READING = FOUR-DIGIT DECIMAL X FACTOR: 0.2765/2E3 = 0.2765 X 2 X 10**3")
    readings = printout_readings(result)
    if not readings:
        lines += ["", "NO READINGS"]
    for tm, values in readings:
        lines += ["", f"T = {_num(tm)} MACHINE S = {_num(tm / beta)} {unit}",
                  f"  {'AMP':<8s} {'READING':>14s}  LABEL"]
        for ref, volts in values:
            ch = info.get(ref) or Channel(signal=ref, ref=ref)
            scale = ch.scale if ch.scale is not None else 1.0
            text = format_value(volts * scale, scale, v_ref=v_ref)
            label = ch.label or ""
            if ch.unit and ch.scale is not None:
                label = f"{label} ({ch.unit})" if label else f"({ch.unit})"
            lines.append(f"  {_amp_name(result, ref):<8s} {text:>14s}  {label}".rstrip())
    lines += ["", f"PAGE {page}".rjust(LINE_WIDTH)]
    return "\n".join(line.upper() for line in lines) + "\n"


def write_printout(result, path, *, page=1):
    """Write the print-out page to ``path`` (whole or not at all). Returns the path."""
    text = format_printout(result, page=page)
    with atomic_write(path) as fh:
        fh.write(text)
    return Path(path)


_TIME_RE = re.compile(r"^T = (\S+) MACHINE S = (\S+) ")
_LINE_RE = re.compile(r"^\s+(\S+)\s+(\S+/\S+E[+-]?\d+)(?:\s+(.*))?$")


def parse_printout(text):
    """The reduction step: a print-out page back to numbers.

    Returns ``[{"time": machine s, "time_problem": ..., "amplifier": "A067",
    "reading": "0.2765/2E3", "value": 553.0, "label": ...}]``."""
    out = []
    tm = tp = None
    for line in str(text).splitlines():
        m = _TIME_RE.match(line)
        if m:
            tm, tp = float(m.group(1)), float(m.group(2))
            continue
        m = _LINE_RE.match(line)
        if m and tm is not None:
            try:
                value = parse_value(m.group(2))
            except ValueError:
                continue
            out.append({"time": tm, "time_problem": tp, "amplifier": m.group(1),
                        "reading": m.group(2), "value": value, "label": m.group(3) or ""})
    return out
