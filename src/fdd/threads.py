"""Worker processes, one per core, and one BLAS and OpenMP thread in each.

fdd runs its parallel work (simulation, features, training) as processes, one per core; a
BLAS that also starts a thread per core inside each of them puts two threads on every core,
and on small matrices that is ruinous: on 2 cores an MLP fit took 2.7 s alone and 29.7 s
beside a second such process (issue 16's note has the commands).
"""

from __future__ import annotations

import os

from fdd.errors import ConfigError

WORKERS = "FDD_WORKERS"

VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def one_thread_per_child() -> None:
    """Processes started from now on load their BLAS and OpenMP with one thread each, unless
    the user set a count."""
    for name in VARIABLES:
        os.environ.setdefault(name, "1")


def default_workers() -> int:
    """Worker processes when ``--workers`` is not given: ``FDD_WORKERS``, else the cores this
    process may run on (its CPU affinity where the OS has one, so a container's or
    ``taskset``'s limit holds; macOS has none: all its cores)."""
    value = os.environ.get(WORKERS)
    if value is None:
        if hasattr(os, "sched_getaffinity"):
            return len(os.sched_getaffinity(0))
        return os.cpu_count() or 1
    try:
        workers = int(value)
    except ValueError:
        workers = 0
    if workers < 1:
        raise ConfigError(f"{WORKERS}={value!r}: give a whole number of workers, 1 or more")
    return workers
