"""Item 1's inputs: other dtypes and non-contiguous arrays copied (same values as the
contiguous float64 call), NaN passed through as the kernels pass it, and every bad input a
ValueError or TypeError with a message, never a crash."""

import numpy as np
import pytest
import skyarm

m = skyarm.Model("tilthex_arm4")


def test_copies_give_the_same_values():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(16, m.nq))
    expected = m.mass_matrix(q)
    fortran = np.asfortranarray(q)
    strided = np.zeros((16, 2 * m.nq))
    strided[:, ::2] = q
    assert np.array_equal(m.mass_matrix(fortran), expected)
    assert np.array_equal(m.mass_matrix(strided[:, ::2]), expected)
    assert np.array_equal(m.mass_matrix(q.tolist()), expected)
    assert np.array_equal(m.mass_matrix(q[3]), expected[3])
    ints = np.arange(m.nq) % 3
    assert np.array_equal(m.mass_matrix(ints), m.mass_matrix(ints.astype(float)))
    assert m.mass_matrix(q.astype(np.float32), dtype=np.float64).dtype == np.float64
    assert m.mass_matrix(q, dtype="float32").dtype == np.float32


def test_nan_passes_through():
    q = np.zeros(m.nq)
    q[7] = np.nan
    M = m.mass_matrix(q)
    assert np.isnan(M).any() and M.shape == (m.nq, m.nq)


@pytest.mark.parametrize(
    "bad,error,text",
    [
        (np.zeros(3), ValueError, "shape"),
        (np.zeros((2, 3, m.nq)), ValueError, "shape"),
        (np.zeros((4, m.nq + 1)), ValueError, "shape"),
        ("abc", ValueError, "not an array of numbers"),
        ([[1.0, 2.0], [3.0]], ValueError, "not an array of numbers"),
        (None, TypeError, "not None"),
        ({"q": 1}, TypeError, "not an array of numbers"),
        (np.zeros(m.nq, dtype=complex), TypeError, "real numbers"),
        (np.array(["a"] * m.nq), TypeError, "real numbers"),
    ],
)
def test_bad_inputs_raise(bad, error, text):
    with pytest.raises(error, match=text):
        m.mass_matrix(bad)


def test_mismatched_inputs_raise():
    with pytest.raises(ValueError, match="does not match"):
        m.coriolis(np.zeros((4, m.nq)), np.zeros((5, m.nq)))
    with pytest.raises(ValueError, match="does not match"):
        m.coriolis(np.zeros(m.nq), np.zeros((1, m.nq)))
    with pytest.raises(ValueError, match="dtype"):
        m.gravity(np.zeros(m.nq), dtype=np.int32)
    with pytest.raises(KeyError, match="compiled models are"):
        skyarm.Model("no_such_model")
    with pytest.raises(TypeError):
        m.mass_matrix()


def test_empty_batch():
    assert m.mass_matrix(np.zeros((0, m.nq))).shape == (0, m.nq, m.nq)
