name: demo
description: 'Fresh-seed replications of the paper-budget cases where seeding helps:
  CAT-RL on Office World 3 (5K episodes, standard base, 0% against 40% seeded starts)
  and tabular Q-learning on Braking Car (5K episodes, both bases, 0% against 90%);
  10 runs each (seeds 100-109).'
runs: 10
seed: 100
p_seeds:
- 0.0
- 0.9
bases:
- uniform
- standard
defaults:
  eval_episodes: 10
  eval_every: 100
  eval_unit: episodes
grid:
- envs:
  - symseed/OfficeWorld3-v0
  algos:
  - cat-rl
  p_seeds:
  - 0.0
  - 0.4
  bases:
  - standard
  episodes: 5000
  hyperparams:
    batch: 64
- envs:
  - symseed/BrakingCar-v0
  algos:
  - q-learning
  episodes: 5000
