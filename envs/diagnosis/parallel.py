"""Worker processes for the independent fits of one diagnosis.

A diagnosis spends nearly all its time in fits that do not depend on each other: every
candidate alone, the trials of a forward step, the jointly fitted pairs, and the score test's
replays. :class:`FitPool` runs them in worker processes, each holding a copy of the
:class:`.attribution.Attributor` sent once at start-up. Fits are deterministic and results
come back in submission order, so a diagnosis is the same for any number of workers (tested);
only the wall time changes.

Workers are forked where the platform can (they inherit the attributor without pickling, and
a script that calls :func:`.diagnose.diagnose` needs no ``if __name__ == "__main__"`` guard),
as the benchmark's case pool is; elsewhere they are spawned.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

_WORKER: Any = None
"""The worker process's own attributor."""


def _init(attributor: Any) -> None:
    global _WORKER
    _WORKER = attributor


def _fit(job: tuple[list, dict]) -> Any:
    terms, kwargs = job
    return _WORKER.fit(terms, **kwargs)


def _objective(terms: list) -> Any:
    return _WORKER._objective(terms, _WORKER.fit_set, _WORKER._step(terms))


def _context():
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else methods[0])


def default_workers() -> int:
    """Worker processes a diagnosis uses by default: the CPUs this process may run on, at most 4
    (the independent fits of one stage rarely number more than a few dozen)."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


class FitPool:
    """``workers`` processes that fit and replay for ``attributor`` (a copy of it each)."""

    def __init__(self, attributor: Any, workers: int) -> None:
        if workers < 2:
            raise ValueError(f"a FitPool needs at least 2 workers, got {workers}")
        self.workers = workers
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=_context(),
                                         initializer=_init, initargs=(attributor,))

    def fits(self, jobs: list[tuple[list, dict]], done: Callable[[int], None] | None = None) -> Iterator[Any]:
        """:meth:`.attribution.Attributor.fit` of every ``(terms, kwargs)`` job, in order;
        ``done(i)`` is called as job ``i``'s result is taken."""
        futures = [self._pool.submit(_fit, job) for job in jobs]
        for i, f in enumerate(futures):
            result = f.result()
            if done is not None:
                done(i)
            yield result

    def objectives(self, term_lists: list[list]) -> list[Any]:
        """Fit-log residuals (or ``None``) of every explanation, in order."""
        return list(self._pool.map(_objective, term_lists))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> FitPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
