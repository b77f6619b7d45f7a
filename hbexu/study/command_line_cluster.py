"""A Dask cluster started as one is run on a cluster's machines: ``dask scheduler`` and ``dask worker``, each a
process of its own started with Dask's command-line tool, here on 127.0.0.1.

:func:`hbexu.study.executors.dask_executor` then connects to it as to any existing cluster (``scheduler=``). The
tests run studies on it, and ``hbexu bench study --cluster command-line`` measures its throughput.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

from hbexu.errors import HbexuInputError

#: how long the scheduler may take to write its address, s
START_TIMEOUT_S = 60.0
#: how long a process may take to stop after SIGTERM before it is killed, s
STOP_TIMEOUT_S = 30.0


def dask_environment(config: Mapping[str, Any]) -> dict[str, str]:
    """Dask settings (``{"distributed.worker.profile.enabled": False}``) as the environment variables a Dask process
    reads when it starts (``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False``)."""
    return {"DASK_" + key.upper().replace(".", "__").replace("-", "_"): str(value) for key, value in config.items()}


def dask_command() -> str:
    """Dask's command-line tool, next to this Python first."""
    command = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if command is None:
        raise HbexuInputError("Dask's command-line tool 'dask' is not installed: pip install 'dask[distributed]'")
    return command


@contextmanager
def command_line_cluster(workers: int, folder: str | Path, environment: Mapping[str, str] | None = None
                         ) -> Iterator[str]:
    """``dask scheduler`` on a free port of 127.0.0.1 and ``workers`` ``dask worker`` processes (one thread each),
    with ``environment`` (default: this process's), logs and the scheduler file in ``folder``; the workers import
    this hbexu (its folder first on their path). Yields the scheduler's address; at the end stops the processes it
    started, the workers first. An idle timeout ends the scheduler, and a death timeout the workers, should this
    process die without stopping them."""
    from hbexu.config import check_count

    check_count(workers, "workers")
    dask, folder = dask_command(), Path(folder)
    scheduler_file = folder / "scheduler.json"
    package_root = str(Path(__file__).resolve().parents[2])
    environment = dict(os.environ if environment is None else environment)
    environment["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, environment.get("PYTHONPATH", "")) if p)
    commands = [[dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                 "--scheduler-file", str(scheduler_file), "--idle-timeout", "600"]]
    commands += [[dask, "worker", "--scheduler-file", str(scheduler_file), "--nworkers", "1", "--nthreads", "1",
                  "--no-dashboard", "--memory-limit", "0", "--death-timeout", "60", "--name", f"worker-{i}",
                  "--local-directory", str(folder / f"worker-{i}")] for i in range(workers)]
    processes: list[subprocess.Popen] = []
    try:
        for index, command in enumerate(commands):
            log = folder / ("scheduler.log" if index == 0 else f"worker-{index - 1}.log")
            with open(log, "wb") as output:
                processes.append(subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT, env=environment,
                                                  cwd=folder))
            if index == 0:  # the workers read the scheduler's address from its file
                address = _wait_for_address(scheduler_file, processes[0], log)
        yield address
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in reversed(processes):
            try:
                process.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _wait_for_address(scheduler_file: Path, scheduler: subprocess.Popen, log: Path) -> str:
    """The address the scheduler writes to its file, once it has (raises RuntimeError with its log when it does
    not)."""
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            return str(json.loads(scheduler_file.read_text())["address"])
        except (OSError, ValueError, KeyError):  # not yet written, or not completely
            pass
        if scheduler.poll() is not None:
            raise RuntimeError(f"dask scheduler stopped (exit code {scheduler.returncode}): {log.read_text()[-2000:]}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"dask scheduler wrote no address within {START_TIMEOUT_S:g} s")
        time.sleep(0.05)
