name: beyond-safari-catrl
description: 'Seeding strategies beyond the paper (issue 19) on Safari Car with CAT-RL at 15K
  episodes, the budget of the issue''s goal (success from the standard start above the uniform
  base''s), the CAT-RL counterpart of ../beyond/ (Q-learning): the environment''s own start
  (standard, 0%) and the uniform base (0%) as references, and at 50% seeded starts on the
  standard base the paper''s seeds (symseed), fresh states inside partitions (fresh), partitions
  by learning progress (scored by success, and by TD error: the @td-error cell), fresh and
  learning progress combined, the paper''s seeds with the ratio chosen online (+bandit, from 50%),
  the k-step reverse curriculum over the k <= 5 seeds of ../beyond/safari_k5_seeds.json, and the
  black-box reverse curriculum of Florensa et al. (random walks from the k = 1 states of that
  file). CAT-RL steps 64 episodes in lockstep, as in the paper-budget sweep. Same budget,
  hyperparameters and evaluation for every strategy, fixed before any run; 10 runs each.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  episodes: 15000
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
  hyperparams: {batch: 64}
grid:
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: fresh
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: learning-progress
  strategy_options: {score: td-error}
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: symseed+bandit
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond/safari_k5_seeds.json
- envs: [symseed/SafariCar-v0]
  algos: [cat-rl]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond/safari_k5_seeds.json
