name: beyond-mountaincar-deep
description: 'Deep k-step seeds (issue 19, part 1) on Gymnasium''s MountainCar-v0, used
  unmodified, with tabular Q-learning at 1,200 episodes (the budget and package defaults of
  beyond-mountaincar, fixed there before any run): the environment''s own start (standard, 0%)
  and the uniform base (0%) as references (the same configurations as in beyond-mountaincar:
  their records copied), and at 50% seeded starts on the standard base the k-step reverse
  curriculum over mountaincar_deep_seeds.json (symseed seeds --env MountainCar-v0 --horizon 200
  --backward --cells 64 --per-depth 10: 437 seeds whose replayed plans reach the flag in 1 to
  131 steps, 113 distinct plan lengths). Schedule expand with expand_by 12, by beyond-deep''s
  rule fixed before any run there: ceil(depths with seeds / 10), so that the first stage and 9
  expansions open every depth; the other options at their defaults. The same strategy with
  schedule fixed is sweep-fixed.yaml (run ids name a strategy, not its options). Same budget,
  hyperparameters and evaluation for every cell; 10 runs each.'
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
  strategy_options: {expand_by: 12}
