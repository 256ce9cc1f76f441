"""rejax's PPO, DQN, SAC and TD3, and an A2C, each subclassed where Stable-Baselines3's
semantics differ (and only there): the classes that :func:`symseed.agents.jax.hyperparams.build`
configures from the SB3 hyperparameters of ``symseed/agents/configs/<algo>.yaml`` (the mapping,
per algorithm, is in :mod:`symseed.agents.jax.hyperparams`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar

import jax
import jax.numpy as jnp
import numpy as np
import optax
from flax import linen as nn, struct
from flax.core.frozen_dict import FrozenDict
from flax.training.train_state import TrainState
from rejax import DQN, PPO, SAC, TD3
from rejax.algos.algorithm import register_init
from rejax.buffers import Minibatch, ReplayBuffer
from rejax.networks import (
    DeterministicPolicy,
    DiscretePolicy,
    DiscreteQNetwork,
    GaussianPolicy,
    QNetwork,
    SquashedGaussianPolicy,
    VNetwork,
)

if TYPE_CHECKING:
    from symseed.agents.jax.ports import GymnaxSpace

#: rejax's training state of an algorithm: a flax struct dataclass whose fields the algorithm's
#: initialisers (``register_init``) make at run time (rejax ships no types)
RejaxState = Any
#: a pytree of arrays: network parameters, a minibatch of transitions
PyTree = Any
#: a learning rate that changes with the update count (optax's ``Schedule``)
Schedule = Callable[[jax.Array], jax.Array]

# -- helpers -----------------------------------------------------------------------------------

def adam_tx(lr: float | Schedule, max_grad_norm: float | None,
            eps: float = 1e-8) -> optax.GradientTransformation:
    clip = optax.clip_by_global_norm(max_grad_norm) if max_grad_norm is not None else \
        optax.identity()
    return optax.chain(clip, optax.adam(learning_rate=lr, eps=eps))


class UniformReplayBuffer(ReplayBuffer):
    """rejax's buffer, sampled uniformly with replacement (SB3's ReplayBuffer.sample)."""

    def sample(self, num: int, rng: jax.Array) -> Minibatch:
        idx = jax.random.randint(rng, (num,), 0, jnp.maximum(self.num_entries, 1))
        return jax.tree.map(lambda arr: arr[idx], self.data)


class _Cadence:
    """One training iteration: ``ITERATION_FIELD`` env steps on each of ``num_envs``
    environments (the field of :data:`symseed.agents.jax.hyperparams.ITERATION_KEY`)."""

    ITERATION_FIELD: ClassVar[str]

    if TYPE_CHECKING:  # rejax's fields
        total_timesteps: int
        num_envs: int

    @property
    def steps_per_iteration(self) -> int:
        return self.num_envs * self.env_steps_per_iteration

    @property
    def env_steps_per_iteration(self) -> int:
        steps: int = getattr(self, self.ITERATION_FIELD)
        return steps


class _Uniform:
    """Off-policy mixin: the uniform replay buffer."""

    if TYPE_CHECKING:  # provided by rejax's ReplayBufferMixin and Algorithm
        buffer_size: int
        obs_space: GymnaxSpace
        action_space: GymnaxSpace

    @register_init
    def initialize_replay_buffer(self, rng: jax.Array) -> dict[str, Any]:
        buf = UniformReplayBuffer.empty(self.buffer_size, self.obs_space, self.action_space)
        return {"replay_buffer": buf}


def _pick(ts: RejaxState, fields: tuple[str, ...]) -> tuple[PyTree, ...]:
    return tuple(getattr(ts, f) for f in fields)


def _changing(out: RejaxState, inner: RejaxState, fields: tuple[str, ...]) -> tuple[PyTree, ...]:
    """``fields`` of ``out``, checked (at trace time) to be all that ``out`` changed of
    ``inner``: a field the update changed outside them would be silently dropped."""
    for f in dataclasses.fields(inner):
        if f.name not in fields and getattr(out, f.name) is not getattr(inner, f.name):
            raise AssertionError(f"the update changed {f.name!r}, not carried ({fields})")
    return _pick(out, fields)


def gated_updates(start: jax.Array, n: int, update: Callable[[RejaxState], RejaxState],
                  ts: RejaxState, fields: tuple[str, ...]) -> RejaxState:
    """``n`` times ``ts = update(ts)`` where ``start`` holds, else ``ts``; ``update`` may change
    only ``fields`` of the train state, and only they pass through the branch. Under vmap a
    cond is a select of both branches' outputs: passing the whole state would copy the replay
    buffer (TD3 on Mountain Car Continuous: 16 lanes x 300K transitions, 134 MB) at every
    update step. The same values as the cond over the whole state."""
    def body(_: int, carry: tuple[PyTree, ...]) -> tuple[PyTree, ...]:
        inner = ts.replace(**dict(zip(fields, carry, strict=True)))
        return _changing(update(inner), inner, fields)

    carry = jax.lax.cond(start, lambda c: jax.lax.fori_loop(0, n, body, c), lambda c: c,
                         _pick(ts, fields))
    return ts.replace(**dict(zip(fields, carry, strict=True)))


# -- PPO and A2C -------------------------------------------------------------------------------

class SB3PPO(_Cadence, PPO):
    """rejax PPO with SB3's value loss, clip schedule, global-norm clipping and (``a2c``) A2C."""

    ITERATION_FIELD = "num_steps"

    a2c: bool = struct.field(pytree_node=False, default=False)
    lin_lr: float | None = struct.field(pytree_node=False, default=None)
    lin_clip: bool = struct.field(pytree_node=False, default=False)
    clip_vf: float | None = struct.field(pytree_node=False, default=None)
    normalize_advantage: bool = struct.field(pytree_node=False, default=True)
    rms_prop: bool = struct.field(pytree_node=False, default=False)
    rms_prop_eps: float = struct.field(pytree_node=False, default=1e-5)
    grad_norm: float | None = struct.field(pytree_node=False, default=0.5)

    if TYPE_CHECKING:  # rejax's PPO fields used here
        num_steps: int
        num_epochs: int
        num_minibatches: int
        learning_rate: float
        clip_eps: float

    def progress_done(self, ts: RejaxState) -> jax.Array:
        """SB3's 1 - progress_remaining after the current rollout."""
        return jnp.minimum(ts.global_step / self.total_timesteps, 1.0)

    def _lr(self) -> float | Schedule:
        if self.lin_lr is None:
            return self.learning_rate
        start, total = self.lin_lr, self.total_timesteps
        per_iter = self.num_epochs * self.num_minibatches
        size = self.num_envs * self.num_steps

        def schedule(count: jax.Array) -> jax.Array:  # constant within a rollout's updates, as SB3
            done = jnp.minimum((count // per_iter + 1) * size / total, 1.0)
            return start * (1.0 - done)

        return schedule

    @register_init
    def initialize_network_params(self, rng: jax.Array) -> dict[str, TrainState]:
        rng, rng_actor, rng_critic = jax.random.split(rng, 3)
        obs_ph = jnp.empty([1, *self.env.observation_space(self.env_params).shape])
        actor_params = self.actor.init(rng_actor, obs_ph, rng_actor)
        critic_params = self.critic.init(rng_critic, obs_ph)
        clip = optax.clip_by_global_norm(self.grad_norm) if self.grad_norm is not None else \
            optax.identity()
        if self.rms_prop:  # torch RMSprop: alpha 0.99, eps outside the root, initial 0
            opt = optax.rmsprop(self._lr(), decay=0.99, eps=self.rms_prop_eps,
                                eps_in_sqrt=False)
        else:
            opt = optax.adam(self._lr(), eps=1e-5)
        tx = optax.chain(clip, opt)
        return {"actor_ts": TrainState.create(apply_fn=(), params=actor_params, tx=tx),
                "critic_ts": TrainState.create(apply_fn=(), params=critic_params, tx=tx)}

    def _clip(self, ts: RejaxState) -> float | jax.Array:
        return self.clip_eps * (1.0 - self.progress_done(ts)) if self.lin_clip else self.clip_eps

    def update_actor(self, ts: RejaxState, batch: PyTree) -> RejaxState:
        clip_eps = self._clip(ts)

        def loss(params: PyTree) -> jax.Array:
            log_prob, entropy = self.actor.apply(
                params, batch.trajectories.obs, batch.trajectories.action,
                method="log_prob_entropy")
            adv = batch.advantages
            if self.normalize_advantage:
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
            if self.a2c:
                pg = -(adv * log_prob).mean()
            else:
                ratio = jnp.exp(log_prob - batch.trajectories.log_prob)
                clipped = jnp.clip(ratio, 1 - clip_eps, 1 + clip_eps)
                pg = -jnp.minimum(ratio * adv, clipped * adv).mean()
            total: jax.Array = pg - self.ent_coef * entropy.mean()
            return total

        grads = jax.grad(loss)(ts.actor_ts.params)
        return ts.replace(actor_ts=ts.actor_ts.apply_gradients(grads=grads))

    def update_critic(self, ts: RejaxState, batch: PyTree) -> RejaxState:
        def loss(params: PyTree) -> jax.Array:
            value = self.critic.apply(params, batch.trajectories.obs)
            if self.clip_vf is not None:
                old = batch.trajectories.value
                value = old + jnp.clip(value - old, -self.clip_vf, self.clip_vf)
            total: jax.Array = self.vf_coef * jnp.square(batch.targets - value).mean()
            return total

        grads = jax.grad(loss)(ts.critic_ts.params)
        return ts.replace(critic_ts=ts.critic_ts.apply_gradients(grads=grads))

    def greedy(self, ts: RejaxState, obs: jax.Array) -> jax.Array:
        dist = self.actor.apply(ts.actor_ts.params, obs, method="_action_dist")
        if self.discrete:
            return jnp.argmax(dist.logits, axis=-1)
        space = self.action_space
        return jnp.clip(dist.mean(), space.low, space.high)


# -- DQN ---------------------------------------------------------------------------------------

class SB3DQN(_Cadence, _Uniform, DQN):
    """rejax DQN with SB3's collection/training cadence, Huber loss and vanilla target."""

    ITERATION_FIELD = "train_freq"

    train_freq: int = struct.field(pytree_node=False, default=4)
    gradient_steps: int = struct.field(pytree_node=False, default=1)
    learning_starts: int = struct.field(pytree_node=False, default=100)
    grad_norm: float | None = struct.field(pytree_node=False, default=10.0)
    lin_lr: float | None = struct.field(pytree_node=False, default=None)

    @classmethod
    def create_agent(cls, config: dict[str, Any], env: Any, env_params: Any
                     ) -> dict[str, nn.Module]:
        from rejax.networks import EpsilonGreedyPolicy

        hidden = tuple(config.pop("hidden_layer_sizes", (64, 64)))
        n = env.action_space(env_params).n
        agent = EpsilonGreedyPolicy(DiscreteQNetwork)(hidden_layer_sizes=hidden, action_dim=n,
                                                      activation=nn.relu)
        return {"agent": agent}

    @register_init
    def initialize_network_params(self, rng: jax.Array) -> dict[str, Any]:
        obs_ph = jnp.empty([1, *self.env.observation_space(self.env_params).shape])
        q_params = self.agent.init(rng, obs_ph)
        tx = adam_tx(_lin(self.lin_lr, self.learning_rate, self._updates_total()),
                     self.grad_norm)
        return {"q_ts": TrainState.create(apply_fn=(), params=q_params, tx=tx),
                "q_target_params": q_params}

    def _updates_total(self) -> int:
        return max(1, math.ceil(self.total_timesteps / self.steps_per_iteration)
                   * self.gradient_steps)

    @property
    def epsilon_schedule(self) -> Schedule:
        """rejax's linear decay over ``int(exploration_fraction x budget)`` steps; below one
        step optax's schedule would hold ``eps_start`` for ever, where SB3 (``get_linear_fn``)
        uses ``eps_end`` from the first step after step 0."""
        if int(self.exploration_fraction * self.total_timesteps) >= 1:
            decay: Schedule = super().epsilon_schedule
            return decay
        return lambda step: jnp.where(step == 0, self.eps_start, self.eps_end)

    def train_iteration(self, ts: RejaxState) -> RejaxState:
        old_step = ts.global_step

        def collect(ts: RejaxState, _: None) -> tuple[RejaxState, None]:
            eps = self.epsilon_schedule(ts.global_step)
            uniform = ts.global_step < self.learning_starts
            ts, batch = self.collect_transitions(ts, eps, uniform=uniform)
            return ts.replace(replay_buffer=ts.replay_buffer.extend(batch)), None

        ts, _ = jax.lax.scan(collect, ts, None, self.train_freq)
        ts = ts.replace(q_target_params=self.maybe_update_target_params(
            ts.q_ts.params, ts.q_target_params, ts.global_step, old_step))

        def update(_: int, ts: RejaxState) -> RejaxState:
            rng, rng_sample = jax.random.split(ts.rng)
            ts = ts.replace(rng=rng)
            return self.update(ts, ts.replay_buffer.sample(self.batch_size, rng_sample))

        # the whole state through the cond (not gated_updates): one select per train_freq steps,
        # and the committed DQN records were made so (a new program changes floats)
        start = ts.global_step > self.learning_starts
        return jax.lax.cond(start, lambda ts: jax.lax.fori_loop(0, self.gradient_steps, update,
                                                                ts), lambda ts: ts, ts)

    def update(self, ts: RejaxState, mb: PyTree) -> RejaxState:
        next_q = self.agent.apply(ts.q_target_params, mb.next_obs).max(axis=1)
        target = mb.reward + jnp.logical_not(mb.done) * self.gamma * next_q

        def loss(params: PyTree) -> jax.Array:
            q = self.agent.apply(params, mb.obs, mb.action, method="take")
            total: jax.Array = optax.huber_loss(q, jax.lax.stop_gradient(target), delta=1.0).mean()
            return total

        grads = jax.grad(loss)(ts.q_ts.params)
        return ts.replace(q_ts=ts.q_ts.apply_gradients(grads=grads))

    def greedy(self, ts: RejaxState, obs: jax.Array) -> jax.Array:
        return jnp.argmax(self.agent.apply(ts.q_ts.params, obs), axis=-1)


def _lin(lin: float | None, constant: float, total_updates: int) -> float | Schedule:
    if lin is None:
        return constant
    schedule: Schedule = optax.linear_schedule(lin, 0.0, max(int(total_updates), 1))
    return schedule


# -- SAC ---------------------------------------------------------------------------------------

class SB3SAC(_Cadence, _Uniform, SAC):
    """rejax SAC with SB3's cadence, warm-up, fixed or learned entropy coefficient."""

    ITERATION_FIELD = "train_freq"

    train_freq: int = struct.field(pytree_node=False, default=1)
    gradient_steps: int = struct.field(pytree_node=False, default=1)
    learning_starts: int = struct.field(pytree_node=False, default=100)
    fixed_alpha: float | None = struct.field(pytree_node=False, default=None)
    initial_alpha: float = struct.field(pytree_node=False, default=1.0)
    lin_lr: float | None = struct.field(pytree_node=False, default=None)

    @register_init
    def initialize_network_params(self, rng: jax.Array) -> dict[str, Any]:
        out: dict[str, Any] = SAC.initialize_network_params(self, rng)
        tx = adam_tx(_lin(self.lin_lr, self.learning_rate,
                          math.ceil(self.total_timesteps / self.steps_per_iteration)
                          * self.gradient_steps), None)
        alpha0 = self.fixed_alpha if self.fixed_alpha is not None else self.initial_alpha
        out["actor_ts"] = TrainState.create(apply_fn=(), params=out["actor_ts"].params, tx=tx)
        out["critic_ts"] = TrainState.create(apply_fn=(), params=out["critic_ts"].params, tx=tx)
        out["alpha_ts"] = TrainState.create(
            apply_fn=(), params=FrozenDict({"log_alpha": jnp.array(math.log(alpha0))}), tx=tx)
        return out

    def update_alpha(self, ts: RejaxState, logprob: jax.Array) -> RejaxState:
        if self.fixed_alpha is not None:
            return ts
        return SAC.update_alpha(self, ts, logprob)

    def train_iteration(self, ts: RejaxState) -> RejaxState:
        def collect(ts: RejaxState, _: None) -> tuple[RejaxState, None]:
            ts, batch = self.collect_transitions(ts)
            return ts.replace(replay_buffer=ts.replay_buffer.extend(batch)), None

        ts, _ = jax.lax.scan(collect, ts, None, self.train_freq)

        def update(ts: RejaxState) -> RejaxState:
            rng, rng_sample = jax.random.split(ts.rng)
            ts = ts.replace(rng=rng)
            ts = self.update(ts, ts.replay_buffer.sample(self.batch_size, rng_sample))
            return ts.replace(critic_target_params=jax.tree.map(
                lambda p, tp: tp * self.polyak + p * (1 - self.polyak),
                ts.critic_ts.params, ts.critic_target_params))

        return gated_updates(ts.global_step > self.learning_starts, self.gradient_steps, update,
                             ts, ("rng", "actor_ts", "critic_ts", "alpha_ts",
                                  "critic_target_params"))

    def collect_transitions(self, ts: RejaxState) -> tuple[RejaxState, Minibatch]:
        rng, rng_action = jax.random.split(ts.rng)
        ts = ts.replace(rng=rng)
        space = self.action_space

        def uniform(rng: jax.Array) -> jax.Array:
            drawn: jax.Array = jax.vmap(space.sample)(jax.random.split(rng, self.num_envs))
            return drawn

        def policy(rng: jax.Array) -> jax.Array:
            acted: jax.Array = self.actor.apply(ts.actor_ts.params, ts.last_obs, rng,
                                                method="act")
            return acted

        actions = jax.lax.cond(ts.global_step < self.learning_starts, uniform, policy,
                               rng_action)
        rng, rng_steps = jax.random.split(ts.rng)
        ts = ts.replace(rng=rng)
        next_obs, env_state, rewards, dones, _ = self.vmap_step(
            jax.random.split(rng_steps, self.num_envs), ts.env_state, actions, self.env_params)
        batch = Minibatch(obs=ts.last_obs, action=actions, reward=rewards, next_obs=next_obs,
                          done=dones)
        ts = ts.replace(last_obs=next_obs, env_state=env_state,
                        global_step=ts.global_step + self.num_envs)
        return ts, batch

    def greedy(self, ts: RejaxState, obs: jax.Array) -> jax.Array:
        dist = self.actor.apply(ts.actor_ts.params, obs, method="_action_dist")
        a = jnp.tanh(dist.mean())
        lo, hi = self.action_space.low, self.action_space.high
        action: jax.Array = (hi + lo) / 2 + a * (hi - lo) / 2
        return action


# -- TD3 ---------------------------------------------------------------------------------------

class SB3TD3(_Cadence, _Uniform, TD3):
    """rejax TD3 with the uniform buffer and SB3's network sizes."""

    ITERATION_FIELD = "policy_delay"

    lin_lr: float | None = struct.field(pytree_node=False, default=None)

    @classmethod
    def create_agent(cls, config: dict[str, Any], env: Any, env_params: Any
                     ) -> dict[str, nn.Module]:
        hidden = tuple(config.pop("hidden_layer_sizes", (400, 300)))
        space = env.action_space(env_params)
        actor = DeterministicPolicy(int(np.prod(space.shape)), (space.low, space.high),
                                    hidden_layer_sizes=hidden, activation=nn.relu)
        critic = QNetwork(hidden_layer_sizes=hidden, activation=nn.relu)
        return {"actor": actor, "critic": critic}

    @register_init
    def initialize_network_params(self, rng: jax.Array) -> dict[str, Any]:
        out: dict[str, Any] = TD3.initialize_network_params(self, rng)
        tx = adam_tx(_lin(self.lin_lr, self.learning_rate,
                          math.ceil(self.total_timesteps / self.steps_per_iteration)), None)
        out["actor_ts"] = TrainState.create(apply_fn=(), params=out["actor_ts"].params, tx=tx)
        out["critic_ts"] = TrainState.create(apply_fn=(), params=out["critic_ts"].params, tx=tx)
        return out

    def train_critic(self, ts: RejaxState) -> tuple[RejaxState, Minibatch]:
        """rejax's, with only the critic and the key passing through the warm-up branch
        (:func:`gated_updates`)."""
        start = ts.global_step > self.fill_buffer
        ts, transitions = self.collect_transitions(ts, uniform=jnp.logical_not(start))
        ts = ts.replace(replay_buffer=ts.replay_buffer.extend(transitions))
        fields = ("rng", "critic_ts")

        def body(carry: tuple[PyTree, ...], _: None) -> tuple[tuple[PyTree, ...], Minibatch]:
            inner = ts.replace(**dict(zip(fields, carry, strict=True)))
            rng, rng_sample = jax.random.split(inner.rng)
            inner = inner.replace(rng=rng)
            mb = inner.replay_buffer.sample(self.batch_size, rng_sample)
            return _changing(self.update_critic(inner, mb), inner, fields), mb

        idle = jax.tree.map(lambda a: jnp.empty((self.num_epochs, *a.shape), a.dtype),
                            ts.replay_buffer.sample(self.batch_size, jax.random.PRNGKey(0)))
        carry, minibatches = jax.lax.cond(
            start, lambda c: jax.lax.scan(body, c, None, self.num_epochs),
            lambda c: (c, idle), _pick(ts, fields))
        return ts.replace(**dict(zip(fields, carry, strict=True))), minibatches

    def train_policy(self, ts: RejaxState, minibatches: Minibatch, old_global_step: jax.Array
                     ) -> RejaxState:
        """rejax's, with only the actor passing through the warm-up branch."""
        fields = ("actor_ts",)

        def body(carry: tuple[PyTree, ...], mb: Minibatch) -> tuple[tuple[PyTree, ...], None]:
            inner = ts.replace(**dict(zip(fields, carry, strict=True)))
            return _changing(self.update_actor(inner, mb), inner, fields), None

        carry = jax.lax.cond(ts.global_step > self.fill_buffer,
                             lambda c: jax.lax.scan(body, c, minibatches)[0], lambda c: c,
                             _pick(ts, fields))
        ts = ts.replace(**dict(zip(fields, carry, strict=True)))
        return ts.replace(
            critic_target_params=self.maybe_update_target_params(
                ts.critic_ts.params, ts.critic_target_params, ts.global_step, old_global_step),
            actor_target_params=self.maybe_update_target_params(
                ts.actor_ts.params, ts.actor_target_params, ts.global_step, old_global_step))

    def greedy(self, ts: RejaxState, obs: jax.Array) -> jax.Array:
        action: jax.Array = self.actor.apply(ts.actor_ts.params, obs)
        return action


#: the JAX learners, as :func:`symseed.agents.jax.hyperparams.build` makes them
JaxAlgorithm = SB3PPO | SB3DQN | SB3SAC | SB3TD3

__all__ = ["SB3DQN", "SB3PPO", "SB3SAC", "SB3TD3", "DiscretePolicy", "GaussianPolicy",
           "SquashedGaussianPolicy", "VNetwork"]
