# The evidence that decides (issue 15): the paper's budgets against both bases, committed.
# Tabular: Safari Car (100K episodes, the paper's Table I / Fig. 7) and Office World 1-3 (5K
# episodes, Fig. 9-10) with Q-learning and CAT-RL, all 11 ratios, evaluation every 100
# episodes; Braking Car and Cart Pole at the package budgets (5K episodes). Deep: every deep pair of symseed.agents.PAPER_PAIRS at the package budgets
# (rl-baselines3-zoo's where it has the environment), 0/20/50/100%, on the JAX learners
# (impl: jax; same hyperparameters as the SB3 path, see docs/training.md). Every cell runs both
# bases: uniform over the state bounds (the paper's baseline) and standard (the environment's
# own reset(), what users train from). Same hyperparameters for every ratio and base.
# Run it (resumes from the committed records; --only runs a slice):
#   symseed experiment --preset paper-budget --out results/paper-budget \
#       --records docs/results/paper-budget/records
name: paper-budget
description: >-
  The paper's budgets against both bases: Safari Car (100K episodes) and Office World 1-3 (5K
  episodes) with Q-learning and CAT-RL at all 11 ratios; the deep pairs at the package budgets
  on the JAX learners at 0/20/50/100%; 10 runs (5 for SAC and TD3); bases uniform and standard.
  Two settings differ from the package defaults, for every ratio and base alike: CAT-RL steps 64
  episodes in lockstep (default 8), and SAC and TD3 use 64-64 networks (the zoo's 256-256 and
  400-300 are compute-bound on 2 cores). The JAX learners count truncation at the time limit
  as termination, as rejax does (SB3 bootstraps from the last state there; docs/training.md).
runs: 10
seed: 0
p_seeds: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
bases: [uniform, standard]
defaults:
  eval_episodes: 10
grid:
  - envs: [symseed/SafariCar-v0]
    algos: [q-learning]
    episodes: 100000          # the paper: 100K episodes (Table I, Fig. 7)
    eval_every: 100
    eval_unit: episodes
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [q-learning]
    episodes: 5000            # the paper: 5K episodes (Fig. 9, 10)
    eval_every: 100
    eval_unit: episodes
  - envs: [symseed/BrakingCar-v0, CartPole-v1]
    algos: [q-learning]       # package budgets (5K episodes; the paper gives none)
  # CAT-RL with 64 lockstep episodes (the package default is 8), as Q-learning: 2.7-2.9x the
  # env steps per second on Safari Car and Office World 1 (measured; the updates of a lockstep
  # step are applied in slot order, so none is lost: symseed/agents/catrl.py). The same for
  # every ratio and base; stated in the report.
  - envs: [symseed/SafariCar-v0]
    algos: [cat-rl]
    episodes: 100000          # the paper: 100K episodes (Table I)
    eval_every: 100
    eval_unit: episodes
    hyperparams: {batch: 64}
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [cat-rl]
    episodes: 5000            # the paper: 5K episodes (Fig. 9, 10)
    eval_every: 100
    eval_unit: episodes
    hyperparams: {batch: 64}
  - envs: [symseed/BrakingCar-v0, CartPole-v1]
    algos: [cat-rl]           # package budgets (5K episodes; the paper gives none)
    hyperparams: {batch: 64}
  - envs: [symseed/SafariCar-v0, symseed/BrakingCar-v0, CartPole-v1]
    algos: [dqn, ppo, a2c]    # package budgets (rl-baselines3-zoo's where it has the env)
    impl: jax
    p_seeds: [0.0, 0.2, 0.5, 1.0]
  - envs: [symseed/BrakingCarContinuous-v0, Pendulum-v1, MountainCarContinuous-v0]
    algos: [ppo, a2c]
    impl: jax
    p_seeds: [0.0, 0.2, 0.5, 1.0]
  # SAC and TD3 with 64-64 networks (actor and critics) instead of the zoo's 256-256 (SAC) and
  # 400-300 (TD3), the same for every ratio and base: at the zoo's sizes they are compute-bound
  # on 2 cores (TD3 Pendulum, 16 runs: 0.55 s per update step at 400-300, about 140 CPU-hours
  # for the Mountain Car cells alone); stated in the report.
  - envs: [symseed/BrakingCarContinuous-v0, Pendulum-v1, MountainCarContinuous-v0]
    algos: [sac, td3]
    impl: jax
    p_seeds: [0.0, 0.2, 0.5, 1.0]
    runs: 5                   # compute-bound on 2 cores (the issue allows 5)
    hyperparams: {policy_kwargs: {net_arch: [64, 64]}}
