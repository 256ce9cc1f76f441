"""Issue 17, class 1 (crash on normal use): any ``--env-kwarg`` for CartPole-v1 (even
``render_mode='rgb_array'`` or ``sutton_barto_reward=True``) made ``train --algo q-learning``
fail with "state variable 'theta_dot' = 3.62 is outside [-3.5, 3.5]": with keyword arguments
the tabular learners step Gymnasium instances, which were set to each state the environment
had reached, validated against the seeding bounds that CartPole's velocities leave. A state the
environment reached is now written as it is (still checked for shape and finiteness)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

from symseed.cli import main
from symseed.envs import set_state
from symseed.errors import EnvStateError


@pytest.mark.parametrize("algo", ["q-learning", "cat-rl"])
def test_tabular_training_with_an_env_kwarg(algo: str, tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "run"
    assert main(["train", "--env", "CartPole-v1", "--algo", algo, "--p-seed", "0",
                 "--episodes", "64", "--seed", "0", "--env-kwarg", "sutton_barto_reward=True",
                 "--out", str(out), "--no-progress"]) == 0, capsys.readouterr().err
    assert (out / "run.json").is_file()


def test_a_reached_state_past_the_bounds_is_written_as_it_is() -> None:
    env = gym.make("CartPole-v1")
    env.reset(seed=0)
    with pytest.raises(EnvStateError, match="'theta_dot' = 3.7 is outside"):
        set_state(env, [0.0, 0.0, 0.0, 3.7])  # a start or a seed: inside the bounds
    set_state(env, [0.0, 0.0, 0.0, 3.7], bounds=False)
    assert env.unwrapped.state[3] == 3.7
    with pytest.raises(EnvStateError, match="not a finite number"):
        set_state(env, [0.0, 0.0, 0.0, math.nan], bounds=False)
    with pytest.raises(EnvStateError, match="must have 4 values"):
        set_state(env, [0.0, 0.0, 0.0], bounds=False)


@pytest.mark.skipif(importlib.util.find_spec("rejax") is None, reason="needs the [jax] extra")
def test_the_jax_ports_take_gymnasiums_time_limit() -> None:
    """``--impl jax --env-kwarg max_episode_steps=50`` (what every other learner takes) was
    refused with "unknown environment arguments ['max_episode_steps'] for the JAX port (known:
    max_steps_in_episode)", and ``max_steps_in_episode=50`` by ``gymnasium.make``: no time
    limit could be set on the JAX learners. The port now reads Gymnasium's name."""
    from symseed.agents.jax.ports import make_port
    from symseed.errors import UsageError

    assert make_port("Pendulum-v1", {"max_episode_steps": 7}).max_steps == 7
    assert make_port("Pendulum-v1").max_steps == 200
    for bad in (0, 2.5, "abc", True):
        with pytest.raises(UsageError, match="max_episode_steps must be a whole number >= 1"):
            make_port("Pendulum-v1", {"max_episode_steps": bad})
