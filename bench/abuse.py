#!/usr/bin/env python3
"""Abuse benchmark of `funnelras serve`: reruns every row of issue 13's table.

usage: bench/abuse.py [--binary build/server/funnelras] [--only NAME ...] [--json OUT]
                      [--parse-timeout S] [--phase-seconds S] [--list]

Python 3 standard library only. The script starts its own servers (`funnelras serve --host
127.0.0.1 --port 0 --examples examples --web web` plus each scenario's flags), one or more per
scenario, on free loopback ports, and kills every one of them at the end, on Ctrl-C or on
SIGTERM. Each measure is one line `SCENARIO  MEASURE  VALUE` on stdout; `--json OUT` also writes
them all as one JSON object (`--json -` prints it). Scenarios, in order (`--only` picks some):

  parse            time to the answer of a ~1 MiB synthesize body (85k empty objects, 85k empty
                   arrays, nested arrays at depth 60; 10k objects for scale), --parse-timeout each
  starvation       health p50/p99 (100 sequential GETs, a connection each, 5 s timeout) idle and
                   while 200 slowloris sockets, 50 idle keep-alive connections, 8 max-cost
                   synthesize requests, and slowloris + synthesize are held; timeouts and 503s;
                   and when one health request with a --patient-seconds timeout is answered
  sigterm          time from SIGTERM to exit, idle and with 2 slowloris sockets (cap 15 s)
  range            400 ranges on POST synthesize, 1500 ranges on GET /index.html: status, bytes
  host             Host/Origin attacker.example on GET health and POST synthesize; no Host
  budget           max-cost synthesize under --budget-ms 1000 and 10000 (3 runs each): median,
                   worst, overrun; a dimension-64 scenario's answer size
  reuseport        a second server on the same port: exits (code) or starts
  early413         the head of a POST with Content-Length 100 MiB: time to the 413
  pipelining       two GETs in one write: answers within 3 s
  halfclose        POST synthesize then shutdown(SHUT_WR): is an answer received
  symlinks         examples/x.json and web/x linking outside (temporary copies of both folders)
  snapshot-memory  RSS around one and four concurrent 4096x4096 snapshots, and 10 s later
  headers          Cache-Control on the API, CSP and frame-ancestors on the page

The whole run takes about 5 minutes on a 2-core machine with the defaults (the slow rows are
bounded by --parse-timeout, 20 s a body, --phase-seconds, 25 s, and --patient-seconds, 45 s, a
starvation phase).
"""

import argparse
import json
import os
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = os.path.join(ROOT, "examples")
WEB = os.path.join(ROOT, "web")
MIB = 1 << 20

# --------------------------------------------------------------------------------------------
# Reporting


class Report:
    """Prints one line per measure and keeps them for the JSON summary."""

    def __init__(self):
        self.scenarios = {}

    def add(self, scenario, measure, value):
        self.scenarios.setdefault(scenario, {})[measure] = value
        print(f"{scenario:<16} {measure:<60} {show(value)}", flush=True)


def show(value):
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:,.0f}"
    if isinstance(value, int) and not isinstance(value, bool):
        return f"{value:,}"
    return str(value)


def ms(seconds):
    return round(seconds * 1000.0, 1)


def percentile(values, p):
    """Nearest rank; None stands for a timeout and sorts last."""
    if not values:
        return None
    ordered = sorted(values, key=lambda v: float("inf") if v is None else v)
    rank = max(1, -(-len(ordered) * p // 100))
    return ordered[int(rank) - 1]


# --------------------------------------------------------------------------------------------
# The server under test


class Server:
    """One `funnelras serve` child process on 127.0.0.1, its stderr in a log file."""

    running = []  # every server started and not yet reaped, for the cleanup on exit

    def __init__(self, binary, flags=(), port=0, examples=EXAMPLES, web=WEB):
        self.log = tempfile.NamedTemporaryFile(prefix="abuse-serve-", suffix=".log", delete=False)
        self.args = [binary, "serve", "--host", "127.0.0.1", "--port", str(port),
                     "--examples", examples, "--web", web, *flags]
        self.process = subprocess.Popen(self.args, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=self.log)
        Server.running.append(self)
        self.port = None

    @property
    def pid(self):
        return self.process.pid

    def log_text(self):
        with open(self.log.name, "r", errors="replace") as f:
            return f.read()

    def wait_listening(self, timeout=10.0):
        """The port once the server prints it, or None when the process exits first."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = re.search(r"listening on http://127\.0\.0\.1:(\d+)", self.log_text())
            if found:
                self.port = int(found.group(1))
                return self.port
            if self.process.poll() is not None:
                return None
            time.sleep(0.05)
        return None

    def rss_kib(self):
        return self._status_kib("VmRSS")

    def hwm_kib(self):
        return self._status_kib("VmHWM")

    def _status_kib(self, field):
        try:
            with open(f"/proc/{self.pid}/status") as f:
                for line in f:
                    if line.startswith(field + ":"):
                        return int(line.split()[1])
        except OSError:
            pass
        return None

    def stop(self, grace=1.0):
        """SIGTERM, then SIGKILL after `grace` seconds; always reaps the process."""
        if self.process.poll() is None:
            try:
                self.process.send_signal(signal.SIGTERM)
                self.process.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self in Server.running:
            Server.running.remove(self)
        self.log.close()
        try:
            os.unlink(self.log.name)
        except OSError:
            pass

    @classmethod
    def stop_all(cls):
        for server in list(cls.running):
            server.stop(grace=0.5)


class Serving:
    """`with Serving(ctx, flags) as server:` a started server, stopped on the way out."""

    def __init__(self, ctx, flags=(), **kwargs):
        self.server = Server(ctx.binary, flags, **kwargs)

    def __enter__(self):
        if self.server.wait_listening() is None:
            text = self.server.log_text()
            self.server.stop()
            raise RuntimeError(f"the server did not start: {' '.join(self.server.args)}\n{text}")
        return self.server

    def __exit__(self, *exc):
        self.server.stop()
        return False


# --------------------------------------------------------------------------------------------
# Raw HTTP over sockets (so that Host, Range, pipelining and half-close are ours to shape)


class Response:
    def __init__(self, status, headers, body, nbytes, seconds):
        self.status = status
        self.headers = headers  # lower-case names; repeated fields joined with ", "
        self.body = body  # bytes, or None when not kept
        self.nbytes = nbytes  # body bytes received
        self.seconds = seconds  # from the request's first byte to the answer's last

    def json(self):
        return json.loads(self.body)


class Reader:
    """Buffered reads from a socket, every read bounded by one deadline."""

    def __init__(self, sock, deadline):
        self.sock = sock
        self.deadline = deadline
        self.buffer = b""

    def _fill(self):
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError("deadline")
        self.sock.settimeout(left)
        try:
            data = self.sock.recv(1 << 16)
        except socket.timeout:
            raise TimeoutError("deadline") from None
        if not data:
            raise EOFError("closed")
        self.buffer += data

    def until(self, marker, limit=1 << 20):
        while marker not in self.buffer:
            if len(self.buffer) > limit:
                raise ValueError("answer head too long")
            self._fill()
        head, self.buffer = self.buffer.split(marker, 1)
        return head

    def take(self, n, keep):
        """Reads n bytes; returns them (keep) or b"" (only counted)."""
        kept, got = [], 0
        while got < n:
            if not self.buffer:
                self._fill()
            piece, self.buffer = self.buffer[: n - got], self.buffer[n - got:]
            got += len(piece)
            if keep:
                kept.append(piece)
        return b"".join(kept)

    def rest(self, keep):
        """Reads to the end of the stream; returns (bytes or b"", count)."""
        kept, got = [], 0
        while True:
            got += len(self.buffer)
            if keep:
                kept.append(self.buffer)
            self.buffer = b""
            try:
                self._fill()
            except EOFError:
                return b"".join(kept), got


def read_response(reader, keep_body=True, started=None):
    started = time.monotonic() if started is None else started
    head = reader.until(b"\r\n\r\n").decode("latin-1")
    lines = head.split("\r\n")
    parts = lines[0].split(" ", 2)
    status = int(parts[1])
    headers = {}
    for line in lines[1:]:
        name, _, value = line.partition(":")
        key = name.strip().lower()
        headers[key] = (headers[key] + ", " if key in headers else "") + value.strip()
    if "content-length" in headers:
        n = int(headers["content-length"])
        body = reader.take(n, keep_body)
    elif "chunked" in headers.get("transfer-encoding", "").lower():
        chunks, n = [], 0
        while True:
            size = int(reader.until(b"\r\n").split(b";")[0], 16)
            if size == 0:
                reader.until(b"\r\n")
                break
            chunks.append(reader.take(size, keep_body))
            reader.take(2, False)
            n += size
        body = b"".join(chunks)
    elif status in (204, 304) or 100 <= status < 200:
        body, n = b"", 0
    else:
        body, n = reader.rest(keep_body)
    return Response(status, headers, body if keep_body else None, n, time.monotonic() - started)


def request(method, path, body=None, headers=(), host="127.0.0.1", close=True):
    """The bytes of one HTTP/1.1 request; host=None leaves the Host field out."""
    lines = [f"{method} {path} HTTP/1.1"]
    if host is not None:
        lines.append(f"Host: {host}")
    lines.extend(f"{name}: {value}" for name, value in headers)
    if body is not None:
        lines.append("Content-Type: application/json")
        lines.append(f"Content-Length: {len(body)}")
    if close:
        lines.append("Connection: close")
    return ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1") + (body or b"")


def connect(port, timeout=5.0):
    return socket.create_connection(("127.0.0.1", port), timeout=timeout)


def exchange(port, data, timeout, keep_body=True, half_close=False, sockets=None):
    """Sends `data` on a new connection and reads one answer within `timeout` seconds.

    Raises TimeoutError, EOFError (closed without an answer) or OSError. `sockets`, when
    given, is a list the open socket is added to, so that another thread can shut it down.
    """
    started = time.monotonic()
    deadline = started + timeout
    sock = connect(port, timeout=min(timeout, 5.0))
    if sockets is not None:
        sockets.append(sock)
    try:
        sock.settimeout(max(0.01, deadline - time.monotonic()))
        sock.sendall(data)
        if half_close:
            sock.shutdown(socket.SHUT_WR)
        return read_response(Reader(sock, deadline), keep_body, started)
    except socket.timeout:
        raise TimeoutError("deadline") from None
    finally:
        sock.close()


def outcome(call):
    """Runs call() -> Response; returns (Response or None, "timeout"/"closed"/"error: ..." or status)."""
    try:
        response = call()
        return response, response.status
    except TimeoutError:
        return None, "timeout"
    except EOFError:
        return None, "closed"
    except (OSError, ValueError) as error:
        return None, f"error: {error}"


def get(port, path, timeout=10.0, **kwargs):
    return exchange(port, request("GET", path), timeout, **kwargs)


def post(port, path, body, timeout=30.0, headers=(), **kwargs):
    return exchange(port, request("POST", path, body, headers), timeout, **kwargs)


# --------------------------------------------------------------------------------------------
# Load holders: slowloris sockets, idle keep-alive connections, synthesize requests in flight


class Slowloris:
    """n connections that each send one more header line every `every` seconds, never ending."""

    def __init__(self, port, n, every=3.0):
        self.sockets, self.failed = [], 0
        for i in range(n):
            try:
                sock = connect(port, timeout=2.0)
                sock.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow-{i}: 0\r\n".encode())
                self.sockets.append(sock)
            except OSError:
                self.failed += 1
        self.every = every
        self.stopped = threading.Event()
        self.thread = threading.Thread(target=self._trickle, daemon=True)
        self.thread.start()

    def _trickle(self):
        line = 1
        while not self.stopped.wait(self.every):
            for sock in self.sockets:
                try:
                    sock.settimeout(1.0)
                    sock.sendall(f"X-Slow-{line}: {line}\r\n".encode())
                except OSError:
                    pass  # a socket the server closed stays counted as closed by alive()
            line += 1

    def alive(self):
        """How many sockets the server has not closed (nothing to read, no EOF)."""
        count = 0
        for sock in self.sockets:
            try:
                sock.setblocking(False)
                data = sock.recv(1, socket.MSG_PEEK)
                count += 0 if data == b"" else 1  # an answer (e.g. 408) also counts as alive
            except BlockingIOError:
                count += 1
            except OSError:
                pass
        return count

    def close(self):
        self.stopped.set()
        self.thread.join(timeout=5)
        for sock in self.sockets:
            sock.close()


class IdleKeepAlive:
    """n connections that each make one keep-alive request (answer read in the background),
    then stay silent."""

    def __init__(self, port, n, path="/api/v1/health"):
        self.sockets, self.answered, self.statuses = [], 0, []
        for _ in range(n):
            try:
                sock = connect(port, timeout=2.0)
                sock.sendall(request("GET", path, close=False))
                self.sockets.append(sock)
            except OSError:
                pass
        self.lock = threading.Lock()
        self.threads = [threading.Thread(target=self._read, args=(s,), daemon=True)
                        for s in self.sockets]
        for thread in self.threads:
            thread.start()

    def _read(self, sock):
        try:
            response = read_response(Reader(sock, time.monotonic() + 120.0))
            with self.lock:
                self.answered += 1
                self.statuses.append(response.status)
        except (OSError, EOFError, TimeoutError, ValueError):
            pass

    def close(self):
        for sock in self.sockets:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()


class InFlight:
    """n concurrent requests (POSTs of one body, or GETs when body is None), each on its own
    thread and connection; results are (status, seconds, body bytes)."""

    def __init__(self, port, path, body, n, timeout=120.0):
        self.results, self.sockets = [], []
        self.lock = threading.Lock()
        self.threads = [threading.Thread(target=self._run, args=(port, path, body, timeout),
                                         daemon=True) for _ in range(n)]
        for thread in self.threads:
            thread.start()

    def _run(self, port, path, body, timeout):
        data = request("GET", path) if body is None else request("POST", path, body)
        response, status = outcome(lambda: exchange(port, data, timeout, keep_body=False,
                                                    sockets=self.sockets))
        with self.lock:
            self.results.append((status, response.seconds if response else None,
                                 response.nbytes if response else None))

    def join(self, timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        for thread in self.threads:
            thread.join(None if deadline is None else max(0.0, deadline - time.monotonic()))
        return list(self.results)

    def close(self):
        for sock in list(self.sockets):
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        self.join(timeout=5)


# --------------------------------------------------------------------------------------------
# Scenarios (request bodies)


def load_example(name="paper-fig"):
    with open(os.path.join(EXAMPLES, name + ".json")) as f:
        return json.load(f)


def compact(value):
    return json.dumps(value, separators=(",", ":")).encode()


def max_cost_scenario():
    """paper-fig at every request limit: 16 starts, 256 boxes, 200 iterations, 50 restarts.

    The boxes sit on a 17 x 16 grid over the 5 x 5 arena (0.1 wide, gaps of about 0.2), with
    the cells over the target left out; the starts lie on the grid's corners at the left, in
    the gaps, so that every path to the target crosses many boxes' projections.
    """
    scenario = load_example()
    target_lo, target_hi = scenario["target"]["lower"], scenario["target"]["upper"]
    cols, rows, size = 17, 16, 0.1
    dx, dy = 5.0 / cols, 5.0 / rows
    boxes = []
    for j in range(rows):
        for i in range(cols):
            cx, cy = (i + 0.5) * dx, (j + 0.5) * dy
            lo, hi = [cx - size / 2, cy - size / 2], [cx + size / 2, cy + size / 2]
            near_target = all(lo[k] < target_hi[k] + 0.2 and hi[k] > target_lo[k] - 0.2
                              for k in range(2))
            if not near_target and len(boxes) < 256:
                boxes.append({"id": f"b{len(boxes)}", "shape": "box",
                              "lower": [round(v, 4) for v in lo],
                              "upper": [round(v, 4) for v in hi]})
    scenario["name"] = "max-cost"
    scenario["obstacles"] = boxes
    scenario["starts"] = [[round(dx * (1 + k % 2), 4), round(dy * (1 + 2 * (k // 2)), 4), 0.0]
                          for k in range(16)]
    algorithm = scenario["params"]["algorithm"]
    algorithm["max_iterations"] = 200
    algorithm["restarts"] = 50
    return scenario


def dimension64_scenario(target_bytes=20000):
    """A single integrator in 64 dimensions, 16 starts, and boxes off the paths up to ~20 kB."""
    n = 64
    scenario = {
        "format": "funnel-ras/1",
        "name": "dimension-64",
        "model": {"kind": "single_integrator", "dimension": n},
        "state_space": {"lower": [0.0] * n, "upper": [10.0] * n},
        "target": {"lower": [8.0] * n, "upper": [9.0] * n},
        "obstacles": [],
        "starts": [[round(1.0 + 0.05 * ((k + i) % 16), 2) for i in range(n)] for k in range(16)],
    }
    k = 0
    while len(compact(scenario)) < target_bytes and k < 256:
        # Component k % n low and every other component high: far from every straight path
        # from a start near 1..2 to the target near 8..9.
        lower = [8.5] * n
        upper = [9.8] * n
        lower[k % n], upper[k % n] = 0.2 + 0.01 * (k // n), 0.6
        scenario["obstacles"].append({"id": f"o{k}", "shape": "box", "lower": lower,
                                      "upper": upper})
        k += 1
    return scenario


# --------------------------------------------------------------------------------------------
# The scenarios, one function each: (ctx) -> None, every measure through ctx.report.add


def scenario_parse(ctx):
    base = load_example()
    room = MIB - len(compact(base)) - 64
    nested = "[" * 60 + "]" * 60
    variants = [
        ("objects-10k", "{" + ",".join(f'"k{i}":{{}}' for i in range(10000)) + "}"),
        ("objects-85k", "{" + ",".join(f'"k{i}":{{}}' for i in range(85000)) + "}"),
        ("arrays-85k", "{" + ",".join(f'"k{i}":[]' for i in range(85000)) + "}"),
        ("nested-60", "[" + ",".join([nested] * (room // (len(nested) + 1))) + "]"),
    ]
    for name, extra in variants:
        text = compact(base)[:-1] + b',"extra":' + extra.encode() + b"}"
        ctx.report.add("parse", f"{name}: body bytes", len(text))
        with Serving(ctx) as server:
            response, status = outcome(lambda: post(server.port, "/api/v1/synthesize", text,
                                                    ctx.parse_timeout))
            ctx.report.add("parse", f"{name}: status", status)
            ctx.report.add("parse", f"{name}: time (ms)",
                           ms(response.seconds) if response else f">{ctx.parse_timeout:g} s")


def probe_health(port, count, per_request, cap):
    """count sequential GET /api/v1/health, a connection each, within cap seconds in all."""
    latencies, statuses = [], []
    stop = time.monotonic() + cap
    for _ in range(count):
        if time.monotonic() >= stop:
            break
        response, status = outcome(lambda: get(port, "/api/v1/health", per_request))
        latencies.append(response.seconds if response else None)
        statuses.append(status)
    return latencies, statuses


def scenario_starvation(ctx):
    synth_body = compact(max_cost_scenario())

    def slowloris(port):
        return [Slowloris(port, 200)]

    def keepalive(port):
        return [IdleKeepAlive(port, 50)]

    def synth(port):
        return [InFlight(port, "/api/v1/synthesize", synth_body, 8)]

    phases = [
        ("idle", lambda port: []),
        ("(a) 200 slowloris", slowloris),
        ("(b) 50 idle keep-alive", keepalive),
        ("(c) 8 max-cost synthesize", synth),
        ("(d) slowloris + synthesize", lambda port: slowloris(port) + synth(port)),
    ]
    for name, hold in phases:
        with Serving(ctx) as server:
            holders = hold(server.port)
            try:
                time.sleep(1.0 if holders else 0.0)
                # One patient request first in the queue (the "health after N s"), then
                # the 100 probes with their 5 s timeouts.
                patient = InFlight(server.port, "/api/v1/health", None, 1, ctx.patient_seconds)
                latencies, statuses = probe_health(server.port, 100, 5.0, ctx.phase_seconds)
                first = patient.join(timeout=ctx.patient_seconds + 5.0)
                patient.close()
                answered = [v for v in latencies if v is not None]
                p50, p99 = percentile(latencies, 50), percentile(latencies, 99)
                seen_503 = statuses.count(503)
                for holder in holders:
                    if isinstance(holder, InFlight):
                        seen_503 += [r[0] for r in holder.results].count(503)
                    if isinstance(holder, IdleKeepAlive):
                        seen_503 += holder.statuses.count(503)
                ctx.report.add("starvation", f"{name}: health sent / answered",
                               f"{len(latencies)} / {len(answered)}")
                ctx.report.add("starvation", f"{name}: health p50 (ms)",
                               ms(p50) if p50 is not None else "timeout")
                ctx.report.add("starvation", f"{name}: health p99 (ms)",
                               ms(p99) if p99 is not None else "timeout")
                ctx.report.add("starvation", f"{name}: health timeouts (5 s)",
                               statuses.count("timeout"))
                ctx.report.add("starvation", f"{name}: 503 answers", seen_503)
                ctx.report.add("starvation",
                               f"{name}: one health waiting <= {ctx.patient_seconds:g} s (ms)",
                               ms(first[0][1]) if first and first[0][1] is not None
                               else (first[0][0] if first else "timeout"))
            finally:
                for holder in holders:
                    holder.close()


def scenario_sigterm(ctx):
    for name, clients in (("idle", 0), ("2 slowloris", 2)):
        with Serving(ctx) as server:
            holder = Slowloris(server.port, clients) if clients else None
            try:
                time.sleep(1.0)
                started = time.monotonic()
                server.process.send_signal(signal.SIGTERM)
                try:
                    code = server.process.wait(timeout=15.0)
                    ctx.report.add("sigterm", f"{name}: time to exit (ms)",
                                   ms(time.monotonic() - started))
                    ctx.report.add("sigterm", f"{name}: exit code", code)
                except subprocess.TimeoutExpired:
                    server.process.kill()
                    ctx.report.add("sigterm", f"{name}: time to exit (ms)", "did not exit (15 s)")
            finally:
                if holder:
                    holder.close()


def scenario_range(ctx):
    body = compact(load_example())
    with Serving(ctx) as server:
        rss = server.rss_kib()
        ranges = ("Range", "bytes=" + ",".join(["0-"] * 400))
        response, status = outcome(lambda: post(server.port, "/api/v1/synthesize", body, 60.0,
                                                headers=[ranges], keep_body=False))
        ctx.report.add("range", "POST synthesize, 400 ranges: status", status)
        if response:
            ctx.report.add("range", "POST synthesize, 400 ranges: bytes", response.nbytes)
            ctx.report.add("range", "POST synthesize, 400 ranges: time (ms)", ms(response.seconds))
            ctx.report.add("range", "POST synthesize, 400 ranges: content-type",
                           response.headers.get("content-type", "-").split(";")[0])
        ctx.report.add("range", "POST synthesize, 400 ranges: RSS before -> after (KiB)",
                       f"{rss} -> {server.rss_kib()}")
        plain, _ = outcome(lambda: post(server.port, "/api/v1/synthesize", body, 60.0,
                                        keep_body=False))
        ctx.report.add("range", "POST synthesize, no range: bytes", plain.nbytes if plain else "-")
        ranges = ("Range", "bytes=" + ",".join(["0-"] * 1500))
        response, status = outcome(lambda: exchange(
            server.port, request("GET", "/index.html", headers=[ranges]), 60.0, keep_body=False))
        ctx.report.add("range", "GET /index.html, 1500 ranges: status", status)
        ctx.report.add("range", "GET /index.html, 1500 ranges: bytes",
                       response.nbytes if response else "-")
        ctx.report.add("range", "GET /index.html, file bytes",
                       os.path.getsize(os.path.join(WEB, "index.html")))


def scenario_host(ctx):
    body = compact(load_example())
    foreign = [("Origin", "http://attacker.example")]
    with Serving(ctx) as server:
        checks = [
            ("GET health, Host+Origin attacker.example",
             request("GET", "/api/v1/health", headers=foreign, host="attacker.example")),
            ("POST synthesize, Host+Origin attacker.example",
             request("POST", "/api/v1/synthesize", body, foreign, host="attacker.example")),
            ("GET health, HTTP/1.1 without Host", request("GET", "/api/v1/health", host=None)),
        ]
        for name, data in checks:
            response, status = outcome(lambda: exchange(server.port, data, 30.0))
            ctx.report.add("host", f"{name}: status", status)


def scenario_budget(ctx):
    body = compact(max_cost_scenario())
    for budget_ms in (1000, 10000):
        with Serving(ctx, ["--budget-ms", str(budget_ms)]) as server:
            walls, statuses, stopped = [], [], []
            for _ in range(3):
                response, status = outcome(lambda: post(server.port, "/api/v1/synthesize", body,
                                                        budget_ms / 1000.0 * 4 + 30))
                statuses.append(status)
                if response and status == 200:
                    walls.append(response.seconds)
                    stopped.append(response.json().get("stopped"))
                elif response:
                    ctx.report.add("budget", f"{budget_ms} ms: answer",
                                   response.body[:300].decode(errors="replace"))
            name = f"--budget-ms {budget_ms}"
            ctx.report.add("budget", f"{name}: statuses", ",".join(map(str, statuses)))
            ctx.report.add("budget", f"{name}: result stopped", ",".join(map(str, stopped)))
            if walls:
                median, worst = statistics.median(walls), max(walls)
                ctx.report.add("budget", f"{name}: wall times (ms)",
                               ", ".join(str(ms(w)) for w in walls))
                ctx.report.add("budget", f"{name}: median (ms)", ms(median))
                ctx.report.add("budget", f"{name}: worst (ms)", ms(worst))
                ctx.report.add("budget", f"{name}: overrun median / worst (%)",
                               f"{(median * 1000 / budget_ms - 1) * 100:.1f} / "
                               f"{(worst * 1000 / budget_ms - 1) * 100:.1f}")
            if budget_ms == 10000:
                text = compact(dimension64_scenario())
                ctx.report.add("budget", "dimension 64: body bytes", len(text))
                response, status = outcome(lambda: post(server.port, "/api/v1/synthesize", text,
                                                        90.0, keep_body=False))
                ctx.report.add("budget", "dimension 64: status", status)
                if response:
                    ctx.report.add("budget", "dimension 64: answer bytes", response.nbytes)
                    ctx.report.add("budget", "dimension 64: time (ms)", ms(response.seconds))


def scenario_reuseport(ctx):
    with Serving(ctx) as first:
        second = Server(ctx.binary, port=first.port)
        try:
            port = second.wait_listening(timeout=3.0)
            if port is None:
                try:
                    code = second.process.wait(timeout=2.0)
                    last = (second.log_text().strip().splitlines() or ["-"])[-1]
                    ctx.report.add("reuseport", "second server", f"exited with {code}: {last}")
                except subprocess.TimeoutExpired:
                    ctx.report.add("reuseport", "second server", "neither listening nor exited")
                return
            ctx.report.add("reuseport", "second server", f"started on the same port {port}")
            for _ in range(20):
                outcome(lambda: get(first.port, "/api/v1/health", 5.0))
            time.sleep(0.2)
            counts = [s.log_text().count("/api/v1/health") for s in (first, second)]
            ctx.report.add("reuseport", "20 health requests answered by first / second",
                           f"{counts[0]} / {counts[1]}")
        finally:
            second.stop()


def scenario_early413(ctx):
    head = (b"POST /api/v1/synthesize HTTP/1.1\r\nHost: 127.0.0.1\r\n"
            b"Content-Type: application/json\r\nContent-Length: 104857600\r\n\r\n")
    with Serving(ctx) as server:
        response, status = outcome(lambda: exchange(server.port, head, 15.0, keep_body=False))
        ctx.report.add("early413", "Content-Length 100 MiB, no body: status", status)
        ctx.report.add("early413", "Content-Length 100 MiB, no body: time (ms)",
                       ms(response.seconds) if response else "-")


def scenario_pipelining(ctx):
    two = request("GET", "/api/v1/health", close=False) * 2
    with Serving(ctx) as server:
        sock = connect(server.port)
        answers = []
        try:
            sock.sendall(two)
            reader = Reader(sock, time.monotonic() + 3.0)
            for _ in range(2):
                answers.append(read_response(reader).status)
        except (TimeoutError, EOFError, OSError, ValueError):
            pass
        finally:
            sock.close()
        ctx.report.add("pipelining", "two GETs in one write: answers within 3 s",
                       f"{len(answers)} ({','.join(map(str, answers)) or '-'})")


def scenario_halfclose(ctx):
    body = compact(load_example())
    with Serving(ctx) as server:
        response, status = outcome(lambda: exchange(
            server.port, request("POST", "/api/v1/synthesize", body), 10.0, half_close=True))
        ctx.report.add("halfclose", "POST synthesize then SHUT_WR: answer",
                       f"received {status} ({response.nbytes} bytes)" if response
                       else f"none ({status})")
        logged = re.findall(r"POST /api/v1/synthesize (\d{3})", server.log_text())
        ctx.report.add("halfclose", "status in the server's log", ",".join(logged) or "-")


def foreign_bytes(body, foreign):
    """Whether an answer holds the foreign file's bytes, or the first of them in a parse error."""
    if foreign in body:
        return "yes"
    echoed = re.search(rb"last read: '([^']*)'", body)
    if echoed and echoed.group(1) and foreign.startswith(echoed.group(1)):
        return f"its first {len(echoed.group(1))} byte(s), echoed in the error"
    return "no"


def scenario_symlinks(ctx):
    tmp = tempfile.mkdtemp(prefix="abuse-symlinks-")
    try:
        examples = os.path.join(tmp, "examples")
        web = os.path.join(tmp, "web")
        shutil.copytree(EXAMPLES, examples, symlinks=True)
        shutil.copytree(WEB, web, symlinks=True, ignore=shutil.ignore_patterns("node_modules"))
        os.mkdir(os.path.join(tmp, "outside"))
        secret = os.path.join(tmp, "outside", "secret.json")
        marker = "foreign-secret-7f3a"
        with open(secret, "w") as f:
            json.dump(dict(load_example(), name=marker, description=marker), f)
        os.symlink(secret, os.path.join(examples, "x.json"))
        os.symlink("/etc/passwd", os.path.join(examples, "y.json"))
        os.symlink("/etc/passwd", os.path.join(web, "x"))
        with open("/etc/passwd", "rb") as f:
            passwd = f.read(64).split(b"\n")[0]
        with Serving(ctx, examples=examples, web=web) as server:
            checks = [
                ("GET /api/v1/examples/x (-> a JSON file outside)", "/api/v1/examples/x",
                 marker.encode()),
                ("GET /api/v1/examples/y (-> /etc/passwd)", "/api/v1/examples/y", passwd),
                ("GET /api/v1/examples (the list)", "/api/v1/examples", marker.encode()),
                ("GET /x (web/x -> /etc/passwd)", "/x", passwd),
            ]
            for name, path, foreign in checks:
                response, status = outcome(lambda: get(server.port, path, 10.0))
                ctx.report.add("symlinks", f"{name}: status", status)
                ctx.report.add("symlinks", f"{name}: foreign bytes served",
                               foreign_bytes(response.body, foreign) if response else "no")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def scenario_snapshot_memory(ctx):
    scenario = load_example()
    with Serving(ctx) as server:
        result, status = outcome(lambda: post(server.port, "/api/v1/synthesize", compact(scenario)))
        if status != 200:
            ctx.report.add("snapshot-memory", "synthesize paper-fig", status)
            return
        body = compact({"scenario": scenario, "result": result.json(),
                        "options": {"width": 4096, "height": 4096}})
        ctx.report.add("snapshot-memory", "RSS before (KiB)", server.rss_kib())
        response, status = outcome(lambda: post(server.port, "/api/v1/snapshot", body, 120.0,
                                                keep_body=False))
        ctx.report.add("snapshot-memory", "one 4096x4096: status", status)
        if response:
            ctx.report.add("snapshot-memory", "one 4096x4096: PNG bytes / time (ms)",
                           f"{response.nbytes:,} / {ms(response.seconds)}")
        ctx.report.add("snapshot-memory", "RSS after one (KiB)", server.rss_kib())
        four = InFlight(server.port, "/api/v1/snapshot", body, 4, timeout=240.0)
        results = four.join(timeout=250.0)
        four.close()
        ctx.report.add("snapshot-memory", "four at once: statuses",
                       ",".join(str(r[0]) for r in results))
        ctx.report.add("snapshot-memory", "RSS after four at once (KiB)", server.rss_kib())
        ctx.report.add("snapshot-memory", "peak RSS, VmHWM (KiB)", server.hwm_kib())
        time.sleep(10.0)
        ctx.report.add("snapshot-memory", "RSS 10 s later (KiB)", server.rss_kib())


def scenario_headers(ctx):
    with Serving(ctx) as server:
        api, _ = outcome(lambda: get(server.port, "/api/v1/health"))
        page, _ = outcome(lambda: get(server.port, "/"))
        csp = page.headers.get("content-security-policy") if page else None
        ctx.report.add("headers", "API Cache-Control",
                       api.headers.get("cache-control", "absent") if api else "no answer")
        ctx.report.add("headers", "page Content-Security-Policy", csp or "absent")
        ctx.report.add("headers", "page frame-ancestors",
                       "present" if csp and "frame-ancestors" in csp else "absent")
        ctx.report.add("headers", "page X-Frame-Options",
                       page.headers.get("x-frame-options", "absent") if page else "no answer")


SCENARIOS = {
    "parse": scenario_parse,
    "starvation": scenario_starvation,
    "sigterm": scenario_sigterm,
    "range": scenario_range,
    "host": scenario_host,
    "budget": scenario_budget,
    "reuseport": scenario_reuseport,
    "early413": scenario_early413,
    "pipelining": scenario_pipelining,
    "halfclose": scenario_halfclose,
    "symlinks": scenario_symlinks,
    "snapshot-memory": scenario_snapshot_memory,
    "headers": scenario_headers,
}


# --------------------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="scenarios: " + ", ".join(SCENARIOS))
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "server", "funnelras"))
    parser.add_argument("--only", nargs="+", choices=sorted(SCENARIOS), metavar="NAME",
                        help="run only these scenarios")
    parser.add_argument("--json", metavar="OUT", help="write the summary as JSON ('-': stdout)")
    parser.add_argument("--parse-timeout", type=float, default=20.0, metavar="S",
                        help="timeout of each parse request (default 20)")
    parser.add_argument("--phase-seconds", type=float, default=25.0, metavar="S",
                        help="cap on each starvation phase's 100 health probes (default 25)")
    parser.add_argument("--patient-seconds", type=float, default=45.0, metavar="S",
                        help="timeout of the one patient health request of each starvation "
                             "phase (default 45)")
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")
    ctx = parser.parse_args()
    if ctx.list:
        print("\n".join(SCENARIOS))
        return 0
    if not os.access(ctx.binary, os.X_OK):
        sys.exit(f"no funnelras binary at {ctx.binary}: build it "
                 "(cmake --build build --target funnelras) or pass --binary")
    ctx.binary = os.path.abspath(ctx.binary)
    ctx.report = Report()

    # SIGTERM ends the script as Ctrl-C does, through the finally below.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    started = time.monotonic()
    failed = []
    try:
        for name, run in SCENARIOS.items():
            if ctx.only and name not in ctx.only:
                continue
            try:
                run(ctx)
            except (RuntimeError, OSError, ValueError) as error:
                failed.append(name)
                ctx.report.add(name, "scenario error", str(error).splitlines()[0])
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        Server.stop_all()
    elapsed = time.monotonic() - started
    print(f"{'total':<16} {'wall time (s)':<60} {elapsed:.1f}", flush=True)
    if ctx.json:
        summary = {"binary": ctx.binary, "seconds": round(elapsed, 1),
                   "scenarios": ctx.report.scenarios}
        text = json.dumps(summary, indent=2, ensure_ascii=False)
        if ctx.json == "-":
            print(text)
        else:
            with open(ctx.json, "w") as f:
                f.write(text + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
