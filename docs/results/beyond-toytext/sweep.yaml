name: beyond-toytext
description: 'Seeding strategies on sparse-reward Gymnasium toy-text environments (issue 19),
  used unmodified: FrozenLake8x8-v1 (slippery, its one reward at the far corner),
  CliffWalking-v1 and CliffWalkingSlippery-v1 (capped at 1,000 steps per episode) and Taxi-v4
  (200-step episodes, +20 for the drop-off), with Q-learning at 5K episodes (the package
  defaults, untuned). References: the environment''s own start (standard, 0%) and the uniform
  base (0%); at 50% seeded starts on the standard base: the paper''s seeds (symseed), fresh
  states inside partitions (fresh), partitions by learning progress, the k-step reverse
  curriculum over the k <= 5 seeds of cliffwalking_k5_seeds.json (symseed seeds --env
  CliffWalking-v1 --horizon 5), taxi_k5_seeds.json (symseed seeds --env Taxi-v4 --horizon 5),
  and, for the slippery steps, whose plans reach nothing for sure, the plans of the
  non-slippery step: frozenlake8x8_k5_seeds.json (symseed seeds --env FrozenLake8x8-v1
  --env-kwarg is_slippery=False --horizon 5 --goal reward>0; its states are those k moves from
  the goal) and cliffwalkingslippery_k5_seeds.json (symseed seeds --env CliffWalkingSlippery-v1
  --env-kwarg is_slippery=False --horizon 5, the same 200 seeds as CliffWalking-v1''s), and the
  black-box reverse curriculum of Florensa et al. (random walks from the k = 1 states of the
  same files, given to it as goal states). The first session (120 runs) ran FrozenLake8x8 and
  CliffWalking without the reverse curriculum; the second added it there and ran Taxi and
  CliffWalkingSlippery; a third added fresh and learning progress combined
  (fresh+learning-progress, the combination every beyond sweep runs) on all four. Same budget, hyperparameters and evaluation for every strategy; 10 runs
  each.'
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
- envs: [FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4, CliffWalkingSlippery-v1]
  algos: [q-learning]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4, CliffWalkingSlippery-v1]
  algos: [q-learning]
- envs: [FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4, CliffWalkingSlippery-v1]
  algos: [q-learning]
  strategy: fresh
  p_seeds: [0.5]
- envs: [FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4, CliffWalkingSlippery-v1]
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
- envs: [Taxi-v4]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/taxi_k5_seeds.json
- envs: [CliffWalkingSlippery-v1]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/cliffwalkingslippery_k5_seeds.json
- envs: [FrozenLake8x8-v1]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/frozenlake8x8_k5_seeds.json
- envs: [CliffWalking-v1]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/cliffwalking_k5_seeds.json
- envs: [Taxi-v4]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/taxi_k5_seeds.json
- envs: [CliffWalkingSlippery-v1]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-toytext/cliffwalkingslippery_k5_seeds.json
- envs: [FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4, CliffWalkingSlippery-v1]
  algos: [q-learning]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
