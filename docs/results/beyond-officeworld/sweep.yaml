name: beyond-officeworld
description: 'Seeding strategies beyond the paper (issue 19) on Office World 2 and 3 with
  CAT-RL at the paper''s 5K episodes, the pairs of the issue''s goal: the environment''s own
  start (standard, 0%) and the uniform base (0%) as references, and at 50% seeded starts on
  the standard base the paper''s seeds (symseed), fresh states inside partitions (fresh),
  partitions by learning progress, and both combined; and the paper''s seeds and fresh states
  with the ratio chosen online by a bandit (+bandit, from 50%); the k-step reverse curriculum
  over the k <= 5 seeds of officeworld2_k5_seeds.json (symseed seeds --env
  symseed/OfficeWorld2-v0 --horizon 5) and officeworld3_k5_seeds.json (symseed seeds --env
  symseed/OfficeWorld3-v0 --horizon 5), both with the default --goal success (the delivery to
  the far office, the only success of both), computed on the deterministic step (slip 0, the
  step the Office Worlds are partitioned on; a plan of the slippery step reaches nothing for
  sure): their states are the 13 cells within 5 moves of the far office, holding coffee and
  mail; and the black-box reverse curriculum of Florensa et al. (random walks from the k = 1
  states of the same files, given to it as goal states). CAT-RL steps 64 episodes in lockstep,
  as in the paper-budget sweep. The first two sessions (160 runs) ran the strategies up to
  +bandit; the third added k-step and reverse-curriculum. Same budget, hyperparameters and
  evaluation for every strategy; 10 runs each.'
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
- envs: [symseed/OfficeWorld2-v0]
  algos: [cat-rl]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-officeworld/officeworld2_k5_seeds.json
- envs: [symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-officeworld/officeworld3_k5_seeds.json
- envs: [symseed/OfficeWorld2-v0]
  algos: [cat-rl]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-officeworld/officeworld2_k5_seeds.json
- envs: [symseed/OfficeWorld3-v0]
  algos: [cat-rl]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-officeworld/officeworld3_k5_seeds.json
