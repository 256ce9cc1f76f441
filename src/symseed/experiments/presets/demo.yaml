# The demo of the whole method (./run demo), after Safari Car is partitioned, seeded and drawn:
# fresh-seed replications of the two cases where the committed evidence (the paper-budget sweep,
# docs/results/paper-budget/headline.md) finds that seeding helps most clearly:
# - CAT-RL on Office World 3 at the paper's budget (5K episodes), from the environment's own
#   start (the standard base, what users train from): 0% against 40%, the cell's best mixture;
# - tabular Q-learning on Braking Car at its budget (5K episodes), 0% against 90%, on both bases
#   (uniform over the state bounds, the paper's; standard, the environment's own reset).
# 10 runs each with seeds 100-109, which the evidence did not use (out of sample). CAT-RL steps
# 64 episodes in lockstep, as in the paper-budget sweep. 60 runs (their time: docs/experiments.md).
name: demo
description: >-
  Fresh-seed replications of the paper-budget cases where seeding helps: CAT-RL on Office
  World 3 (5K episodes, standard base, 0% against 40% seeded starts) and tabular Q-learning on
  Braking Car (5K episodes, both bases, 0% against 90%); 10 runs each (seeds 100-109).
runs: 10
seed: 100
p_seeds: [0.0, 0.9]
bases: [uniform, standard]
defaults:
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
grid:
  - envs: [symseed/OfficeWorld3-v0]
    algos: [cat-rl]
    episodes: 5000
    bases: [standard]
    p_seeds: [0.0, 0.4]
    hyperparams: {batch: 64}
  - envs: [symseed/BrakingCar-v0]
    algos: [q-learning]
    episodes: 5000
