"""The model language and actuator limits through Python (issue 13)."""
import math

import numpy as np
import pytest

import sdre


def test_expressions_and_time_in_the_plant():
    m = sdre.expression_model(
        ["x", "v"], ["u"],
        A=[[0, 1], ["-(alpha + beta*x^2)", -0.3]], B=[[0], [1]], Q=[[1, 0], [0, 1]], R=[[1]],
        constants={"alpha": -1.0, "beta": 1.0},
        expressions={"k": "alpha + beta*x^2", "d": "0.5*cos(1.2*t)"},
        f=["v", "-0.3*v - k*x + d"],
        u_min=[-2.0], u_max=[math.inf], state_labels=["x [m]", "v [m/s]"])
    A, B, Q, R = m.evaluate([0.5, 0.0])
    assert A[1, 0] == pytest.approx(-(-1.0 + 0.25))
    assert m.u_min.tolist() == [-2.0]
    assert math.isinf(m.u_max[0])
    assert m.state_labels == ["x [m]", "v [m/s]"]
    assert m.input_labels == ["u"]


def test_time_in_the_sdc_model_needs_time_varying():
    args = dict(states=["x"], inputs=["u"], A=[["-1 - t"]], B=[[1]], Q=[[1]], R=[[1]])
    with pytest.raises(ValueError, match="time_varying"):
        sdre.expression_model(**args)
    m = sdre.expression_model(**args, time_varying=True)
    assert m.evaluate([1.0], t=2.0)[0][0, 0] == -3.0


def test_bad_limits_are_refused():
    with pytest.raises(ValueError, match="u_min"):
        sdre.Model(1, 1, A=[[1.0]], B=[[1.0]], Q=[[1.0]], R=[[1.0]], u_min=[1.0], u_max=[0.5])
    with pytest.raises(ValueError, match="state_labels"):
        sdre.Model(2, 1, A=np.eye(2), B=[[0.0], [1.0]], Q=np.eye(2), R=[[1.0]], state_labels=["a"])
