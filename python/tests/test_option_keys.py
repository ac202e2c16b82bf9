"""The keywords of sdre.simulate are the keys of the scenario file's [simulation] table (one table,
SimOptionKeys in include/sdre/sim/sim_options.hpp, declares them): every key is a keyword that sets
its value, the defaults are the ones scenarios/README.md documents, and a refusal names the key."""
import math

import pytest

import sdre

# A value of each key other than its default, with what the key needs around it. A key added to the
# table without a sample fails test_every_key_has_a_sample.
SAMPLES = {
    "x0": ([0.5], {}),
    "t0": (0.25, {}),
    "t_final": (2.5, {}),
    "integrator": ("rk4", {"step": 0.01}),
    "rel_tol": (1e-4, {}),
    "abs_tol": ([1e-8], {}),
    "refine": (2, {}),
    "max_step": (0.05, {}),
    "initial_step": (0.001, {}),
    "step": (0.02, {"integrator": "euler"}),
    "regulation_tolerance": (0.02, {}),
    "regulation_scale_max": (10.0, {}),
    "regulation_trend_multiple": (3.0, {}),
    "regulation_trend_decay": (0.5, {}),
    "output_times": ([0.0, 0.5, 1.0], {}),
    "max_rhs_evaluations": (1000, {}),
    "max_time": (5.0, {}),
    "divergence_ratio": (100.0, {}),
    "true_cost": (False, {}),
    "tolerance_check": (False, {}),
    "control": ("sampled", {"control_period": 0.1}),
    "control_period": (0.125, {"control": "sampled"}),
    "hold": ("gain", {"control": "sampled", "control_period": 0.1}),
    "triggers": ({"sdc": 0.2}, {"control": "triggered"}),
    "min_update_gap": (0.01, {"control": "triggered", "triggers": {"periodic": 0.1}}),
}


def model():
    return sdre.expression_model(states=["x1"], inputs=["u"], A=[["1"]], B=[["1"]], Q=[["1"]], R=[["1"]])


def readme_defaults(source_dir):
    text = (source_dir / "scenarios" / "README.md").read_text()
    section = text[text.index("### `[simulation]`"):]
    section = section[:section.index("\n### ", 1)]
    out = {}
    for line in section.splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.split("|")[1:-1]]
        default = cells[1]
        if default.startswith("`"):
            default = default[1:default.index("`", 1)].strip('"')
        out[cells[0].strip("`")] = default
    return out


def test_every_key_has_a_sample():
    assert {k["name"] for k in sdre.simulation_option_keys()} == set(SAMPLES)


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_every_key_is_a_keyword_that_sets_it(name):
    value, context = SAMPLES[name]
    kw = {"x0": [1.0], "t_final": 1.0, **context, name: value}
    got = sdre.simulation_options(model(), **kw)[name]
    assert got == value, f"{name}: {got!r}"
    assert sdre.simulation_options(None)[name] != value  # the sample is not the default


def test_the_defaults_are_the_documented_ones(source_dir):
    documented = readme_defaults(source_dir)
    defaults = sdre.simulation_options(None)
    for key in sdre.simulation_option_keys():
        name, text = key["name"], key["default"]
        assert documented[name] == text, name
        assert key["doc"] and key["range"], name
        value = defaults[name]
        if text == "required":
            continue
        if text == "none":
            assert not value, name
        elif isinstance(value, bool):
            assert str(value).lower() == text, name
        elif isinstance(value, str):
            assert value == text, name
        elif isinstance(value, list):
            assert value == [float(text)], name
        else:
            assert math.isclose(value, float(text), rel_tol=0, abs_tol=0), name


def test_a_simulation_uses_the_keywords():
    run = sdre.simulate(model(), "sdre", x0=[1.0], t_final=1.0, output_times="0:0.25:1", refine=2,
                        tolerance_check=False)
    assert list(run.t) == [0.0, 0.25, 0.5, 0.75, 1.0]


def test_a_refusal_names_the_key():
    with pytest.raises(ValueError, match=r"sdre.simulate: regulation_trend_decay must be in \(0, 1\), got 1.5"):
        sdre.simulate(model(), "sdre", x0=[1.0], t_final=1.0, regulation_trend_decay=1.5)
    with pytest.raises(ValueError, match=r"sdre.simulate: triggers.sdc: delta_A must be finite and > 0"):
        sdre.simulate(model(), "sdre", x0=[1.0], t_final=1.0, control="triggered", triggers={"sdc": -1})
    with pytest.raises(ValueError, match=r"sdre.simulate: refine must be an integer"):
        sdre.simulate(model(), "sdre", x0=[1.0], t_final=1.0, refine=2.5)
    with pytest.raises(TypeError, match="unknown option 'reltol'; known: x0, t0, t_final"):
        sdre.simulate(model(), "sdre", x0=[1.0], t_final=1.0, reltol=1e-3)
