"""The post-processing's rotation stacks (hbexu.rotation_stacks): the compiled path against hbexu.rotations'
numpy at every angle, the numpy fallback equal to it, the mid-frame, and the refusals."""

from __future__ import annotations

import numpy as np
import pytest

import hbexu.rotation_stacks as stacks
from hbexu.rotations import matrix_to_rotation_vector, rot_x, rotation_vector_to_matrix
from hbexu.versions import gap_kernel

compiled = pytest.mark.skipif(gap_kernel() is None, reason="the extension was not built (no C compiler)")
# the entries of a rotation matrix are at most 1: libm's sines and numpy's differ in the last bit, and so may
# the products built from them (measured: 1.7e-15)
ROUNDING = 4e-15


def _rotation_vectors(count: int = 20_000) -> np.ndarray:
    rng = np.random.default_rng(7)
    axes = rng.normal(size=(count, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([np.zeros(10), [1e-300, 1e-12, 1e-9, 1e-8, 1e-4],
                             rng.uniform(0, np.pi, count - 25), np.pi - np.logspace(-12, -1, 6), [np.pi, 3.5, 7.0, 40.0]])
    vectors = axes * angles[:, None]
    vectors[-8:-5] = np.pi * np.eye(3)  # half turns about each axis: Shepperd's method picks another component
    return vectors


@compiled
def test_compiled_matrices_and_vectors_agree_with_numpy_to_rounding():
    v = _rotation_vectors()
    matrices = stacks.matrices(v)
    np.testing.assert_allclose(matrices, rotation_vector_to_matrix(v), rtol=0, atol=ROUNDING)
    assert np.mean(matrices == rotation_vector_to_matrix(v)) > 0.5  # the same formulas, mostly the same bits
    back = stacks.vectors(matrices)
    np.testing.assert_allclose(back, matrix_to_rotation_vector(matrices), rtol=0, atol=ROUNDING * np.pi)
    # within a half turn the vectors come back (a half turn may come back as its opposite, the same rotation)
    inside = np.linalg.norm(v, axis=1) < np.pi - 1e-6
    np.testing.assert_allclose(back[inside], v[inside], rtol=0, atol=1e-9)
    np.testing.assert_allclose(stacks.matrices(back), matrices, rtol=0, atol=1e-12)


@compiled
def test_compiled_products_agree_with_numpy_to_rounding():
    a, b = stacks.matrices(_rotation_vectors()), stacks.matrices(_rotation_vectors()[::-1].copy())
    np.testing.assert_allclose(stacks.products(a, b, transpose_a=True), a.transpose(0, 2, 1) @ b, rtol=0,
                               atol=ROUNDING)
    np.testing.assert_allclose(stacks.products(a, b), a @ b, rtol=0, atol=ROUNDING)
    general = np.random.default_rng(3).normal(size=(50, 3, 3))  # not only rotations
    np.testing.assert_allclose(stacks.products(general, general[::-1]), general @ general[::-1], rtol=1e-14)


def test_the_numpy_fallback_is_hbexu_rotations(monkeypatch):
    monkeypatch.setattr(stacks, "_kernel", None)
    v = _rotation_vectors(500)
    np.testing.assert_array_equal(stacks.matrices(v), rotation_vector_to_matrix(v))
    m = stacks.matrices(v)
    np.testing.assert_array_equal(stacks.vectors(m), matrix_to_rotation_vector(m))
    np.testing.assert_array_equal(stacks.products(m, m[::-1], transpose_a=True), m.transpose(0, 2, 1) @ m[::-1])


@pytest.mark.parametrize("path", ["compiled", "numpy"])
def test_the_stacks_keep_their_shapes_and_the_mid_frame_is_halfway(path, monkeypatch):
    if path == "numpy":
        monkeypatch.setattr(stacks, "_kernel", None)
    elif gap_kernel() is None:
        pytest.skip("the extension was not built")
    assert stacks.matrices(np.zeros(3)).shape == (3, 3)
    assert stacks.matrices(np.zeros((4, 5, 3))).shape == (4, 5, 3, 3)
    assert stacks.vectors(np.eye(3)).shape == (3,)
    np.testing.assert_allclose(stacks.matrices([0.3, 0.0, 0.0]), rot_x(0.3), atol=1e-16)
    first = stacks.matrices(_rotation_vectors(300))
    relative = _rotation_vectors(300)[::-1]
    relative = 0.8 * np.where(np.linalg.norm(relative, axis=1, keepdims=True) <= np.pi, relative, 0.1)  # halving unique
    second = stacks.products(first, stacks.matrices(relative))
    mid = stacks.halfway(first, second)
    np.testing.assert_allclose(stacks.vectors(stacks.products(first, mid, transpose_a=True)), 0.5 * relative,
                               atol=1e-12)
    np.testing.assert_allclose(stacks.vectors(stacks.products(mid, second, transpose_a=True)), 0.5 * relative,
                               atol=1e-12)


def test_wrong_shapes_are_refused_with_what_was_given():
    with pytest.raises(ValueError, match=r"rotation vectors must end in shape \(3,\), got \(4, 2\)"):
        stacks.matrices(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"rotation matrices must end in shape \(3, 3\), got \(2, 3\)"):
        stacks.vectors(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"one shape, got \(2, 3, 3\) and \(3, 3, 3\)"):
        stacks.products(np.zeros((2, 3, 3)), np.zeros((3, 3, 3)))


@compiled
def test_the_kernel_refuses_buffers_it_cannot_use():
    kernel = gap_kernel()
    with pytest.raises(ValueError, match="rotation_matrices: out has room for 1 items, the input has 2"):
        kernel.rotation_matrices(np.zeros((2, 3)), np.zeros((1, 3, 3)))
    with pytest.raises(ValueError, match="rotation_vectors: the input has 10 numbers, not a multiple of 9"):
        kernel.rotation_vectors(np.zeros(10), np.zeros(3))
    with pytest.raises(TypeError, match="rotation_matrices: the input must be a float64 array"):
        kernel.rotation_matrices(np.zeros((2, 3), dtype=np.float32), np.zeros((2, 3, 3)))
    with pytest.raises(TypeError, match="rotation_vectors: out must be a C-contiguous writable array"):
        kernel.rotation_vectors(np.zeros((2, 3, 3)), np.zeros((3, 2)).T)
    a = np.zeros((2, 3, 3))
    with pytest.raises(ValueError, match="products: out must not be one of the factors"):
        kernel.products(a, a.copy(), False, a)
    with pytest.raises(ValueError, match="products: b has 9 numbers, a 18"):
        kernel.products(a, np.zeros((1, 3, 3)), True, np.zeros((2, 3, 3)))
