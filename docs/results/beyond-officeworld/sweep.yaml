name: beyond-officeworld
description: 'Seeding strategies beyond the paper (issue 19) on Office World 2 and 3 with
  CAT-RL at the paper''s 5K episodes, the pairs of the issue''s goal: the environment''s own
  start (standard, 0%) and the uniform base (0%) as references, and at 50% seeded starts on
  the standard base the paper''s seeds (symseed), fresh states inside partitions (fresh),
  partitions by learning progress, and both combined; and the paper''s seeds and fresh states
  with the ratio chosen online by a bandit (+bandit, from 50%). CAT-RL steps 64 episodes in lockstep, as
  in the paper-budget sweep. Same budget, hyperparameters and evaluation for every strategy;
  10 runs each.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  episodes: 5000
  eval_every: 100
  eval_unit: episodes
  eval_episodes: 10
  hyperparams: {batch: 64}
grid:
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: fresh
  p_seeds: [0.5]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: symseed+bandit
  p_seeds: [0.5]
- envs: [symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: fresh+bandit
  p_seeds: [0.5]
