"""sdre.simulate, models from callables and expressions, scenarios: the paper's Table I through
Python equals `sdre paper --json`; a callable model equals the same model as expressions."""
import json
import math

import numpy as np
import pytest

import sdre


def test_table_one_equals_the_tool(cli):
    tool = cli.json("paper", "--json")["results"]
    runs = sdre.run_scenario(sdre.paper_scenario())
    assert [r.controller for r in runs] == [t["approach"] for t in tool] == ["sdre", "irl_sdre", "uncontrolled"]
    for r, t in zip(runs, tool):
        assert str(r.status) == t["status"]
        assert r.cost_trapz == t["cost_trapz"] or (np.isinf(r.cost_trapz) and t["cost_trapz"] is None)
        if t["cost"] is not None:
            assert r.cost == t["cost"]
        assert r.stats["output_points"] == t["output_points"] == len(r.t)
        assert r.stats["rhs_evaluations"] == t["rhs_evaluations"]
        np.testing.assert_array_equal(r.x_end, t["x_end"])
    # Table I's printed digits (the paper, Section IV): SDRE 9.2113, IRL-SDRE 9.2268.
    assert round(runs[0].cost_trapz, 4) == 9.2113 and round(runs[1].cost_trapz, 4) == 9.2268
    assert runs[2].status == sdre.RunStatus.DIVERGED


def test_trajectories_are_read_only_views_of_the_run():
    run = sdre.simulate(sdre.paper_scenario(), "sdre")
    n, m, N = 2, 1, len(run.t)
    assert run.x.shape == (N, n) and run.u.shape == (N, m) and run.K.shape == (N, m, n)
    assert run.x.base is run and run.K.base is run  # no copy: the arrays keep the run alive
    assert not run.x.flags.writeable
    # u = -K x at every output point of the continuous loop
    np.testing.assert_allclose(run.u[:, 0], -np.einsum("kij,kj->ki", run.K, run.x)[:, 0], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(run.x[0], [3.0, 1.0])
    x = run.x
    del run
    assert x.sum() == x.sum()  # still valid after the Run object is gone from the namespace


def paper_callables(**kw):
    return sdre.Model(["x1", "x2"], ["u"],
                      A=lambda x: [[1.0 - x[0] ** 2, 1.0], [1.0 + x[0] * x[1], -1.0]],
                      B=[[1.0], [1.0]], Q=np.eye(2), R=[[1.0]], name="paper-python", **kw)


def test_a_callable_model_equals_the_expression_model():
    scenario = sdre.paper_scenario()
    ref = sdre.simulate(scenario, "sdre")
    mine = sdre.simulate(paper_callables(), "sdre", x0=[3.0, 1.0], t_final=10.0)
    expr = sdre.simulate(sdre.expression_model(["x1", "x2"], ["u"], A=[["1 - x1^2", 1], ["1 + x1*x2", -1]],
                                               B=[[1], [1]], Q=[[1, 0], [0, 1]], R=[[1]]),
                         "sdre", x0=[3.0, 1.0], t_final=10.0)
    for run in (mine, expr):
        assert run.status == sdre.RunStatus.REGULATED
        assert len(run.t) == len(ref.t)
        np.testing.assert_allclose(run.x, ref.x, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(run.cost, ref.cost, rtol=1e-12)
    compiled = sdre.simulate(sdre.paper_model(), "sdre", x0=[3.0, 1.0], t_final=10.0)
    np.testing.assert_allclose(compiled.x, ref.x, rtol=1e-12, atol=1e-14)


def test_model_evaluate_and_names():
    m = paper_callables()
    A, B, Q, R = m.evaluate([2.0, 3.0])
    np.testing.assert_array_equal(A, [[-3.0, 1.0], [7.0, -1.0]])
    assert m.state_names == ["x1", "x2"] and m.input_names == ["u"] and m.num_states == 2


def test_sampled_and_triggered_loops():
    s = sdre.paper_scenario()
    run = sdre.simulate(s, "sdre", control="sampled", control_period=0.1)
    assert run.control == sdre.ControlMode.SAMPLED and run.status == sdre.RunStatus.REGULATED
    assert run.stats["gain_updates"] == 100  # t_j = 0, 0.1, ..., 9.9
    trig = sdre.simulate(s, "sdre", control="triggered", triggers={"state": 0.1})
    assert trig.status == sdre.RunStatus.REGULATED and trig.stats["gain_updates"] > 1
    for r in (run, trig):
        # The gain is held between updates; every update after the first is a pair of rows at one t.
        dt, dK = np.diff(r.t), np.abs(np.diff(r.K, axis=0)).sum(axis=(1, 2))
        assert np.all(dK[dt > 0] == 0)
        assert np.count_nonzero(dt == 0) == r.stats["gain_updates"] - 1
    # The sampled instants are exactly j * 0.1.
    np.testing.assert_allclose(run.t[1:][np.diff(run.t) == 0], 0.1 * np.arange(1, 100), rtol=0, atol=1e-12)


def test_controller_settings_as_a_dict():
    s = sdre.paper_scenario()
    a = sdre.simulate(s, {"name": "irl_sdre", "seed": 7, "window": 0.1})
    b = sdre.simulate(s, {"name": "irl_sdre", "seed": 7, "window": 0.1})
    assert a.cost == b.cost and a.diagnostics["irl_calls"] > 0
    with pytest.raises(ValueError, match='controller irl_sdre has no setting "seeds"; known: .*seed'):
        sdre.simulate(s, {"name": "irl_sdre", "seeds": 7})
    with pytest.raises(ValueError, match="unknown controller \"lqr\"; known: sdre"):
        sdre.simulate(s, "lqr")


def test_callables_that_raise_or_return_the_wrong_shape():
    def bad_A(x):
        raise ZeroDivisionError("inside A")

    with pytest.raises(ZeroDivisionError, match="inside A"):
        sdre.simulate(sdre.Model(2, 1, bad_A, [[1.0], [1.0]], np.eye(2), [[1.0]]), "sdre", x0=[1.0, 0.0])
    wrong = sdre.Model(2, 1, lambda x: np.eye(3), [[1.0], [1.0]], np.eye(2), [[1.0]])
    with pytest.raises(ValueError, match=r"sdre.Model: A\(x\) must return shape \(2, 2\), got shape \(3, 3\)"):
        sdre.simulate(wrong, "sdre", x0=[1.0, 0.0])
    complex_B = sdre.Model(2, 1, np.eye(2), lambda x: np.ones((2, 1), dtype=complex), np.eye(2), [[1.0]])
    with pytest.raises(sdre.DTypeError, match=r"B\(x\) has dtype complex128"):
        sdre.simulate(complex_B, "sdre", x0=[1.0, 0.0])


def test_bad_models_and_options_are_named():
    with pytest.raises(ValueError, match="sdre.Model: Q must be 2 x 2, got 3 x 3"):
        sdre.Model(2, 1, np.eye(2), [[1.0], [1.0]], np.eye(3), [[1.0]])
    with pytest.raises(ValueError, match=r"sdre.Model: R has a non-finite entry inf at \(0, 0\)"):
        sdre.Model(2, 1, np.eye(2), [[1.0], [1.0]], np.eye(2), [[np.inf]])
    with pytest.raises(ValueError, match="A\\[0\\]\\[1\\]"):
        sdre.expression_model(["x1", "x2"], ["u"], A=[["x1", "x3 +"], ["0", "0"]], B=[[1], [1]], Q=[[1, 0], [0, 1]], R=[[1]])
    m = sdre.paper_model()
    with pytest.raises(ValueError, match="x0 is needed"):
        sdre.simulate(m, "sdre")
    with pytest.raises(ValueError, match="x0"):
        sdre.simulate(m, "sdre", x0=[1.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="unknown option 'tfinal'"):
        sdre.simulate(m, "sdre", x0=[1.0, 2.0], tfinal=3.0)
    with pytest.raises(ValueError, match='unknown control mode "digital"; known: continuous, sampled, triggered'):
        sdre.simulate(m, "sdre", x0=[1.0, 2.0], control="digital")
    with pytest.raises(ValueError, match="period"):
        sdre.simulate(m, "sdre", x0=[1.0, 2.0], control="sampled")
    with pytest.raises(TypeError, match="system must be an sdre.Model or an sdre.Scenario"):
        sdre.simulate("paper", "sdre")


def test_scenario_files(source_dir):
    s = sdre.load_scenario(str(source_dir / "scenarios/paper.toml"))
    assert s.name == "paper" and s.controllers == ["sdre", "irl_sdre", "uncontrolled"]
    np.testing.assert_array_equal(s.x0, [3.0, 1.0])
    with pytest.raises(ValueError, match="nope.toml"):
        sdre.load_scenario(str(source_dir / "nope.toml"))


def test_sweep_equals_the_tool(source_dir, cli, tmp_path):
    paper = source_dir / "scenarios/paper.toml"
    cli("sweep", paper, "--axis", "x1=-2:2:3", "--axis", "x2=-1:1:2", "--controller", "sdre", "--controller",
        "uncontrolled", "--out", tmp_path, "--no-figures", "--quiet")
    mine = sdre.sweep(str(paper), {"x1": (-2, 2, 3), "x2": "-1:1:2"}, controllers=["sdre", "uncontrolled"], threads=2)
    assert mine.csv() == (tmp_path / "sweep.csv").read_text()
    assert mine.points.shape == (6, 2) and mine.controllers == ["sdre", "uncontrolled"]
    rows = mine.rows
    assert len(rows["cost"]) == 12 and set(rows["status"][0::2]) == {"regulated"}
    # a constant axis re-reads the file; a Scenario object without its path cannot
    assert sdre.sweep(str(paper), {"x1": (1, 2, 2)}, controllers=["sdre"]).rows["status"].tolist() == ["regulated"] * 2
    with pytest.raises(ValueError, match="x9"):
        sdre.sweep(str(paper), {"x9": (0, 1, 2)})


# Issue 23, item 5: a failing callable is the run status the tool gives the same failure, and
# sdre.Model checks Q and R as the scenario reader does. The reference is `sdre run` on a
# scenario file whose expressions fail where the callables do (x1 < 1, reached at t ~ 0.3 s).
PAPER_TOML = """name = "fails"
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [["1 - x1^2 + (x1 < 1 ? {bad} : 0)", "1"], ["1 + x1*x2", "-1"]]
B = [[1], [1]]
{f}
[cost]
Q = {Q}
R = {R}
[simulation]
x0 = [3.0, 1.0]
t_final = 10.0
[controllers.sdre]
"""


def failing_A(kind):
    def A(x):
        a = [[1.0 - x[0] ** 2, 1.0], [1.0 + x[0] * x[1], -1.0]]
        if x[0] < 1 and kind != "none":
            if kind == "raise":
                raise ArithmeticError(f"no model below x1 = 1 (x1 = {x[0]:.3f})")
            a[0][0] += math.nan if kind == "nan" else math.inf
        return a
    return A


# The plant f = A(x) x written out, failing where A does (for a failure in f instead of A).
F_TOML = 'f = ["(1 - x1^2)*x1 + x2 + (x1 < 1 ? {bad} : 0)", "(1 + x1*x2)*x1 - x2"]'


def failing_f(kind):
    A = failing_A(kind)

    def f(x):
        a = A(x)
        return [a[0][0] * x[0] + x[1], a[1][0] * x[0] - x[1]]
    return f


def tool_run(cli, tmp_path, bad="0", Q="[[1, 0], [0, 1]]", R="[[1]]", check=True, where="A"):
    f = tmp_path / "fails.toml"
    a_bad, f_line = (bad, "") if where == "A" else ("0", F_TOML.format(bad=bad))
    f.write_text(PAPER_TOML.format(bad=a_bad, Q=Q, R=R, f=f_line))
    return cli("run", f, "--json", check=check)


@pytest.mark.parametrize("where, status", [("A", "controller_failed"), ("f", "integration_failed")])
@pytest.mark.parametrize("kind", ["nan", "inf", "raise"])
def test_a_failing_callable_is_the_tools_run_status(cli, tmp_path, kind, where, status):
    # sqrt(-1) is NaN in muParser and 1/0 is inf: the expression fails at the states where the
    # callable does. An exception has no expression counterpart; it gets a NaN's status.
    tool = json.loads(tool_run(cli, tmp_path, bad="1/0" if kind == "inf" else "sqrt(-1)", where=where).stdout)
    tool = tool["results"][0]
    assert tool["status"] == status
    A = failing_A(kind) if where == "A" else failing_A("none")
    f = failing_f(kind) if where == "f" else None
    model = sdre.Model(["x1", "x2"], ["u"], A=A, B=[[1.0], [1.0]], Q=np.eye(2), R=[[1.0]], f=f)
    run = sdre.simulate(model, "sdre", x0=[3.0, 1.0], t_final=10.0)  # returns: no exception
    assert str(run.status) == tool["status"] and run.cause == tool["cause"]
    assert len(run.t) == tool["output_points"] and run.t_end == pytest.approx(tool["t_end"], rel=1e-9)
    np.testing.assert_allclose(run.x_end, tool["x_end"], rtol=1e-9)
    assert run.message.startswith(tool["message"].split(" at x = ")[0].split(" (t = ")[0])
    assert run.message.count(f"sdre.Model: {where}(x)") == 1 and "\n" not in run.message
    if kind == "raise":
        assert f"sdre.Model: {where}(x) raised ArithmeticError: no model below x1 = 1 (x1 = 0." in run.message
    else:
        assert f"sdre.Model: {where}(x) has a non-finite entry {kind} at (0, 0) at x = [0." in run.message
    assert run.x.shape == (len(run.t), 2) and run.x[0].tolist() == [3.0, 1.0]  # the run so far is kept
    # Outside a simulation, a failing callable still raises (Model.evaluate is a direct call).
    if where == "A":
        with pytest.raises((ArithmeticError, ValueError)):
            model.evaluate([0.5, 0.0])


def test_an_interrupt_in_a_callable_still_stops_the_simulation():
    def A(x):
        if x[0] < 1:
            raise KeyboardInterrupt
        return [[1.0 - x[0] ** 2, 1.0], [1.0 + x[0] * x[1], -1.0]]
    with pytest.raises(KeyboardInterrupt):
        sdre.simulate(sdre.Model(2, 1, A, [[1.0], [1.0]], np.eye(2), [[1.0]]), "sdre", x0=[3.0, 1.0])


def test_a_callable_failing_at_x0_is_bad_input_as_in_a_file():
    # The reader refuses a scenario whose matrices are not finite at x0 (exit 2); so does simulate.
    model = sdre.Model(["x1", "x2"], ["u"], A=failing_A("raise"), B=[[1.0], [1.0]], Q=np.eye(2), R=[[1.0]])
    with pytest.raises(ArithmeticError, match="no model below x1 = 1"):
        sdre.simulate(model, "sdre", x0=[0.5, 1.0])


@pytest.mark.parametrize("Q, R, key", [("[[1, 2], [0, 1]]", "[[1]]", "Q"), ("[[1, 0], [0, 1]]", "[[-1]]", "R")])
def test_q_and_r_are_checked_as_the_reader_checks_them(cli, tmp_path, Q, R, key):
    # The reader's message ends "Q(x0) must be symmetric, got Q(x0) = ... at x0 = [3, 1]".
    p = tool_run(cli, tmp_path, Q=Q, R=R, check=False)
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    reader = p.stderr.strip().split(f"cost.{key}: ", 1)[1] if f"cost.{key}: " in p.stderr else p.stderr.strip()
    reason = reader[reader.index(f"{key}(x0) must be"):]
    q, r = np.array(json.loads(Q), dtype=float), np.array(json.loads(R), dtype=float)
    A = failing_A("nan")
    # constants: refused by sdre.Model itself, in the reader's words without "(x0)"
    constant = reason.split(" at x0 = ")[0].replace(f"{key}(x0)", key)
    with pytest.raises(ValueError) as e:
        sdre.Model(2, 1, A, [[1.0], [1.0]], q, r)
    assert str(e.value) == "sdre.Model: " + constant
    # callables: refused by sdre.simulate at x0, in exactly the reader's words
    model = sdre.Model(2, 1, A, [[1.0], [1.0]], lambda x: q, lambda x: r)
    with pytest.raises(ValueError) as e:
        sdre.simulate(model, "sdre", x0=[3.0, 1.0])
    assert str(e.value) == "sdre.simulate: " + reason
