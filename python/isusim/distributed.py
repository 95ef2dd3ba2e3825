"""isusim.distributed: the studies of isusim on a Dask cluster.

    import isusim, isusim.distributed as dist
    with dist.cluster("local:4") as client:            # or "tcp://scheduler:8786"
        run = dist.sweep(isusim.Config(), {"damper.orifice_diameter": "3 mm:6 mm:2000"},
                         client=client, out="out")
    run.summary                                         # what out/sweep.json holds

The cases of a study are split into chunks of consecutive cases; each chunk
runs in a worker through the compiled core (the isusim package on the worker),
which returns the chunk's rows as the lines of sweep.csv, formatted by the same
function as `isusim sweep` writes with. The workers receive only text: the
configuration's values as given (with where each came from, which the messages
of failed cases quote), the --vary strings and the range of cases. The client
writes the chunks in case order as they arrive into the same files as the
local command (sweep.csv, sweep.json, manifest.json), keeping at most a window
of chunks in flight or waiting for their turn, so that memory does not grow
with the number of cases.

The ride studies (ride, ride_limit) run a speed (a roughness and a speed)
per task; the workers return each run's metrics as exact doubles and the
client assembles the files of `isusim ride` / `isusim ride-limit` with the
compiled function the local command assembles its own with.

A worker that dies has its chunks rerun elsewhere (the tasks are pure
functions of their arguments); a study stopped by a signal keeps the rows
written so far and is continued with resume=True (`--resume`). See
docs/distributed.md.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import hashlib
import io
import json
import math
import os
import queue
import signal
import struct
import sys
import threading
import time
import tomllib
import warnings
from dataclasses import dataclass, field
from typing import Callable, Iterator, Mapping, Optional, Sequence, Union

from . import _isusim
from ._isusim import InputError, NumericalError, OutputError

__all__ = ["ClusterError", "Interrupted", "StudyRun", "cluster", "sweep", "tolerance", "ride", "ride_limit",
           "DEFAULT_CHUNK_SIZE", "DEFAULT_TOLERANCE_CHUNK_SIZE", "DEFAULT_RIDE_CHUNK_SIZE"]

#: Cases (sweep) and evaluations (tolerance) per chunk unless chunk_size is given
#: (docs/distributed.md, "Chunk size").
DEFAULT_CHUNK_SIZE = 1000
DEFAULT_TOLERANCE_CHUNK_SIZE = 1000
#: Runs per chunk of the ride studies: a run takes seconds, the chunk's overhead milliseconds.
DEFAULT_RIDE_CHUNK_SIZE = 1
#: Seconds to reach a scheduler, and to wait for a worker's answer to the preflight.
CONNECT_TIMEOUT_S = 10.0
PREFLIGHT_TIMEOUT_S = 60.0
#: Chunks in flight or waiting for their turn, per worker thread.
WINDOW_PER_THREAD = 2

_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class ClusterError(Exception):
    """The cluster cannot run the study: the scheduler cannot be reached, it has
    no workers, or a worker lacks the isusim package or has another version.
    The message names the address or the worker and what is missing."""


class Interrupted(KeyboardInterrupt):
    """A study stopped by a signal (SIGINT, SIGTERM, SIGHUP) after the rows so far
    were written and the manifest says so; `signal` is its number."""

    def __init__(self, signum: int, message: str = ""):
        super().__init__(message or _isusim.signal_name(signum))
        self.signal = signum


@dataclass(frozen=True)
class StudyRun:
    """A distributed study that ended: `summary` is what OUT/<command>.json holds,
    `exit_status` that of the command line (0, or 4 when some cases failed), and
    `files` the paths written."""

    summary: dict
    exit_status: int
    files: list = field(default_factory=list)
    failures: list = field(default_factory=list)  #: (case, reason) of the first failed cases
    summary_text: str = ""  #: the ride studies: the summary as `isusim ride --json` prints it


# ---------------------------------------------------------------------------
# The cluster


@contextlib.contextmanager
def cluster(scheduler: str, timeout: float = CONNECT_TIMEOUT_S, option: str = "scheduler") -> Iterator:
    """A distributed.Client of `scheduler` for the duration of the block.

    "tcp://HOST:8786" (or tls://, ws://) connects to a running scheduler (raises
    ClusterError naming the address if it cannot within `timeout` seconds);
    "local:N" starts a LocalCluster of N single-threaded worker processes on
    this machine and stops it afterwards.
    """
    from distributed import Client

    address = str(scheduler).strip()
    if address.startswith("local:"):
        n_text = address[len("local:"):]
        if not (n_text.isdigit() and 1 <= int(n_text) <= 1024):
            raise InputError(f"{option} {address}: local:N needs a number of worker processes N from 1 to 1024")
        local = _start_local_cluster(int(n_text))
        client = None
        try:
            client = Client(local, set_as_default=False)
            client._isusim_local = local  # the processes to end if the study must stop at once
            client.register_worker_plugin(_IgnoreInterrupt(), name=_IgnoreInterrupt.name)
            yield client
        finally:
            if client is not None:
                client.close()
            local.close()
        return
    if "://" not in address:
        raise InputError(f"{option} {address}: expected tcp://HOST:PORT (a running `dask scheduler`, port 8786 by "
                         "default) or local:N")
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as e:
        raise ClusterError(f"{option} {address}: cannot reach the scheduler within {timeout:g} s ({e}); is "
                           f"`dask scheduler` running there, and is its port open to this machine? "
                           "(docs/distributed.md)") from None
    except ValueError as e:  # an address distributed cannot parse
        raise InputError(f"{option} {address}: not a scheduler address ({e}); expected tcp://HOST:PORT or local:N") \
            from None
    try:
        yield client
    finally:
        client.close()


def _start_local_cluster(n: int):
    import logging

    from distributed import LocalCluster

    # Quiet: a worker ended on purpose (or by the user) is not an error of the
    # study, which reruns its chunks; the study's own messages say what matters.
    # No dashboard (and no warning when another cluster holds its port).
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                            silence_logs=logging.CRITICAL)


class _IgnoreInterrupt:
    """Worker plugin of local:N: the worker processes ignore SIGINT, so that Ctrl-C
    in the terminal (sent to the whole process group) stops the study in the
    client, at a row boundary, rather than killing the workers under it."""

    name = "isusim-ignore-sigint"

    def setup(self, worker):
        import signal as _signal
        import threading as _threading

        if _threading.current_thread() is _threading.main_thread():
            _signal.signal(_signal.SIGINT, _signal.SIG_IGN)


def _workers(client) -> dict:
    return dict(client.scheduler_info().get("workers", {}))


def _worker_name(address: str, info: Mapping) -> str:
    name = info.get("name")
    extra = [] if name in (None, "", address) else [f"name {name}"]
    if info.get("host"):
        extra.append(f"host {info['host']}")
    return f"worker {address}" + (f" ({', '.join(extra)})" if extra else "")


def _make_preflight():
    # Defined inside a function so that the task is sent by value: it runs on a
    # worker that cannot import isusim, and says so.
    def isusim_preflight():
        import platform
        import sys as _sys

        info = {"python": platform.python_version(), "executable": _sys.executable, "machine": platform.machine()}
        try:
            import isusim as _pkg
            from isusim import _isusim as _core
        except Exception as e:  # noqa: BLE001 - any failure to load is the answer
            info["error"] = f"{type(e).__name__}: {e}"
            return info
        info["version"] = _core.version()
        info["package"] = os.path.dirname(_pkg.__file__) if getattr(_pkg, "__file__", None) else "?"
        return info

    return isusim_preflight


def preflight(client, timeout: float = PREFLIGHT_TIMEOUT_S) -> dict:
    """Checks every worker of the client's cluster before a study: each must
    import the isusim package and have this version of the compiled core.
    Returns {address: info}; raises ClusterError naming each worker that cannot
    run the study and what it lacks, or if there are no workers."""
    scheduler = client.scheduler.address
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        raise ClusterError(f"scheduler {scheduler}: no worker connected within {timeout:g} s; start some with "
                           f"`dask worker {scheduler}` (docs/distributed.md)") from None
    workers = _workers(client)
    check = _make_preflight()
    token = hashlib.sha256(f"{time.time_ns()}-{os.getpid()}".encode()).hexdigest()[:12]
    futures = {addr: client.submit(check, key=f"isusim-preflight-{token}-{i}", workers=[addr],
                                   allow_other_workers=False, pure=False)
               for i, addr in enumerate(workers)}
    deadline = time.monotonic() + timeout
    answers, problems = {}, []
    expected = _isusim.version()
    for addr, f in futures.items():
        who = _worker_name(addr, workers[addr])
        try:
            info = f.result(timeout=max(0.1, deadline - time.monotonic()))
        except (TimeoutError, OSError):
            if addr in _workers(client):
                problems.append(f"{who}: did not answer the preflight within {timeout:g} s")
            continue  # a worker that left meanwhile is no obstacle
        except Exception as e:  # noqa: BLE001
            problems.append(f"{who}: the preflight failed: {type(e).__name__}: {e}")
            continue
        answers[addr] = info
        if "error" in info:
            problems.append(f"{who}: cannot import the isusim package ({info['error']}; Python {info['python']} "
                            f"at {info['executable']}, {info['machine']})")
        elif info["version"] != expected:
            problems.append(f"{who}: has isusim {info['version']} ({info['package']}), this client {expected}")
    client.cancel(list(futures.values()))
    if problems:
        raise ClusterError("the cluster cannot run the study:\n  " + "\n  ".join(problems) +
                           f"\nEvery worker needs the isusim Python package of version {expected}, built for its "
                           "machine, importable by the worker's Python (docs/distributed.md).")
    if not answers:
        raise ClusterError(f"scheduler {scheduler}: every worker left during the preflight")
    return answers


# ---------------------------------------------------------------------------
# Signals: the first stops the study at a row boundary, a second at once.


class _GracefulStop:
    def __init__(self, client=None):
        self.signal = 0
        self._client = client
        self._previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in _SIGNALS:
                self._previous[s] = signal.signal(s, self._on_signal)
        return self

    def __exit__(self, *exc):
        for s, h in self._previous.items():
            signal.signal(s, h)
        return False

    def _on_signal(self, signum, frame):
        if self.signal == 0:
            self.signal = signum
            return
        # A second signal: the process ends now, leaving no temporary file and no worker of local:N behind.
        _isusim.remove_pending_temporaries()
        local = getattr(self._client, "_isusim_local", None)
        for w in list(getattr(local, "workers", {}).values()) if local is not None else []:
            pid = getattr(getattr(w, "process", None), "pid", None)
            if pid:
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
        os._exit(128 + signum)

    def check(self):
        if self.signal:
            raise Interrupted(self.signal)


# ---------------------------------------------------------------------------
# Chunks in flight, results in order


def _ordered_results(client, count: int, submit: Callable[[int], object], window: Callable[[], int],
                     stop: _GracefulStop, on_complete: Callable[[int], None]) -> Iterator:
    """Yields (i, result) for i = 0 .. count-1 in order while at most window()
    chunks are in flight or done but not yet yielded. `submit(i)` returns the
    Future of chunk i; a chunk whose worker died is rerun by the scheduler."""
    done: queue.Queue = queue.Queue()
    futures: dict = {}
    ready: dict = {}
    next_submit = next_yield = 0
    try:
        while next_yield < count:
            while next_submit < count and next_submit < next_yield + max(1, window()):
                f = submit(next_submit)
                f.add_done_callback(functools.partial(lambda q, i, _f: q.put(i), done, next_submit))
                futures[next_submit] = f
                next_submit += 1
            while next_yield not in ready:
                stop.check()
                try:
                    i = done.get(timeout=0.25)
                except queue.Empty:
                    continue
                if i not in futures:
                    continue
                ready[i] = _future_result(futures[i], stop)
                futures.pop(i).release()
                on_complete(i)
            yield next_yield, ready.pop(next_yield)
            next_yield += 1
    finally:
        if futures:
            with contextlib.suppress(Exception):
                client.cancel(list(futures.values()))


def _future_result(f, stop: _GracefulStop):
    # The result is fetched from the worker that holds it; if that worker died
    # meanwhile, the scheduler computes the chunk again and the wait goes on.
    while True:
        stop.check()
        try:
            return f.result(timeout=1.0)
        except TimeoutError:
            continue


class _Progress:
    """Cases done as chunks complete: a bar on a terminal, a line per chunk otherwise,
    or a function's calls (progress=callable)."""

    def __init__(self, what: str, total: int, start: int, show, stream=None):
        self.what, self.total, self.done, self.start = what, total, start, start
        self.stream = stream or sys.stderr
        self.callback = show if callable(show) else None
        self.enabled = bool(show) and self.callback is None
        self.tty = self.enabled and self.stream.isatty()
        self.t0 = time.monotonic()
        self._last_draw = 0.0

    def chunk_done(self, first: int, count: int, chunk: int, chunks: int, written: int):
        self.done += count
        if self.callback is not None:
            self.callback({"done": self.done, "total": self.total, "written": written, "chunk": chunk,
                           "chunks": chunks, "first": first, "count": count})
            return
        if not self.enabled:
            return
        elapsed = max(time.monotonic() - self.t0, 1e-9)
        rate = (self.done - self.start) / elapsed
        if self.tty:
            now = time.monotonic()
            if now - self._last_draw < 0.1 and self.done < self.total:
                return
            self._last_draw = now
            width = 40
            filled = int(width * self.done / max(self.total, 1))
            self.stream.write(f"\r[{'#' * filled:<{width}}] {self.done}/{self.total} {self.what}, {rate:.0f}/s")
            if self.done >= self.total:
                self.stream.write("\n")
        else:
            w = self.what
            self.stream.write(f"isusim: chunk {chunk + 1} of {chunks} done ({w} {first} to {first + count - 1}): "
                              f"{self.done} of {self.total} {w} done, {written} written, {rate:.0f} {w}/s\n")
        self.stream.flush()

    def end(self):
        if self.tty and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()


def _threads(client) -> int:
    return max(1, sum(int(w.get("nthreads", 1)) for w in _workers(client).values()))


class _Window:
    """WINDOW_PER_THREAD chunks per worker thread, the thread count re-read every few seconds."""

    def __init__(self, client):
        self.client = client
        self.value = WINDOW_PER_THREAD * _threads(client)
        self.t = time.monotonic()

    def __call__(self) -> int:
        if time.monotonic() - self.t > 5.0:
            self.t = time.monotonic()
            with contextlib.suppress(Exception):
                self.value = WINDOW_PER_THREAD * _threads(self.client)
        return self.value


# ---------------------------------------------------------------------------
# The sweep


# The studies a worker has seen, by digest: checked and parsed once per worker.
_WORKER_SPECS: dict = {}


def _sweep_chunk(digest: str, version: str, values: list, vary: list, origin: str, first: int, count: int):
    """The task of one chunk (runs in a worker): the lines of sweep.csv of cases
    [first, first + count), with the counts and the first failures."""
    if _isusim.version() != version:
        raise ClusterError(f"{_this_worker()}: has isusim {_isusim.version()}, the study's client {version}")
    spec = _WORKER_SPECS.get(digest)
    if spec is None:
        spec = _isusim._SweepSpec(_isusim._Config.from_values([tuple(v) for v in values]), list(vary), origin)
        if len(_WORKER_SPECS) >= 8:
            _WORKER_SPECS.clear()
        _WORKER_SPECS[digest] = spec
    return spec.chunk(first, count)


def _this_worker() -> str:
    try:
        from distributed import get_worker

        return f"worker {get_worker().address}"
    except Exception:  # noqa: BLE001
        return "a worker"


@dataclass
class _Names:
    """How the options are named in messages: the command line's or the Python call's."""

    vary: str
    resume: str
    out: str
    scheduler: str


_CLI_NAMES = _Names("--vary", "--resume", "--out", "--scheduler")
_API_NAMES = _Names("sweep(vary=...)", "sweep(resume=True)", "sweep(out=...)", "sweep(client=...)")
_API_TOLERANCE_NAMES = _Names("", "tolerance(resume=True)", "tolerance(out=...)", "tolerance(client=...)")


def sweep(config=None, vary: Union[Mapping[str, object], Sequence] = (), client=None, out="out",
          chunk_size: Optional[int] = None, resume: bool = False, *, progress=True) -> StudyRun:
    """A cycle for every combination of the varied values, on a Dask cluster
    (`python3 -m isusim sweep --scheduler ...`).

    `config` is an isusim.Config (default: the built-in one) and `vary` as in
    isusim.sweep; `client` a distributed.Client or an address ("tcp://HOST:8786",
    "local:N"); the files go to the folder `out` (sweep.csv byte for byte that
    of `isusim sweep` of the same study, sweep.json, manifest.json).
    `chunk_size` cases per task (default: DEFAULT_CHUNK_SIZE, fewer when that
    would leave workers idle); `resume`: continue the study whose files are in
    `out` (the same configuration and axes), skipping the cases written.
    `progress`: True (a bar on a terminal, a line per chunk otherwise), False,
    or a function called with a dict (done, total, written, chunk, ...) as each
    chunk completes.

    Returns a StudyRun (exit_status 4 if some cases failed: their rows say why).
    Raises InputError on bad input, ClusterError if the cluster cannot run the
    study, Interrupted (a KeyboardInterrupt) after a signal stopped it with the
    rows so far written.
    """
    from . import Config, _axis

    cfg = config if config is not None else Config()
    if not isinstance(cfg, Config):
        raise TypeError(f"sweep(config=...): expected an isusim.Config, got {type(cfg).__name__}")
    items = list(vary.items() if isinstance(vary, Mapping) else vary)
    options = [_axis(k, v) for k, v in items]
    if not options:
        raise InputError("sweep(vary=...): give at least one key to vary")
    _chunk_size(chunk_size, 1, 1)  # checked before any work
    if client is None:
        raise ValueError("sweep(client=...): give a distributed.Client or an address (\"tcp://HOST:8786\", "
                         "\"local:N\")")
    study = _prepare_sweep(cfg._c, options, "sweep(vary=...)", os.fspath(out), resume, _API_NAMES,
                           [sys.executable] + list(sys.argv))
    if isinstance(client, str):
        with cluster(client, option="sweep(client=...)") as c:
            return _run_sweep(study, c, chunk_size, progress, client)
    return _run_sweep(study, client, chunk_size, progress, str(client.scheduler.address))


def _digest(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, separators=(",", ":")).encode()).hexdigest()[:20]


def _chunk_size(requested: Optional[int], remaining: int, threads: int, default: int = DEFAULT_CHUNK_SIZE) -> int:
    if requested is not None:
        if isinstance(requested, bool) or not isinstance(requested, int) or not 1 <= requested <= 10_000_000:
            raise InputError(f"chunk size = {requested!r}: must be a whole number of cases from 1 to 10000000")
        return requested
    # Enough chunks that every worker thread gets a few (a study ends with the
    # slowest chunk), never more cases per chunk than the default.
    return max(1, min(default, math.ceil(remaining / (4 * threads))))


@dataclass
class _SweepStudy:
    """A sweep checked before any cluster or file: its spec, the values and
    origin its rows are computed with, and what an earlier run wrote (resume)."""

    spec: object
    values: list
    options: list
    origin: str
    config_toml: str
    out: str
    names: _Names
    command_line: list
    earlier: Optional[dict] = None

    @property
    def start(self) -> int:
        return self.earlier["written"] if self.earlier else 0


def _prepare_sweep(native_cfg, options: list, origin: str, out: str, resume: bool, names: _Names,
                   command_line: list) -> _SweepStudy:
    spec = _isusim._SweepSpec(native_cfg, options, origin)  # bad input before any work or file
    if not out:
        raise InputError(f"{names.out} \"\": name an output folder, e.g. {names.out} out")
    study = _SweepStudy(spec, [list(v) for v in native_cfg.values()], list(options), origin, native_cfg.to_toml(),
                        out, names, command_line)
    if resume:
        study.earlier = _resume_point(out, spec, study.config_toml, options, names)
        # The earlier run's values and origin: the resumed rows are those of the
        # uninterrupted study, messages of failed cases included.
        study.values, study.origin = study.earlier["values"], study.earlier["origin"]
        study.spec = _isusim._SweepSpec(_isusim._Config.from_values([tuple(v) for v in study.values]), options,
                                        study.origin)
    return study


def _run_chunked(study, client, chunk_size, total: int, default: int, command: str, on_open: Optional[Callable],
                 write: Callable) -> StudyRun:
    """The frame of a study in chunks: the workers' preflight, the chunks of
    the cases not yet written, the run folder; write(folder, chunks, size,
    workers, threads) computes and writes the files. A failure is recorded in
    the manifest with the exit status it gives."""
    infos = preflight(client)
    workers = _workers(client)
    threads = sum(int(workers.get(a, {}).get("nthreads", 1)) for a in infos) or 1
    size = _chunk_size(chunk_size, total - study.start, threads, default)
    chunks = [(first, min(size, total - first)) for first in range(study.start, total, size)]
    if on_open is not None:
        on_open()
    folder = _isusim._RunFolder(study.out, command, study.command_line, _isusim.now_utc(), study.config_toml,
                                _isusim.input_files(study.command_line[1:]), study.names.out)
    try:
        return write(folder, chunks, size, len(infos), threads)
    except Interrupted:
        raise
    except BaseException as e:
        status = 2 if isinstance(e, (InputError, ClusterError)) else 3 if isinstance(e, OutputError) else 1
        folder.fail(status, str(e))
        raise


def _run_sweep(study: _SweepStudy, client, chunk_size, progress, scheduler_text: str,
               on_open: Callable = None) -> StudyRun:
    def write(folder, chunks, size, n_workers, threads):
        return _write_sweep(folder, study, client, chunks, size, n_workers, threads, scheduler_text, progress)

    return _run_chunked(study, client, chunk_size, study.spec.cases, DEFAULT_CHUNK_SIZE, "sweep", on_open, write)


def _write_sweep(folder, study: _SweepStudy, client, chunks: list, size: int, n_workers: int, threads: int,
                 scheduler_text: str, progress) -> StudyRun:
    spec, start, earlier = study.spec, study.start, study.earlier
    total = spec.cases
    version = _isusim.version()
    digest = _digest(version, study.values, study.options, study.origin)
    stream = folder.stream("sweep.csv")
    stream.write(spec.header + "\n")
    ok = failed = 0
    failures: list = []
    if earlier:
        stream.write(earlier["text"])
        ok, failed, failures = earlier["ok"], earlier["failed"], list(earlier["failures"])
    written = start

    def study_entry():
        entry = {"kind": "sweep", "vary": study.options, "origin": study.origin, "cases": total,
                 "cases_written": written, "chunk_size": size, "scheduler": scheduler_text, "values": study.values}
        if earlier:
            entry["resumed_at_case"] = start
        return entry

    def submit(i):
        first, count = chunks[i]
        return client.submit(_sweep_chunk, digest, version, study.values, study.options, study.origin, first, count,
                             key=f"isusim-sweep-{digest}-{first}-{count}", pure=True)

    folder.set_entry("study", json.dumps(study_entry()))
    show = _Progress("cases", total, start, progress)
    stopped = 0
    with _GracefulStop(client) as stop:
        try:
            results = _ordered_results(client, len(chunks), submit, _Window(client), stop,
                                       lambda i: show.chunk_done(*chunks[i], i, len(chunks), written))
            for i, (text, c_ok, c_failed, c_failures) in results:
                stream.write(text)
                written += chunks[i][1]
                ok += c_ok
                failed += c_failed
                failures.extend(c_failures[:max(0, 5 - len(failures))])
        except Interrupted as e:
            stopped = e.signal
        finally:
            show.end()
    path = stream.commit()
    summary = {"cases": total, "done": written, "ok": ok, "failed": failed, "scheduler": scheduler_text,
               "workers": n_workers, "threads": threads, "chunk_size": size, "file": path}
    if earlier:
        summary["resumed_at_case"] = start
    if stopped:
        summary["interrupted_by"] = _isusim.signal_name(stopped)
    status = 128 + stopped if stopped else 4 if failed else 0
    files = [path, folder.write_file("sweep.json", json.dumps(summary, indent=2) + "\n")]
    folder.set_entry("study", json.dumps(study_entry()))
    folder.finish(status, bool(stopped))
    run = StudyRun(summary, status, files, failures)
    if stopped:
        e = Interrupted(stopped, f"interrupted by {_isusim.signal_name(stopped)} after {written} of {total} cases; "
                                 f"{path} holds the rows written so far")
        e.run = run
        raise e
    return run


def _earlier_manifest(out: str, names: _Names, kind: str):
    """(manifest, its study entry) of the earlier distributed study of this kind in `out`,
    written by this version; InputError naming what is there otherwise."""
    manifest_path = os.path.join(out, "manifest.json")
    try:
        with open(manifest_path, encoding="utf-8") as f:
            m = json.load(f)
    except FileNotFoundError:
        raise InputError(f"{names.resume}: {manifest_path} does not exist: there is no earlier study in {out} to "
                         "resume (run without it to start one)") from None
    except (OSError, ValueError) as e:
        raise InputError(f"{names.resume}: cannot read {manifest_path}: {e}") from None
    entry = m.get("study") if isinstance(m, dict) else None
    if m.get("command") != kind or not isinstance(entry, dict) or entry.get("kind") != kind:
        what = f"`isusim {m.get('command')}`" if isinstance(m, dict) and m.get("command") else "another program"
        raise InputError(f"{names.resume}: {out} holds the files of {what}, not of a distributed {kind} study "
                         f"(python3 -m isusim {kind} --scheduler ...): nothing to resume")
    if m.get("isusim_version") != _isusim.version():
        raise InputError(f"{names.resume}: {out} was written by isusim {m.get('isusim_version')}, this is "
                         f"{_isusim.version()}: its results may differ; start the study again")
    return m, entry


def _resume_point(out: str, spec, config_toml: str, options: list, names: _Names) -> dict:
    """What an earlier run in `out` wrote, after checking that it is this study:
    {written, text (its rows), ok, failed, failures, values, origin}."""
    m, study = _earlier_manifest(out, names, "sweep")
    manifest_path = os.path.join(out, "manifest.json")
    if m.get("configuration") != config_toml:
        raise InputError(f"{names.resume}: {out} holds a study of another configuration: "
                         f"{_config_difference(m.get('configuration', ''), config_toml)}; resume with the same "
                         "configuration (-c files and --set values), or start the study in another folder")
    try:
        earlier_spec = _isusim._SweepSpec(_isusim._Config.from_values([tuple(v) for v in study["values"]]),
                                          list(study["vary"]), str(study["origin"]))
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(f"{names.resume}: {manifest_path} does not describe its study ({e}); start it again") \
            from None
    axes_now, axes_then = spec.axes, earlier_spec.axes
    if axes_now != axes_then:
        raise InputError(f"{names.resume}: {out} holds a study of other axes: "
                         f"{_axes_difference(axes_then, axes_now, study['vary'], options)}; resume with the same "
                         f"{names.vary} options, or start the study in another folder")
    written = study.get("cases_written", 0)
    if not isinstance(written, int) or not 0 <= written <= spec.cases:
        raise InputError(f"{names.resume}: {manifest_path}: cases_written = {written!r} is not a number of cases "
                         f"of this study (0 to {spec.cases})")
    state = {"written": written, "text": "", "ok": 0, "failed": 0, "failures": [], "values": study["values"],
             "origin": str(study["origin"])}
    if written:
        state.update(_read_rows(os.path.join(out, "sweep.csv"), spec.header, written, names))
    return state


def _read_rows(path: str, header: str, written: int, names: _Names) -> dict:
    """The first `written` rows of an earlier sweep.csv, checked: its header is
    this study's and its rows are cases 0, 1, ... written - 1."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except OSError as e:
        raise InputError(f"{names.resume}: cannot read {path}, which should hold {written} rows: "
                         f"{e.strerror or e}") from None
    first_line, _, body = text.partition("\n")
    if first_line != header:
        raise InputError(f"{names.resume}: {path} is not this study's table (its header differs)")
    rows = list(csv.reader(io.StringIO(body, newline="")))
    columns = header.split(",")
    status_col, error_col = columns.index("status"), len(columns) - 1
    if len(rows) != written or any(len(r) != len(columns) or r[0] != str(i) for i, r in enumerate(rows)):
        raise InputError(f"{names.resume}: {path} holds {len(rows)} rows where the manifest records {written} "
                         "cases written in order: start the study again")
    failed_rows = [(i, r[error_col]) for i, r in enumerate(rows) if r[status_col] != "ok"]
    return {"text": body, "ok": written - len(failed_rows), "failed": len(failed_rows), "failures": failed_rows[:5]}


def _flat_toml(text: str) -> dict:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return {}
    return {f"{s}.{k}": v for s, table in doc.items() if isinstance(table, dict) for k, v in table.items()}


def _config_difference(then: str, now: str) -> str:
    a, b = _flat_toml(then), _flat_toml(now)
    diffs = []
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            show = lambda d: json.dumps(d[key]) if key in d else "not set"
            diffs.append(f"{key} = {show(a)} there, {show(b)} now")
    return "; ".join(diffs[:5]) + ("; ..." if len(diffs) > 5 else "") if diffs else "the configurations differ"


def _axes_difference(then: list, now: list, vary_then: list, vary_now: list) -> str:
    keys_then, keys_now = [k for k, _ in then], [k for k, _ in now]
    if keys_then != keys_now:
        return f"it varies {', '.join(keys_then)}; this run {', '.join(keys_now)}"
    for (key, v_then), (_, v_now) in zip(then, now):
        if v_then != v_now:
            if len(v_then) != len(v_now):
                return f"{key} has {len(v_then)} values there ({_vary_of(key, vary_then)}), {len(v_now)} now"
            j = next(i for i, (x, y) in enumerate(zip(v_then, v_now)) if x != y)
            return f"{key} value {j + 1} is {v_then[j]} there, {v_now[j]} now"
    return "the axes differ"


def _vary_of(key: str, vary: list) -> str:
    return next((v for v in vary if v.split("=", 1)[0] == key), key)


# ---------------------------------------------------------------------------
# The tolerance study


# The plans a worker has built, by digest: the study parsed and checked once per worker.
_WORKER_PLANS: dict = {}


def _tolerance_chunk(digest: str, version: str, source: dict, values: list, options: dict, first: int, count: int):
    """The task of one chunk (runs in a worker): the evaluations of rows
    [first, first + count) as (doubles, errors, failed count)."""
    if _isusim.version() != version:
        raise ClusterError(f"{_this_worker()}: has isusim {_isusim.version()}, the study's client {version}")
    plan = _WORKER_PLANS.get(digest)
    if plan is None:
        plan = _tolerance_plan(source, _isusim._Config.from_values([tuple(v) for v in values]), options)
        if len(_WORKER_PLANS) >= 8:
            _WORKER_PLANS.clear()
        _WORKER_PLANS[digest] = plan
    return plan.chunk(first, count)


def _tolerance_plan(source: dict, native_cfg, options: dict):
    return _isusim._TolerancePlan(source["text"], source["is_json"], source["origin"], source["base_dir"], native_cfg,
                                  options["samples"], options["seed"], options["sampling"], options["sensitivity"],
                                  options["bootstrap"], options["confidence"], options["bins"])


_TOLERANCE_OPTIONS = ("samples", "seed", "sampling", "sensitivity", "bootstrap", "confidence", "bins")
#: Where a stopped tolerance study keeps the evaluations done, for --resume.
_TOLERANCE_PARTIAL = "tolerance-evaluations.partial.csv"


@dataclass
class _ToleranceStudy:
    """A tolerance study checked before any cluster or file: the plan (on the
    client, which gathers the rows), what the workers rebuild it from, and what
    an earlier run gathered (resume)."""

    plan: object
    source: dict
    values: list
    options: dict
    config_toml: str
    out: str
    names: "_Names"
    command_line: list
    earlier: Optional[dict] = None

    @property
    def start(self) -> int:
        return self.earlier["written"] if self.earlier else 0


def _study_source(study, base_dir: Optional[str], what: str) -> dict:
    """The study as text the workers parse to the same study: a file's TOML, or a dict's JSON."""
    if isinstance(study, Mapping):
        from .design import _json_default

        return {"text": json.dumps(study, default=_json_default), "is_json": True, "origin": "study",
                "base_dir": os.fspath(base_dir or ".")}
    if isinstance(study, (str, os.PathLike)):
        path = os.fspath(study)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"{path}: cannot open the study file ({e.strerror or e})") from None
        except UnicodeDecodeError as e:
            raise InputError(f"{path}: the study file is not UTF-8 text ({e})") from None
        return {"text": text, "is_json": False, "origin": path, "base_dir": os.path.dirname(path) or "."}
    raise TypeError(f"{what}: expected a dict or the path of a study TOML file, got {type(study).__name__}")


def _prepare_tolerance(base_cfg, source: dict, options: dict, out: str, resume: bool, names: "_Names",
                       command_line: list) -> _ToleranceStudy:
    # The configuration the study is evaluated on (its config files and [set] over base_cfg), as values the
    # workers rebuild it from: they need neither the files nor this machine's paths.
    resolved = _isusim._study_config(source["text"] if source["is_json"] else source["origin"], not source["is_json"],
                                     source["base_dir"], base_cfg)
    plan = _tolerance_plan(source, resolved, options)  # bad input before any work or file
    if not out:
        raise InputError(f"{names.out} \"\": name an output folder, e.g. {names.out} out")
    study = _ToleranceStudy(plan, source, [list(v) for v in resolved.values()], dict(options), base_cfg.to_toml(),
                            out, names, command_line)
    if resume:
        study.earlier = _tolerance_resume_point(study)
        if study.earlier["written"]:
            plan.add(0, study.earlier["values"], study.earlier["errors"])
    return study


def _tolerance_entry(study: _ToleranceStudy, written: int, size: int, scheduler_text: str) -> dict:
    entry = {"kind": "tolerance", "evaluations": study.plan.evaluations, "evaluations_written": written,
             "chunk_size": size, "scheduler": scheduler_text, "options": study.options, "study": study.source,
             "values": study.values}
    if study.earlier:
        entry["resumed_at_evaluation"] = study.start
    return entry


def _tolerance_resume_point(study: _ToleranceStudy) -> dict:
    """What an earlier run in study.out gathered, after checking that it is this study:
    {written, values (bytes), errors}."""
    names, out = study.names, study.out
    m, entry = _earlier_manifest(out, names, "tolerance")
    manifest_path = os.path.join(out, "manifest.json")
    if entry.get("study") != study.source:
        raise InputError(f"{names.resume}: {out} holds another study than {study.source['origin']} (its text "
                         "differs); resume with the same study, or start it in another folder")
    if entry.get("values") != study.values:
        raise InputError(f"{names.resume}: {out} holds a study of another configuration: "
                         f"{_config_difference(m.get('configuration', ''), study.config_toml)}; resume with the "
                         "same configuration (-c files, --set values and the study's config files), or start the "
                         "study in another folder")
    if entry.get("options") != study.options:
        then = entry.get("options") if isinstance(entry.get("options"), dict) else {}
        diffs = [f"{k} = {then.get(k)!r} there, {study.options[k]!r} now" for k in _TOLERANCE_OPTIONS
                 if then.get(k) != study.options[k]]
        raise InputError(f"{names.resume}: {out} holds a study with other options: {'; '.join(diffs)}")
    written = entry.get("evaluations_written", 0)
    total = study.plan.evaluations
    if not isinstance(written, int) or not 0 <= written <= total:
        raise InputError(f"{names.resume}: {manifest_path}: evaluations_written = {written!r} is not a number of "
                         f"evaluations of this study (0 to {total})")
    state = {"written": written, "values": b"", "errors": []}
    if written:
        state.update(_read_evaluations(os.path.join(out, _TOLERANCE_PARTIAL), written, names))
    return state


def _evaluation_lines(first: int, values: bytes, errors: list) -> str:
    """Rows of the partial file: row, error, then the metrics' values exactly (hexadecimal floats)."""
    count = len(errors)
    per_row = len(values) // 8 // count if count else 0
    numbers = struct.unpack(f"={count * per_row}d", values)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for i, error in enumerate(errors):
        w.writerow([first + i, error] + [x.hex() for x in numbers[i * per_row:(i + 1) * per_row]])
    return buf.getvalue()


def _read_evaluations(path: str, written: int, names: "_Names") -> dict:
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise InputError(f"{names.resume}: cannot read {path}, which should hold {written} evaluations: "
                         f"{e.strerror or e}") from None
    if len(rows) != written or any(len(r) < 2 or r[0] != str(i) for i, r in enumerate(rows)):
        raise InputError(f"{names.resume}: {path} holds {len(rows)} evaluations where the manifest records "
                         f"{written} in order: start the study again")
    try:
        numbers = [float.fromhex(x) for r in rows for x in r[2:]]
    except ValueError as e:
        raise InputError(f"{names.resume}: {path}: not a file of evaluations ({e}): start the study again") from None
    return {"values": struct.pack(f"={len(numbers)}d", *numbers), "errors": [r[1] for r in rows]}


def tolerance(study, config=None, client=None, out="out", *, samples: int = 1000, seed: int = 1,
              sampling: str = "sobol", sensitivity: bool = True, bootstrap: int = 500, confidence: float = 0.95,
              bins: int = 40, chunk_size: Optional[int] = None, resume: bool = False, progress=True,
              base_dir: Optional[str] = None) -> StudyRun:
    """The tolerance study on a Dask cluster (`python3 -m isusim tolerance STUDY --scheduler ...`).

    `study` and the options as in isusim.tolerance (a study TOML file or a
    dict); `client` a distributed.Client or an address ("tcp://HOST:8786",
    "local:N"). The evaluations run in the workers in chunks of consecutive
    rows; the client gathers them in order and writes the files of `isusim
    tolerance` into `out` (tolerance.json, samples.csv, histograms.csv,
    sensitivity.csv byte for byte those of a local run, and manifest.json).
    `resume`: continue the study stopped in `out`, skipping the evaluations
    done. `progress` as in sweep().

    Returns a StudyRun (summary: what tolerance.json holds; exit_status 4 if
    some evaluations failed: their rows in samples.csv say why).
    """
    from . import _native

    if client is None:
        raise ValueError("tolerance(client=...): give a distributed.Client or an address (\"tcp://HOST:8786\", "
                         "\"local:N\")")
    _chunk_size(chunk_size, 1, 1, DEFAULT_TOLERANCE_CHUNK_SIZE)  # checked before any work
    source = _study_source(study, base_dir, "tolerance(study=...)")
    options = {"samples": int(samples), "seed": int(seed), "sampling": str(sampling),
               "sensitivity": bool(sensitivity), "bootstrap": int(bootstrap), "confidence": float(confidence),
               "bins": int(bins)}
    prepared = _prepare_tolerance(_native(config), source, options, os.fspath(out), resume, _API_TOLERANCE_NAMES,
                                  [sys.executable] + list(sys.argv))
    if isinstance(client, str):
        with cluster(client, option="tolerance(client=...)") as c:
            return _run_tolerance(prepared, c, chunk_size, progress, client)
    return _run_tolerance(prepared, client, chunk_size, progress, str(client.scheduler.address))


def _run_tolerance(study: _ToleranceStudy, client, chunk_size, progress, scheduler_text: str,
                   on_open: Callable = None) -> StudyRun:
    def write(folder, chunks, size, _workers_, _threads):
        return _write_tolerance(folder, study, client, chunks, size, scheduler_text, progress)

    return _run_chunked(study, client, chunk_size, study.plan.evaluations, DEFAULT_TOLERANCE_CHUNK_SIZE, "tolerance",
                        on_open, write)


def _stop_with_partial(folder, partial, entry: dict, signum: int, what: str, total: int, written: int,
                       scheduler_text: str):
    """A study whose files are assembled at the end, stopped by a signal: the
    rows gathered so far committed as the partial file, the manifest saying so;
    raises Interrupted (its .run: the summary of the stop)."""
    path = partial.commit()
    folder.set_entry("study", json.dumps(entry))
    summary = {what: total, "done": written, "scheduler": scheduler_text,
               "interrupted_by": _isusim.signal_name(signum), "file": path}
    folder.finish(128 + signum, True)
    e = Interrupted(signum, f"interrupted by {_isusim.signal_name(signum)} after {written} of {total} {what}; "
                            f"{path} holds those done")
    e.run = StudyRun(summary, 128 + signum, [path])
    raise e


def _write_tolerance(folder, study: _ToleranceStudy, client, chunks: list, size: int, scheduler_text: str,
                     progress) -> StudyRun:
    total, start = study.plan.evaluations, study.start
    version = _isusim.version()
    digest = _digest(version, study.source, study.values, study.options)
    # The evaluations gathered, kept as a file only if the study stops before the end (for resume).
    partial = folder.stream(_TOLERANCE_PARTIAL)
    if study.earlier and study.earlier["written"]:
        partial.write(_evaluation_lines(0, study.earlier["values"], study.earlier["errors"]))
    written = start

    def submit(i):
        first, count = chunks[i]
        return client.submit(_tolerance_chunk, digest, version, study.source, study.values, study.options, first,
                             count, key=f"isusim-tolerance-{digest}-{first}-{count}", pure=True)

    folder.set_entry("study", json.dumps(_tolerance_entry(study, written, size, scheduler_text)))
    show = _Progress("evaluations", total, start, progress)
    stopped = 0
    with _GracefulStop(client) as stop:
        try:
            results = _ordered_results(client, len(chunks), submit, _Window(client), stop,
                                       lambda i: show.chunk_done(*chunks[i], i, len(chunks), written))
            for i, (values, errors, _failed) in results:
                first = chunks[i][0]
                study.plan.add(first, values, errors)
                partial.write(_evaluation_lines(first, values, errors))
                written += chunks[i][1]
        except Interrupted as e:
            stopped = e.signal
        finally:
            show.end()
        if not stopped:
            # Every evaluation is in: a first signal from here on lets the files be
            # assembled and written (the study is complete), a second ends the process.
            del partial  # not committed: no such file in the folder
            files, summary_text, failed = study.plan.files()
            paths = [folder.write_file(name, text) for name, text in files]
    if stopped:
        _stop_with_partial(folder, partial, _tolerance_entry(study, written, size, scheduler_text), stopped,
                           "evaluations", total, written, scheduler_text)
    folder.set_entry("study", json.dumps(_tolerance_entry(study, written, size, scheduler_text)))
    status = 4 if failed else 0
    folder.finish(status, False)
    summary = json.loads(summary_text)
    return StudyRun(summary, status, paths, [])


# ---------------------------------------------------------------------------
# The ride studies: isusim ride (a run per speed) and isusim ride-limit (a run
# per roughness and speed)


# The plans a worker has built, by digest: the vehicle and its courses made once per worker.
_WORKER_RIDE_PLANS: dict = {}

_COURSE_OPTIONS = ("length", "seed", "spacing", "run_up", "detrend_length", "max_gap")


def _ride_plan(values: list, study: dict, file_text: Optional[str]):
    return _isusim._RidePlan(_isusim._Config.from_values([tuple(v) for v in values]), study["kind"], study["course"],
                             study["rms"], study["speeds"], study["options"], study["record"], file_text, study["cli"])


def _worker_ride_plan(digest: str, version: str, values: list, study: dict, file_text: Optional[str]):
    if _isusim.version() != version:
        raise ClusterError(f"{_this_worker()}: has isusim {_isusim.version()}, the study's client {version}")
    plan = _WORKER_RIDE_PLANS.get(digest)
    if plan is None:
        plan = _ride_plan(values, study, file_text)
        if len(_WORKER_RIDE_PLANS) >= 8:
            _WORKER_RIDE_PLANS.clear()
        _WORKER_RIDE_PLANS[digest] = plan
    return plan


def _ride_chunk(digest: str, version: str, values: list, study: dict, file_text: Optional[str], first: int,
                count: int):
    """The task of one chunk (runs in a worker): the metrics of runs [first,
    first + count) as doubles, and each run's error as (kind, message)."""
    return _worker_ride_plan(digest, version, values, study, file_text).chunk(first, count)


def _ride_record_task(digest: str, version: str, values: list, study: dict, file_text: Optional[str]):
    """The run at the record speed (runs in a worker): (kind, message, its metrics, record.csv)."""
    plan = _worker_ride_plan(digest, version, values, study, file_text)
    try:
        metrics, text = plan.record()
    except InputError as e:
        return "input", str(e), b"", b""
    except NumericalError as e:
        return "numerical", str(e), b"", b""
    return "", "", metrics, text


def _run_failure(kind: str, message: str) -> Exception:
    """The exception a failed run raises in the local command: the same message and exit status."""
    if kind == "input":
        return InputError(message)
    if kind == "numerical":
        return NumericalError(message)
    return RuntimeError(message)


@dataclass
class _RideStudy:
    """A ride or ride-limit study checked before any cluster or file: the plan
    (on the client, which gathers the runs), what the workers rebuild it from
    (the configuration's values, the options' text, a profile file's text), and
    what an earlier run gathered (resume)."""

    plan: object
    values: list
    study: dict
    file_text: Optional[str]
    config_toml: str
    out: str
    names: _Names
    command_line: list
    earlier: Optional[dict] = None

    @property
    def command(self) -> str:
        return self.study["kind"]

    @property
    def start(self) -> int:
        return self.earlier["written"] if self.earlier else 0

    @property
    def partial(self) -> str:
        """Where a stopped study keeps the runs done, for resume."""
        return f"{self.command}-runs.partial.csv"


def _option_text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        raise TypeError("expected a number (SI) or a quantity with a unit, not a bool")
    if isinstance(value, (int, float)):
        return repr(float(value))
    return str(value)


def _values_text(values, what: str) -> str:
    if isinstance(values, str):
        return values
    texts = [_option_text(v) for v in values]
    if not texts:
        raise InputError(f"{what}: give at least one value")
    for t in texts:
        if "," in t or ":" in t:
            raise InputError(f"{what}: value \"{t}\" contains a comma or a colon; give a list of single values, "
                             "or one text \"FROM:TO:COUNT\" or \"A,B,...\"")
    return ",".join(texts)


def _ride_study_text(kind: str, course: str, rms: str, speeds: str, options: Mapping[str, str], record: str,
                     cli: bool) -> dict:
    return {"kind": kind, "course": course, "rms": rms, "speeds": speeds,
            "options": {k: options[k] for k in _COURSE_OPTIONS if options.get(k)}, "record": record, "cli": cli}


def _prepare_ride(native_cfg, study: dict, out: str, resume: bool, names: _Names, command_line: list) -> _RideStudy:
    plan = _ride_plan([list(v) for v in native_cfg.values()], study, None)  # bad input before any work or file
    if not out:
        raise InputError(f"{names.out} \"\": name an output folder, e.g. {names.out} out")
    prepared = _RideStudy(plan, [list(v) for v in native_cfg.values()], study, plan.file_text, native_cfg.to_toml(),
                          out, names, command_line)
    if resume:
        prepared.earlier = _ride_resume_point(prepared)
        if prepared.earlier["written"]:
            plan.add(prepared.earlier["values"])
    return prepared


def _file_digest(text: Optional[str]) -> Optional[str]:
    return None if text is None else hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest()


def _ride_entry(study: _RideStudy, written: int, size: int, scheduler_text: str) -> dict:
    entry = {"kind": study.command, "runs": study.plan.runs, "runs_written": written, "chunk_size": size,
             "scheduler": scheduler_text, "study": study.study, "profile_file_sha256": _file_digest(study.file_text),
             "values": study.values}
    if study.earlier:
        entry["resumed_at_run"] = study.start
    return entry


def _ride_resume_point(study: _RideStudy) -> dict:
    """What an earlier run in study.out gathered, after checking that it is this study:
    {written, values (bytes)}."""
    names, out = study.names, study.out
    m, entry = _earlier_manifest(out, names, study.command)
    manifest_path = os.path.join(out, "manifest.json")
    if entry.get("values") != study.values:
        raise InputError(f"{names.resume}: {out} holds a study of another configuration: "
                         f"{_config_difference(m.get('configuration', ''), study.config_toml)}; resume with the "
                         "same configuration (-c files and --set values), or start the study in another folder")
    then = entry.get("study") if isinstance(entry.get("study"), dict) else {}
    if then != study.study:
        cli = study.study["cli"]
        shown = {"course": "COURSE" if cli else "course", "rms": "--rms" if cli else "rms",
                 "speeds": "--speeds" if cli else "speeds", "record": "--record" if cli else "record"}
        diffs = [f"{shown[k]} {then.get(k)!r} there, {study.study[k]!r} now" for k in shown
                 if then.get(k) != study.study[k]]
        o_then, o_now = then.get("options") or {}, study.study["options"]
        diffs += [f"{'--' + k.replace('_', '-') if cli else k} {o_then.get(k, '')!r} there, {o_now.get(k, '')!r} now"
                  for k in _COURSE_OPTIONS if o_then.get(k, "") != o_now.get(k, "")]
        raise InputError(f"{names.resume}: {out} holds a study with other options: "
                         f"{'; '.join(diffs) or 'they differ'}; resume with the same ones, or start the study in "
                         "another folder")
    if entry.get("profile_file_sha256") != _file_digest(study.file_text):
        raise InputError(f"{names.resume}: the profile file {study.study['course']} has changed since the study in "
                         f"{out} began: start the study again")
    written = entry.get("runs_written", 0)
    total = study.plan.runs
    if not isinstance(written, int) or not 0 <= written <= total:
        raise InputError(f"{names.resume}: {manifest_path}: runs_written = {written!r} is not a number of runs of "
                         f"this study (0 to {total})")
    state = {"written": written, "values": b""}
    if written:
        state["values"] = _read_evaluations(os.path.join(out, study.partial), written, names)["values"]
    return state


def ride(config=None, course: str = "iso8608:D", speeds="10km/h:60km/h:11", client=None, out="out", *,
         length=None, seed: int = 1, spacing=None, run_up=None, detrend_length=None, max_gap=None, record=None,
         chunk_size: Optional[int] = None, resume: bool = False, progress=True) -> StudyRun:
    """The ride study on a Dask cluster (`python3 -m isusim ride COURSE --scheduler ...`).

    The arguments as in isusim.ride (speeds "FROM:TO:COUNT", "A,B,..." or a
    list; length, spacing, ... quantities with a unit or SI numbers); `client`
    a distributed.Client or an address ("tcp://HOST:8786", "local:N"). Each
    speed is a run in a worker; the client gathers the runs in order and writes
    the files of `isusim ride` into `out` (ride.csv, units.csv, ride.json and,
    with `record`, record.csv byte for byte those of a local run, and
    manifest.json). `chunk_size` runs per task (default 1); `resume`: continue
    the study stopped in `out`, skipping the runs done. `progress` as in sweep().

    Returns a StudyRun (summary: what ride.json holds). A run that fails fails
    the study as locally: InputError or NumericalError with the run's message.
    """
    options = {"length": length, "seed": seed, "spacing": spacing, "run_up": run_up,
               "detrend_length": detrend_length, "max_gap": max_gap}
    study = _ride_study_text("ride", str(course), "", _values_text(speeds, "speeds"),
                             {k: _option_text(v) if k != "seed" else str(v) for k, v in options.items()},
                             _option_text(record), False)
    return _ride_api(config, study, client, out, chunk_size, resume, progress, "ride")


def ride_limit(config=None, rms="0.5in:4in:8", speeds="5km/h:60km/h:12", client=None, out="out", *,
               length="500 m", seed: int = 1, spacing=None, detrend_length=None, chunk_size: Optional[int] = None,
               resume: bool = False, progress=True) -> StudyRun:
    """The mobility curve on a Dask cluster (`python3 -m isusim ride-limit --scheduler ...`):
    a run per RMS roughness and speed in the workers, the files of `isusim
    ride-limit` (ride.csv, ride_limit.csv, ride-limit.json byte for byte) in
    `out`. The arguments as in isusim.ride_limit; the rest as in ride()."""
    options = {"length": length, "seed": seed, "spacing": spacing, "detrend_length": detrend_length}
    study = _ride_study_text("ride-limit", "", _values_text(rms, "rms"), _values_text(speeds, "speeds"),
                             {k: _option_text(v) if k != "seed" else str(v) for k, v in options.items()}, "", False)
    return _ride_api(config, study, client, out, chunk_size, resume, progress, "ride_limit")


def _ride_api(config, study: dict, client, out, chunk_size, resume, progress, function: str) -> StudyRun:
    from . import _native

    if client is None:
        raise ValueError(f"{function}(client=...): give a distributed.Client or an address (\"tcp://HOST:8786\", "
                         "\"local:N\")")
    _chunk_size(chunk_size, 1, 1, DEFAULT_RIDE_CHUNK_SIZE)  # checked before any work
    names = _Names("", f"{function}(resume=True)", f"{function}(out=...)", f"{function}(client=...)")
    prepared = _prepare_ride(_native(config), study, os.fspath(out), resume, names,
                             [sys.executable] + list(sys.argv))
    if isinstance(client, str):
        with cluster(client, option=f"{function}(client=...)") as c:
            return _run_ride(prepared, c, chunk_size, progress, client)
    return _run_ride(prepared, client, chunk_size, progress, str(client.scheduler.address))


def _run_ride(study: _RideStudy, client, chunk_size, progress, scheduler_text: str,
              on_open: Callable = None) -> StudyRun:
    def write(folder, chunks, size, _workers_, _threads):
        return _write_ride(folder, study, client, chunks, size, scheduler_text, progress)

    return _run_chunked(study, client, chunk_size, study.plan.runs, DEFAULT_RIDE_CHUNK_SIZE, study.command, on_open,
                        write)


def _write_ride(folder, study: _RideStudy, client, chunks: list, size: int, scheduler_text: str,
                progress) -> StudyRun:
    plan, total, start = study.plan, study.plan.runs, study.start
    version = _isusim.version()
    digest = _digest(version, study.values, study.study, _file_digest(study.file_text))
    args = (digest, version, study.values, study.study, study.file_text)
    # The runs gathered, kept as a file only if the study stops before the end (for resume).
    partial = folder.stream(study.partial)
    if study.earlier and study.earlier["written"]:
        partial.write(_evaluation_lines(0, study.earlier["values"], [""] * study.earlier["written"]))
    written = start
    # The record run alongside the others (locally it follows them; the files are the same).
    record = client.submit(_ride_record_task, *args, key=f"isusim-ride-record-{digest}", pure=True) \
        if plan.has_record else None

    def submit(i):
        first, count = chunks[i]
        return client.submit(_ride_chunk, *args, first, count, key=f"isusim-{study.command}-{digest}-{first}-{count}",
                             pure=True)

    folder.set_entry("study", json.dumps(_ride_entry(study, written, size, scheduler_text)))
    show = _Progress("runs", total, start, progress)
    stopped = 0
    record_result = None
    with _GracefulStop(client) as stop:
        try:
            results = _ordered_results(client, len(chunks), submit, _Window(client), stop,
                                       lambda i: show.chunk_done(*chunks[i], i, len(chunks), written))
            for i, (values, errors) in results:
                first, count = chunks[i]
                failed = next(((kind, message) for kind, message in errors if kind), None)
                if failed is not None:  # the study fails as locally, with the first failed run's message
                    raise _run_failure(*failed)
                plan.add(values)
                partial.write(_evaluation_lines(first, values, [""] * count))
                written += count
            record_result = _future_result(record, stop) if record is not None else None
        except Interrupted as e:
            stopped = e.signal
        finally:
            show.end()
            if record is not None:  # done with it (its result taken), or not wanted any more
                with contextlib.suppress(Exception):
                    client.cancel([record])
        if not stopped:
            # Every run is in: a first signal from here on lets the files be
            # assembled and written (the study is complete), a second ends the process.
            if record_result is not None:
                kind, message, record_values, record_csv = record_result
                if kind:
                    raise _run_failure(kind, message)
                files, summary_text = plan.files(record_values, record_csv)
            else:
                files, summary_text = plan.files()
            del partial  # not committed: no such file in the folder
            paths = [folder.write_file(name, text) for name, text in files]
    if stopped:
        _stop_with_partial(folder, partial, _ride_entry(study, written, size, scheduler_text), stopped, "runs",
                           total, written, scheduler_text)
    folder.set_entry("study", json.dumps(_ride_entry(study, written, size, scheduler_text)))
    folder.finish(0, False)
    return StudyRun(json.loads(summary_text), 0, paths, [], summary_text)


# ---------------------------------------------------------------------------
# The command line: python3 -m isusim sweep|tolerance ... --scheduler ...


def _add_config_options(p) -> None:
    p.add_argument("-c", "--config", action="append", default=[], metavar="FILE",
                   help="TOML configuration file, merged in order over the built-in one (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one key: --set damper.orifice_diameter=\"4.5 mm\" (repeatable; a bare number is SI)")
    p.add_argument("-o", "--out", default="out", metavar="DIR", help="folder for the files and OUT/manifest.json "
                                                                     "(default: out)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")
    p.add_argument("--plot", action="store_true", help="draw the figures of this run into OUT as PNG")


def _add_cluster_options(p, what: str, default_chunk: int) -> None:
    p.add_argument("--scheduler", required=True, metavar="tcp://HOST:8786|local:N",
                   help="a running Dask scheduler, or local:N to start N worker processes on this machine")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help=f"{what} per task (default {default_chunk}, fewer if that leaves workers idle)")
    p.add_argument("--resume", action="store_true",
                   help=f"continue the study in OUT (stopped by a signal), skipping the {what} done; refuses "
                        "another study, configuration or options")
    p.add_argument("--timeout", type=float, default=CONNECT_TIMEOUT_S, metavar="SECONDS",
                   help=f"to reach the scheduler (default {CONNECT_TIMEOUT_S:g})")


def add_sweep_parser(sub) -> None:
    """The `sweep` subcommand of `python3 -m isusim`: the options of `isusim sweep`
    (but --threads) and those of the cluster."""
    p = sub.add_parser("sweep", help="isusim sweep on a Dask cluster (docs/distributed.md)",
                       description="A cycle for every combination of --vary values, computed on a Dask cluster; "
                                   "the files of `isusim sweep` (sweep.csv byte for byte the same). Exit status: 0 "
                                   "ok; 1 numerical or internal failure; 2 bad input, a scheduler that cannot be "
                                   "reached or a worker that cannot run isusim; 3 an output file could not be "
                                   "written; 4 some cases failed (their rows say why); 128+N interrupted by signal "
                                   "N (continue with --resume).")
    p.add_argument("--vary", action="append", required=True, metavar="KEY=FROM:TO:COUNT|KEY=V1,V2,...",
                   help="a key and its values, e.g. --vary damper.orifice_diameter=\"3 mm:6 mm:13\" "
                        "(repeatable: one axis each; the last varies fastest)")
    _add_config_options(p)
    _add_cluster_options(p, "cases", DEFAULT_CHUNK_SIZE)


def _print_summary(summary: dict, files: list, as_json: bool) -> None:
    if as_json:
        print(json.dumps(summary))
    else:
        for k, v in summary.items():
            print(f"{k} = {json.dumps(v)}")
        for f in files:
            print(f"wrote {f}")
    sys.stdout.flush()


def _cli_config(args):
    """The configuration of -c and --set, after the checks of the cluster options (bad input: exit 2)."""
    if not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise InputError(f"--timeout = {args.timeout:g}: must be a number of seconds > 0")
    if args.chunk_size is not None and not 1 <= args.chunk_size <= 10_000_000:
        raise InputError(f"--chunk-size = {args.chunk_size}: must be from 1 to 10000000")
    cfg = _isusim._Config.defaults()
    for path in args.config:
        cfg.merge_file(path)
    for assignment in args.set:
        cfg.set_assignment(assignment)
    return cfg


def _run_command(args, run: Callable, opened: dict):
    """(exit status, None) if run() failed or was interrupted (said on stderr), else (0, its StudyRun)."""
    try:
        return 0, run()
    except Interrupted as e:
        if getattr(e, "run", None) is not None:
            _print_summary(e.run.summary, e.run.files, args.json)
        print(f"isusim: {e}" + ("; continue with --resume" if opened["folder"] else ""), file=sys.stderr)
        return 128 + e.signal, None
    except (InputError, ClusterError) as e:
        print(f"isusim: error: {e}", file=sys.stderr)
        return 2, None
    except OutputError as e:
        print(f"isusim: error: {e}", file=sys.stderr)
        return 3, None
    except NumericalError as e:
        print(f"isusim: numerical failure: {e}", file=sys.stderr)
        return 1, None
    except Exception as e:  # noqa: BLE001 - a worker's failure, the cluster's, ours: said, exit 1
        print(f"isusim: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1, None


def _plot_after(args, status: int) -> int:
    if args.plot:
        from . import __main__ as cli

        plot_status = cli._plot(args.out)
        if plot_status:
            return plot_status
    return status


def run_sweep_command(args, argv: Sequence[str]) -> int:
    """`python3 -m isusim sweep`: the exit status of the command line."""
    command_line = [sys.executable, "-m", "isusim"] + list(argv)
    opened = {"folder": False}

    def run():
        cfg = _cli_config(args)
        # Bad input, and a folder that cannot be resumed, before the cluster (exit 2).
        study = _prepare_sweep(cfg, list(args.vary), "--vary", args.out, args.resume, _CLI_NAMES, command_line)
        with cluster(args.scheduler, timeout=args.timeout, option="--scheduler") as client:
            return _run_sweep(study, client, args.chunk_size, True, args.scheduler,
                              on_open=lambda: opened.update(folder=True))

    status, run_ = _run_command(args, run, opened)
    if run_ is None:
        return status
    _print_summary(run_.summary, run_.files, args.json)
    if run_.summary["failed"]:
        path = run_.summary["file"]
        print(f"isusim: {run_.summary['failed']} of {run_.summary['done']} cases failed (status = error in {path}); "
              f"the first {len(run_.failures)}:", file=sys.stderr)
        for index, reason in run_.failures:
            print(f"  case {index}: {reason}", file=sys.stderr)
    return _plot_after(args, run_.exit_status)


def add_tolerance_parser(sub) -> None:
    """The `tolerance` subcommand of `python3 -m isusim`: the options of `isusim tolerance`
    (but --threads) and those of the cluster."""
    p = sub.add_parser("tolerance", help="isusim tolerance on a Dask cluster (docs/distributed.md)",
                       description="The metrics' distribution and Sobol' indices under the variables' tolerances, "
                                   "evaluated on a Dask cluster; the files of `isusim tolerance` (byte for byte the "
                                   "same). Exit status: 0 ok; 1 numerical or internal failure; 2 bad input, a "
                                   "scheduler that cannot be reached or a worker that cannot run isusim; 3 an output "
                                   "file could not be written; 4 some evaluations failed (their rows say why); 128+N "
                                   "interrupted by signal N (continue with --resume).")
    p.add_argument("study", metavar="STUDY", help="design study (TOML, docs/design.md)")
    _add_config_options(p)
    p.add_argument("--samples", type=int, default=1000, help="samples n (the sensitivity indices cost n (k + 2) "
                                                             "evaluations; default 1000)")
    p.add_argument("--seed", type=int, default=1, help="seed of the sampling and the bootstrap (default 1)")
    p.add_argument("--sampling", default="sobol", choices=("sobol", "lhs"),
                   help="sobol or lhs (Latin hypercube; default sobol)")
    p.add_argument("--no-sensitivity", action="store_true", help="only the distribution (n evaluations)")
    p.add_argument("--bootstrap", type=int, default=500, help="bootstrap resamples of the indices' intervals "
                                                              "(default 500)")
    p.add_argument("--confidence", type=float, default=0.95, help="probability of those intervals (default 0.95)")
    p.add_argument("--bins", type=int, default=40, help="histogram bins per metric (default 40)")
    _add_cluster_options(p, "evaluations", DEFAULT_TOLERANCE_CHUNK_SIZE)


def run_tolerance_command(args, argv: Sequence[str]) -> int:
    """`python3 -m isusim tolerance`: the exit status of the command line."""
    command_line = [sys.executable, "-m", "isusim"] + list(argv)
    opened = {"folder": False}

    def run():
        cfg = _cli_config(args)
        if not 0 <= args.seed < 2 ** 64:
            raise InputError(f"--seed = {args.seed}: must be from 0 to {2 ** 64 - 1}")
        if args.samples < 0:
            raise InputError(f"--samples = {args.samples}: must be from 2 to 10000000")
        options = {"samples": args.samples, "seed": args.seed, "sampling": args.sampling,
                   "sensitivity": not args.no_sensitivity, "bootstrap": args.bootstrap,
                   "confidence": args.confidence, "bins": args.bins}
        study = _prepare_tolerance(cfg, _study_source(args.study, None, "STUDY"), options, args.out, args.resume,
                                   _CLI_NAMES, command_line)
        with cluster(args.scheduler, timeout=args.timeout, option="--scheduler") as client:
            return _run_tolerance(study, client, args.chunk_size, True, args.scheduler,
                                  on_open=lambda: opened.update(folder=True))

    status, run_ = _run_command(args, run, opened)
    if run_ is None:
        return status
    _print_summary(run_.summary, run_.files, args.json)
    if run_.exit_status == 4:
        print(f"isusim tolerance: {run_.summary['failed_evaluations']} evaluation(s) failed (their rows say why); "
              "exit status 4", file=sys.stderr)
    return _plot_after(args, run_.exit_status)


def _add_course_arguments(p, run_up: bool = True, max_gap: bool = True) -> None:
    """The options of `isusim ride` that lay out a course, as text (parsed by the compiled core as there)."""
    p.add_argument("--length", metavar="LENGTH", help="course length, e.g. 500m or \"2 km\" (default 500 m; a "
                                                      "profile file: its own)")
    p.add_argument("--seed", metavar="N", help="seed of the random phases, a whole number (default 1)")
    p.add_argument("--spacing", metavar="LENGTH", help="knot spacing of generated courses (default 0.05m)")
    if run_up:
        p.add_argument("--run-up", metavar="LENGTH", help="halfround: flat ground before the obstacle (default 10m)")
    p.add_argument("--detrend-length", metavar="LENGTH", help="base length of the moving-average detrend of the RMS "
                                                              "elevation (default 10ft)")
    if max_gap:
        p.add_argument("--max-gap", metavar="LENGTH", help="profile file: the longest step allowed between rows "
                                                           "(default 0.5m)")


def _course_option_text(args) -> dict:
    return {k: getattr(args, k, None) or "" for k in _COURSE_OPTIONS}


def add_ride_arguments(p) -> None:
    """The arguments of `python3 -m isusim ride COURSE ... --scheduler ...` (those of
    `isusim ride` but --threads and --modes, and the cluster's), added to the
    parser of `python3 -m isusim ride`, whose report runs without COURSE."""
    p.add_argument("course", nargs="?", metavar="COURSE",
                   help="with --scheduler: iso8608:A..H, rms:LENGTH (e.g. rms:1.5in), halfround:HEIGHT or file:PATH "
                        "(CSV x_m,z_m)")
    p.add_argument("--speeds", default="10km/h:60km/h:11", metavar="FROM:TO:COUNT|A,B,...",
                   help="with --scheduler: the speeds, e.g. \"10km/h:60km/h:11\" (default)")
    p.add_argument("--record", default="", metavar="SPEED",
                   help="with --scheduler: also write the time series at this speed (record.csv)")
    _add_course_arguments(p)
    p.add_argument("--json", action="store_true", help="with --scheduler: print the summary as one JSON object")
    p.add_argument("--plot", action="store_true", help="with --scheduler: draw the figures of the run into OUT")
    p.add_argument("--scheduler", metavar="tcp://HOST:8786|local:N",
                   help="run the ride study of COURSE (isusim ride) on a Dask cluster: a running scheduler, or "
                        "local:N worker processes on this machine (docs/distributed.md)")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help=f"with --scheduler: runs per task (default {DEFAULT_RIDE_CHUNK_SIZE})")
    p.add_argument("--resume", action="store_true", help="with --scheduler: continue the study in OUT (stopped by a "
                                                         "signal), skipping the runs done")
    p.add_argument("--timeout", type=float, default=CONNECT_TIMEOUT_S, metavar="SECONDS",
                   help=f"with --scheduler: to reach the scheduler (default {CONNECT_TIMEOUT_S:g})")


def add_ride_limit_parser(sub) -> None:
    """The `ride-limit` subcommand of `python3 -m isusim`: the options of `isusim
    ride-limit` (but --threads) and those of the cluster."""
    p = sub.add_parser("ride-limit", help="isusim ride-limit on a Dask cluster (docs/distributed.md)",
                       description="The mobility curve: a run per RMS roughness and speed, computed on a Dask "
                                   "cluster; the files of `isusim ride-limit` (byte for byte the same). Exit status: "
                                   "0 ok; 1 a numerical or internal failure; 2 bad input, a scheduler that cannot be "
                                   "reached or a worker that cannot run isusim; 3 an output file could not be "
                                   "written; 128+N interrupted by signal N (continue with --resume).")
    p.add_argument("--rms", default="0.5in:4in:8", metavar="FROM:TO:COUNT|A,B,...",
                   help="detrended RMS elevations, e.g. \"0.5in:4in:8\" (default)")
    p.add_argument("--speeds", default="5km/h:60km/h:12", metavar="FROM:TO:COUNT|A,B,...",
                   help="the speeds, e.g. \"5km/h:60km/h:12\" (default)")
    _add_course_arguments(p)
    _add_config_options(p)
    _add_cluster_options(p, "runs", DEFAULT_RIDE_CHUNK_SIZE)


def _run_ride_study(args, argv: Sequence[str], study: dict) -> int:
    command_line = [sys.executable, "-m", "isusim"] + list(argv)
    opened = {"folder": False}

    def run():
        cfg = _cli_config(args)
        # Bad input, and a folder that cannot be resumed, before the cluster (exit 2).
        prepared = _prepare_ride(cfg, study, args.out, args.resume, _CLI_NAMES, command_line)
        with cluster(args.scheduler, timeout=args.timeout, option="--scheduler") as client:
            return _run_ride(prepared, client, args.chunk_size, True, args.scheduler,
                             on_open=lambda: opened.update(folder=True))

    status, run_ = _run_command(args, run, opened)
    if run_ is None:
        return status
    if args.json:
        print(run_.summary_text)
        sys.stdout.flush()
    else:
        _print_summary({k: v for k, v in run_.summary.items() if k != "rows"}, run_.files, False)
    _warn_open_energy_balance(study["kind"], run_.summary)
    return _plot_after(args, run_.exit_status)


def _warn_open_energy_balance(command: str, summary: dict) -> None:
    """The runs whose energy balance does not close (energy_balance_open), said on stderr as `isusim` says them."""
    open_runs = summary.get("energy_balance_open") or []
    if not open_runs:
        return
    runs = ", ".join(f"{r['run']} ({r['energy_balance_relative']:.2g})" for r in open_runs)
    print(f"isusim {command}: warning: the energy balance does not close to {summary['energy_balance_limit']:g} of "
          f"the work in {len(open_runs)} run(s): {runs}. The integration error is large there (typically the wheels "
          f"off the ground and the stops hit); run those cases again with a smaller simulation.relative_tolerance "
          f"(docs/model.md §14)", file=sys.stderr)


def run_ride_command(args, argv: Sequence[str]) -> int:
    """`python3 -m isusim ride COURSE ... --scheduler ...`: the exit status of the command line."""
    study = _ride_study_text("ride", args.course, "", args.speeds, _course_option_text(args), args.record, True)
    return _run_ride_study(args, argv, study)


def run_ride_limit_command(args, argv: Sequence[str]) -> int:
    """`python3 -m isusim ride-limit ... --scheduler ...`: the exit status of the command line."""
    study = _ride_study_text("ride-limit", "", args.rms, args.speeds, _course_option_text(args), "", True)
    return _run_ride_study(args, argv, study)
