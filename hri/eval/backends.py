"""Where runs execute: in-process, a local process pool, or Ray.

Every backend takes the tasks of :func:`hri.eval.worker.execute_run` and
yields their outcomes as they finish (in any order). Backends never touch the
store; the caller writes each outcome as it arrives.
"""

from __future__ import annotations

import importlib.util
import os
import re
import signal
import socket
import sys
import threading
import traceback
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from hri.errors import OptionError, Terminated
from hri.eval import warm
from hri.eval.schedule import LongestFirst
from hri.eval.worker import execute_run, failed_outcome

__all__ = [
    "BACKENDS",
    "MP_CONTEXT",
    "RAY_CONNECT_TIMEOUT_ENV",
    "check_backend",
    "limit_threads",
    "run_tasks",
]

BACKENDS = ("local", "ray")
#: the multiprocessing start method of the local pool: workers forked from a fresh server
#: interpreter that preloaded the study's modules (spawn where there is no forkserver), so
#: a worker inherits no state (generators, open files, threads) from the parent
MP_CONTEXT = warm.CONTEXT
#: seconds to wait for a Ray cluster's address to answer (default 10)
RAY_CONNECT_TIMEOUT_ENV = "HRI_RAY_CONNECT_TIMEOUT"
_ADDRESS_RE = re.compile(
    r"^(?:ray://)?(?P<host>[A-Za-z0-9.\-]+|\[[0-9A-Fa-f:]+\]):(?P<port>[0-9]{1,5})$"
)


def run_tasks(
    tasks: list[dict[str, Any]],
    *,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
) -> Iterator[dict[str, Any]]:
    """Execute ``tasks`` and yield one outcome per task as each finishes."""
    check_backend(workers=workers, backend=backend, address=address)
    if backend == "ray":
        return _ray(tasks, workers, address)
    if workers == 1:
        return (execute_run(t) for t in tasks)
    return _pool(tasks, workers)


#: what backend 'ray' says where Ray is not installed
RAY_MISSING = "backend 'ray' needs Ray: pip install 'hri-sim[ray]'"


def check_backend(*, workers: int, backend: str, address: str | None) -> None:
    """Raise :class:`OptionError` for a bad backend, worker count or Ray address."""
    if backend not in BACKENDS:
        raise OptionError(f"backend {backend!r} is not one of {', '.join(BACKENDS)}")
    if not isinstance(workers, int) or workers < 1:
        raise OptionError(f"workers must be a positive integer, got {workers!r}")
    if address is not None and backend != "ray":
        raise OptionError("an address is only used with backend 'ray'")
    if backend == "ray" and importlib.util.find_spec("ray") is None:  # found, not imported
        raise OptionError(RAY_MISSING)
    if address is not None:
        _check_address(address)


#: environment variables that cap the thread pools of numerical libraries loaded later
THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _check_address(address: str) -> None:
    """``--address`` must be ``auto``, ``HOST:PORT`` or ``ray://HOST:PORT`` whose port answers
    within ``HRI_RAY_CONNECT_TIMEOUT`` seconds (Ray itself retries for minutes)."""
    if address == "auto":
        return
    m = _ADDRESS_RE.match(address)
    if m is None or not 0 < int(m["port"]) < 65536:
        raise OptionError(
            f"--address {address!r}: expected HOST:PORT, ray://HOST:PORT or auto "
            "(e.g. ray://10.0.0.5:10001)"
        )
    try:
        timeout = float(os.environ.get(RAY_CONNECT_TIMEOUT_ENV, "10"))
    except ValueError:
        raise OptionError(f"{RAY_CONNECT_TIMEOUT_ENV} must be a number of seconds") from None
    host = m["host"].strip("[]")
    try:
        socket.create_connection((host, int(m["port"])), timeout=timeout).close()
    except OSError as err:
        raise OptionError(
            f"--address {address}: no Ray cluster answers there within {timeout:g} s "
            f"({err.strerror or err}); is the head node running?"
        ) from None


def _init_worker() -> None:
    """A pool worker: one BLAS thread, Ctrl-C left to the parent (which stops the pool),
    and gone when the process that forked it is (a SIGKILL of hri eval left it running)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm.die_with_parent()
    limit_threads()


def limit_threads() -> None:
    """Give a pool worker one BLAS/OpenMP thread, as Ray does for its workers.

    N single-run workers on N cores are faster than N workers that each spin
    up (and busy-wait in) a BLAS thread per core. Episodes do not change: the
    tests compare a pool's episodes with those of a run in the parent.
    """
    for name in THREAD_ENV:
        os.environ[name] = "1"
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - installed with scikit-learn
        return
    threadpool_limits(1)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)


def _new_pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=warm.context(),
        initializer=_init_worker,
    )


def _submit(pool: ProcessPoolExecutor, task: dict[str, Any]) -> Future[dict[str, Any]]:
    """Submit with SIGINT blocked: a worker the pool starts now inherits the blocked signal
    from its first instruction on, so a Ctrl-C to the process group while it is still
    starting up cannot kill it with a traceback (the parent gets the signal once unblocked)."""
    mask = getattr(signal, "pthread_sigmask", None)
    if mask is None:  # pragma: no cover - not POSIX
        return pool.submit(execute_run, task)
    old = mask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        return pool.submit(execute_run, task)
    finally:
        mask(signal.SIG_SETMASK, old)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel what has not started and terminate the workers (an interrupt
    must not leave processes running their current task to the end)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5)
        if proc.is_alive():  # pragma: no cover - ignored SIGTERM
            proc.kill()
            proc.join(timeout=5)


def _pool(tasks: list[dict[str, Any]], workers: int) -> Iterator[dict[str, Any]]:
    """Run on a process pool, one task per worker in flight, the longest expected first
    (:class:`~hri.eval.schedule.LongestFirst`).

    A worker that dies (a crash in native code, the OOM killer) breaks the
    whole pool: the runs in flight then are recorded as failed, with a message
    saying so, and a new pool takes the rest. One task per worker keeps that
    to the crashing run and at most ``workers - 1`` bystanders (retried on the
    next start), and lets an interrupt cancel everything not yet started.
    """
    workers = min(workers, max(1, len(tasks)))
    pool = _new_pool(workers)
    finished = False
    queue = LongestFirst(tasks)  # the longest expected run next (hri.eval.schedule)
    pending: dict[Future[dict[str, Any]], dict[str, Any]] = {}
    try:
        while queue or pending:
            broken = False
            while queue and len(pending) < workers:
                task = queue.pop()
                try:
                    pending[_submit(pool, task)] = task
                except BrokenProcessPool:  # a worker died after the last wait returned
                    queue.put_back(task)
                    broken = True
                    break
            if broken:
                # the runs in flight went down with the pool (their futures are being failed);
                # collect them below, then continue on a new pool
                done, _ = wait(pending)
            else:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                task = pending.pop(fut)
                try:
                    outcome = fut.result()
                except BrokenProcessPool:
                    broken = True
                    outcome = failed_outcome(task, _DIED)
                queue.finished(task, outcome)
                yield outcome
            if broken:
                for task in pending.values():
                    yield failed_outcome(task, _DIED)
                pending.clear()
                _stop(pool)
                pool = _new_pool(workers)
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:  # an interrupt, or the consumer stopped early: no worker may outlive us
            _stop(pool)


_DIED = (
    "a worker process died while this run was in flight (this run, or one running beside "
    "it, crashed the process: a fault in native code, the OOM killer, os._exit)"
)


def _init_local_ray(ray: Any, workers: int) -> None:
    """Start a local Ray instance whose workers import from this process's ``sys.path``.

    The raylet, and so every worker it starts, inherits the environment at
    ``ray.init``; PYTHONPATH is set only for that call. (A ``runtime_env`` would
    do the same but starts a separate, slower worker pool.)
    """
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p and os.path.isdir(p))
    try:
        ray.init(num_cpus=workers, include_dashboard=False, logging_level="WARNING")
    finally:
        if old is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = old


def _ray(
    tasks: list[dict[str, Any]], workers: int, address: str | None
) -> Iterator[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise OptionError(RAY_MISSING) from None
    started = False
    if not ray.is_initialized():
        # ray.init installs its own SIGTERM handlers (sys.exit(15) while it connects, a crash
        # report after): give back the caller's afterwards (hri's CLI turns SIGTERM into an
        # orderly stop that shuts Ray down), and turn a SIGTERM during the init into one
        sigterm = signal.getsignal(signal.SIGTERM)
        try:
            if address is not None:
                ray.init(address=address, logging_level="WARNING", log_to_driver=True)
            else:
                _init_local_ray(ray, workers)
        except SystemExit as exc:
            if exc.code != signal.SIGTERM:
                raise
            ray.shutdown()  # whatever the init had started
            raise Terminated(signal.SIGTERM) from None
        finally:
            if callable(sigterm) and threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGTERM, sigterm)
        started = True
    try:
        remote = ray.remote(num_cpus=1, max_retries=1)(execute_run)
        refs = {remote.remote(t): t for t in tasks}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                try:
                    yield ray.get(ref)
                except ray.exceptions.RayError:  # the worker died, or Ray failed it
                    yield failed_outcome(refs[ref], traceback.format_exc())
    finally:
        if started:
            ray.shutdown()
