"""The ranges of the deep learners' hyperparameters (DQN, PPO, A2C, SAC, TD3; SB3 and JAX alike).

Stable-Baselines3 checks few of its constructor arguments (a negative learning rate fails deep
in torch, ``n_envs = 0`` as an IndexError, ``gamma = 5`` not at all) and the JAX learners check
fewer (a negative learning rate trains by gradient ascent). :func:`check_deep_hyperparams`
refuses, before any work, a value outside the range its meaning allows, naming the key, the
range and the value. Keys it does not list are left to the learner.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from symseed.errors import UsageError

#: most environments one run steps together (a vector env of n copies; each holds its state)
MAX_N_ENVS = 4096
#: most environment steps an on-policy rollout holds at once (``n_envs x n_steps``)
MAX_ROLLOUT = 1_000_000
#: most transitions an off-policy replay buffer holds (``buffer_size``)
MAX_BUFFER = 10_000_000
#: most samples one gradient step takes (``batch_size``)
MAX_BATCH_SIZE = 1_000_000
#: most passes over one rollout (``n_epochs``) and most gradient steps after one collection
#: (``gradient_steps``): beyond them a run does no more than repeat itself for hours
MAX_EPOCHS = 1_000
MAX_GRADIENT_STEPS = 1_000
#: hidden layers of a network (``policy_kwargs.net_arch``): at most this wide, this many, and
#: this many weights between consecutive hidden layers in all (100 M float32 weights: 400 MB per
#: copy, and an optimizer keeps several)
MAX_LAYER_WIDTH = 10_000
MAX_LAYERS = 100
MAX_HIDDEN_WEIGHTS = 100_000_000
#: TD3's ``policy_delay``: critic updates per actor update
MAX_POLICY_DELAY = 1_000
#: SB3's ``n_steps`` where the package YAML gives none
_SB3_N_STEPS = {"ppo": 2048, "a2c": 5}
_POLICIES = ("MlpPolicy", "CnnPolicy", "MultiInputPolicy")

#: whether a hyperparameter's value (as the YAML or the user gave it) is in its range
Test = Callable[[object], bool]


def _real(v: object) -> float | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    x = float(v)
    return x if math.isfinite(x) else None


def _schedule(v: object) -> float | None:
    """A number, or the initial value of an rl-zoo3 linear schedule ``lin_<x>``."""
    if isinstance(v, str) and v.startswith("lin_"):
        try:
            x = float(v[4:])
        except ValueError:
            return None
        return x if math.isfinite(x) else None
    return _real(v)


def _positive(v: object) -> bool:
    x = _schedule(v)
    return x is not None and x > 0


def _non_negative(v: object) -> bool:
    x = _real(v)
    return x is not None and x >= 0


def _unit(v: object) -> bool:
    x = _real(v)
    return x is not None and 0 <= x <= 1


def _half_open_unit(v: object) -> bool:
    x = _real(v)
    return x is not None and 0 < x <= 1


def _count(minimum: int, maximum: int | None = None) -> Test:
    def ok(v: object) -> bool:
        return (isinstance(v, int) and not isinstance(v, bool) and v >= minimum
                and (maximum is None or v <= maximum))
    return ok


def _ent_coef(v: object) -> bool:  # SAC: "auto" or "auto_<initial>" learns it
    if isinstance(v, str) and (v == "auto" or v.startswith("auto_")):
        return v == "auto" or _positive(_float_or_none(v[5:]))
    return _non_negative(v)


def _float_or_none(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _train_freq(v: object) -> bool:  # n, or (n, "step" | "episode")
    if isinstance(v, (list, tuple)):
        return len(v) == 2 and _count(1)(v[0]) and v[1] in ("step", "episode")
    return _count(1)(v)


def _gradient_steps(v: object) -> bool:  # -1: as many as the environment steps
    return (v == -1 and not isinstance(v, bool)) or _count(1, MAX_GRADIENT_STEPS)(v)


def _boolean(v: object) -> bool:
    return isinstance(v, bool)


def _target_entropy(v: object) -> bool:  # SAC: "auto" (-dim A) or a number
    return v == "auto" or _real(v) is not None


def _optional(test: Test) -> Test:
    return lambda v: v is None or test(v)


#: key -> (test, wording of the range)
RANGES: dict[str, tuple[Test, str]] = {
    "learning_rate": (_positive, "a positive number or 'lin_<positive number>'"),
    "clip_range": (_positive, "a positive number or 'lin_<positive number>'"),
    "clip_range_vf": (_optional(_positive), "null or a positive number"),
    "gamma": (_unit, "a discount in [0, 1]"),
    "gae_lambda": (_unit, "a number in [0, 1]"),
    "tau": (_half_open_unit, "a soft-update factor in (0, 1]"),
    "exploration_fraction": (_unit, "a fraction in [0, 1]"),
    "exploration_initial_eps": (_unit, "a probability in [0, 1]"),
    "exploration_final_eps": (_unit, "a probability in [0, 1]"),
    "ent_coef": (_ent_coef, "a number >= 0 (or, for sac, 'auto' / 'auto_<positive number>')"),
    "vf_coef": (_non_negative, "a number >= 0"),
    "max_grad_norm": (_optional(_positive), "a positive number"),
    "noise_std": (_non_negative, "a number >= 0"),
    "rms_prop_eps": (_positive, "a positive number"),
    "n_envs": (_count(1, MAX_N_ENVS), f"a whole number in 1..{MAX_N_ENVS:,}"),
    "n_steps": (_count(1), "a positive whole number"),  # n_envs x n_steps: MAX_ROLLOUT
    "batch_size": (_count(1, MAX_BATCH_SIZE), f"a whole number in 1..{MAX_BATCH_SIZE:,}"),
    "n_epochs": (_count(1, MAX_EPOCHS), f"a whole number in 1..{MAX_EPOCHS:,}"),
    "buffer_size": (_count(1, MAX_BUFFER), f"a whole number in 1..{MAX_BUFFER:,}"),
    "target_update_interval": (_count(1), "a positive whole number"),
    "learning_starts": (_count(0), "a whole number >= 0"),
    "train_freq": (_train_freq, "a positive whole number, or [n, 'step' | 'episode']"),
    "gradient_steps": (_gradient_steps, f"a whole number in 1..{MAX_GRADIENT_STEPS:,}, or -1"),
    "policy_delay": (_count(1, MAX_POLICY_DELAY), f"a whole number in 1..{MAX_POLICY_DELAY:,}"),
    "target_policy_noise": (_non_negative, "a number >= 0"),
    "target_noise_clip": (_non_negative, "a number >= 0"),
    "target_entropy": (_target_entropy, "'auto' or a finite number"),
    "normalize_advantage": (_boolean, "true or false"),
    "use_rms_prop": (_boolean, "true or false"),
    "use_sde": (_boolean, "true or false"),
    "use_sde_at_warmup": (_boolean, "true or false"),
    "optimize_memory_usage": (_boolean, "true or false"),
}


def check_deep_hyperparams(algo: str, hyperparams: dict[str, Any], impl: str = "sb3") -> None:
    """UsageError naming the first hyperparameter outside its range (:data:`RANGES`)."""
    prefix = f"impl 'jax' {algo}" if impl == "jax" else algo
    for key, value in hyperparams.items():
        if key == "policy" and impl != "jax":
            if value not in _POLICIES:
                raise UsageError(f"{prefix}: hyperparameter 'policy' must be one of "
                                 f"{', '.join(_POLICIES)}, got {value!r}")
            continue
        rule = RANGES.get(key)
        if rule is not None and not rule[0](value):
            raise UsageError(f"{prefix}: hyperparameter {key!r} must be {rule[1]}, got {value!r}")
    arch = (hyperparams.get("policy_kwargs") or {})
    arch = arch.get("net_arch") if isinstance(arch, dict) else None
    if arch is not None and not _net_arch(arch):
        raise UsageError(f"{prefix}: hyperparameter policy_kwargs.net_arch must be a list of "
                         f"positive whole numbers (the hidden layers), or a mapping of such "
                         f"lists (pi, vf, qf), got {arch!r}")
    if arch is not None:
        problem = _net_arch_size(arch)
        if problem:
            raise UsageError(f"{prefix}: hyperparameter policy_kwargs.net_arch {problem}, got "
                             f"{arch!r}")
    if algo in _SB3_N_STEPS:
        n_envs, n_steps = hyperparams.get("n_envs", 1), hyperparams.get("n_steps",
                                                                         _SB3_N_STEPS[algo])
        if n_envs * n_steps > MAX_ROLLOUT:
            raise UsageError(f"{prefix}: hyperparameters n_envs x n_steps (the rollout held at "
                             f"once) must be at most {MAX_ROLLOUT:,} steps, got {n_envs!r} x "
                             f"{n_steps!r}")


def _net_arch(v: object) -> bool:
    """A list of positive whole numbers, or a mapping of such lists."""
    def layers(x: object) -> bool:
        return isinstance(x, (list, tuple)) and all(_count(1)(n) for n in x)
    if isinstance(v, dict):
        return bool(v) and all(layers(x) for x in v.values())
    return layers(v)


def _net_arch_size(v: object) -> str:
    """What makes a well-formed ``net_arch`` too large to hold ('' when nothing does)."""
    groups: list[Any] = list(v.values()) if isinstance(v, dict) else [v]
    for layers in groups:  # lists of positive whole numbers (_net_arch checked)
        widths = [int(n) for n in layers]
        if max(widths, default=0) > MAX_LAYER_WIDTH:
            return f"must have layers at most {MAX_LAYER_WIDTH:,} wide"
        if len(widths) > MAX_LAYERS:
            return f"must have at most {MAX_LAYERS} hidden layers ({len(widths)} given)"
        weights = sum(a * b for a, b in zip(widths, widths[1:]))
        if weights > MAX_HIDDEN_WEIGHTS:
            return (f"must have at most {MAX_HIDDEN_WEIGHTS:,} weights between its hidden "
                    f"layers ({weights:,} given)")
    return ""
