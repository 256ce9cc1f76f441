"""The SB3 hyperparameters of ``symseed/agents/configs/<algo>.yaml`` mapped onto the JAX
learners: rejax's PPO, DQN, SAC and TD3, and an A2C, each subclassed in
:mod:`symseed.agents.jax.algos` where Stable-Baselines3's semantics differ; :func:`build` maps
the YAML's SB3 arguments onto them. Where an SB3 argument is not given, SB3's own default is
used (:data:`SB3_DEFAULTS`), not rejax's. The mapping, per algorithm (SB3 name -> what the JAX
learner does):

Every algorithm
    ``n_envs`` -> ``num_envs`` (vmapped environments per run); ``learning_rate`` -> Adam (RMSprop
    for A2C's ``use_rms_prop``) learning rate; ``lin_<x>`` -> a linear schedule from x to 0 over the
    budget, stepped once per rollout as SB3's progress (PPO/A2C) or per update (off-policy);
    ``gamma``; ``policy_kwargs.net_arch`` -> hidden layers (a list, or a dict with equal ``pi`` and
    ``vf``/``qf``) with SB3's default activations (tanh for PPO/A2C, relu for DQN/SAC/TD3) and
    SB3's default sizes (64-64 PPO/A2C/DQN, 256-256 SAC, 400-300 TD3); ``max_grad_norm`` -> clip by
    global norm (per network: SB3 clips actor and critic jointly in PPO/A2C, where they share an
    optimizer; here each network has its own optimizer of the same settings).
    Not mapped (ignored, stated): ``policy`` (always an MLP on the observation), ``use_sde`` /
    ``sde_sample_freq`` (no state-dependent exploration: a state-independent Gaussian),
    ``policy_kwargs.log_std_init`` / ``ortho_init`` (flax's default initialisation, log std 0).
    Truncation at the time limit is treated as termination (no bootstrapping from the last
    state; SB3 bootstraps there).
PPO (rejax PPO)
    ``n_steps`` -> ``num_steps``; ``batch_size`` -> ``num_minibatches = n_envs n_steps /
    batch_size`` (must divide; a batch_size of the rollout or more is one minibatch, the whole
    rollout, as SB3 samples it); ``n_epochs`` -> ``num_epochs``; ``gae_lambda``; ``clip_range`` ->
    ``clip_eps`` (``lin_`` scheduled as SB3); ``clip_range_vf`` (None: no value clipping, as SB3;
    rejax always clips); ``ent_coef``; ``vf_coef`` (SB3's value loss, mean squared error, not
    rejax's half of it); ``normalize_advantage`` (per minibatch, as SB3). Adam eps 1e-5 (SB3's).
A2C (ours: PPO with one epoch over one minibatch, the loss ``-A log pi`` without ratio or clip)
    ``n_steps``; ``gae_lambda`` (SB3 default 1.0); ``ent_coef``; ``vf_coef``;
    ``normalize_advantage`` (default False); ``use_rms_prop`` (default True: RMSprop decay 0.99,
    eps ``rms_prop_eps`` = 1e-5 outside the square root, as torch) else Adam.
DQN (rejax DQN; its own ``train_iteration``)
    ``train_freq`` env steps per env, then ``gradient_steps`` updates (-1: as many as steps);
    ``learning_starts`` (uniform random actions before, no updates until past it);
    ``batch_size``; ``buffer_size`` (capped at the budget: identical while it never fills);
    uniform sampling with replacement (SB3's; rejax samples without); Huber loss (SB3's
    smooth L1; rejax: squared); vanilla DQN target (SB3; rejax: double DQN);
    ``target_update_interval`` env steps with ``tau`` (polyak ``1 - tau``), checked after each
    collection, before its updates; ``exploration_fraction``, ``exploration_initial_eps``,
    ``exploration_final_eps`` (linear over ``int(fraction x budget)`` steps; under one step, the
    final value after step 0, as SB3); ``max_grad_norm`` (default 10).
SAC (rejax SAC; its own ``train_iteration``)
    ``train_freq``, ``gradient_steps``, ``learning_starts`` (uniform actions before),
    ``batch_size``, ``buffer_size``, ``tau``, ``target_update_interval`` as for DQN; ``ent_coef``:
    ``auto`` (learned, initial 1) / ``auto_<x>`` (learned, initial x) / a number (fixed);
    ``target_entropy`` (``auto``: -dim A). Update order as rejax (actor, critic, alpha; SB3:
    alpha, critic, actor). Log std clipped to [-10, 2] (rejax; SB3 [-20, 2]).
TD3 (rejax TD3)
    ``train_freq`` must be 1 (rejax's structure: one env step per critic update);
    ``gradient_steps`` -> critic updates per step; ``policy_delay``; ``learning_starts``
    (uniform actions before); ``noise_type``/``noise_std`` -> Gaussian exploration noise of
    std ``noise_std`` x half the action range (SB3 adds it in the [-1, 1] scaled space;
    ``ornstein-uhlenbeck`` is approximated by Gaussian noise of the same std); no
    ``noise_type``: no exploration noise (SB3's default); ``target_policy_noise`` and
    ``target_noise_clip`` likewise scaled by half the range; ``tau``; ``batch_size``,
    ``buffer_size`` as DQN.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from symseed.agents.jax.algos import SB3DQN, SB3PPO, SB3SAC, SB3TD3, JaxAlgorithm
from symseed.errors import UsageError

if TYPE_CHECKING:
    from symseed.agents.jax.ports import RecordingEnv, RecParams

#: SB3's defaults of the arguments the JAX learners use (stable-baselines3 2.x)
SB3_DEFAULTS: dict[str, dict[str, Any]] = {
    "ppo": {"learning_rate": 3e-4, "n_steps": 2048, "batch_size": 64, "n_epochs": 10,
            "gamma": 0.99, "gae_lambda": 0.95, "clip_range": 0.2, "clip_range_vf": None,
            "normalize_advantage": True, "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5,
            "n_envs": 1, "net_arch": [64, 64]},
    "a2c": {"learning_rate": 7e-4, "n_steps": 5, "gamma": 0.99, "gae_lambda": 1.0,
            "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5, "rms_prop_eps": 1e-5,
            "use_rms_prop": True, "normalize_advantage": False, "n_envs": 1,
            "net_arch": [64, 64]},
    "dqn": {"learning_rate": 1e-4, "buffer_size": 1_000_000, "learning_starts": 100,
            "batch_size": 32, "tau": 1.0, "gamma": 0.99, "train_freq": 4, "gradient_steps": 1,
            "target_update_interval": 10000, "exploration_fraction": 0.1,
            "exploration_initial_eps": 1.0, "exploration_final_eps": 0.05,
            "max_grad_norm": 10.0, "n_envs": 1, "net_arch": [64, 64]},
    "sac": {"learning_rate": 3e-4, "buffer_size": 1_000_000, "learning_starts": 100,
            "batch_size": 256, "tau": 0.005, "gamma": 0.99, "train_freq": 1,
            "gradient_steps": 1, "ent_coef": "auto", "target_update_interval": 1,
            "target_entropy": "auto", "n_envs": 1, "net_arch": [256, 256]},
    "td3": {"learning_rate": 1e-3, "buffer_size": 1_000_000, "learning_starts": 100,
            "batch_size": 256, "tau": 0.005, "gamma": 0.99, "train_freq": 1,
            "gradient_steps": 1, "policy_delay": 2, "target_policy_noise": 0.2,
            "target_noise_clip": 0.5, "noise_type": None, "noise_std": 0.1, "n_envs": 1,
            "net_arch": [400, 300]},
}
#: hyperparameters accepted but not mapped (module docstring)
IGNORED = ("policy", "use_sde", "sde_sample_freq", "use_sde_at_warmup", "stats_window_size",
           "optimize_memory_usage", "replay_buffer_class", "replay_buffer_kwargs",
           "handle_timeout_termination", "verbose", "tensorboard_log", "device")
_IGNORED_POLICY_KWARGS = ("log_std_init", "ortho_init", "squash_output", "full_std",
                          "use_expln")


# -- building from the YAML hyperparameters ----------------------------------------------------

def _net_arch(algo: str, hyper: dict[str, Any]) -> tuple[int, ...]:
    pk = dict(hyper.get("policy_kwargs") or {})
    arch = pk.get("net_arch", SB3_DEFAULTS[algo]["net_arch"])
    def layers(v: object) -> bool:
        return isinstance(v, (list, tuple)) and all(
            isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in v)

    if isinstance(arch, dict) and arch and all(layers(v) for v in arch.values()):
        sizes = {k: tuple(v) for k, v in arch.items()}
        if len(set(sizes.values())) != 1:
            raise UsageError(f"impl 'jax' {algo}: policy_kwargs.net_arch {arch} has different "
                             "actor and critic layers; the JAX learners need one list")
        return next(iter(sizes.values()))
    if not layers(arch):
        raise UsageError(f"impl 'jax' {algo}: policy_kwargs.net_arch must be a list of positive "
                         f"integers, got {arch!r}")
    return tuple(arch)


def _schedule(algo: str, name: str, value: object) -> tuple[float, bool]:
    """(value, is linear) of an SB3 number or ``lin_<x>``."""
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            return float(value[4:]), True
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UsageError(f"impl 'jax' {algo}: {name} must be a number or 'lin_<number>', "
                         f"got {value!r}")
    return float(value), False


def _int(algo: str, h: dict[str, Any], name: str, minimum: int = 1) -> int:
    v = h[name]
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise UsageError(f"impl 'jax' {algo}: {name} must be an integer >= {minimum}, got {v!r}")
    return int(v)


def effective(algo: str, hyperparams: dict[str, Any]) -> dict[str, Any]:
    """The run's hyperparameters over SB3's defaults; unknown keys are a UsageError."""
    if algo not in SB3_DEFAULTS:
        raise UsageError(f"impl 'jax' has no {algo!r}; it has {', '.join(SB3_DEFAULTS)}")
    h = dict(SB3_DEFAULTS[algo])
    known = set(h) | set(IGNORED) | {"policy_kwargs"}
    if algo == "td3":
        known |= {"noise_type", "noise_std"}
    unknown = sorted(set(hyperparams) - known)
    if unknown:
        raise UsageError(f"impl 'jax' {algo}: hyperparameter {unknown[0]!r} has no JAX "
                         f"mapping; known: {', '.join(sorted(known - set(IGNORED)))}")
    h.update(hyperparams)
    if not isinstance(h.get("policy_kwargs") or {}, dict):
        raise UsageError(f"impl 'jax' {algo}: policy_kwargs must be a mapping such as "
                         f"{{'net_arch': [64, 64]}}, got {h['policy_kwargs']!r}")
    pk = dict(h.get("policy_kwargs") or {})
    bad = sorted(set(pk) - {"net_arch", *_IGNORED_POLICY_KWARGS})
    if bad:
        raise UsageError(f"impl 'jax' {algo}: policy_kwargs.{bad[0]} has no JAX mapping")
    return h


def steps_per_iteration(algo: str, hyperparams: dict[str, Any]) -> int:
    """Env steps of one training iteration over all environments (the learner's
    ``steps_per_iteration``): the grain of the evaluation schedule (symseed.agents.jax.train)."""
    h = effective(algo, hyperparams)
    return _int(algo, h, "n_envs") * _int(algo, h, ITERATION_KEY[algo])


#: the hyperparameter that sets one training iteration's steps per environment
ITERATION_KEY = {"ppo": "n_steps", "a2c": "n_steps", "dqn": "train_freq", "sac": "train_freq",
                 "td3": "policy_delay"}


def build(algo: str, env: RecordingEnv, env_params: RecParams, hyperparams: dict[str, Any],
          budget_steps: int) -> JaxAlgorithm:
    """The rejax algorithm of ``algo`` on ``env`` from SB3 hyperparameters (module doc)."""
    h = effective(algo, hyperparams)
    hidden = _net_arch(algo, h)
    n_envs = _int(algo, h, "n_envs")
    lr, lin_lr = _schedule(algo, "learning_rate", h["learning_rate"])
    common: dict[str, Any] = {"env": env, "env_params": env_params,
                              "total_timesteps": int(budget_steps), "gamma": float(h["gamma"]),
                              "learning_rate": lr, "lin_lr": lr if lin_lr else None,
                              "skip_initial_evaluation": True}
    if algo in ("ppo", "a2c"):
        return _on_policy(algo, h, common, n_envs, hidden)
    buffer = min(_int(algo, h, "buffer_size"), int(budget_steps) + n_envs)
    offp = {"num_envs": n_envs, "buffer_size": buffer, "batch_size": _int(algo, h, "batch_size"),
            "polyak": 1.0 - float(h["tau"])}
    starts = _int(algo, h, "learning_starts", 0)
    if algo == "dqn":
        return _dqn(h, common, offp, n_envs, starts, hidden)
    if algo == "sac":
        return _sac(h, common, offp, n_envs, starts, hidden)
    return _td3(h, common, offp, starts, hidden, env, env_params)


def _on_policy(algo: str, h: dict[str, Any], common: dict[str, Any], n_envs: int,
               hidden: tuple[int, ...]) -> SB3PPO:
    """PPO, or A2C (PPO with one epoch over one minibatch and A2C's loss)."""
    n_steps = _int(algo, h, "n_steps")
    if algo == "ppo":
        rollout = n_envs * n_steps
        batch = min(_int(algo, h, "batch_size"), rollout)  # SB3: one minibatch, the rollout
        if rollout % batch:
            raise UsageError(f"impl 'jax' ppo: batch_size {batch} must divide n_envs x "
                             f"n_steps = {rollout} (or be at least it)")
        clip, lin_clip = _schedule(algo, "clip_range", h["clip_range"])
        extra = {"num_epochs": _int(algo, h, "n_epochs"),
                 "num_minibatches": rollout // batch, "clip_eps": clip,
                 "lin_clip": lin_clip,
                 "clip_vf": None if h["clip_range_vf"] is None else float(h["clip_range_vf"])}
    else:
        extra = {"num_epochs": 1, "num_minibatches": 1, "a2c": True,
                 "rms_prop": bool(h["use_rms_prop"]), "rms_prop_eps": float(h["rms_prop_eps"])}
    mgn = h["max_grad_norm"]
    made: SB3PPO = SB3PPO.create(
        **common, num_envs=n_envs, num_steps=n_steps, gae_lambda=float(h["gae_lambda"]),
        ent_coef=float(h["ent_coef"]), vf_coef=float(h["vf_coef"]),
        normalize_advantage=bool(h["normalize_advantage"]),
        grad_norm=None if mgn is None else float(mgn),
        agent_kwargs={"activation": "tanh", "hidden_layer_sizes": hidden}, **extra)
    return made


def _cadence(algo: str, h: dict[str, Any], n_envs: int) -> tuple[int, int]:
    """SB3's ``train_freq`` and ``gradient_steps`` (-1: as many as the steps collected)."""
    tf = _int(algo, h, "train_freq")
    gs = int(h["gradient_steps"])
    return tf, (tf * n_envs if gs == -1 else gs)


def _dqn(h: dict[str, Any], common: dict[str, Any], offp: dict[str, Any], n_envs: int,
         starts: int, hidden: tuple[int, ...]) -> SB3DQN:
    tf, gs = _cadence("dqn", h, n_envs)
    if gs < 1:
        raise UsageError(f"impl 'jax' dqn: gradient_steps must be >= 1 or -1, got {gs}")
    made: SB3DQN = SB3DQN.create(
        **common, **offp, train_freq=tf, gradient_steps=gs, learning_starts=starts,
        fill_buffer=starts, target_update_freq=_int("dqn", h, "target_update_interval"),
        eps_start=float(h["exploration_initial_eps"]),
        eps_end=float(h["exploration_final_eps"]),
        exploration_fraction=float(h["exploration_fraction"]),
        grad_norm=None if h["max_grad_norm"] is None else float(h["max_grad_norm"]),
        hidden_layer_sizes=hidden)
    return made


def _sac(h: dict[str, Any], common: dict[str, Any], offp: dict[str, Any], n_envs: int,
         starts: int, hidden: tuple[int, ...]) -> SB3SAC:
    tf, gs = _cadence("sac", h, n_envs)
    ent = h["ent_coef"]
    fixed, initial = None, 1.0
    if isinstance(ent, str) and ent.startswith("auto"):
        initial = float(ent[5:]) if ent.startswith("auto_") else 1.0
    elif isinstance(ent, (int, float)) and not isinstance(ent, bool) and ent > 0:
        fixed = float(ent)
    else:
        raise UsageError(f"impl 'jax' sac: ent_coef must be 'auto', 'auto_<x>' or a "
                         f"positive number, got {ent!r}")
    if h["target_entropy"] != "auto":
        raise UsageError("impl 'jax' sac: only target_entropy 'auto' (-dim A) is mapped")
    made: SB3SAC = SB3SAC.create(
        **common, **offp, train_freq=tf, gradient_steps=gs, learning_starts=starts,
        fill_buffer=starts, target_update_freq=1, fixed_alpha=fixed, initial_alpha=initial,
        hidden_layer_sizes=hidden, agent_kwargs={"activation": "relu"})
    return made


def _td3(h: dict[str, Any], common: dict[str, Any], offp: dict[str, Any], starts: int,
         hidden: tuple[int, ...], env: RecordingEnv, env_params: RecParams) -> SB3TD3:
    if _int("td3", h, "train_freq") != 1:
        raise UsageError("impl 'jax' td3: train_freq must be 1 (one env step per critic update, "
                         "rejax's TD3); use impl 'sb3' for other values")
    space = env.action_space(env_params)
    half = float(np.max((np.asarray(space.high) - np.asarray(space.low)) / 2))
    noise = h.get("noise_type")
    if noise not in (None, "normal", "ornstein-uhlenbeck"):
        raise UsageError(f"impl 'jax' td3: noise_type must be 'normal' or 'ornstein-uhlenbeck', "
                         f"got {noise!r}")
    expl = 0.0 if noise is None else float(h["noise_std"]) * half
    made: SB3TD3 = SB3TD3.create(
        **common, **offp, fill_buffer=starts, num_epochs=_int("td3", h, "gradient_steps"),
        policy_delay=_int("td3", h, "policy_delay"), exploration_noise=expl,
        target_noise=float(h["target_policy_noise"]) * half,
        target_noise_clip=float(h["target_noise_clip"]) * half, target_update_freq=1,
        hidden_layer_sizes=hidden)
    return made
