name: beyond-mountaincar
description: 'Seeding strategies on Gymnasium''s MountainCar-v0 (issue 19; sparse reward: -1 per
  step until the flag, 200-step episodes), used unmodified, with tabular Q-learning (the
  package defaults: a 20 x 20 grid, alpha 0.1, gamma 0.99, epsilon from 1.0 down by 0.999 per
  episode to 0.05, untuned) at 1,200 episodes: the budget at which one calibration run of the
  environment''s own start alone (seed 0, 3,000 episodes, evaluated every 100) first had a
  standard-start success in 0.2-0.6 (0.5; 0.0 up to episode 1,000, 0.7 at 1,100, then 0.0 to
  1.0 from one evaluation to the next up to 3,000: not saturated), chosen before any other run.
  References: the environment''s own start (standard, 0%) and the uniform base (0%); at 50%
  seeded starts on the standard base: the paper''s seeds (symseed), fresh states inside
  partitions (fresh), partitions by learning progress, the k-step reverse curriculum over the
  k <= 5 seeds of mountaincar_k5_seeds.json (symseed seeds --env MountainCar-v0 --horizon 5
  --k 5), and the black-box reverse curriculum of Florensa et al. (random walks from the k = 1
  states of that file, given to it as goal states); and, added later with the same budget,
  fresh and learning progress combined (fresh+learning-progress, the combination every beyond
  sweep runs). Same budget, hyperparameters and
  evaluation for every strategy; 10 runs each.'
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
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: fresh
  p_seeds: [0.5]
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-mountaincar/mountaincar_k5_seeds.json
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-mountaincar/mountaincar_k5_seeds.json
- envs: [MountainCar-v0]
  algos: [q-learning]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
