"""The ``symseed partition`` command line: exit codes, messages, and the JSON it writes.

Exit 0 when complete, 1 when incomplete (truncated or unknown), 2 on a usage or input error with
the message on stderr and nothing written.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from symseed.cli import main

from symseed_testkit import REPO, check_schema, line_of, smt_holds

SAFARI_ARGS = ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
               "--action", "a=0,1,2"]
FUNCTIONS = {"cos", "sin", "tan", "exp", "log", "sqrt", "floor", "atan", "tanh", "true", "false",
             "float32", "float16"}  # float32(x): a value rounded as a float32 array stores it


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


def run(argv, capsys):
    code = main(["partition", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def names_in(condition: str) -> set[str]:
    return set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", condition)) - FUNCTIONS


# --------------------------------------------------------------------------- success


@pytest.fixture(scope="module")
def safari_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "safari.json"
    mp = pytest.MonkeyPatch()
    mp.chdir(REPO)
    try:
        code = main(["partition", *SAFARI_ARGS, "--json", str(path), "--quiet"])
    finally:
        mp.undo()
    return code, json.loads(path.read_text())


def test_safari_exit_0_and_a_valid_json(safari_json):
    code, j = safari_json
    assert code == 0
    check_schema(j, target="examples/safari.py:step")
    assert j["state"] == [{"name": "p", "type": "real", "low": -1.2, "high": 2.4},
                          {"name": "v", "type": "real", "low": -0.07, "high": 0.07}]
    assert j["action"] == [{"name": "a", "type": "int", "values": [0, 1, 2]}]
    assert j["truncated"] is False and j["unknown"] == []
    assert {p["action"]["a"] for p in j["partitions"]} == {0, 1, 2}


def test_safari_json_conditions_are_over_the_state_variables(safari_json):
    _, j = safari_json
    for p in j["partitions"]:
        assert names_in(p["condition"]) <= {"p", "v"}, p["condition"]
        assert set(p["witness"]) == {"p", "v"}
        if p["status"] == "sat":
            assert smt_holds(p["smtlib"], p["witness"]), p["id"]


def test_safari_json_witnesses_replay(safari_json):
    """Every witness, run in float64 through the original code, returns what the JSON says."""
    _, j = safari_json
    ns: dict = {}
    exec(compile((REPO / "examples" / "safari.py").read_text(), "safari.py", "exec"), ns)
    for p in j["partitions"]:
        got = ns["step"](p["witness"]["p"], p["witness"]["v"], p["action"]["a"])
        assert list(got) == p["returns"], p["id"]
    assert any(p["returns"][2] == 1000.0 for p in j["partitions"])


def test_json_to_stdout(capsys):
    code, out, err = run([*SAFARI_ARGS, "--json", "-", "--no-progress"], capsys)
    assert code == 0
    j = json.loads(out)  # stdout is the JSON only: no table mixed in
    check_schema(j, target="examples/safari.py:step")


def test_table_shows_the_partitions(capsys, safari_json, monkeypatch):
    _, j = safari_json
    n = len(j["partitions"])
    monkeypatch.setenv("COLUMNS", "200")  # wide: one table row per partition
    code, out, err = run([*SAFARI_ARGS, "--no-progress"], capsys)
    assert code == 0
    assert f"{n} partitions of examples/safari.py:step" in out
    rows = re.findall(r"^\W*?(\d+) [│|] a=(\d)", out, flags=re.M)
    assert [int(i) for i, _ in rows] == list(range(n))
    assert [int(a) for _, a in rows] == [p["action"]["a"] for p in j["partitions"]]
    assert re.search(rf"\b{n} partitions, \d+ infeasible branches, 0 unknown", out)
    assert "TRUNCATED" not in out
    monkeypatch.setenv("COLUMNS", "80")  # narrow: one block per partition
    code, out, err = run([*SAFARI_ARGS, "--no-progress"], capsys)
    assert code == 0
    blocks = re.findall(r"^partition (\d+): a=(\d), (sat|delta-sat)", out, flags=re.M)
    assert [(int(i), int(a)) for i, a, _ in blocks] == [(p["id"], p["action"]["a"]) for p in j["partitions"]]


def test_max_paths_truncates_with_exit_1(tmp_path, capsys):
    path = tmp_path / "out.json"
    code, out, err = run([*SAFARI_ARGS, "--max-paths", "3", "--json", str(path), "--quiet"], capsys)
    assert code == 1
    j = json.loads(path.read_text())
    check_schema(j)
    assert j["truncated"] is True
    assert len(j["partitions"]) == 3


def test_timeout_truncates_with_exit_1(tmp_path, capsys):
    path = tmp_path / "out.json"
    code, _, _ = run([*SAFARI_ARGS, "--timeout", "0.001", "--json", str(path), "--quiet"], capsys)
    assert code == 1
    assert json.loads(path.read_text())["truncated"] is True


def test_unknown_paths_give_exit_1(tmp_path, capsys):
    src = tmp_path / "loop.py"
    src.write_text("def step(x):\n    n = 0\n    while x > 1:\n        x = x - 1\n        n += 1\n"
                   "    return n\n")
    path = tmp_path / "out.json"
    code, _, _ = run([f"{src}:step", "--state", "x=0:20", "--max-depth", "3", "--json", str(path),
                      "--quiet"], capsys)
    assert code == 1
    j = json.loads(path.read_text())
    check_schema(j)
    assert j["unknown"] and j["truncated"] is False
    # n iterations take n + 1 decisions: at most 3 decisions leave n = 0, 1, 2
    assert sorted(p["returns"] for p in j["partitions"]) == [0, 1, 2]


def test_integer_and_continuous_action_syntax(tmp_path, capsys):
    src = tmp_path / "mixed.py"
    src.write_text("def step(k, x, u):\n    return 1 if k * x + u > 0.5 else 0\n")
    path = tmp_path / "out.json"
    code, _, _ = run([f"{src}:step", "--state", "k=0..3", "--state", "x=-1:1", "--action", "u=-0.5:0.5",
                      "--json", str(path), "--quiet"], capsys)
    assert code == 0
    j = json.loads(path.read_text())
    check_schema(j)
    assert j["state"][0] == {"name": "k", "type": "int", "low": 0, "high": 3}
    assert j["action"] == [{"name": "u", "type": "real", "low": -0.5, "high": 0.5}]
    assert sorted(p["returns"] for p in j["partitions"]) == [0, 1]
    for p in j["partitions"]:
        assert set(p["witness"]) == {"k", "x", "u"} and p["action"] == {}
        w = p["witness"]
        assert p["returns"] == (1 if w["k"] * w["x"] + w["u"] > 0.5 else 0)


@pytest.mark.parametrize("env_id,names", [
    ("CartPole-v1", ["x", "x_dot", "theta", "theta_dot"]),
    ("MountainCar-v0", ["position", "velocity"]),
])
def test_env_target(tmp_path, capsys, env_id, names):
    path = tmp_path / "env.json"
    code, _, err = run(["--env", env_id, "--json", str(path), "--quiet"], capsys)
    assert code == 0, err
    j = json.loads(path.read_text())
    check_schema(j, target=f"--env {env_id}")
    assert [v["name"] for v in j["state"]] == names
    assert j["action"][0]["name"] == "a" and "values" in j["action"][0]
    for p in j["partitions"]:
        assert names_in(p["condition"]) <= set(names), p["condition"]


def test_env_state_narrowing(tmp_path, capsys):
    path = tmp_path / "env.json"
    code, _, err = run(["--env", "CartPole-v1", "--state", "x=-0.5:0.5", "--json", str(path), "--quiet"], capsys)
    assert code == 0, err
    j = json.loads(path.read_text())
    assert j["state"][0] == {"name": "x", "type": "real", "low": -0.5, "high": 0.5}
    for p in j["partitions"]:
        assert -0.5 <= p["witness"]["x"] <= 0.5


def test_env_continuous_action_narrowing(tmp_path, capsys):
    path = tmp_path / "env.json"
    code, _, err = run(["--env", "MountainCarContinuous-v0", "--action", "u=-0.5:0.5", "--json", str(path),
                        "--quiet"], capsys)
    assert code == 0, err
    j = json.loads(path.read_text())
    check_schema(j, target="--env MountainCarContinuous-v0")
    assert j["action"] == [{"name": "u", "type": "real", "low": -0.5, "high": 0.5}]
    assert j["partitions"]
    for p in j["partitions"]:
        assert p["action"] == {} and -0.5 <= p["witness"]["u"] <= 0.5
        assert names_in(p["condition"]) <= {"position", "velocity", "u"}


def test_console_script():
    exe = Path(sys.executable).with_name("symseed")
    proc = subprocess.run([str(exe), "partition", *SAFARI_ARGS, "--max-paths", "2", "--json", "-"],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert json.loads(proc.stdout)["truncated"] is True


# --------------------------------------------------------------------------- errors: exit 2, nothing written


def check_error(argv, capsys, tmp_path, *fragments):
    path = tmp_path / "never.json"
    code, out, err = run([*argv, "--json", str(path), "--no-progress"], capsys)
    assert code == 2, (out, err)
    assert not path.exists(), "an error must write nothing"
    assert list(tmp_path.iterdir()) == [] or all(not p.name.endswith(".json") for p in tmp_path.iterdir())
    assert "symseed: error: " in err
    for f in fragments:
        assert f in err, (f, err)
    return err


SAFARI = "examples/safari.py:step"


#: a bad declaration of ``p`` (the rest of the Safari declaration as it should be), and the
#: error it gets
BAD_P = {
    "p=-inf:2.4": "Bounds must be finite, got low=-inf for 'p'",
    "p=-1.2:nan": "Bounds must be finite, got high=nan for 'p'",
    "p=2.4:-1.2": "Bounds are inverted, got low=2.4 > high=-1.2 for 'p'",
    "p=a:b": "--state 'p' needs numbers, got 'a'",
    "p": "--state takes NAME=LO:HI, NAME=LO..HI or NAME=V1,V2,..., got 'p'",
    "p=0,1": "--state takes NAME=LO:HI (real) or NAME=LO..HI (integer), got 'p=0,1'",
}


@pytest.mark.parametrize("p", BAD_P,
                         ids=["inf", "nan", "inverted", "not-numbers", "no-equals", "state-values"])
def test_a_bad_state_declaration_exits_2_and_writes_nothing(p, capsys, tmp_path):
    check_error([SAFARI, "--state", p, "--state", "v=-0.07:0.07", "--action", "a=0,1,2"], capsys,
                tmp_path, BAD_P[p])


@pytest.mark.parametrize("argv,fragments", [
    ([SAFARI, "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07", "--action", "a=0,x"],
     ["--action a values must be numbers, got 'x'"]),
    ([SAFARI, "--state", "p=-1.2:2.4"],
     ["examples/safari.py:step takes 3 positional parameter(s) (p, v, a), but 1 variable(s) were declared"]),
    ([SAFARI, "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07", "--action", "a=0,1,2", "--action", "b=0,1"],
     ["takes 3 positional parameter(s) (p, v, a), but 4 variable(s)"]),
    ([SAFARI], ["declare the parameters of examples/safari.py:step with --state and --action"]),
    (["no_such_module_xyz:step", "--state", "x=0:1"], ["Target module not found: 'no_such_module_xyz'"]),
    (["examples/no_such_file.py:step", "--state", "x=0:1"], ["Target file not found: 'examples/no_such_file.py'"]),
    (["examples/safari.py:no_such_step", "--state", "x=0:1"], ["'examples/safari.py' has no function 'no_such_step'"]),
    (["examples/safari.py"], ["A target is 'package.module:function' or 'path/to/file.py:function'"]),
    ([], ["partition needs a TARGET"]),
    ([SAFARI, "--env", "CartPole-v1"], ["give either a TARGET or --env ID, not both"]),
    (["--env", "NoSuchEnv-v0"], ["Unknown or unusable environment id 'NoSuchEnv-v0'"]),
    (["--env", "CartPole-v1", "--state", "foo=0:1"],
     ["--state names 'foo', which is not a state variable of 'CartPole-v1' "
      "(its state variables: x, x_dot, theta, theta_dot)"]),
    (["--env", "CartPole-v1", "--action", "u=0:1"], ["--action names 'u', which is not an action variable"]),
    ([SAFARI, *SAFARI_ARGS[1:], "--max-paths", "many"], ["argument --max-paths: invalid int value: 'many'"]),
    ([SAFARI, *SAFARI_ARGS[1:], "--max-paths", "0"], ["max_paths must be at least 1, got 0"]),
    ([SAFARI, *SAFARI_ARGS[1:], "--timeout", "-1"], ["--timeout takes positive, finite seconds, got '-1'"]),
    ([SAFARI, *SAFARI_ARGS[1:], "--env-kwarg", "x=1"], ["--env-kwarg goes with --env"]),
], ids=["action-not-number", "too-few", "too-many", "no-vars", "module", "file", "function", "no-colon", "no-target",
        "target-and-env", "env-id", "env-state-name", "env-action-name", "max-paths-int",
        "max-paths-0", "timeout-negative", "env-kwarg"])
def test_usage_errors_exit_2_and_write_nothing(argv, fragments, capsys, tmp_path):
    check_error(argv, capsys, tmp_path, *fragments)


def test_json_into_a_missing_folder_exits_2(capsys, tmp_path):
    path = tmp_path / "no" / "such" / "dir" / "out.json"
    code, out, err = run([*SAFARI_ARGS, "--json", str(path), "--quiet"], capsys)
    assert code == 2
    assert "--json: the folder of" in err and "does not exist" in err
    assert not path.parent.exists()


def _write(tmp_path, name, src):
    (tmp_path / "src").mkdir(exist_ok=True)
    p = tmp_path / "src" / f"{name}.py"
    p.write_text(src)
    return p


RAISES = '''\
def step(x):
    if x > 0.5:
        raise ValueError("boom on the far side")
    return 0
'''

SHY = '''\
def step(x):
    if not isinstance(x, float):
        raise ValueError("not a plain float")
    return 0
'''


def test_step_that_raises_is_a_partition_exit_0(capsys, tmp_path):
    src = _write(tmp_path, "raises", RAISES)
    code, out, err = run([f"{src}:step", "--state", "x=0:1", "--no-progress"], capsys)
    assert code == 0, err
    line = line_of(RAISES, "raise ValueError")
    assert out.splitlines()[0] == f"1 partition raises ValueError at {src}:{line} (id 1)"


def test_step_that_raises_only_under_the_engine_exit_2_one_line(capsys, tmp_path):
    src = _write(tmp_path, "shy", SHY)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    err = check_error([f"{src}:step", "--state", "x=0:1"], capsys, out_dir,
                      "symseed's engine followed the step function to a raise of ValueError at "
                      f"{src}:{line_of(SHY, 'raise ValueError')} on the state (x=0.5), but run "
                      "on plain values it returned")
    assert len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("body,needle", [
    # float(x) and np.float32(x) are modelled (symseed.engine.libimpl); these are not
    ("return math.frexp(x)", "math.frexp(x)"),
    ("return {x: 1}", "{x: 1}"),
    ("return np.float16(x) * 2", "np.float16(x)"),
], ids=["frexp", "hash", "np.float16"])
def test_unsupported_construct_exit_2_names_file_and_line(capsys, tmp_path, body, needle):
    text = f"import math\nimport numpy as np\n\n\ndef step(x):\n    x = x + 1\n    {body}\n"
    src = _write(tmp_path, "unsupported", text)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    check_error([f"{src}:step", "--state", "x=0:1"], capsys, out_dir,
                f"unsupported construct at {src}:{line_of(text, needle)}: ")


NONDET = '''\
import numpy as np

RNG = np.random.default_rng()  # the step's own generator: not an input (random.random() is)


def step(x):
    if x > RNG.random():
        return 1
    return 0
'''


def test_non_deterministic_step_exit_2(capsys, tmp_path):
    src = _write(tmp_path, "nondet", NONDET)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    check_error([f"{src}:step", "--state", "x=0:1"], capsys, out_dir,
                "the step function is not deterministic")


def test_help_exits_0(capsys):
    with pytest.raises(SystemExit) as e:
        main(["partition", "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for flag in ("--state", "--action", "--env", "--max-paths", "--timeout", "--json"):
        assert flag in out
