name: paper-budget
description: 'The paper''s budgets against both bases: Safari Car (100K episodes)
  and Office World 1-3 (5K episodes) with Q-learning and CAT-RL at all 11 ratios;
  the deep pairs at the package budgets on the JAX learners at 0/20/50/100%; 10 runs
  (5 for SAC and TD3); bases uniform and standard. Two settings differ from the package
  defaults, for every ratio and base alike: CAT-RL steps 64 episodes in lockstep (default
  8), and SAC and TD3 use 64-64 networks (the zoo''s 256-256 and 400-300 are compute-bound
  on 2 cores). The JAX learners count truncation at the time limit as termination,
  as rejax does (SB3 bootstraps from the last state there; docs/training.md).'
runs: 10
seed: 0
p_seeds:
- 0.0
- 0.1
- 0.2
- 0.3
- 0.4
- 0.5
- 0.6
- 0.7
- 0.8
- 0.9
- 1.0
bases:
- uniform
- standard
defaults:
  eval_episodes: 10
grid:
- envs:
  - symseed/SafariCar-v0
  algos:
  - q-learning
  episodes: 100000
  eval_every: 100
  eval_unit: episodes
- envs:
  - symseed/OfficeWorld1-v0
  - symseed/OfficeWorld2-v0
  - symseed/OfficeWorld3-v0
  algos:
  - q-learning
  episodes: 5000
  eval_every: 100
  eval_unit: episodes
- envs:
  - symseed/BrakingCar-v0
  - CartPole-v1
  algos:
  - q-learning
- envs:
  - symseed/SafariCar-v0
  algos:
  - cat-rl
  episodes: 100000
  eval_every: 100
  eval_unit: episodes
  hyperparams:
    batch: 64
- envs:
  - symseed/OfficeWorld1-v0
  - symseed/OfficeWorld2-v0
  - symseed/OfficeWorld3-v0
  algos:
  - cat-rl
  episodes: 5000
  eval_every: 100
  eval_unit: episodes
  hyperparams:
    batch: 64
- envs:
  - symseed/BrakingCar-v0
  - CartPole-v1
  algos:
  - cat-rl
  hyperparams:
    batch: 64
- envs:
  - symseed/SafariCar-v0
  - symseed/BrakingCar-v0
  - CartPole-v1
  algos:
  - dqn
  - ppo
  - a2c
  p_seeds:
  - 0.0
  - 0.2
  - 0.5
  - 1.0
  impl: jax
- envs:
  - symseed/BrakingCarContinuous-v0
  - Pendulum-v1
  - MountainCarContinuous-v0
  algos:
  - ppo
  - a2c
  p_seeds:
  - 0.0
  - 0.2
  - 0.5
  - 1.0
  impl: jax
- envs:
  - symseed/BrakingCarContinuous-v0
  - Pendulum-v1
  - MountainCarContinuous-v0
  algos:
  - sac
  - td3
  runs: 5
  p_seeds:
  - 0.0
  - 0.2
  - 0.5
  - 1.0
  hyperparams:
    policy_kwargs:
      net_arch:
      - 64
      - 64
  impl: jax
