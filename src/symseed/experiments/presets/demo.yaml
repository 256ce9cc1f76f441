# The demo of the whole method (./run demo): Safari Car partitioned by symbolic execution, its
# seeds made, tabular Q-learning trained from uniform starts (0%) and from a 50% mixture of
# seeds and uniform starts, 5 runs each, then compared with intervals (symseed report).
# About 1-2 minutes on 2 cores.
name: demo
description: >-
  The demo of the whole method: tabular Q-learning on Safari Car, uniform starts (0%) against a
  50% mixture of SymSeed seeds and uniform starts, 5 runs each, 3000 episodes per run.
runs: 5
seed: 0
p_seeds: [0.0, 0.5]
defaults:
  eval_every: 250
  eval_unit: episodes
  eval_episodes: 10
grid:
  - envs: [symseed/SafariCar-v0]
    algos: [q-learning]
    episodes: 3000
