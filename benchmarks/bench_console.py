"""Does the console keep up with real time? Machine seconds advanced per wall second.

    python benchmarks/bench_console.py                       # the 10-segment Phase II patch
    python benchmarks/bench_console.py --patch patches/examples/vanderpol.yaml --seconds 5

Measured in one process, one after the other:

1. ``analogsim.run`` of the patch for the same machine time (the baseline: the engine alone);
2. the console's stepping loop without a browser (``console.machine.Machine.operate`` in chunks
   of about one tick of wall time, the lamps read after each chunk, as the console's machine
   thread does);
3. the whole console at "as fast as it computes": its server, its machine thread, frames
   encoded as JSON and sent over server-sent events to a reader that parses them all;
4. the whole console at "real time" for a few wall seconds: machine time over wall time
   (it keeps up when it is behind the wall clock by no more than one record interval, the
   grain it advances by, plus a tick).

Prints machine seconds per wall second of each and the ratios to the baseline, and the load.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import analogsim  # noqa: E402
from analogsim import defaults  # noqa: E402
from analogsim.console import server as srv  # noqa: E402
from analogsim.console.machine import Machine  # noqa: E402


def baseline(path, seconds):
    patch = analogsim.load(path)
    patch.run.duration = seconds
    fast = analogsim.compile(patch, fast=True)
    t0 = time.perf_counter()
    fast.run()
    return seconds / (time.perf_counter() - t0)


def stepping(path, seconds):
    m = Machine(path)
    wpi, t0 = 1e-4, time.perf_counter()
    while m.steps_to(seconds):
        n = min(m.steps_to(seconds), max(1, int(defaults.CONSOLE_TICK / wpi)))
        t1 = time.perf_counter()
        m.operate(n)
        m.lamps()
        wpi = 0.5 * wpi + 0.5 * (time.perf_counter() - t1) / n
    return m.t / (time.perf_counter() - t0)


def whole(path, pace, seconds=None, wall=None):
    """Machine seconds per wall second of the console serving one page-like reader."""
    c = srv.Console(path)
    server, threads = srv.start(c, 0)
    base = "http://%s:%d" % server.server_address[:2]
    got = {"frames": 0, "bytes": 0}

    def reader():
        try:
            with urllib.request.urlopen(base + "/api/events", timeout=30) as r:
                for line in r:
                    if line.startswith(b"data: "):
                        json.loads(line[6:])
                        got["frames"] += 1
                        got["bytes"] += len(line)
                    if c.stopping.is_set():
                        break
        except OSError:
            pass

    th = threading.Thread(target=reader)
    th.start()
    time.sleep(0.5)
    c.command({"cmd": "stop_at", "value": seconds or ""})
    c.command({"cmd": "pace", "pace": pace})
    t0 = time.perf_counter()
    c.command({"cmd": "mode", "mode": "OPERATE"})
    if seconds:
        while c.mode == "OPERATE":
            time.sleep(0.01)
    else:
        time.sleep(wall)
    elapsed = time.perf_counter() - t0
    t_machine = c.machine.t
    got["behind"] = elapsed - t_machine
    got["grain"] = c.machine.interval + defaults.CONSOLE_TICK
    srv.shutdown(c, server, threads)
    th.join()
    return t_machine / elapsed, got


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--patch", default=str(ROOT / "patches" / "mooring" / "dynamic_A_10seg.yaml"))
    ap.add_argument("--seconds", type=float, default=64.0, help="machine seconds (1-3)")
    ap.add_argument("--wall", type=float, default=8.0, help="wall seconds at real time (4)")
    args = ap.parse_args(argv)
    print(f"patch {args.patch}; {args.seconds:g} machine s; load {os.getloadavg()[0]:.2f} "
          f"(1-min), {os.cpu_count()} cores")
    b = baseline(args.patch, args.seconds)
    s = stepping(args.patch, args.seconds)
    f, got = whole(args.patch, "fast", seconds=args.seconds)
    r, got_r = whole(args.patch, "real", wall=args.wall)
    print(f"{'':44s} machine s / wall s   vs run")
    print(f"{'1 analogsim.run (engine alone)':44s} {b:12.1f} {1:10.2f}")
    print(f"{'2 console stepping loop, no browser':44s} {s:12.1f} {s / b:10.2f}")
    print(f"{'3 console + SSE, as fast as it computes':44s} {f:12.1f} {f / b:10.2f}"
          f"   ({got['frames']} frames, {got['bytes'] / 1e6:.1f} MB)")
    print(f"{'4 console + SSE, real time':44s} {r:12.3f}"
          f"   ({got_r['frames']} frames in {args.wall:g} s; behind the wall clock by "
          f"{got_r['behind']:.3f} s at the end, grain {got_r['grain']:.3f} s)")
    kept = f >= 1.0 and got_r["behind"] <= got_r["grain"]
    print(f"real time kept: {'yes' if kept else 'NO'} (headroom {f:.1f}x at full speed)")


if __name__ == "__main__":
    main()
