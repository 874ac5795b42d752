"""Tests of nfdi.sim.reference."""

from __future__ import annotations

import numpy as np
import pytest

from nfdi.errors import ConfigError, SerializationError, ShapeError
from nfdi.sim.reference import (
    CallableReference,
    PaperReference,
    SinusoidReference,
    reference_from_dict,
)

pytestmark = pytest.mark.roundoff  # references to 1e-13–1e-15 of closed forms (np.sin/cos)


def test_paper_reference_matches_the_papers_formulas():
    """PaperReference: q1d = 0.5(sin t + sin 2t), q2d = 0.5(cos 3t + cos 4t), and derivatives."""
    ref = PaperReference()
    for t in (0.0, 0.37, 2.0, 19.9, 60.0):
        q, qd, qdd = ref(t)
        np.testing.assert_allclose(q, [0.5 * (np.sin(t) + np.sin(2 * t)),
                                       0.5 * (np.cos(3 * t) + np.cos(4 * t))], atol=1e-14)
        np.testing.assert_allclose(qd, [0.5 * (np.cos(t) + 2 * np.cos(2 * t)),
                                        -0.5 * (3 * np.sin(3 * t) + 4 * np.sin(4 * t))],
                                   atol=1e-13)
        np.testing.assert_allclose(qdd, [-0.5 * (np.sin(t) + 4 * np.sin(2 * t)),
                                         -0.5 * (9 * np.cos(3 * t) + 16 * np.cos(4 * t))],
                                   atol=1e-13)


def test_sinusoid_derivatives_match_finite_differences():
    """q̇_d and q̈_d of a general sinusoid reference equal central differences of q_d, q̇_d."""
    ref = SinusoidReference([[0.3, 0.1], [0.2, 0.0], [1.0, 0.5]],
                            [[1.5, 4.0], [0.7, 1.0], [2.0, 3.0]],
                            phases=[[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]], offsets=[0.1, -0.2, 0.3])
    eps = 1e-6
    for t in (0.0, 1.3, 7.7):
        q_p, qd_p, _ = ref(t + eps)
        q_m, qd_m, _ = ref(t - eps)
        _, qd, qdd = ref(t)
        np.testing.assert_allclose(qd, (q_p - q_m) / (2 * eps), atol=1e-8)
        np.testing.assert_allclose(qdd, (qd_p - qd_m) / (2 * eps), atol=1e-7)


def test_sample_equals_pointwise_evaluation():
    """The vectorised sample() gives the same arrays as calling the reference at each time."""
    ref = PaperReference()
    times = np.linspace(0.0, 5.0, 11)
    q, qd, qdd = ref.sample(times)
    for i, t in enumerate(times):
        for a, b in zip((q[i], qd[i], qdd[i]), ref(t), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-15)


def test_callable_reference_without_acceleration():
    """A callable returning (q_d, q̇_d) gives q̈_d = None and learns n from its first call."""
    ref = CallableReference(lambda t: (np.array([t, 2 * t]), np.array([1.0, 2.0])))
    q, _qd, qdd = ref(0.5)
    assert ref.n == 2 and qdd is None and not ref.has_acceleration
    np.testing.assert_array_equal(q, [0.5, 1.0])
    _, _, qdd_all = ref.sample(np.array([0.0, 1.0]))
    assert qdd_all is None


def test_callable_reference_checks_shapes_and_callability():
    """Wrong output shapes raise ShapeError; a non-callable raises ConfigError."""
    ref = CallableReference(lambda t: (np.zeros(3), np.zeros(2)), n=3)
    with pytest.raises(ShapeError, match="qd_d"):
        ref(0.0)
    with pytest.raises(ConfigError, match="callable"):
        CallableReference(42)
    with pytest.raises(ConfigError, match="must return"):
        CallableReference(lambda t: np.zeros(2))(0.0)


def test_sinusoid_shape_mismatch_raises():
    """Frequencies of another shape than amplitudes raise ShapeError naming the field."""
    with pytest.raises(ShapeError, match="frequencies"):
        SinusoidReference([[1.0, 2.0]], [[1.0]])


def test_reference_dict_round_trip_and_callable_refusal():
    """to_dict/reference_from_dict rebuild sinusoid and paper references; callables refuse."""
    ref = SinusoidReference([0.2, 0.4], [1.0, 2.0], offsets=[0.0, 1.0])
    again = reference_from_dict(ref.to_dict())
    for a, b in zip(ref(1.234), again(1.234), strict=True):
        np.testing.assert_array_equal(a, b)
    assert isinstance(reference_from_dict(PaperReference().to_dict()), PaperReference)
    with pytest.raises(SerializationError, match="callable"):
        reference_from_dict(CallableReference(np.sin, n=1, name="sine").to_dict())
    with pytest.raises(SerializationError, match="kinds are"):
        reference_from_dict({"kind": "spline"})
