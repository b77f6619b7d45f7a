"""Rotations of whole records: the post-processing's stacks of rotation vectors and matrices (a run to rest has
27 000 samples per segment), compiled where the extension is built (``hbexu/contact/_gapkernel.c``), else
:mod:`hbexu.rotations` in numpy.

The two agree to rounding (libm's sines and numpy's differ in the last bit: about 1e-15 of an entry), so only
what is computed from a finished run uses this module; the build, the settling and the solve use
:mod:`hbexu.rotations` alone, and a run's trajectory does not depend on whether the extension is built.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hbexu.rotations import matrix_to_rotation_vector, rotation_vector_to_matrix
from hbexu.versions import gap_kernel

_kernel = gap_kernel()


def _stack(values: ArrayLike, shape: tuple[int, ...], name: str) -> NDArray[np.float64]:
    array = np.ascontiguousarray(values, dtype=float)
    if array.shape[array.ndim - len(shape):] != shape:
        raise ValueError(f"{name} must end in shape {shape}, got {array.shape}")
    return array


def matrices(rotation_vectors_rad: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices of rotation vectors (axis times angle, rad): (..., 3) -> (..., 3, 3); as
    :func:`hbexu.rotations.rotation_vector_to_matrix`."""
    v = _stack(rotation_vectors_rad, (3,), "rotation vectors")
    if _kernel is None:
        return rotation_vector_to_matrix(v)
    out = np.empty(v.shape[:-1] + (3, 3))
    _kernel.rotation_matrices(v, out)
    return out


def vectors(rotation_matrices: ArrayLike) -> NDArray[np.float64]:
    """Rotation vectors (|angle| <= pi, rad) of rotation matrices: (..., 3, 3) -> (..., 3); as
    :func:`hbexu.rotations.matrix_to_rotation_vector`."""
    m = _stack(rotation_matrices, (3, 3), "rotation matrices")
    if _kernel is None:
        return matrix_to_rotation_vector(m)
    out = np.empty(m.shape[:-2] + (3,))
    _kernel.rotation_vectors(m, out)
    return out


def products(a: ArrayLike, b: ArrayLike, transpose_a: bool = False) -> NDArray[np.float64]:
    """``a^T b`` (``transpose_a``: ``b`` in the frame of ``a``) or ``a b`` of each pair of 3 x 3 matrices of two
    stacks of one shape (..., 3, 3)."""
    x, y = _stack(a, (3, 3), "a"), _stack(b, (3, 3), "b")
    if x.shape != y.shape:
        raise ValueError(f"the stacks must have one shape, got {x.shape} and {y.shape}")
    if _kernel is None:
        return (np.swapaxes(x, -1, -2) if transpose_a else x) @ y
    out = np.empty(x.shape)
    _kernel.products(x, y, transpose_a, out)
    return out


def rotate(rotation_matrices: ArrayLike, vectors: ArrayLike, transpose: bool = False) -> NDArray[np.float64]:
    """``R v`` (a vector in the frame of ``R`` into the global frame) or ``R^T v`` (``transpose``: a global vector
    into the frame of ``R``) for a stack of matrices (..., 3, 3) and one vector each (..., 3) or one for all (3,)."""
    m = _stack(rotation_matrices, (3, 3), "rotation matrices")
    v = _stack(vectors, (3,), "vectors")
    if v.shape != (3,) and v.shape != m.shape[:-1]:
        raise ValueError(f"vectors must have shape (3,) or {m.shape[:-1]}, got {v.shape}")
    if _kernel is None:
        return np.einsum("...ji,...j->...i" if transpose else "...ij,...j->...i", m, v)
    out = np.empty(m.shape[:-1])
    _kernel.rotate(m, v, transpose, out)
    return out


def halfway(first: ArrayLike, second: ArrayLike) -> NDArray[np.float64]:
    """The rotation halfway between ``first`` and ``second`` (stacks (n, 3, 3)): ``first`` turned by half the
    relative rotation ``first^T second`` about its axis: the mid-frame of a joint)."""
    return products(first, matrices(0.5 * vectors(products(first, second, transpose_a=True))))
