"""A controller added from outside the library (tests/control/toy_controller.cpp: one file, its
last line the registration) runs through `sdre run`, `sdre sweep` and sdre.simulate.

The toy is u = -k x. On the scalar plant x' = a x + b u with cost integral of q x^2 + r u^2 the
closed loop is x(t) = x0 exp(-c t), c = b k - a > 0, so the cost to T is, in closed form,
    x0^2 (q + r k^2) (1 - exp(-2 c T)) / (2 c),
which the test computes itself and compares with the tool's and the module's cost.

SDRE_TOY_CLI: the tool with the toy (sdre_toy); SDRE_TOY_PYTHONPATH: the package sdre whose
module has the toy (python_toy/), when Python is built."""
import csv
import json
import math
import os
import subprocess
import sys

import pytest

A, B, Q, R, T = 0.5, 1.0, 1.0, 0.5, 8.0  # open loop unstable (a > 0)

SCENARIO = f"""name = "toy_linear"
[model]
states = ["x"]
inputs = ["u"]
A = [[{A}]]
B = [[{B}]]
[cost]
Q = [[{Q}]]
R = [[{R}]]
[simulation]
x0 = [1.0]
t_final = {T}
integrator = "ode45"
rel_tol = 1e-10
abs_tol = 1e-12
[controllers.toy]
gain = 1.5
[controllers.sdre]
"""


def closed_form(x0, k):
    c = B * k - A
    return x0 * x0 * (Q + R * k * k) * (1.0 - math.exp(-2.0 * c * T)) / (2.0 * c)


def tool(*args, check=True):
    return subprocess.run([os.environ["SDRE_TOY_CLI"], *args], capture_output=True, text=True, check=check)


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "toy_linear.toml"
    path.write_text(SCENARIO)
    return path


def test_the_tool_knows_the_toy_and_runs_it_to_the_closed_form(scenario):
    summary = json.loads(tool("run", str(scenario), "--json").stdout)
    runs = {r["approach"]: r for r in summary["results"]}
    assert list(runs) == ["sdre", "toy"]  # the built-in controllers first, then the registered ones
    toy = runs["toy"]
    assert toy["status"] == "regulated"
    assert toy["cost"] == pytest.approx(closed_form(1.0, 1.5), rel=1e-7)
    # The toy reports its own numbers and options, which the report prints without knowing it.
    assert toy["diagnostics"]["toy_gain"] == 1.5
    options = [c for c in summary["provenance"]["controllers"] if c["name"] == "toy"][0]["options"]
    assert options == {"gain": 1.5}
    # Its own flag, registered by the tool from the registry, reaches its spec.
    flagged = json.loads(tool("run", str(scenario), "--json", "--controller", "toy", "--toy-gain", "3").stdout)
    assert flagged["results"][0]["cost"] == pytest.approx(closed_form(1.0, 3.0), rel=1e-7)
    # Bad input stays one line and exit 2, naming the key or the flag.
    scenario.write_text(SCENARIO.replace("gain = 1.5", 'gain = "two"'))
    bad = tool("run", str(scenario), check=False)
    assert bad.returncode == 2 and "[controllers.toy].gain" in bad.stderr and len(bad.stderr.splitlines()) == 1
    scenario.write_text(SCENARIO.replace("[controllers.sdre]\n", ""))
    bad = tool("run", str(scenario), "--learner", "known_b", check=False)
    assert bad.returncode == 2 and "--learner: the run has no irl_sdre controller" in bad.stderr


def test_a_sweep_runs_the_toy_at_every_point(scenario, tmp_path):
    out = tmp_path / "sweep"
    tool("sweep", str(scenario), "--axis", "x=0.5:2:4", "--controller", "toy", "--out", str(out), "--quiet",
         "--no-figures")
    with open(out / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == ["toy"] * 4
    for r, x0 in zip(rows, [0.5, 1.0, 1.5, 2.0]):
        assert float(r["x"]) == x0 and r["status"] == "regulated"
        assert float(r["cost"]) == pytest.approx(closed_form(x0, 1.5), rel=1e-7)
    # The toy has no seed: a seed axis asks for a controller that has one, named by the registry.
    bad = tool("sweep", str(scenario), "--seeds", "1:2", "--controller", "toy", check=False)
    assert bad.returncode == 2 and "a seed axis needs the irl_sdre controller" in bad.stderr


@pytest.mark.skipif("SDRE_TOY_PYTHONPATH" not in os.environ, reason="the Python module is not built")
def test_python_simulates_the_toy(scenario):
    code = f"""
import json, sys
import sdre
sc = sdre.load_scenario({str(scenario)!r})
a = sdre.simulate(sc, "toy")
b = sdre.simulate(sc, {{"name": "toy", "gain": 3.0}})
print(json.dumps([sc.controllers, str(a.status), a.cost, b.cost]))
"""
    env = dict(os.environ, PYTHONPATH=os.environ["SDRE_TOY_PYTHONPATH"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    controllers, status, cost_a, cost_b = json.loads(out.stdout)
    assert controllers == ["sdre", "toy"] and status == "regulated"
    assert cost_a == pytest.approx(closed_form(1.0, 1.5), rel=1e-7)
    assert cost_b == pytest.approx(closed_form(1.0, 3.0), rel=1e-7)
