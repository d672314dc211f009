"""Batch processing: one task per mesh over a whole asset library, on a local process pool or on Dask.

    rows = jndmesh.batch.run(paths, "quantize", scene, out_dir="results")             # process pool
    rows = jndmesh.batch.run(paths, "jnd", scene, client=distributed.Client(...))     # Dask

Tasks: ``analyze`` (per-face model, paper §3-4), ``jnd`` (per-vertex JND profile, §5.1) and
``quantize`` (the lowest invisible quantization level, §5.2). Each mesh gives one summary row (a plain
dict: mesh, name, task, status, error, vertices, faces, seconds, cached, and the task's figures) and,
with ``out_dir``, two files written atomically: ``NAME.TASK.npz`` (the per-vertex or per-face arrays) and
``NAME.TASK.json`` (the row and the settings), the JSON last, so that it marks a complete result. A
re-run with the same settings and unchanged mesh files (path, size, modification time) reuses complete
results (``cached`` true) and redoes the rest, so an interrupted batch resumes; a mesh that fails records its error (``status`` "error") and the batch goes on.
``summary.csv`` and ``summary.json`` hold every row, in input order.

Threads: each worker runs one mesh at a time with ``threads`` OpenMP threads (``jndmesh.set_num_threads``
in the worker, before the task). The default divides the machine's cores among the local workers
(``os.cpu_count() // workers``, at least 1). Under Dask, start workers with one task thread each
(``dask worker ADDRESS --nworkers K --nthreads 1``, or ``LocalCluster(threads_per_worker=1)``) and pass
``threads`` = cores per machine / K, so that K workers x ``threads`` OpenMP threads fill the cores
without oversubscribing them.

With the local process pool (spawned processes), a script calling ``run`` must guard its entry point
with ``if __name__ == "__main__":``, as for any multiprocessing code.

Everything sent to a worker (the ``Job``, ``Scene``, light sets) and every result object pickles, so
``process`` can also be mapped by a user's own Dask, Ray or multiprocessing code.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import dataclasses
import hashlib
import io
import json
import multiprocessing
import math
import os
import re
import sys
import time
import traceback
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _core
from .extras import require
from ._files import atomic_write
from .quantization import DEFAULT_BITS, _check_bits
from .quantization import DEFAULT_SETTINGS as QUANTIZATION_SETTINGS
from .scene import Scene
from .settings import JndSettings, resolve

TASKS = ("analyze", "jnd", "quantize")
SUMMARY_FIELDS = ["mesh", "name", "task", "status", "error", "vertices", "faces", "seconds", "threads", "cached"]
TASK_FIELDS = {
    "analyze": ["mean_contrast", "median_threshold", "visible_faces", "degenerate_faces"],
    "jnd": ["median_jnd", "min_jnd", "mean_jnd", "saturated", "lights"],
    "quantize": ["bits", "score", "step", "gltfpack_vp", "levels"],
}


@dataclass(frozen=True)
class Job:
    """One mesh's task and everything it needs; pickles (sent to the workers)."""

    path: str
    task: str
    name: str
    scene: Optional[Scene] = None
    settings: JndSettings = JndSettings()  # the JND's: every task's, the light set included
    bits: Sequence[int] = tuple(DEFAULT_BITS)
    out_dir: Optional[str] = None
    threads: int = 0  # OpenMP threads in the worker (0: leave as is)
    key: str = ""  # the settings' digest: a stored result counts only under the same settings


def settings_key(task: str, scene: Optional[Scene], settings: JndSettings, bits) -> str:
    """A digest of everything that determines a task's result (and the library version)."""
    d = {"task": task, "scene": (scene or Scene()).to_dict(), "settings": settings.to_dict(), "version": _core.__version__}
    if task == "quantize":
        d["bits"] = sorted(int(b) for b in bits)
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


def mesh_key(settings: str, path: Union[str, os.PathLike]) -> str:
    """The key of one mesh's result: the settings' digest with the file's identity (absolute path, size,
    modification time), so that an edited or replaced mesh is recomputed."""
    p = Path(path).absolute()
    try:
        st = p.stat()
        ident = f"{p}|{st.st_size}|{st.st_mtime_ns}"
    except OSError:
        ident = f"{p}|missing"
    return hashlib.sha256(f"{settings}|{ident}".encode()).hexdigest()[:16]


def mesh_paths(source: Union[str, os.PathLike, Iterable[Union[str, os.PathLike]]]) -> List[Path]:
    """The meshes of a batch: a directory (its files with a supported extension, sorted), a manifest
    (a text file naming one mesh per line, relative to the manifest; '#' starts a comment), a mesh file
    (a batch of one), or a list."""
    if isinstance(source, (str, os.PathLike)):
        p = Path(source)
        if p.is_dir():
            ext = {e.lower() for e in _core.supported_extensions()}
            return sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in ext)
        if not p.is_file():
            raise _core.MeshIOError(f"{p}: no such manifest or directory")
        if p.suffix.lower() in {e.lower() for e in _core.supported_extensions()}:
            return [p]  # a mesh file itself: a batch of one
        try:
            text = p.read_text()
        except UnicodeDecodeError:
            raise _core.InputError(f"{p}: not a manifest (a UTF-8 text file naming one mesh per line)") from None
        out = []
        for line in text.splitlines():
            line = re.sub(r"(^|\s)#.*$", "", line).strip()  # a comment: '#' at the start or after a space
            if line:
                q = Path(line)
                out.append(q if q.is_absolute() else p.parent / q)
        return out
    return [Path(s) for s in source]


def _unique(paths: List[Path]) -> List[Path]:
    """Absolute paths (workers on other machines resolve nothing relative), each mesh once."""
    seen, out = set(), []
    for p in paths:
        a = Path(os.path.abspath(p))
        if a not in seen:
            seen.add(a)
            out.append(a)
    return out


def _names(paths: Sequence[Path]) -> List[str]:
    """Result names: the file stem, with a digest of the path where two meshes share a stem."""
    stems = [p.stem for p in paths]
    return [s if stems.count(s) == 1 else f"{s}-{hashlib.sha1(str(p.resolve()).encode()).hexdigest()[:8]}"
            for s, p in zip(stems, paths)]


def _result_paths(job: Job) -> tuple:
    base = Path(job.out_dir) / f"{job.name}.{job.task}"
    return base.with_suffix(base.suffix + ".json"), base.with_suffix(base.suffix + ".npz")


def stored_row(job: Job) -> Optional[dict]:
    """The row of a complete stored result under the job's settings, else None."""
    if not job.out_dir:
        return None
    jpath, npath = _result_paths(job)
    try:
        doc = json.loads(jpath.read_text())
    except (OSError, ValueError):
        return None
    if doc.get("key") != job.key or doc.get("row", {}).get("status") != "ok" or not npath.is_file():
        return None
    # The JSON names the digest of its own arrays: two runs writing one folder left one run's JSON beside
    # the other's arrays, which counted as complete (40 of 200 tries). Such a pair is redone.
    if doc.get("arrays_sha256") != _sha256(npath):
        return None
    return {**doc["row"], "cached": True}


def _sha256(path: Path) -> Optional[str]:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def _stats(x: np.ndarray) -> tuple:
    return (float(np.median(x)), float(np.min(x)), float(np.mean(x))) if x.size else (None, None, None)


def _run_task(job: Job, mesh) -> tuple:
    """The task's summary figures and arrays."""
    from .jnd import jnd
    from .model import analyze
    from .quantization import select_quantization

    if job.task == "analyze":
        a = analyze(mesh, job.scene)
        if isinstance(a, _core.EdgeAnalysis):
            thr = np.asarray(a.contrast_threshold)
            figures = {"mean_contrast": float(np.mean(a.contrast)) if len(a) else None,
                       "median_threshold": float(np.nanmedian(thr)) if np.isfinite(thr).any() else None,
                       "visible_faces": int(np.sum(np.asarray(a.normalized_contrast) > 1)), "degenerate_faces": 0}
            return figures, {"contrast": a.contrast, "threshold": a.contrast_threshold, "edges": a.edges}
        thr = np.asarray(a.contrast_threshold)
        figures = {"mean_contrast": float(np.mean(a.contrast)),
                   "median_threshold": float(np.nanmedian(thr)) if np.isfinite(thr).any() else None,
                   "visible_faces": int(np.sum(np.asarray(a.normalized_contrast) > 1)),
                   "degenerate_faces": int(a.n_degenerate)}
        return figures, {"contrast": a.contrast, "frequency": a.frequency, "regularity": a.regularity,
                         "threshold": a.contrast_threshold}
    lights = job.settings.lights
    if job.task == "jnd":
        r = jnd(mesh, job.scene, settings=job.settings)
        t = np.asarray(r.threshold)
        med, lo, mean = _stats(t[~np.asarray(r.saturated)])
        figures = {"median_jnd": med, "min_jnd": lo, "mean_jnd": mean, "saturated": int(np.sum(r.saturated)),
                   "lights": "scene" if lights is None else f"{type(lights).__name__}(n={lights.n})"}
        return figures, {"threshold": r.threshold, "saturated": r.saturated, "light_index": r.light_index}
    q = select_quantization(mesh, job.scene, bits=job.bits, settings=job.settings)
    figures = {"bits": q.bits, "score": q.score, "step": q.step, "gltfpack_vp": q.gltfpack_vp,
               "levels": " ".join(f"{b}:{s:.4g}" for b, s in q.scores.items())}
    return figures, {"theta": q.theta[0] if q.bits is not None else np.zeros(0),
                     "bits_tried": np.array(list(q.scores), dtype=np.int32),
                     "scores": np.array(list(q.scores.values()), dtype=np.float64)}


def process(job: Job) -> dict:
    """Run one job (in any process): load the mesh, run its task, write its result files when
    ``job.out_dir`` is set, and return its summary row. Errors are recorded in the row, never raised
    (KeyboardInterrupt excepted)."""
    if job.threads:
        _core.set_num_threads(job.threads)
    row = _row(job, status="ok", error="", threads=_core.num_threads())
    t0 = time.perf_counter()
    arrays: Dict[str, np.ndarray] = {}
    try:
        mesh = _core.Mesh.load(job.path)
        row["vertices"], row["faces"] = mesh.n_vertices, mesh.n_faces
        figures, arrays = _run_task(job, mesh)
        row.update(figures)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001 - a failing mesh must not stop the batch
        row["status"] = "error"
        row["error"] = f"{type(exc).__name__}: {exc}"
        if not isinstance(exc, (_core.Error, OSError, ValueError)):
            row["error"] += " | " + traceback.format_exc(limit=3).replace("\n", " ")
    row["seconds"] = round(time.perf_counter() - t0, 6)
    for k, v in row.items():  # summaries are strict JSON: a non-finite figure is reported as missing
        if isinstance(v, float) and not math.isfinite(v):
            row[k] = None
    if job.out_dir:
        try:
            _write_result(job, row, arrays)
        except OSError as exc:  # disk full, permissions: this mesh fails, the batch goes on
            row["status"] = "error"
            row["error"] = f"could not write its results: {type(exc).__name__}: {exc}"
    return row


def _write_result(job: Job, row: dict, arrays: Dict[str, np.ndarray]) -> None:
    jpath, npath = _result_paths(job)
    # The JSON marks a complete result: remove an earlier one first, so that new arrays never sit beside
    # an old JSON (of other settings) if this write is interrupted.
    jpath.unlink(missing_ok=True)
    digest = None
    if row["status"] == "ok":
        buf = io.BytesIO()
        np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
        data = buf.getvalue()
        digest = hashlib.sha256(data).hexdigest()
        atomic_write(npath, lambda tmp: tmp.write_bytes(data))
    doc = {"key": job.key, "arrays_sha256": digest, "row": row, "scene": (job.scene or Scene()).to_dict(),
           "settings": {**job.settings.to_dict(), "bits": list(job.bits)}}
    atomic_write(jpath, lambda tmp: tmp.write_text(json.dumps(doc, indent=1, default=_json_default, allow_nan=False)))


def _json_default(x):
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating,)):
        return float(x)
    return str(x)


def _pool_worker_init(threads: int) -> None:
    # A worker must not outlive the batch: SIGKILL of the parent left workers running their queues.
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if threads:
        _core.set_num_threads(threads)


def run(paths, task: str, scene: Optional[Scene] = None, client=None, out_dir=None, workers: Optional[int] = None,
        threads: Optional[int] = None, settings: Optional[JndSettings] = None, bits: Sequence[int] = DEFAULT_BITS,
        progress: Optional[Callable[[int, int, dict], None]] = None, **conveniences) -> List[dict]:
    """Run ``task`` on every mesh of ``paths`` (a directory, a manifest or a list; see ``mesh_paths``) and
    return one summary row per mesh, in input order (also written to ``out_dir``/summary.csv and .json).

    ``client``: a ``distributed.Client`` to run on Dask; otherwise a local process pool of ``workers``
    processes (default: one per core; 1: in this process). ``threads``: OpenMP threads per worker (default:
    the cores divided among the local workers; under Dask, 1). ``settings``: the JND's (default: the
    task's own, ``JndSettings()`` for ``jnd``, `select_quantization`'s ``DEFAULT_SETTINGS`` for
    ``quantize``), or its fields as keywords.
    ``progress(done, total, row)`` is called as each mesh finishes."""
    if task not in TASKS:
        raise _core.InputError(f"batch: task must be one of {', '.join(TASKS)}, got {task!r}")
    if isinstance(scene, dict):
        scene = Scene.from_dict(scene)  # as every other function takes it (a dict failed with AttributeError)
    elif scene is not None and not isinstance(scene, Scene):
        raise _core.InputError(f"batch: scene must be a jndmesh.Scene or a dict, got {type(scene).__name__}")
    settings = resolve(settings, QUANTIZATION_SETTINGS if task == "quantize" else JndSettings(),
                       **conveniences)
    bits = _checked_bits(bits)
    files = _unique(mesh_paths(paths))
    if not files:
        raise _core.InputError(f"batch: no mesh found in {paths}")
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    # Checked here, once: an invalid count failed in every worker's initializer instead, and each mesh was
    # reported as "its worker process died".
    # (Dask workers run on machines of their own, whose cores set_num_threads checks there.)
    if client is not None:
        require("dask", "batch on Dask")
    most = 64 * cores if client is None else 2**31 - 1
    for name, value in (("workers", workers), ("threads", threads)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                                  or not 1 <= value <= most):
            raise _core.InputError(f"batch: {name} must be an integer in 1..{most}"
                                   f"{' (64 per core)' if client is None else ''}, got {value!r}")
    key = settings_key(task, scene, settings, bits)
    out = os.path.abspath(out_dir) if out_dir is not None else None
    if out is not None:
        _check_writable(out)  # before the work: a folder that cannot be written lost every computed row
    # Locked for the whole run, results and summary; SIGTERM takes Ctrl-C's way out.
    with _folder_lock(out), _sigterm_as_interrupt():
        jobs = [Job(str(p), task, n, scene, settings, tuple(bits), out, 0, mesh_key(key, p))
                for p, n in zip(files, _names(files))]

        rows: List[Optional[dict]] = [stored_row(j) for j in jobs]
        todo = [i for i, r in enumerate(rows) if r is None]
        if client is None:
            workers = max(1, min(int(workers or cores), max(1, len(todo))))
            threads = max(1, cores // workers) if threads is None else int(threads)
        else:
            threads = 1 if threads is None else int(threads)
        for i in todo:
            jobs[i] = dataclasses.replace(jobs[i], threads=threads)
        done = 0
        if progress:
            for r in rows:
                if r is not None:
                    done += 1
                    progress(done, len(jobs), r)
        done = len(jobs) - len(todo)

        def finished(i: int, row: dict) -> None:
            nonlocal done
            rows[i] = row
            done += 1
            if progress:
                progress(done, len(jobs), row)

        if todo and client is not None:
            from distributed import as_completed

            token = uuid.uuid4().hex[:8]  # a fresh key per run: Dask must not hand back an earlier run's row
            futures = {client.submit(process, jobs[i], pure=False, key=f"jndmesh-{task}-{jobs[i].name}-{token}"): i
                       for i in todo}
            try:
                for fut in as_completed(futures):
                    i = futures[fut]
                    try:
                        finished(i, fut.result())
                    except Exception as exc:  # a worker died (the task itself records its errors)
                        finished(i, _failed(jobs[i], exc))
            except BaseException:
                client.cancel(list(futures))  # interrupted: the cluster must not go on with this batch
                raise
        elif todo and workers == 1:
            old = _core.num_threads()
            try:
                for i in todo:
                    finished(i, process(jobs[i]))
            finally:
                _core.set_num_threads(old)
        elif todo:
            _run_pool(jobs, todo, workers, threads, finished)

        result = [r for r in rows if r is not None]
        if out is not None:
            write_summary(result, out)
        return result


def _checked_bits(bits) -> tuple:
    """The levels as a sorted tuple, each an integer in [1, 30], or InputError before any work: a
    range(6, 10**8) was walked whole first, and ['a'] or [nan] raised ValueError per mesh."""
    if isinstance(bits, range) and (len(bits) > 30 or (len(bits) and (bits[0] < 1 or bits[-1] > 30))):
        raise _core.InputError(f"batch: bits must be levels in [1, 30], got {bits!r}")
    try:
        levels = list(bits)
    except TypeError:
        raise _core.InputError(f"batch: bits must be a sequence of levels, got {bits!r}") from None
    if not levels or len(levels) > 30:
        raise _core.InputError(f"batch: bits must name 1 to 30 levels in [1, 30], got {len(levels)}")
    return tuple(sorted({_check_bits(b) for b in levels}))


def _row(job: Job, **values) -> Dict[str, Any]:
    """A summary row of the job's task with every field, None where not given."""
    row: Dict[str, Any] = {k: None for k in SUMMARY_FIELDS + TASK_FIELDS[job.task]}
    row.update(mesh=job.path, name=job.name, task=job.task, cached=False, **values)
    return row


def _failed(job: Job, exc: BaseException) -> dict:
    return _row(job, status="error", error=f"worker failed: {type(exc).__name__}: {exc}")


@contextlib.contextmanager
def _folder_lock(out: Optional[str]):
    """Hold an exclusive lock on ``out`` (a lock file in it) while a batch writes there; a second batch
    into the same folder is refused at once rather than mixing its results with this one's. (Workers on
    other machines write through their own file systems; there the arrays' digest still keeps a mixed
    pair from counting as complete.)"""
    if out is None:
        yield
        return
    import fcntl

    fd = os.open(os.path.join(out, ".jndmesh-batch.lock"), os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise _core.MeshIOError(f"batch: another batch is writing to the output folder '{out}' "
                                    "(wait for it, or choose another folder)") from None
        yield
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt while a batch runs (main thread only), so that it takes the same
    way out as Ctrl-C: queued meshes dropped, worker processes ended, nothing left behind."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _terminate(ex: cf.ProcessPoolExecutor) -> None:
    """End a pool at once: cancel what is queued and terminate the workers. ``shutdown(wait=False)``
    alone left them finishing their meshes, and the interpreter's exit then joined them (Ctrl-C printed
    "interrupted" and the process went on). The executor keeps its processes in ``_processes``, the one
    place they can be reached."""
    processes = list(getattr(ex, "_processes", {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=5)
        if p.is_alive():
            p.kill()
            p.join(timeout=5)


def _run_pool(jobs: List[Job], todo: List[int], workers: int, threads: int, finished) -> None:
    """A process pool (spawned: OpenMP does not survive fork). A worker that dies (a crash in native
    code) breaks the pool and every mesh still in it; those go to a fresh pool, and only when a round
    completes none of them (the crashing mesh comes first each time) are they run one per process, so
    that just the mesh that crashes its own process is recorded as failed."""
    ctx = multiprocessing.get_context("spawn")

    def pool(n: int) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_pool_worker_init, initargs=(threads,))

    def one_round(indices: List[int], n: int) -> List[int]:
        broken: List[int] = []
        ex = pool(n)
        try:
            futures = {ex.submit(process, jobs[i]): i for i in indices}
            for fut in cf.as_completed(futures):
                i = futures[fut]
                try:
                    finished(i, fut.result())
                except cf.process.BrokenProcessPool:
                    broken.append(i)
                except Exception as exc:  # noqa: BLE001 - e.g. a result that cannot be sent back
                    finished(i, _failed(jobs[i], exc))
        except BaseException:
            # Interrupted (Ctrl-C, SIGTERM, or the progress callback raised): end the workers instead of
            # waiting for them; complete results stay on disk for the next run.
            _terminate(ex)
            raise
        ex.shutdown(wait=True)
        return sorted(broken)

    remaining = list(todo)
    while remaining:
        broken = one_round(remaining, min(workers, len(remaining)))
        if len(broken) < len(remaining):
            remaining = broken  # progress: the rest go to a fresh pool
            continue
        for i in broken:  # no progress: isolate each
            if one_round([i], 1):
                finished(i, _failed(jobs[i], RuntimeError("its worker process died (a crash in native code)")))
        return


def _check_writable(out: str) -> None:
    """Create ``out`` if needed and write (then remove) a file in it, or MeshIOError naming the folder."""
    import tempfile

    try:
        os.makedirs(out, exist_ok=True)
        with tempfile.TemporaryFile(dir=out, prefix=".jndmesh-probe-"):
            pass
    except OSError as exc:
        raise _core.MeshIOError(f"batch: cannot write to the output folder '{out}': {exc.strerror or exc}") from None


def write_summary(rows: List[dict], out_dir) -> None:
    """summary.csv and summary.json in ``out_dir`` (atomically)."""
    out = Path(out_dir)
    fields = list(SUMMARY_FIELDS)
    for r in rows:
        fields += [k for k in r if k not in fields]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: "" if r.get(k) is None else r.get(k) for k in fields})
    atomic_write(out / "summary.csv", lambda tmp: tmp.write_text(buf.getvalue()))
    atomic_write(out / "summary.json", lambda tmp: tmp.write_text(json.dumps(rows, indent=1, default=_json_default)))


__all__ = ["Job", "TASKS", "mesh_paths", "process", "run", "settings_key", "stored_row", "write_summary"]
