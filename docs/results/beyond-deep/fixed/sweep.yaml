name: beyond-deep-fixed
description: 'The second cell of beyond-deep (sweep.yaml there): the k-step reverse curriculum
  over safari_deep_seeds.json with schedule fixed (every depth open from the start) at 50%
  seeded starts on the standard base, Safari Car, Q-learning, 15K episodes, against the
  standard start at 0% and the uniform base at 0% (the same 20 runs as in sweep.yaml: same
  configurations, their records copied). A sweep of its own because run ids name a strategy,
  not its options.'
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
  strategy: k-step
  seeds_file: docs/results/beyond-deep/safari_deep_seeds.json
  strategy_options: {schedule: fixed}
