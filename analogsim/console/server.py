"""The console's server: the machine run in steps by one thread, the page fed by server-sent
events, commands taken as small JSON posts. Python's standard library only
(``http.server.ThreadingHTTPServer``), bound to 127.0.0.1.

Threads: the HTTP server's own (``serve_forever``), one per open request (the event stream of
each page), and the machine's. Every thread ends when the console stops: Ctrl-C, the last page
closed (its event stream gone for ``defaults.CONSOLE_LINGER`` seconds), or ``Console.stop()``.
"""
from __future__ import annotations

import errno
import json
import math
import tempfile
import threading
import time
from collections import deque
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from .. import defaults
from ..errors import AnalogsimError, PatchError
from .machine import Machine
from .savepatch import default_target, save_patch

STATIC = Path(__file__).with_name("static")
_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
          ".css": "text/css; charset=utf-8"}
MODES = ("RESET", "OPERATE", "HOLD")


def patch_svg(patch):
    """The patch drawn by ``analogsim draw`` (draw.draw_patch) as SVG text, and its layout:
    block name -> (x, y, w, h, kind) in the drawing's layout units."""
    from ..draw import draw_patch
    with tempfile.TemporaryDirectory(prefix="analogsim-console-") as tmp:
        out = Path(tmp) / "patch.svg"
        lay = draw_patch(patch, out)
        svg = out.read_text()
    blocks = {nd.name: (nd.x, nd.y, nd.w, nd.h, nd.kind)
              for nd in lay.nodes.values() if not nd.dummy}
    return svg[svg.find("<svg"):], blocks


class Console:
    """One machine, its stepping thread, and what the pages are sent."""

    def __init__(self, path, realism="ideal", seed=None, overrides=None):
        self.lock = threading.RLock()
        self.stopping = threading.Event()
        self.wake = threading.Event()
        self.changed = threading.Condition()
        self.frames = deque(maxlen=defaults.CONSOLE_FRAMES_KEPT)
        self.seq = 0
        self.clients = 0
        self.ever_connected = False
        self.alone_since = None
        self.realism, self.seed, self.overrides = realism, seed, overrides
        self._open(path)

    # -- the machine -----------------------------------------------------------------------
    def _open(self, path):
        machine = Machine(path, realism=self.realism, seed=self.seed, overrides=self.overrides)
        svg, blocks = patch_svg(machine.patch)
        with self.lock:
            self.machine = machine
            self.original = machine.settings()
            self.svg, self.blocks = svg, blocks
            self.mode = "RESET"
            self.cycle = 0
            self.repop = False
            self.period = machine.duration
            self.stop_at = machine.duration
            self.pace = "real"
            self.traced = self._traced()
            self.generation = getattr(self, "generation", 0) + 1
            self.loaded_ts = machine.time_scale
            self._publish_now(reset=True)

    def _traced(self):
        """The signals the strip chart and the X-Y plotter draw (the patch's recorders, or
        the first integrators when it has none)."""
        m = self.machine
        rec = m.patch.recorders or {}
        chart = []
        for sc in rec.get("stripchart") or []:
            for ch in sc.get("channels", []):
                chart.append({"signal": m.ref(ch["signal"]), "label": ch.get("label") or
                              ch["signal"], "scale": ch.get("scale") or 1.0,
                              "unit": ch.get("unit") or "V"})
        if not chart:
            chart = [{"signal": f"{n}.{c.default_output}", "label": n, "scale": 1.0,
                      "unit": "V"} for n, c in m.patch.components.items()
                     if c.type_name == "integrator"][:4]
        xy = []
        for p in rec.get("xy") or []:
            xy.append({"x": m.ref(p["x"]), "y": m.ref(p["y"]), "label": p.get("label") or "",
                       "x_scale": p.get("x_scale") or 1.0, "y_scale": p.get("y_scale") or 1.0})
        if not xy and len(chart) >= 2:
            xy = [{"x": chart[0]["signal"], "y": chart[1]["signal"], "label": "",
                   "x_scale": chart[0]["scale"], "y_scale": chart[1]["scale"]}]
        sigs = []
        for c in chart:
            sigs.append(c["signal"])
        for p in xy:
            sigs += [p["x"], p["y"]]
        order = list(dict.fromkeys(sigs))
        return {"chart": chart, "xy": xy, "signals": order,
                "columns": [m.index[s] for s in order]}

    def info(self):
        """Everything the page needs once: the drawing, the pots, the lamps, the recorders."""
        with self.lock:
            m = self.machine
            p = m.patch
            amps = {}
            for name, comp in p.components.items():
                for port in getattr(comp, "limits", {}) or {}:
                    if math.isfinite(comp.limits[port]):
                        amps[f"{name}.{port}"] = name
            return {"title": p.title or Path(p.file).name, "file": p.file,
                    "realism": self.realism, "svg": self.svg, "v_ref": p.machine.v_ref, "blocks": self.blocks,
                    "signals": m.signals, "amplifiers": amps,
                    "defaults": {n: f"{n}.{p.components[n].default_output}"
                                 for n in p.components if n != "REF"},
                    "pots": [{"name": n, "setting": p.components[n].setting,
                              "note": p.notes.get(n, "")} for n in m.pots],
                    "traced": self.traced, "duration": m.duration, "interval": m.interval,
                    "time_scale": m.time_scale,
                    "time_scales": [float(s) for s in p.machine.time_scales],
                    "save_to": str(default_target(p.file)), "generation": self.generation,
                    "state": self._state()}

    def _state(self):
        return {"mode": self.mode, "repop": self.repop, "period": self.period,
                "stop_at": self.stop_at, "pace": self.pace, "cycle": self.cycle,
                "time_scale": self.machine.time_scale}

    def _publish(self, frame, reset=False, error=None):
        """A frame for the pages: new record rows of the traced signals, every signal now,
        the lamps, the mode."""
        m = self.machine
        cols = self.traced["columns"]
        new = frame.rows if frame else ([m.last] if reset else [])  # RESET: the t = 0 record
        rows = [[r[0]] + [r[c] for c in cols] for r in new]
        lamps = {}
        if not reset:
            v_ref = m.patch.machine.v_ref
            for sig, (_, lit) in m.lamps().items():
                lamps[sig] = 2 if lit or abs(m.value(sig)) >= v_ref * defaults.OVERLOAD_FRACTION \
                    else 1
        out = {"t": m.t, "rows": rows, "now": list(m.last[1:]), "lamps": lamps,
               "reset": reset, "pots": m.settings(), "state": self._state(),
               "generation": self.generation}
        if error:
            out["error"] = error
        with self.changed:
            self.seq += 1
            self.frames.append((self.seq, json.dumps(_nan_safe(out))))
            self.changed.notify_all()

    def _publish_now(self, reset=False, error=None):
        self._publish(None, reset=reset, error=error)

    def run_machine(self):
        """The machine's thread: OPERATE in chunks of record intervals, paced to wall time
        (``pace: real``) or as fast as it computes (``pace: fast``)."""
        wall_per_interval = 1e-4
        while not self.stopping.is_set():
            frame = None
            with self.lock:
                if self.mode == "OPERATE":
                    frame, wall_per_interval = self._chunk(wall_per_interval)
            if frame is None:
                self.wake.wait(defaults.CONSOLE_TICK)
                self.wake.clear()
            self._linger()

    def _chunk(self, wpi):
        m = self.machine
        end = self.period if self.repop else self.stop_at
        left = m.steps_to(end) if end else 1 << 30
        cap = max(1, int(defaults.CONSOLE_TICK / max(wpi, 1e-7)))  # about one tick of work
        if self.pace == "real":
            due = int(math.floor((time.monotonic() - self.wall0) / m.interval - 1e-9)) \
                - self.done
            n = min(due, cap, left)
        else:
            n = min(cap, left)
        if left <= 0:
            if self.repop:
                self.cycle += 1
                m.reset()
                self._go()
                self._publish_now(reset=True)
                return True, wpi
            self.mode = "HOLD"
            self._publish_now()
            return True, wpi
        if n <= 0:
            return None, wpi
        t0 = time.perf_counter()
        try:
            frame = m.operate(n)
        except Exception as err:  # noqa: BLE001  (a NaN, a loop that fails: one line, HOLD)
            self.mode = "HOLD"
            self._publish_now(error=one_line(err))
            return True, wpi
        self.done += n
        wpi = 0.5 * wpi + 0.5 * (time.perf_counter() - t0) / n
        self._publish(frame)
        return frame, wpi

    def _go(self):
        """OPERATE from now: the wall clock the real-time pace follows."""
        self.wall0 = time.monotonic()
        self.done = 0

    # -- commands (from the page) ----------------------------------------------------------
    def command(self, body):
        """One command of the page -> a JSON-able answer; a mistake -> {"error": one line}."""
        try:
            with self.lock:
                answer = self._command(body)
        except Exception as err:  # noqa: BLE001  (the page shows one line, never a traceback)
            return {"error": one_line(err)}
        self.wake.set()
        return answer or {"ok": True}

    def _command(self, body):
        m = self.machine
        cmd = body.get("cmd")
        if cmd == "mode":
            mode = body.get("mode")
            if mode not in MODES:
                raise PatchError(f"unknown mode {mode!r} (RESET, OPERATE or HOLD)", field="mode")
            if mode == "RESET":
                self.cycle = 0
                m.reset()
                self.mode = "RESET"
                self._publish_now(reset=True)
            elif mode == "OPERATE":
                end = self.period if self.repop else self.stop_at
                if end and m.steps_to(end) <= 0 and not self.repop:
                    raise PatchError(f"the machine is at t = {m.t:g} s, past the stop time; "
                                     f"press RESET", field="stop at")
                self.mode = "OPERATE"
                self._go()
                self._publish_now()
            else:
                self.mode = "HOLD"
                self._publish_now()
        elif cmd == "pot":
            setting = m.set_pot(str(body.get("name")), body.get("value"))
            self._publish_now(reset=self.mode == "RESET")
            return {"ok": True, "setting": setting}
        elif cmd == "repop":
            period = _positive(body.get("period", self.period), "rep-op period")
            self.repop = bool(body.get("on"))
            self.period = period
            self._publish_now()
        elif cmd == "stop_at":
            value = body.get("value")
            self.stop_at = None if value in (None, "", 0) else _positive(value, "stop at")
            self._publish_now()
        elif cmd == "pace":
            if body.get("pace") not in ("real", "fast"):
                raise PatchError("pace is real or fast", field="pace")
            self.pace = body["pace"]
            self._go()
        elif cmd == "time_scale":
            m.set_time_scale(body.get("value"))
            self.mode, self.cycle = "RESET", 0
            self._publish_now(reset=True)
        elif cmd == "save":
            name = (body.get("file") or "").strip()
            target = Path(name) if name else default_target(m.patch.file)
            how = save_patch(m.patch, m.settings(), target, original=self.original,
                             time_scale=m.time_scale if m.time_scale != self.loaded_ts else None)
            return {"ok": True, "file": str(target), "how": how}
        elif cmd == "open":
            name = (body.get("file") or "").strip()
            if not name:
                raise PatchError("name a patch file to open", field="open")
            self._open(name)
            return {"ok": True, "reload": True}
        else:
            raise PatchError(f"unknown command {cmd!r}", field="cmd")
        return None

    # -- pages -------------------------------------------------------------------------------
    def _linger(self):
        """Stop when the last page has been gone for CONSOLE_LINGER seconds."""
        with self.changed:
            if self.ever_connected and self.clients == 0:
                if self.alone_since is None:
                    self.alone_since = time.monotonic()
                elif time.monotonic() - self.alone_since > defaults.CONSOLE_LINGER:
                    self.stopping.set()
            else:
                self.alone_since = None

    def events(self, write):
        """Feed one page: every frame from now on, until the console stops or the page goes."""
        with self.changed:
            self.clients += 1
            self.ever_connected = True
            last = self.seq - 1  # the latest frame at once
        try:
            while not self.stopping.is_set():
                with self.changed:
                    if self.seq <= last:
                        self.changed.wait(defaults.CONSOLE_HEARTBEAT)
                    pending = [(s, f) for s, f in self.frames if s > last]
                if pending:
                    last = pending[-1][0]
                    write("".join(f"data: {f}\n\n" for _, f in pending))
                else:
                    write(": beat\n\n")
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass
        finally:
            with self.changed:
                self.clients -= 1

    def stop(self):
        self.stopping.set()
        self.wake.set()
        with self.changed:
            self.changed.notify_all()


def one_line(err):
    """An error as the page shows it: the emulator's one line, or the exception's own."""
    if isinstance(err, AnalogsimError):
        return err.one_line()
    return " ".join(f"internal error: {type(err).__name__}: {err}".split())


def _positive(value, field):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PatchError(f"{value!r} is not a number", field=field) from None
    if not math.isfinite(v) or v <= 0:
        raise PatchError(f"{v:g} must be a positive number of machine seconds", field=field)
    return v


def _nan_safe(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _nan_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_nan_safe(v) for v in obj]
    return obj


class _Handler(BaseHTTPRequestHandler):
    console: Console = None  # set on the subclass made per server
    protocol_version = "HTTP/1.1"
    timeout = 10  # seconds a connection may stay silent (no idle socket keeps a thread)

    def log_message(self, fmt, *args):  # quiet: the console prints its address only
        pass

    def _send(self, code, body, ctype="application/json"):
        data = body if isinstance(body, bytes) else body.encode()
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")  # one request per connection: none left idle
        self.end_headers()
        self.close_connection = True
        self.wfile.write(data)

    def do_GET(self):  # noqa: N802
        path = self.path.split("?", 1)[0]
        if path == "/":
            path = "/index.html"
        if path == "/api/info":
            self._send(200, json.dumps(_nan_safe(self.console.info())))
        elif path == "/api/events":
            self.send_response(200)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-store")
            self.send_header("Connection", "close")
            self.end_headers()
            self.close_connection = True

            def write(text):
                self.wfile.write(text.encode())
                self.wfile.flush()
            self.console.events(write)
        else:
            f = (STATIC / path.lstrip("/")).resolve()
            if f.parent != STATIC.resolve() or not f.is_file() or f.suffix not in _TYPES:
                self._send(404, "not found", "text/plain")
                return
            self._send(200, f.read_bytes(), _TYPES[f.suffix])

    def do_POST(self):  # noqa: N802
        if self.path != "/api/command":
            self._send(404, "not found", "text/plain")
            return
        try:
            n = int(self.headers.get("Content-Length") or 0)
            if n > defaults.CONSOLE_MAX_POST:
                raise ValueError
            body = json.loads(self.rfile.read(n) or b"{}")
            if not isinstance(body, dict):
                raise ValueError
        except ValueError:
            self._send(400, json.dumps({"error": "a command is a small JSON object"}))
            return
        self._send(200, json.dumps(_nan_safe(self.console.command(body))))


class Server(ThreadingHTTPServer):
    daemon_threads = False  # server_close() joins every request thread
    block_on_close = True


def start(console, port=defaults.CONSOLE_PORT):
    """Listen on 127.0.0.1:port and start the HTTP and machine threads -> (server, threads).
    A port in use is a one-line error (another console on it)."""
    handler = type("Handler", (_Handler,), {"console": console})
    try:
        server = Server(("127.0.0.1", int(port)), handler)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise AnalogsimError(f"port {port} on 127.0.0.1 is in use (another console?); "
                                 f"choose another with --port", field="--port") from None
        raise AnalogsimError(f"cannot listen on 127.0.0.1:{port}: {exc.strerror or exc}",
                             field="--port") from None
    threads = [threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.2},
                                name="console-http"),
               threading.Thread(target=console.run_machine, name="console-machine")]
    for th in threads:
        th.start()
    return server, threads


def shutdown(console, server, threads):
    """Stop the machine, the event streams and the server; join every thread."""
    console.stop()
    server.shutdown()
    server.server_close()  # joins the request threads (daemon_threads is off)
    for th in threads:
        th.join()


def serve(path, port=defaults.CONSOLE_PORT, realism="ideal", seed=None, overrides=None,
          announce=print):
    """Run the console on 127.0.0.1:port until Ctrl-C or the last page closes."""
    console = Console(path, realism=realism, seed=seed, overrides=overrides)
    server, threads = start(console, port)
    host, real_port = server.server_address[:2]
    announce(f"analogsim console: http://{host}:{real_port}/  ({console.machine.patch.file}; "
             f"Ctrl-C or close the page to stop)")
    try:
        while not console.stopping.wait(0.2):
            pass
    finally:
        shutdown(console, server, threads)
    return 0
