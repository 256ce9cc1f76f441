"""Bad input to ``symseed partition``: one line on stderr naming the thing, the problem and the
value; exit 2; nothing written; checked before any analysis starts.

Every case here was a traceback, a wrong answer or a silent success before (issue 6).
"""

from __future__ import annotations

import os

import gymnasium as gym
import pytest

import symseed
from symseed.cli import main
from symseed.errors import UsageError

from symseed_testkit import REPO

SAFARI_ARGS = ["examples/safari.py:step", "--state", "p=-1.2:2.4", "--state", "v=-0.07:0.07",
               "--action", "a=0,1,2"]


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


def refused(argv, capsys, tmp_path, *fragments, json_arg=True):
    """Run ``symseed partition ARGV``: exit 2, exactly one line on stderr holding each fragment,
    nothing on stdout, and nothing left in ``tmp_path``."""
    before = sorted(os.listdir(tmp_path))
    extra = ["--json", str(tmp_path / "never.json")] if json_arg else []
    code = main(["partition", *argv, *extra, "--no-progress"])
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("symseed: error: "), err
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    assert sorted(os.listdir(tmp_path)) == before, "an error must write nothing"
    return lines[0]


def _src(tmp_path, name, text):
    d = tmp_path / "src"
    d.mkdir(exist_ok=True)
    p = d / f"{name}.py"
    p.write_text(text)
    return p


# --------------------------------------------------------------------------- option values


@pytest.mark.parametrize("option,value,fragment", [
    ("--solver-timeout", "inf", "--solver-timeout takes positive, finite seconds, got 'inf'"),
    ("--solver-timeout", "nan", "--solver-timeout takes positive, finite seconds, got 'nan'"),
    ("--solver-timeout", "1e12", "--solver-timeout takes at most 1000 seconds, got '1e12'"),
    ("--solver-timeout", "0", "--solver-timeout takes positive, finite seconds, got '0'"),
    ("--solver-timeout", "soon", "--solver-timeout takes seconds (a number), got 'soon'"),
    ("--timeout", "inf", "--timeout takes positive, finite seconds, got 'inf' (leave the option out for no limit)"),
    ("--seed", "-1", "--seed takes a whole number >= 0, got '-1'"),
    ("--seed", "1.5", "--seed takes a whole number, got '1.5'"),
])
def test_bad_option_values(capsys, tmp_path, option, value, fragment):
    refused([*SAFARI_ARGS, option, value], capsys, tmp_path, fragment)


@pytest.mark.parametrize("action,fragment", [
    ("a=1e400", "--action a values must be finite numbers, got '1e400' (it reads as inf)"),
    ("a=-1e400,0", "--action a values must be finite numbers, got '-1e400' (it reads as -inf)"),
    ("a=0,1,1", "--action a lists the value '1' twice (as 1 before): give each value once"),
    ("a=1,1.0", "--action a lists the value '1.0' twice (as 1 before): give each value once"),
])
def test_bad_enumerated_values(capsys, tmp_path, action, fragment):
    refused([SAFARI_ARGS[0], *SAFARI_ARGS[1:5], "--action", action], capsys, tmp_path, fragment)


def test_state_bound_1e400_is_infinite(capsys, tmp_path):
    refused(["examples/safari.py:step", "--state", "p=-1.2:1e400", "--state", "v=-0.07:0.07",
             "--action", "a=0,1,2"], capsys, tmp_path, "Bounds must be finite, got high=inf for 'p'")


def test_an_argparse_error_is_one_line(capsys, tmp_path):
    refused([*SAFARI_ARGS, "--max-paths", "many"], capsys, tmp_path,
            "argument --max-paths: invalid int value: 'many'", "(see 'symseed partition --help')")


# --------------------------------------------------------------------------- variables declared twice


TWO = "def step(x, y):\n    return 1 if x > y else 0\n"


def test_the_same_state_variable_twice(capsys, tmp_path):
    src = _src(tmp_path, "two", TWO)
    refused([f"{src}:step", "--state", "x=0:1", "--state", "x=0:1"], capsys, tmp_path / "src",
            "the variable 'x' is declared twice (--state and --state): give each variable once")


def test_a_state_and_an_action_of_the_same_name(capsys, tmp_path):
    src = _src(tmp_path, "two", TWO)
    refused([f"{src}:step", "--state", "x=0:1", "--action", "x=0,1"], capsys, tmp_path / "src",
            "the variable 'x' is declared twice (--state and --action)")


def test_an_env_state_narrowed_twice(capsys, tmp_path):
    refused(["--env", "CartPole-v1", "--state", "x=-1:1", "--state", "x=-0.5:0.5"], capsys, tmp_path,
            "the variable 'x' is declared twice")


def test_python_api_refuses_a_name_twice_and_a_value_twice():
    def f(x, a):
        return 1 if x > a else 0

    with pytest.raises(UsageError) as e:
        symseed.partition(f, state={"x": (0.0, 1.0)}, action={"x": [0, 1]})
    assert str(e.value) == "Variable names must be unique, got 'x' twice"
    with pytest.raises(UsageError) as e:
        symseed.partition(f, state={"x": (0.0, 1.0)}, action={"a": [0, 1, 1]})
    assert str(e.value) == "The enumerated variable 'a' lists the value 1 twice: give each value once"
    with pytest.raises(UsageError):
        symseed.partition(f, state={"x": (0.0, 1.0)}, action={"a": [0.5, 1, 1.0]})


# --------------------------------------------------------------------------- --json destinations


def test_json_naming_a_directory(capsys, tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    refused([*SAFARI_ARGS, "--json", str(d)], capsys, tmp_path,
            f"--json {str(d)!r} is a directory: give a file name", json_arg=False)
    assert os.listdir(d) == []


def test_json_in_an_unwritable_place(capsys, tmp_path):
    refused([*SAFARI_ARGS, "--json", "/proc/symseed-test.json"], capsys, tmp_path,
            "--json '/proc/symseed-test.json' cannot be written: cannot create a file in '/proc'",
            json_arg=False)


def test_json_empty_name(capsys, tmp_path):
    refused([*SAFARI_ARGS, "--json", ""], capsys, tmp_path,
            "--json needs a file name ('-' for stdout), got ''", json_arg=False)


# --------------------------------------------------------------------------- targets


def test_module_whose_own_import_fails(capsys, tmp_path, monkeypatch):
    _src(tmp_path, "needs_missing_dep", "import symseed_no_such_dependency\n\n\ndef step(x):\n    return x\n")
    monkeypatch.chdir(tmp_path / "src")
    monkeypatch.syspath_prepend(str(tmp_path / "src"))
    refused(["needs_missing_dep:step", "--state", "x=0:1"], capsys, tmp_path,
            "Importing 'needs_missing_dep' raised ModuleNotFoundError: No module named "
            "'symseed_no_such_dependency' (the module exists; one of its own imports failed)")


def test_module_that_is_missing_is_not_found(capsys, tmp_path):
    refused(["symseed_no_such_module:step", "--state", "x=0:1"], capsys, tmp_path,
            "Target module not found: 'symseed_no_such_module'")
    refused(["symseed.no_such_submodule:step", "--state", "x=0:1"], capsys, tmp_path,
            "Target module not found: 'symseed.no_such_submodule'")


def test_keyword_only_parameter(capsys, tmp_path):
    src = _src(tmp_path, "kwonly", "def step(x, *, y):\n    return 1 if x > y else 0\n")
    for decl in (["--state", "x=0:1"], ["--state", "x=0:1", "--state", "y=0:1"]):
        refused([f"{src}:step", *decl], capsys, tmp_path / "src",
                f"{src}:step has keyword-only parameter(s) without a default (y): symseed passes "
                "the declared variables positionally")


def test_keyword_only_parameter_with_a_default_is_fine(tmp_path):
    def step(x, *, y=0.5):
        return 1 if x > y else 0
    assert len(symseed.partition(step, state={"x": (0.0, 1.0)}).partitions) == 2


# --------------------------------------------------------------------------- environments


def _constructor_raises(**kwargs):
    raise RuntimeError("no display available")


@pytest.fixture(scope="module", autouse=True)
def _broken_envs():
    gym.register("symseed_test/MissingModule-v0", entry_point="symseed_no_such_module:Env")
    gym.register("symseed_test/RaisingConstructor-v0", entry_point=_constructor_raises)
    yield
    for i in ("symseed_test/MissingModule-v0", "symseed_test/RaisingConstructor-v0"):
        gym.registry.pop(i, None)


@pytest.mark.parametrize("argv,message", [
    pytest.param(["--env", "symseed_test/MissingModule-v0"],
                 "Environment 'symseed_test/MissingModule-v0': loading its entry point "
                 "'symseed_no_such_module:Env' raised ModuleNotFoundError: No module named 'symseed_no_such_module'",
                 id="whose-entry-point-module-is-missing"),
    pytest.param(["--env", "symseed_no_such_module:Foo-v0"],
                 "The module 'symseed_no_such_module' of the environment id 'symseed_no_such_module:Foo-v0' "
                 "was not found",
                 id="id-with-a-module-that-is-missing"),
    pytest.param(["--env", "symseed_test/RaisingConstructor-v0"],
                 "Creating the environment 'symseed_test/RaisingConstructor-v0' raised RuntimeError: "
                 "no display available",
                 id="constructor-that-raises"),
    pytest.param(["--env", "symseed/OfficeWorld1-v0", "--env-kwarg", "slip=2"],
                 "Creating the environment 'symseed/OfficeWorld1-v0' with slip=2 raised ValueError: "
                 "OfficeWorld1-v0: slip must be a probability in [0, 1], got 2",
                 id="constructor-that-rejects-a-value"),
])
def test_env_that_cannot_be_made(argv, message, capsys, tmp_path):
    """An entry point or a module that is missing, a constructor that raises or rejects a value."""
    refused(argv, capsys, tmp_path, message)


def test_env_id_with_a_module_whose_import_fails(capsys, tmp_path, monkeypatch):
    _src(tmp_path, "broken_env_module", "raise RuntimeError('registration failed')\n")
    monkeypatch.chdir(tmp_path / "src")
    monkeypatch.syspath_prepend(str(tmp_path / "src"))
    refused(["--env", "broken_env_module:Foo-v0"], capsys, tmp_path,
            "Importing 'broken_env_module', the module of the environment id 'broken_env_module:Foo-v0', "
            "raised RuntimeError: registration failed")


@pytest.mark.parametrize("env_id,kwarg,fragment", [
    ("symseed/OfficeWorld1-v0", "slip=abc",
     "--env-kwarg slip: 'symseed/OfficeWorld1-v0' expects a number for 'slip', default 0.2, got the text 'abc'"),
    ("symseed/OfficeWorld1-v0", "slip=True",
     "--env-kwarg slip: 'symseed/OfficeWorld1-v0' expects a number for 'slip', default 0.2, got True"),
    ("CartPole-v1", "sutton_barto_reward=1",
     "--env-kwarg sutton_barto_reward: 'CartPole-v1' expects True or False for 'sutton_barto_reward', "
     "default False, got 1"),
    ("CartPole-v1", "gravity=9.8",
     "--env-kwarg gravity: 'CartPole-v1' takes no keyword argument 'gravity' (its keywords: "
     "sutton_barto_reward, render_mode)"),
    ("Pendulum-v1", "g=fast",
     "--env-kwarg g: 'Pendulum-v1' expects a number for 'g', default 10.0, got the text 'fast'"),
])
def test_env_kwarg_of_the_wrong_type_or_name(capsys, tmp_path, env_id, kwarg, fragment):
    refused(["--env", env_id, "--env-kwarg", kwarg], capsys, tmp_path, fragment)


def test_env_kwarg_of_the_right_type_is_passed(tmp_path, capsys):
    path = tmp_path / "mc.json"
    code = main(["partition", "--env", "MountainCar-v0", "--env-kwarg", "goal_velocity=0.5",
                 "--max-paths", "1", "--json", str(path), "--quiet"])
    assert code == 1  # truncated at one partition: the environment was built and analysed
    assert path.exists()
