name: beyond-safari
description: 'Seeding strategies beyond the paper (issue 19) on Safari Car with Q-learning at
  15K episodes, the budget of the issue''s goal (success from the standard start above the
  uniform base''s): the environment''s own start (standard, 0%) and the uniform base (0%) as
  references, and at 50% seeded starts on the standard base the paper''s seeds (symseed),
  fresh states inside partitions (fresh), partitions by learning progress, both combined
  (each scored by success, and by TD error: score td-error, the @td-error cells),
  and the k-step reverse curriculum over the k <= 5 seeds of safari_k5_seeds.json (symseed
  seeds --env symseed/SafariCar-v0 --horizon 5), alone and with learning progress, and the
  black-box reverse curriculum of Florensa et al. (random walks from the k = 1 states of that
  file, given to it as goal states). Same budget, hyperparameters and evaluation for every
  strategy; 10 runs each.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  episodes: 15000
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
grid:
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: fresh
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: learning-progress
  strategy_options: {score: td-error}
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: fresh+learning-progress
  strategy_options: {score: td-error}
  p_seeds: [0.5]
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond/safari_k5_seeds.json
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: k-step+learning-progress
  p_seeds: [0.5]
  seeds_file: docs/results/beyond/safari_k5_seeds.json
- envs: [symseed/SafariCar-v0]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond/safari_k5_seeds.json
