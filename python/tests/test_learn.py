"""sdre.learn: the learners of `sdre learn`, on the arrays of the same log, give the tool's numbers."""
import json
import tomllib

import numpy as np
import pytest

import sdre


@pytest.fixture(scope="module")
def log(source_dir):
    data = np.loadtxt(source_dir / "examples/learn/random2.csv", delimiter=",", skiprows=1)
    config = tomllib.loads((source_dir / "examples/learn/random2.toml").read_text())
    return data[:, 0], data[:, 1:3], data[:, 3:4], config


@pytest.mark.parametrize("method", ["model_free", "known_b"])
def test_equals_the_tool(source_dir, cli, log, method):
    t, x, u, c = log
    tool = cli.json("learn", source_dir / "examples/learn/random2.csv", "--config",
                    source_dir / "examples/learn/random2.toml", "--method", method, "--json")
    B = c["B"] if method == "known_b" else None
    r = sdre.learn(t, x, u, Q=c["Q"], R=c["R"], K0=c["K0"], B=B, interval=c["interval"])
    assert str(r.status) == tool["status"] and r.usable
    np.testing.assert_array_equal(r.K, tool["K"])
    np.testing.assert_array_equal(r.P, tool["P"])
    assert r.iterations == tool["iterations"] and r.rank == tool["rank"] and r.unknowns == tool["unknowns"]
    # The LQR gain of the log's true system, from the file's comment (Kleinman's iteration on A):
    np.testing.assert_allclose(r.K, [[-1.0003706980562364, -0.686382494346858]], rtol=1e-5)


def test_bad_input_is_named(log):
    t, x, u, c = log
    with pytest.raises(ValueError, match=r"sdre.learn: x must be \(N, n\) = \(2001, 2\)"):
        sdre.learn(t, x[:, :1], u, Q=c["Q"], R=c["R"], K0=c["K0"])
    with pytest.raises(ValueError, match='unknown quadrature "simpson"'):
        sdre.learn(t, x, u, Q=c["Q"], R=c["R"], K0=c["K0"], quadrature="simpson")
    with pytest.raises(ValueError, match="interval must be > 0"):
        sdre.learn(t, x, u, Q=c["Q"], R=c["R"], K0=c["K0"], interval=-1.0)
    short = sdre.learn(t[:4], x[:4], u[:4], Q=c["Q"], R=c["R"], K0=c["K0"], interval=0.001)
    assert short.status == sdre.LearnStatus.RANK_DEFICIENT and not short.usable and short.message


def test_irregular_sampling_is_a_warning_as_in_the_tool(source_dir, cli, log, tmp_path):
    # Issue 23, item 6: one row in seven dropped was accepted without a word. The reference for
    # which steps are irregular is computed here from t: |dt - median dt| > 1e-3 median dt.
    t, x, u, c = log
    keep = np.arange(len(t)) % 7 != 6
    dropped = tmp_path / "dropped.csv"
    lines = (source_dir / "examples/learn/random2.csv").read_text().splitlines(keepends=True)
    dropped.write_text(lines[0] + "".join(line for line, k in zip(lines[1:], keep) if k))
    dt = np.diff(t[keep])
    want = np.flatnonzero(np.abs(dt - np.median(dt)) > 1e-3 * np.median(dt)) + 1  # the sample ending the step
    assert len(want) == 285

    r = sdre.learn(t[keep], x[keep], u[keep], Q=c["Q"], R=c["R"], K0=c["K0"], interval=c["interval"])
    assert r.usable and len(r.warnings) == 1
    assert r.sampling["irregular_steps"] == len(want) and r.sampling["first_irregular"] == want[:5].tolist()
    assert r.sampling["median_step"] == np.median(dt) and r.sampling["bound"] == 1e-3
    assert r.warnings[0].startswith(f"irregular sampling: 285 of {len(dt)} time steps differ from the median step "
                                    f"0.001 s by more than 0.1 % of it (t indices {', '.join(map(str, want[:5]))}, ...;")

    p = cli("learn", dropped, "--config", source_dir / "examples/learn/random2.toml", "--json")
    warning, _, body = p.stderr.partition("\n")
    tool = json.loads(p.stdout)
    assert tool["sampling"]["irregular_steps"] == len(want)
    assert tool["sampling"]["first_irregular_rows"] == (want[:5] + 2).tolist()  # row 1 is the header
    assert tool["warnings"] == [warning.removeprefix("sdre learn: warning: ")] and body == ""
    # the same sentence, the tool naming the file's rows where Python names indices into t
    assert tool["warnings"][0].replace("rows " + ", ".join(map(str, want[:5] + 2)), "") == \
        r.warnings[0].replace("t indices " + ", ".join(map(str, want[:5])), "")
    np.testing.assert_array_equal(r.K, tool["K"])

    regular = sdre.learn(t, x, u, Q=c["Q"], R=c["R"], K0=c["K0"], interval=c["interval"])
    assert regular.warnings == [] and regular.sampling["irregular_steps"] == 0
