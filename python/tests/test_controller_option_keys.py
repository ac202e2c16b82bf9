"""The controllers' settings through Python are the keys of their option tables
(include/sdre/control/controller_option_keys.hpp, include/sdre/linalg/care_option_keys.hpp): a bad
value of a controller dict's key or of a keyword of sdre.care is refused naming the key and the value
the caller gave (main showed std::to_string's six decimals: -1e-20 as "-0.000000"), and every
CareOptions member but the method is a keyword of sdre.care."""
import numpy as np
import pytest

import sdre

A2 = [[0.0, 1.0], [-1.0, 0.0]]
B2 = [[0.0], [1.0]]


def test_a_bad_controller_setting_names_the_key_and_the_value():
    scenario = sdre.paper_scenario()
    with pytest.raises(ValueError, match=r'controller sdre\["residual_tolerance"\] residual_tolerance must be finite '
                                         r'and > 0, got -1e-20'):
        sdre.simulate(scenario, {"name": "sdre", "residual_tolerance": -1e-20})
    with pytest.raises(ValueError, match=r'controller irl_sdre\["window"\] window must be finite and >= sample_time, '
                                         r'got 1e-07'):
        sdre.simulate(scenario, {"name": "irl_sdre", "learner": "paper", "window": 1e-7})
    with pytest.raises(ValueError, match=r'controller irl_sdre\["max_iterations"\] iterations and max_iterations must '
                                         r'be at most 100000, got max_iterations = 200000'):
        sdre.simulate(scenario, {"name": "irl_sdre", "learner": "known_b", "max_iterations": 200000})


def test_a_bad_care_keyword_names_the_keyword_and_the_value():
    with pytest.raises(ValueError, match=r"sdre.care: min_rcond must be in \[0, 1\), got -1e-20"):
        sdre.care(A2, B2, np.eye(2), [[1.0]], min_rcond=-1e-20)
    with pytest.raises(ValueError, match=r"sdre.care: max_newton_iterations must be an integer, got 2.5"):
        sdre.care(A2, B2, np.eye(2), [[1.0]], max_newton_iterations=2.5)


def test_every_care_option_but_the_method_is_a_keyword():
    # imaginary_axis_tolerance and refine_above were refused before the table drove the keywords.
    X, _, _ = sdre.care(A2, B2, np.eye(2), [[1.0]], imaginary_axis_tolerance=1e-9, refine_above=1e-13)
    Y, _, _ = sdre.care(A2, B2, np.eye(2), [[1.0]])
    np.testing.assert_allclose(X, Y, rtol=1e-12)
    with pytest.raises(TypeError, match="unknown option 'method_name'; known: imaginary_axis_tolerance, min_rcond"):
        sdre.care(A2, B2, np.eye(2), [[1.0]], method_name="schur")
