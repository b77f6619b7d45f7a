"""The ADAMS ``STEP`` function, written once for numbers, numpy arrays and Exudyn symbolic values."""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np


class Ops(NamedTuple):
    """The elementwise minimum and maximum of a number type, and its choice ``choose(condition, if_true,
    if_false)`` between two branches given as functions of no argument (a plain number evaluates only the one
    chosen; arrays and symbolic expressions hold both)."""

    minimum: Callable[[Any, Any], Any]
    maximum: Callable[[Any, Any], Any]
    choose: Callable[[Any, Callable[[], Any], Callable[[], Any]], Any]


NUMPY_OPS = Ops(np.minimum, np.maximum, lambda condition, if_true, if_false: np.where(condition, if_true(), if_false()))
PYTHON_OPS = Ops(min, max, lambda condition, if_true, if_false: if_true() if condition else if_false())


def symbolic_ops() -> Ops:
    """Min, max and IfThenElse of Exudyn's symbolic reals (imported only when a symbolic function is recorded);
    a compiled IfThenElse evaluates only the branch chosen."""
    import exudyn

    return Ops(exudyn.symbolic.min, exudyn.symbolic.max,
               lambda condition, if_true, if_false: exudyn.symbolic.IfThenElse(condition, if_true(), if_false()))


def adams_step(x: Any, x0: float, h0: float, x1: float, h1: float, ops: Ops = NUMPY_OPS) -> Any:
    """ADAMS ``STEP(x, x0, h0, x1, h1)``: ``h0`` for ``x <= x0``, ``h1`` for ``x >= x1``, and between them
    the cubic ``h0 + (h1 - h0) d^2 (3 - 2 d)`` with ``d = (x - x0)/(x1 - x0)``, which has zero slope at
    both ends. Requires ``x1 > x0``.
    """
    if not x1 > x0:
        raise ValueError(f"STEP needs x1 > x0, got x0={x0}, x1={x1}")
    d = ops.minimum(ops.maximum((x - x0) / (x1 - x0), 0.0), 1.0)
    return h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d)


def smooth_ramp(d: Any) -> Any:
    """STEP's cubic from 0 to 1 over ``d`` in [0, 1], ``d^2 (3 - 2 d)``: :func:`adams_step` from 0 to 1 (or, as
    ``1 - smooth_ramp(d)``, from 1 to 0) to the last bit (times 1 and plus 0 change no number)."""
    return d * d * (3.0 - 2.0 * d)
