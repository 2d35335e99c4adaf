"""Tasks run inline, in local worker processes or on a Dask cluster: the one
task runner of ``map build`` and ``dpsym track IN [IN ...]``.

    from dpsym import jobs
    outcomes = jobs.run_tasks(describe, specs, jobs=2, name=lambda s: s.path, keep_going=True)
    [o.value() for o in outcomes]          # the results in input order; a failure raises jobs.TaskError

:func:`run_tasks` calls ``fn(task, progress)`` for every task and returns
one :class:`Outcome` per task, in input order, whatever order they finish
in: inline in this process (``jobs`` 1 or a single task; ``progress`` is
passed on to ``fn``), in ``jobs`` local worker processes (a
``ProcessPoolExecutor`` of the *spawn* context: no fork of a process that
may hold OpenCV's threads), or as tasks on the Dask distributed scheduler
at ``scheduler`` (:func:`need_dask`; ``pip install 'dpsym[dask]'``). In
workers ``fn`` gets ``progress`` None; ``fn``, the tasks and the results
must pickle, and ``progress(size(result))`` is called as each task ends.

A task that raises does not lose the others: with ``keep_going`` every task
runs and the failure is its :class:`Outcome`'s ``error``; without it the
first failure cancels the tasks not started and raises :class:`TaskError`,
whose message starts with the task's ``name`` (an input's path). An
exception that does not pickle comes back as a ``RuntimeError`` of its
message. ``KeyboardInterrupt`` (Ctrl-C) and, while local worker processes run, SIGTERM
(raised here as ``KeyboardInterrupt`` when SIGTERM has its default
handler) cancel the pending tasks and end the worker processes before the
exception goes on; a worker whose parent dies (even by SIGKILL) ends itself
within a second.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Callable, Generic, Optional, Sequence, TypeVar

__all__ = ["Outcome", "TaskError", "run_tasks", "need_dask", "DASK_HINT"]

T = TypeVar("T")
R = TypeVar("R")

DASK_HINT = "Dask distributed: pip install 'dpsym[dask]'"


class TaskError(RuntimeError):
    """A task failed: ``name`` (its input), ``index`` (its place in the
    tasks) and ``error`` (what it raised, also the ``__cause__``)."""

    def __init__(self, name: str, index: int, error: BaseException):
        super().__init__(f"{name}: {' '.join((str(error) or type(error).__name__).split())}")
        self.name, self.index, self.error = name, index, error
        self.__cause__ = error

    def __reduce__(self):
        return (type(self), (self.name, self.index, self.error))


@dataclass
class Outcome(Generic[R]):
    """One task's end: its ``result``, or the ``error`` it raised."""
    name: str
    index: int
    result: Optional[R] = None
    error: Optional[BaseException] = None

    @property
    def ok(self) -> bool:
        return self.error is None

    def value(self) -> R:
        """The result; a failure raises :class:`TaskError`."""
        if self.error is not None:
            raise TaskError(self.name, self.index, self.error)
        return self.result  # type: ignore[return-value]


def need_dask() -> None:
    """``ImportError`` (its message says how to install it) unless Dask distributed imports."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise ImportError(DASK_HINT) from None


def _picklable(e: BaseException) -> BaseException:
    try:
        pickle.loads(pickle.dumps(e))
        return e
    except Exception:
        return RuntimeError(str(e) or type(e).__name__)


def _call(fn: Callable, task: Any) -> tuple:
    """A task in a worker: ("ok", result) or ("error", the exception, picklable)."""
    try:
        return "ok", fn(task, None)
    except Exception as e:
        return "error", _picklable(e)


def _result(future) -> tuple:
    """A finished future's ("ok", result) or ("error", exception), a lost worker's too."""
    try:
        return future.result()
    except Exception as e:  # the worker died (BrokenProcessPool) or the cluster lost the task
        return "error", e


def _watch_parent(parent: int) -> None:
    """A worker's initializer (in the worker process run_tasks spawned, never
    in the caller's): the worker is killed as its parent would have when
    the parent is gone."""
    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGKILL)
    threading.Thread(target=watch, daemon=True, name="dpsym-watch-parent").start()


class _SigtermRaises:
    """While workers run: SIGTERM raises KeyboardInterrupt in the main thread
    (when SIGTERM has its default handler), so the workers are ended."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
            def raise_interrupt(signum, frame):
                raise KeyboardInterrupt("terminated (SIGTERM)")
            self.old = signal.signal(signal.SIGTERM, raise_interrupt)
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGTERM, self.old)
        return False


def _end_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the worker processes now."""
    processes = list(getattr(pool, "_processes", {}).values())  # before shutdown forgets them
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(5)


def run_tasks(fn: Callable[[T, Optional[Callable[[int], None]]], R], tasks: Sequence[T], *, jobs: int = 1,
              scheduler: Optional[str] = None, progress: Optional[Callable[[int], None]] = None,
              size: Optional[Callable[[R], int]] = None, name: Callable[[T], str] = str,
              keep_going: bool = False) -> list[Outcome[R]]:
    """``fn(task, progress)`` of every task, one :class:`Outcome` each in
    input order (see the module's contract)."""
    tasks = list(tasks)
    out: list[Outcome[R]] = [Outcome(name(t), k) for k, t in enumerate(tasks)]

    def finish(k: int, status: str, value: Any) -> None:
        if status == "ok":
            out[k].result = value
            if progress is not None and size is not None:
                progress(size(value))
        else:
            out[k].error = value
            if not keep_going:
                raise TaskError(out[k].name, k, value)

    if scheduler is not None:
        need_dask()
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
        with Client(scheduler) as client:
            futures = client.map(_call, [fn] * len(tasks), tasks, pure=False)
            index = {f.key: k for k, f in enumerate(futures)}
            try:
                for fut in dask_completed(futures):
                    finish(index[fut.key], *_result(fut))
            except BaseException:
                client.cancel(futures)
                raise
        return out
    if jobs <= 1 or len(tasks) <= 1:
        for k, t in enumerate(tasks):
            try:
                r = fn(t, progress)
            except Exception as e:
                finish(k, "error", e)
            else:
                out[k].result = r
        return out
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=ctx, initializer=_watch_parent,
                               initargs=(os.getpid(),))
    try:
        with _SigtermRaises():
            futs = {pool.submit(_call, fn, t): k for k, t in enumerate(tasks)}
            for f in as_completed(futs):
                finish(futs[f], *_result(f))
    except BaseException:
        _end_pool(pool)
        raise
    pool.shutdown(wait=True)
    return out
