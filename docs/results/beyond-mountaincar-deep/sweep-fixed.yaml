name: beyond-mountaincar-deep-fixed
description: 'The second cell of beyond-mountaincar-deep (sweep.yaml there): the k-step
  reverse curriculum over mountaincar_deep_seeds.json with schedule fixed (every depth open from
  the start) at 50% seeded starts on the standard base, MountainCar-v0, Q-learning, 1,200
  episodes, against the standard start at 0% and the uniform base at 0% (the same 20 runs as in
  sweep.yaml: same configurations, their records copied). A sweep of its own because run ids
  name a strategy, not its options.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  episodes: 1200
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
grid:
- envs: [MountainCar-v0]
  algos: [q-learning]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [MountainCar-v0]
  algos: [q-learning]
  p_seeds: [0.0]
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-mountaincar-deep/mountaincar_deep_seeds.json
  strategy_options: {schedule: fixed}
