"""A benchmark's part in a new Python process: a study's worker count (a process that has imported nothing yet),
or the impact on the other Exudyn module (a process loads only one)."""

from __future__ import annotations

import signal
import subprocess
from typing import Mapping, Sequence

#: how long an interrupted child may take to stop (a study's child stops the cluster it started), s
CHILD_STOP_TIMEOUT_S = 60.0


def run_child(command: Sequence[str], what: str, environment: Mapping[str, str] | None = None) -> str:
    """The standard output of ``command`` run to its end; ``what`` names it in the error of a child that fails
    (its exit code and the last line of its standard error).

    Interrupted, this process interrupts the child in turn and waits up to :data:`CHILD_STOP_TIMEOUT_S` for it
    (``subprocess.run`` would kill it at once, leaving whatever it started running)."""
    with subprocess.Popen(list(command), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          env=None if environment is None else dict(environment)) as child:
        try:
            out, err = child.communicate()
        except BaseException:
            child.send_signal(signal.SIGINT)
            try:
                child.wait(timeout=CHILD_STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                child.kill()
            raise
    if child.returncode != 0:
        last = (err.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"{what} failed (exit code {child.returncode}): {last}")
    return out
