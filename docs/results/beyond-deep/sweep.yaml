name: beyond-deep
description: 'Deep k-step seeds (issue 19, part 1) on Safari Car with Q-learning at 15K
  episodes, the budget of the issue''s goal (success from the standard start above the
  uniform base''s): the environment''s own start (standard, 0%) and the uniform base (0%) as
  references, and at 50% seeded starts on the standard base the k-step reverse curriculum over
  safari_deep_seeds.json (symseed seeds --env symseed/SafariCar-v0 --horizon 200 --backward
  --cells 64 --per-depth 10: 463 seeds whose replayed plans reach the summit in 1 to 161
  steps, 139 distinct plan lengths). Schedule expand with expand_by 14, fixed by one rule
  before any run: ceil(depths with seeds / 10), so that the first stage and 9 expansions open
  every depth; the other options at their defaults. The same strategy with schedule fixed is
  sweep-fixed.yaml (run ids name a strategy, not its options). Same budget, hyperparameters
  and evaluation for every cell; 10 runs each.'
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
  p_seeds: [0.0, 0.5]
  seeds_file: docs/results/beyond-deep/safari_deep_seeds.json
  strategy_options: {expand_by: 14}
