"""sdre.care, sdre.lqr, sdre.place: closed forms, residuals, the C++ tool's results, bad input."""
import json
import math

import numpy as np
import pytest

import sdre

A2 = np.array([[0.0, 1.0], [0.0, 0.0]])
B2 = np.array([[0.0], [1.0]])


def residual(A, B, Q, R, P):
    """||A'P + PA - PBR^-1B'P + Q||_F / (||A'P|| + ||PA|| + ||PGP|| + ||Q||), computed here."""
    G = B @ np.linalg.solve(R, B.T)
    terms = [A.T @ P, P @ A, P @ G @ P, Q]
    return np.linalg.norm(terms[0] + terms[1] - terms[2] + terms[3]) / sum(np.linalg.norm(t) for t in terms)


def test_double_integrator_matches_the_closed_form():
    # A'P + PA - PBB'P + I = 0 for the double integrator: P = [[sqrt 3, 1], [1, sqrt 3]].
    r = sdre.care(A2, B2, np.eye(2), np.eye(1))
    assert r.status == sdre.CareStatus.SOLVED and str(r.status) == "solved" and r.ok
    s3 = math.sqrt(3.0)
    np.testing.assert_allclose(r.P, [[s3, 1.0], [1.0, s3]], rtol=1e-14)
    np.testing.assert_allclose(r.K, [[1.0, s3]], rtol=1e-14)
    # eig(A - BK): s^2 + sqrt(3) s + 1 = 0
    np.testing.assert_allclose(r.eigenvalues, np.roots([1.0, s3, 1.0])[np.argsort(np.roots([1.0, s3, 1.0]).imag)],
                               rtol=1e-13)
    assert r.residual < 1e-15 and residual(A2, B2, np.eye(2), np.eye(1), r.P) < 1e-15


def test_unpacks_as_python_control():
    Q, R = np.diag([1.0, 2.0]), np.array([[0.5]])
    r = sdre.care(A2, B2, Q, R)
    X, L, G = r
    np.testing.assert_array_equal(X, r.P)
    np.testing.assert_array_equal(L, r.eigenvalues)
    np.testing.assert_array_equal(G, r.K)
    K, S, E = sdre.lqr(A2, B2, Q, R)
    np.testing.assert_array_equal(K, r.K)
    np.testing.assert_array_equal(S, r.P)
    np.testing.assert_array_equal(E, r.eigenvalues)
    assert isinstance(sdre.lqr(A2, B2, Q, R), sdre.CareResult)


@pytest.mark.parametrize("method", ["auto", "schur", "pencil", "newton", "closed_form"])
def test_every_method_gives_the_same_solution(method):
    r = sdre.care(A2, B2, np.eye(2), [[1.0]], method=method)
    assert r.ok, r.message
    assert residual(A2, B2, np.eye(2), np.eye(1), r.P) < 1e-13


def test_external_cases_equal_the_tool(source_dir, cli):
    # Other projects' CARE cases (SciPy's CAREX set and others, tests/data/external_care): the
    # module and `sdre care` are the same C++ code, so P, K and the status agree to the last bit
    # (the tool prints 17 significant digits).
    files = sorted((source_dir / "tests/data/external_care/scipy").glob("*.json"))
    assert len(files) >= 10
    compared = refused = 0
    for f in files:
        problem = json.loads(f.read_text())
        if len(problem["A"]) > 12 or set(problem) != {"A", "B", "Q", "R"}:  # *.full.json: E and S too
            continue
        p = cli("care", f, check=False)
        if p.returncode == 2:  # bad input: the same message, after the file's name or the function's
            message = p.stderr.strip().removeprefix("sdre: error: ").removeprefix(f"{f}: ")
            with pytest.raises(ValueError) as e:
                sdre.care(problem["A"], problem["B"], problem["Q"], problem["R"])
            assert str(e.value) == "sdre.care: " + message
            refused += 1
            continue
        tool = json.loads(p.stdout)
        mine = sdre.care(problem["A"], problem["B"], problem["Q"], problem["R"])
        assert str(mine.status) == tool["status"], f
        assert str(mine.method) == tool["method"], f
        if mine.ok:
            np.testing.assert_array_equal(mine.P, np.array(tool["P"]), err_msg=str(f))
            np.testing.assert_array_equal(mine.K, np.array(tool["K"]), err_msg=str(f))
            assert mine.residual == tool["residual"]
            compared += 1
        else:
            assert mine.message == tool["message"]
            with pytest.raises(sdre.CareError, match=tool["status"]):
                X, L, G = mine
    assert compared >= 5


def test_no_stabilizing_solution_is_a_status_and_unpacking_raises():
    # (A, B) with an uncontrollable unstable mode: x2' = x2, no input reaches it.
    r = sdre.care([[0.0, 0.0], [0.0, 1.0]], [[1.0], [0.0]], np.eye(2), [[1.0]])
    assert r.status == sdre.CareStatus.NOT_STABILIZABLE and not r.ok and not r
    assert r.message
    with pytest.raises(sdre.CareError, match="not_stabilizable"):
        X, L, G = r


def test_bad_shapes_give_the_tools_message(tmp_path, cli):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"A": [[1, 2], [3, 4]], "B": [[1], [1], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]]}))
    p = cli("care", f, check=False)
    assert p.returncode == 2
    tool = p.stderr.strip().removeprefix("sdre: error: ").removeprefix(f"{f}: ")
    with pytest.raises(ValueError) as e:
        sdre.care([[1, 2], [3, 4]], [[1], [1], [1]], np.eye(2), [[1]])
    assert str(e.value) == "sdre.care: " + tool


@pytest.mark.parametrize("bad, dtype", [(np.eye(2, dtype=complex), "complex128"), (np.array([["a", "b"], ["c", "d"]]), "<U1"),
                                        (np.eye(2, dtype=bool), "bool"), (np.array([[None, 1], [1, 1]]), "object")])
def test_wrong_dtypes_are_refused_by_name(bad, dtype):
    with pytest.raises(sdre.DTypeError, match=f"sdre.care: Q has dtype {dtype}"):
        sdre.care(A2, B2, bad, [[1.0]])
    assert issubclass(sdre.DTypeError, TypeError) and issubclass(sdre.DTypeError, ValueError)


def test_integer_and_float32_arrays_are_taken_exactly():
    r = sdre.care(np.array([[0, 1], [0, 0]]), np.array([[0], [1]], dtype=np.int32), np.eye(2, dtype=np.float32), 1)
    assert r.ok
    np.testing.assert_array_equal(r.P, sdre.care(A2, B2, np.eye(2), np.eye(1)).P)


def test_shapes_and_values_are_checked_by_name():
    with pytest.raises(ValueError, match=r"sdre.care: B must be a 2-D array \(a matrix\), got shape \(2,\)"):
        sdre.care(A2, np.array([0.0, 1.0]), np.eye(2), [[1.0]])
    with pytest.raises(ValueError, match=r"sdre.care: A has a non-finite entry nan at \(0, 1\)"):
        sdre.care([[0.0, math.nan], [0.0, 0.0]], B2, np.eye(2), [[1.0]])
    with pytest.raises(ValueError, match=r"sdre.care: A must be a 2-D array .* got shape \(2, 2, 1\)"):
        sdre.care(np.zeros((2, 2, 1)), B2, np.eye(2), [[1.0]])
    with pytest.raises(ValueError, match="sdre.care: R is not an array of numbers"):
        sdre.care(A2, B2, np.eye(2), [[1.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match="sdre.care: Q is missing"):
        sdre.care(A2, B2, None, [[1.0]])
    with pytest.raises(ValueError, match="R must be positive definite"):
        sdre.care(A2, B2, np.eye(2), [[-1.0]])
    with pytest.raises(ValueError, match="Q must be symmetric"):
        sdre.care(A2, B2, [[1.0, 1.0], [0.0, 1.0]], [[1.0]])
    with pytest.raises(ValueError, match='unknown method "qr"; known: auto, schur'):
        sdre.care(A2, B2, np.eye(2), [[1.0]], method="qr")
    with pytest.raises(TypeError, match="unknown option 'tolerance'"):
        sdre.care(A2, B2, np.eye(2), [[1.0]], tolerance=1e-3)
    with pytest.raises(ValueError, match="residual_tolerance"):
        sdre.care(A2, B2, np.eye(2), [[1.0]], residual_tolerance=-1.0)


def test_place_puts_the_poles_where_asked():
    r = sdre.place(A2, B2, [-1.0, -2.0])
    assert r.status == sdre.PlaceStatus.PLACED
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A2 - B2 @ r.K)), [-2.0, -1.0], rtol=1e-12)
    c = sdre.place(A2, B2, [-1 + 2j, -1 - 2j])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A2 - B2 @ c.K)), [-1 - 2j, -1 + 2j], rtol=1e-12)
    bad = sdre.place([[1.0, 0.0], [0.0, 2.0]], [[1.0], [0.0]], [-1.0, -2.0])
    assert bad.status == sdre.PlaceStatus.NOT_CONTROLLABLE and bad.K is None and bad.message


def _write(tmp_path, name, A, B, Q, R):
    f = tmp_path / name
    f.write_text(json.dumps({k: np.asarray(v, dtype=float).tolist() for k, v in zip("ABQR", (A, B, Q, R))}))
    return f


def test_method_requested_and_note_say_what_the_tool_says(tmp_path, cli):
    # Issue 23, item 5: method="newton" ran the Schur method without a word where `sdre care`
    # runs Newton-Kleinman or says in "note" why it did not. The tool's JSON is the reference:
    # method, method_requested, note, status and P, to the bit, for each request.
    rng = np.random.default_rng(23)
    A4, B4 = rng.standard_normal((4, 4)), rng.standard_normal((4, 1))
    B2i = rng.standard_normal((3, 2))
    cases = [
        ("paper_closed_form", A2, B2, np.eye(2), [[1.0]], "closed_form"),  # served: no note
        ("four_closed_form", A4, B4, np.eye(4), [[1.0]], "closed_form"),   # n = 4: falls back
        ("four_newton", A4, B4, np.eye(4), [[1.0]], "newton"),             # Newton from the warm start
        # R with rcond 1e-6: Newton-Kleinman works with B R^-1 B' and is not used; the note says so
        ("ill_r_newton", rng.standard_normal((3, 3)), B2i, np.eye(3), np.diag([1.0, 1e-6]), "newton"),
        ("four_schur", A4, B4, np.eye(4), [[1.0]], "schur"),
    ]
    notes = 0
    for name, A, B, Q, R, method in cases:
        tool = cli.json("care", _write(tmp_path, name + ".json", A, B, Q, R), "--method", method)
        mine = sdre.care(A, B, Q, R, method=method)
        assert str(mine.status) == tool["status"] == "solved", name
        assert str(mine.method) == tool["method"], name
        assert str(mine.method_requested) == tool["method_requested"] == method, name
        assert mine.note == tool.get("note", ""), name
        np.testing.assert_array_equal(mine.P, np.array(tool["P"]), err_msg=name)
        notes += bool(mine.note)
        if mine.note:
            assert str(mine.method) != method and f"the result is from {mine.method}" in mine.note
            assert "note=" in repr(mine)
        else:
            assert str(mine.method) == method
    assert notes == 2  # closed_form at n = 4 and newton with an ill-conditioned R
    assert sdre.care(A4, B4, np.eye(4), [[1.0]], method="newton").method == sdre.CareMethod.NEWTON
    assert sdre.lqr(A4, B4, np.eye(4), [[1.0]], method="closed_form").note.startswith("closed_form applies only")
