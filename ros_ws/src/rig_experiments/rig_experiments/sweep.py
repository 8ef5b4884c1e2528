"""Independent experiments in parallel: one process graph and one DDS domain per case, on one
machine (``jobs``) or on a Dask distributed cluster (``client``).

Each case is a whole lock-step (or realtime) experiment, :func:`rig_experiments.experiment.run_experiment`,
whose nodes are their own processes; this module only decides how many run at once (``jobs``) and
gives each its own leased DDS domain, so cases never see each other's topics. Results come back in
the order of the specs. A case that fails does not stop the others; its result says why.

With a ``distributed.Client`` every case is one Dask task; the worker runs it exactly as a ``jobs``
case runs here (:func:`_run_one`: a domain leased from the host's lock directory, so the cases of
several workers on one host never share a domain), with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
so that each case's graph stays on its worker's host. Dask schedules; nothing here does. The case
writes its run directory at ``spec.out`` on the worker, which must be the client's ``spec.out`` too
(a shared output directory), unless ``ship_files``: then it runs in a temporary directory on the
worker and its files (bag, metrics.json) come back through Dask and are written at ``spec.out`` here.

In-process runs (plant and law in one loop, no graph) are spread over worker processes with
:func:`map_in_processes` instead: they need no domain, and the GIL would serialise them on threads.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from multiprocessing import Pool
from pathlib import Path
from typing import Any, TypeVar

from rig_experiments.experiment import ExperimentResult, ExperimentSpec, run_experiment

Item = TypeVar("Item")
RunCases = Callable[[list[ExperimentSpec]], list[Path]]  # runs experiments, returns their run directories
Outcome = TypeVar("Outcome")
WORKER_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
"""Added to a Dask case's environment (its own ``extra_env`` wins): each graph stays on its host."""


class Progress:
    """A one-line progress bar on a terminal (a line per case otherwise), safe to call from threads."""

    def __init__(self, total: int, stream: object = None) -> None:
        self.total, self.done, self.started = total, 0, time.monotonic()
        self.stream = sys.stderr if stream is None else stream
        self._lock = threading.Lock()

    def case_done(self, name: str, result: ExperimentResult) -> None:
        with self._lock:
            self.done += 1
            width = 30
            filled = round(width * self.done / max(1, self.total))
            status = "ok" if result.exit_code == 0 else f"FAILED ({result.message})"
            elapsed = time.monotonic() - self.started
            line = (f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} "
                    f"{elapsed:5.0f} s  {name}: {status}")
            tty = getattr(self.stream, "isatty", lambda: False)()
            end = "\n" if not tty or self.done == self.total else ""
            print(("\r" if tty else "") + line, end=end, file=self.stream, flush=True)  # type: ignore[call-overload]


def _run_one(spec: ExperimentSpec) -> ExperimentResult:
    try:  # a leased domain whatever the environment says: the cases must never share one
        return run_experiment(dataclasses.replace(spec, domain_id="auto"))
    except (OSError, RuntimeError, ValueError, LookupError) as exc:  # a case that cannot start fails alone
        return ExperimentResult(exit_code=2, message=f"{type(exc).__name__}: {exc}", bag=spec.out / "bag",
                                metrics=None)


def run_specs(specs: Sequence[ExperimentSpec], *, jobs: int = 1,
              on_done: Callable[[str, ExperimentResult], None] | None = None, client: Any = None,
              ship_files: bool = False) -> list[ExperimentResult]:
    """Run every spec, at most ``jobs`` at a time, each on its own DDS domain; results in spec order.

    With ``client`` (a ``distributed.Client``) the cases run on its cluster instead, as many at once
    as it has worker threads (``jobs`` is not used); ``ship_files``: see the module's docstring.
    """
    if client is not None:
        return _run_on_dask(specs, client, on_done, ship_files)
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")

    def task(spec: ExperimentSpec) -> ExperimentResult:
        result = _run_one(spec)
        if on_done is not None:
            on_done(str(spec.out), result)
        return result

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(task, specs))


def map_in_processes(function: Callable[[Item], Outcome], items: Sequence[Item], processes: int) -> list[Outcome]:
    """``function`` of every item on ``processes`` worker processes, results in the order of ``items``
    (``function`` and the items must pickle: a module-level function of plain data)."""
    with Pool(processes) as pool:
        return pool.map(function, items)


# --- Dask distributed -----------------------------------------------------------------------------

Files = dict[str, bytes]


def rows_in_parts(items: Sequence[Item], parts: Sequence[Sequence[int]],
                  run_part: Callable[[list[Item]], list[Outcome]], processes: int) -> list[Outcome]:
    """``run_part`` on each part of ``items`` (a list of their indices, run together: a batch of plants), on
    ``processes`` worker processes (1: in this one); its outcomes put back in ``items``' order."""
    work = [[items[i] for i in part] for part in parts]
    done = [run_part(w) for w in work] if processes == 1 else map_in_processes(run_part, work, processes)
    rows: list[Any] = [None] * len(items)
    for part, part_rows in zip(parts, done, strict=True):
        for i, row in zip(part, part_rows, strict=True):
            rows[i] = row
    return rows


def _run_on_worker(spec: ExperimentSpec, ship_files: bool) -> tuple[ExperimentResult, Files | None]:
    """One case on a Dask worker: :func:`_run_one` on this host's graph; its files too if ``ship_files``."""
    spec = dataclasses.replace(spec, extra_env={**WORKER_ENV, **spec.extra_env})
    if not ship_files:
        return _run_one(spec), None
    scratch = Path(tempfile.mkdtemp(prefix="sweep-case-"))
    try:
        result = _run_one(dataclasses.replace(spec, out=scratch / "case"))
        files = {str(f.relative_to(scratch / "case")): f.read_bytes()
                 for f in sorted((scratch / "case").rglob("*")) if f.is_file()}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return dataclasses.replace(result, bag=spec.out / "bag"), files


def _unpack(spec: ExperimentSpec, files: Files) -> None:
    for relative, data in files.items():
        path = spec.out / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)


def _run_on_dask(specs: Sequence[ExperimentSpec], client: Any,
                 on_done: Callable[[str, ExperimentResult], None] | None,
                 ship_files: bool) -> list[ExperimentResult]:
    """Submit every case, collect them as they complete; a case whose task fails fails alone."""
    from distributed import as_completed

    results: dict[int, ExperimentResult] = {}
    futures = {}
    for index, spec in enumerate(specs):
        if ship_files and (spec.out / "bag").exists():  # run_experiment's refusal, here where the bag lands
            results[index] = ExperimentResult(2, f"ParameterError: output '{spec.out / 'bag'}' already exists",
                                              bag=spec.out / "bag", metrics=None)
            if on_done is not None:
                on_done(str(spec.out), results[index])
            continue
        future = client.submit(_run_on_worker, spec, ship_files, key=f"case-{_key(spec)}-{uuid.uuid4().hex[:8]}")
        futures[future] = index
    for future in as_completed(list(futures)):
        index = futures[future]
        spec = specs[index]
        result = _collect(future, spec)
        future.release()
        results[index] = result
        if on_done is not None:
            on_done(str(spec.out), result)
    return [results[i] for i in range(len(specs))]


def _collect(future: Any, spec: ExperimentSpec) -> ExperimentResult:
    """A completed task's result (its shipped files written under ``spec.out``), or why it failed."""
    def failed(why: str) -> ExperimentResult:
        return ExperimentResult(2, why, bag=spec.out / "bag", metrics=None)

    if future.status != "finished":
        try:
            exc = future.exception()
        except BaseException as cancelled:  # a cancelled task raises (asyncio) CancelledError here
            exc = cancelled
        return failed(f"{type(exc).__name__} on the Dask cluster: {exc}")
    result, files = future.result()
    if files is not None:
        try:
            _unpack(spec, files)
        except OSError as exc:
            return failed(f"the run finished on its worker but its files could not be written under {spec.out}: "
                          f"{exc}")
    return result


def _key(spec: ExperimentSpec) -> str:
    return "-".join(Path(spec.out).parts[-2:]).replace(" ", "_")


@contextmanager
def dask_client(scheduler: str | None = None, local_workers: int = 0) -> Iterator[Any]:
    """A ``distributed.Client`` of the scheduler at ``scheduler`` (``tcp://host:8786``), or of a
    ``LocalCluster`` of ``local_workers`` worker processes with one thread each (one case at a time)."""
    if (scheduler is None) == (local_workers < 1):
        raise ValueError("give either a scheduler address or a number of local workers (at least 1)")
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise RuntimeError("running cases on Dask needs the 'distributed' package (pip install -r "
                           "requirements.txt)") from exc
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as exc:
            raise RuntimeError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
        with client:
            yield client
        return
    with LocalCluster(n_workers=local_workers, threads_per_worker=1, processes=True, dashboard_address=None) \
            as cluster, Client(cluster) as client:
        yield client
