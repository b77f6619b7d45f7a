"""Executors that run study cases: a Dask cluster, local or existing, behind ``concurrent.futures.Executor``.

:func:`hbexu.study.runner.run_study` takes any ``concurrent.futures.Executor``; this module provides the
Dask one. Others work unchanged, for example MPI::

    from mpi4py.futures import MPIPoolExecutor
    with MPIPoolExecutor() as executor:
        run_study(study, "out", executor=executor)
"""

from __future__ import annotations

import os
from concurrent.futures import Executor
from contextlib import contextmanager
from typing import Iterator

from hbexu.config import check_count
from hbexu.errors import HbexuInputError


#: resident memory a worker process grows to while running cases (measured 170-250 MB), bytes
WORKER_MEMORY_BYTES = 400 * 2**20
#: local worker processes per core at most (the cases are CPU-bound; more only share the cores)
WORKERS_PER_CORE = 4
#: how long connecting to a scheduler, and waiting for its workers, may take, s
CONNECT_TIMEOUT_S = 10.0
WORKERS_TIMEOUT_S = 120.0
#: Dask settings of a local cluster's workers. A case holds the GIL for a millisecond at a time (each Exudyn step
#: chunk): Dask's statistical profiler (every 10 ms) and its memory (100 ms) and system (500 ms) monitors each
#: wake a thread that must take the GIL from the case, which cost the validation case 4-15 % of its time in a
#: worker on a quiet machine, more on a busy one (README, Performance). The profiler feeds only the dashboard's
#: profile page; the monitors keep running, less often. So does the event-loop watch of every Dask server (the
#: scheduler and the nannies in the study's process, each worker): it measures its loop's delay every 20 ms by
#: default, 0.4-0.8 s of the study's process's CPU time in a study of 30 cases with 2 workers, 0.3 s at 1 s.
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                       "distributed.worker.memory.monitor-interval": "1s",
                       "distributed.admin.system-monitor.interval": "5s",
                       "distributed.admin.tick.interval": "1s"}


def default_workers() -> int:
    """Worker processes of a local cluster: the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def available_memory_bytes() -> int | None:
    """Memory available to new processes on this machine, bytes (None when it cannot be told)."""
    try:
        import psutil

        return int(psutil.virtual_memory().available)
    except ImportError:
        try:
            return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            return None


def max_local_workers() -> int:
    """The most worker processes a local cluster may start here: :data:`WORKERS_PER_CORE` per core, and no
    more than the available memory holds at :data:`WORKER_MEMORY_BYTES` each (at least 1)."""
    limit = WORKERS_PER_CORE * default_workers()
    memory = available_memory_bytes()
    if memory is not None:
        limit = min(limit, memory // WORKER_MEMORY_BYTES)
    return max(1, int(limit))


def check_scheduler_reachable(scheduler: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """Raise :class:`HbexuInputError` at once when nothing listens at a ``tcp://host:port`` scheduler address
    (other protocols are left to Dask)."""
    import socket
    from urllib.parse import urlsplit

    address = scheduler if "://" in scheduler else f"tcp://{scheduler}"
    parts = urlsplit(address)
    if parts.scheme != "tcp":
        return
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        raise HbexuInputError(f"--scheduler {scheduler!r} is not an address like tcp://host:8786")
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as error:
        raise HbexuInputError(f"cannot reach the Dask scheduler at {scheduler}: {error.strerror or error}") from None


def check_workers(workers: int | None, scheduler: str | None, max_workers: int | None = None,
                  raise_with: str | None = "--max-workers {}") -> int | None:
    """Validate a worker count: an integer >= 1 and, for a local cluster, at most ``max_workers`` (default
    :func:`max_local_workers`). ``raise_with`` says in the message how the caller raises the limit, ``{}`` standing
    for the count (the command line's ``--max-workers {}``, the API's ``max_workers={}``), None where it cannot
    be raised."""
    if workers is not None:
        check_count(workers, "workers")
    if workers is not None and scheduler is None:
        limit = max_local_workers() if max_workers is None else max_workers
        if workers > limit:
            memory = available_memory_bytes()
            held = f", {memory / 2**30:.1f} GB available at {WORKER_MEMORY_BYTES / 2**30:.1f} GB each" if memory else ""
            how = f"; raise it with {raise_with.format(workers)}" if raise_with else ""
            raise HbexuInputError(f"--workers {workers} is more than the limit of {limit} local worker processes "
                                  f"({default_workers()} cores{held}){how}")
    return workers


def stop_heartbeat(dask_worker) -> None:
    """Stop a worker's heartbeat to the scheduler before its cluster closes.

    A worker closing its connections while a heartbeat is on its way logs "Failed to communicate with
    scheduler during heartbeat" with a traceback (dask/distributed#7105); on this machine about one local
    study in twelve ended with one on standard error, after every result had been written.
    """
    callback = dask_worker.periodic_callbacks.get("heartbeat")
    if callback is not None:
        callback.stop()


@contextmanager
def dask_executor(scheduler: str | None = None, workers: int | None = None,
                  max_workers: int | None = None) -> Iterator[Executor]:
    """A ``concurrent.futures.Executor`` on a Dask cluster; the cluster and client close on exit.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``), started with the usual Dask tools
        (``dask scheduler`` / ``dask worker``, dask-jobqueue on SLURM, ...); its workers need hbexu installed.
        Without it, a local cluster of worker processes (one thread each) is started.
    workers : int, optional
        Worker processes of the local cluster (default: :func:`default_workers`; at most ``max_workers``,
        default :func:`max_local_workers`); with ``scheduler``, wait (at most :data:`WORKERS_TIMEOUT_S`)
        until that many workers have connected.
    max_workers : int, optional
        Raise (or lower) the limit on local workers.

    An unreachable ``tcp://`` scheduler is an :class:`HbexuInputError` at once, not after Dask's timeout.

    Yields
    ------
    concurrent.futures.Executor
        ``distributed.Client.get_executor(pure=False)``; every worker has imported the simulation stack.
    """
    check_workers(workers, scheduler, max_workers, raise_with="max_workers={}")
    if scheduler is not None:
        check_scheduler_reachable(scheduler)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise HbexuInputError("running a study on Dask needs the package 'distributed': "
                              "pip install 'dask[distributed]'") from None

    from hbexu.study.cases import warm_up

    if scheduler is not None:
        cluster = None
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as error:
            raise HbexuInputError(f"cannot connect to the Dask scheduler at {scheduler}: {error}") from None
        if workers is not None:
            try:
                client.wait_for_workers(workers, timeout=WORKERS_TIMEOUT_S)
            except TimeoutError:
                have = len(client.scheduler_info().get("workers", {}))
                client.close()
                raise HbexuInputError(f"only {have} of the {workers} workers asked for (--workers) connected to "
                                      f"{scheduler} within {WORKERS_TIMEOUT_S:g} s") from None
    else:
        import dask

        # ":0": the scheduler's HTTP server on a free port, so that several local studies run side by side; the
        # workers take the configuration in effect when they start
        with dask.config.set(LOCAL_WORKER_CONFIG):
            cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
        client = Client(cluster)
    try:
        client.run(warm_up)  # imports once per worker, in parallel, before the first case
        executor = client.get_executor(pure=False)
        yield executor
    finally:
        if cluster is not None:
            client.run(stop_heartbeat, on_error="ignore")
        client.close()
        if cluster is not None:
            cluster.close()
