name: beyond-toytext
description: 'Seeding strategies on sparse-reward Gymnasium toy-text environments (issue 19),
  used unmodified: FrozenLake8x8-v1 (slippery, its one reward at the far corner) and
  CliffWalking-v1 (capped at 1,000 steps per episode), with Q-learning at 5K episodes (the
  package defaults, untuned). References: the environment''s own start (standard, 0%) and the
  uniform base (0%); at 50% seeded starts on the standard base: the paper''s seeds (symseed),
  fresh states inside partitions (fresh), partitions by learning progress, and the k-step
  reverse curriculum over the k <= 5 seeds of cliffwalking_k5_seeds.json (symseed seeds --env
  CliffWalking-v1 --horizon 5) and frozenlake8x8_k5_seeds.json (symseed seeds --env
  FrozenLake8x8-v1 --env-kwarg is_slippery=False --horizon 5 --goal reward>0: the plans of the
  non-slippery lake, since a plan of the slippery step reaches nothing for sure; its states
  are those k moves from the goal). Same budget, hyperparameters and evaluation for every
  strategy; 10 runs each.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  episodes: 5000
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
grid:
- envs: [FrozenLake8x8-v1, CliffWalking-v1]
  algos: [q-learning]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [FrozenLake8x8-v1, CliffWalking-v1]
  algos: [q-learning]
- envs: [FrozenLake8x8-v1, CliffWalking-v1]
  algos: [q-learning]
  strategy: fresh
  p_seeds: [0.5]
- envs: [FrozenLake8x8-v1, CliffWalking-v1]
  algos: [q-learning]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [FrozenLake8x8-v1]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/frozenlake8x8_k5_seeds.json
- envs: [CliffWalking-v1]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/cliffwalking_k5_seeds.json
