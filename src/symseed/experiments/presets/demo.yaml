# The demo of the whole method (./run demo), after Safari Car is partitioned, seeded and drawn:
# a fresh-seed replication of the case where the committed evidence (the paper-budget sweep,
# docs/results/paper-budget/headline.md) finds that seeding helps: tabular Q-learning on Braking
# Car at its budget (5K episodes), 0% against 90% seeded starts, on both bases (uniform over the
# state bounds, the paper's; standard, the environment's own reset), 10 runs each with seeds
# 100-109, which the evidence did not use (out of sample). About a minute on 2 cores.
name: demo
description: >-
  A fresh-seed replication of the paper-budget case where seeding helps: tabular Q-learning on
  Braking Car, 5K episodes, 0% against 90% seeded starts, both bases, 10 runs (seeds 100-109).
runs: 10
seed: 100
p_seeds: [0.0, 0.9]
bases: [uniform, standard]
defaults:
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
grid:
  - envs: [symseed/BrakingCar-v0]
    algos: [q-learning]
    episodes: 5000
