name: beyond-mountaincar-dqn
description: 'Seeding strategies on Gymnasium''s MountainCar-v0 (issue 19; sparse reward: -1 per
  step until the flag, 200-step episodes), used unmodified, with Stable-Baselines3 DQN at
  rl-baselines3-zoo''s MountainCar-v0 hyperparameters and budget (src/symseed/agents/configs/
  dqn.yaml: 120K steps, lr 4e-3, batch 128, buffer 10K, learning_starts 1K, gamma 0.98, target
  update every 600 steps, train_freq 16 with 8 gradient steps, epsilon to 0.07 over the first
  20%, a 256 x 256 MLP; untuned, the raw observation), evaluated every 10K steps (10 episodes
  per protocol). The budget is the zoo''s, fixed before any run (no calibration). References:
  the environment''s own start (standard, 0%) and the uniform base (0%); at 50% seeded starts on
  the standard base the strategies of beyond-mountaincar (the Q-learning counterpart), with the
  same seed file for k-step and the reverse curriculum, and fresh and learning progress combined
  (fresh+learning-progress, the combination every beyond sweep runs). Same budget, hyperparameters and
  evaluation for every strategy; 10 runs each.'
runs: 10
seed: 0
p_seeds: [0.0, 0.5]
bases: [standard]
defaults:
  impl: sb3
  eval_every: 10000
  eval_unit: steps
  eval_episodes: 10
grid:
- envs: [MountainCar-v0]
  algos: [dqn]
  bases: [uniform]
  p_seeds: [0.0]
- envs: [MountainCar-v0]
  algos: [dqn]
- envs: [MountainCar-v0]
  algos: [dqn]
  strategy: fresh
  p_seeds: [0.5]
- envs: [MountainCar-v0]
  algos: [dqn]
  strategy: learning-progress
  p_seeds: [0.5]
- envs: [MountainCar-v0]
  algos: [dqn]
  strategy: k-step
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-mountaincar/mountaincar_k5_seeds.json
- envs: [MountainCar-v0]
  algos: [dqn]
  strategy: reverse-curriculum
  p_seeds: [0.5]
  seeds_file: docs/results/beyond-mountaincar/mountaincar_k5_seeds.json
- envs: [MountainCar-v0]
  algos: [dqn]
  strategy: fresh+learning-progress
  p_seeds: [0.5]
