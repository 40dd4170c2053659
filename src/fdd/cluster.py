"""A dask.distributed client for fdd's batch work: a running scheduler (``--scheduler
tcp://HOST:PORT``, workers started with ``dask worker``) or a LocalCluster of processes.

Work goes out as plain data and comes back as data (run files as Parquet bytes, feature
columns as arrays): only this process touches the output folder, so workers need no shared
file system, and a result is the same whichever worker computed it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from itertools import islice

from fdd.errors import ConfigError

CONNECT_TIMEOUT = "20s"  # how long to look for a scheduler before saying it is unreachable


@contextmanager
def client(scheduler: str | None, workers: int) -> Iterator:
    """A connected client; closed (with its LocalCluster) on exit."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("dask is not installed: pip install 'fdd[dask]'") from None
    cluster = None
    if scheduler:
        try:
            c = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"--scheduler: cannot reach {scheduler} ({exc})") from None
    else:
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        c = Client(cluster)
    try:
        yield c
    finally:
        c.close()
        if cluster is not None:
            cluster.close()


def map_unordered(fn: Callable, items: Iterable, scheduler: str | None, workers: int) -> Iterator:
    """``fn(item)`` for every item on the cluster, yielded as each finishes. At most two
    tasks per worker thread are out at a time, so items (a run file's bytes, say) are read
    as the cluster takes them, not all at once."""
    from dask.distributed import as_completed

    with client(scheduler, workers) as c:
        todo = iter(items)
        limit = 2 * max(1, sum(c.nthreads().values()))
        running = as_completed([c.submit(fn, item, pure=False) for item in islice(todo, limit)])
        for future in running:
            for item in islice(todo, 1):
                running.add(c.submit(fn, item, pure=False))
            yield future.result()
