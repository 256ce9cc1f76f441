# paper-quick: every (env, algo) pair of symseed.agents.PAPER_PAIRS (33 pairs) at 0% (uniform
# starts), 20% and 50% mixtures and 100% SymSeed, 5 runs each (660 runs), sized for about 35-40
# minutes of wall time on 2 cores of a shared machine. Budgets were chosen from one measured run
# per pair at 50% on 2 busy workers (load ~6 on the 2 cores; 450 s for the 33 runs at the first
# budgets, cut to ~200 s: the seconds in the comments are those measurements, scaled). Hyperparameters are the package defaults (symseed/agents/configs/*.yaml,
# rl-baselines3-zoo where it has the env) except where a comment below says otherwise; every
# override applies to every ratio of the pair, so the comparison stays fair.
name: paper-quick
description: >-
  Every environment x algorithm pair the paper uses (33), at 0% (uniform starts), 20% and 50%
  mixtures and 100% SymSeed, 5 runs each, with budgets small enough for about 40 minutes on 2
  cores: the tabular learners get 300-5000 episodes, the SB3 learners 600-4000 steps (SAC, TD3
  and DQN with cheaper settings). Small budgets: where the 0% baseline learns little,
  the comparison says little (see the report).
runs: 5
seed: 0
p_seeds: [0.0, 0.2, 0.5, 1.0]
defaults:
  eval_episodes: 10
grid:
  # Safari Car, tabular. Q-learning 2000 episodes (~6 s a run; at 3000 the 0% baseline reached
  # the flag from 80% of the paper's 10 states, never from the standard start in the valley).
  # CAT-RL 600 episodes (~6 s; at 1000 it reached the flag from both).
  - envs: [symseed/SafariCar-v0]
    algos: [q-learning]
    episodes: 2000
    eval_every: 200
    eval_unit: episodes
  - envs: [symseed/SafariCar-v0]
    algos: [cat-rl]
    episodes: 600
    eval_every: 60
    eval_unit: episodes
  # Office World 1-3 (sparse reward, RQ3): CAT-RL 300 episodes (~13 s; 800 episodes took 30-40 s
  # and solved 90-100% of the paper's states at 50%: 300 shows the early phase, where the paper
  # says SymSeed converges faster), evaluated every 30. Q-learning 300 episodes (~5 s; it learns
  # little here, as in the paper), evaluated every 75: it steps its batch of 64 episodes in
  # lockstep and evaluates at most once per lockstep step, so a schedule below 64 episodes is
  # refused (every 30 was silently coarser).
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [cat-rl]
    episodes: 300
    eval_every: 30
    eval_unit: episodes
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [q-learning]
    episodes: 300
    eval_every: 75
    eval_unit: episodes
  # Braking Car (episodes of 1-3 steps) and Cart Pole (~10 steps from uniform starts), tabular.
  - envs: [symseed/BrakingCar-v0]
    algos: [q-learning, cat-rl]
    episodes: 3000
    eval_every: 300
    eval_unit: episodes
  - envs: [CartPole-v1]
    algos: [q-learning]
    episodes: 5000
    eval_every: 500
    eval_unit: episodes
  - envs: [CartPole-v1]
    algos: [cat-rl]
    episodes: 2000
    eval_every: 200
    eval_unit: episodes
  # DQN: 1500 steps (1000 on Braking Car), learning from step 200 (the zoo's 1000 would leave
  # most of the budget unlearned) and [64, 64] networks (the zoo's [256, 256] with its update
  # rates made a 2000-step run take 26-34 s here).
  - envs: [symseed/SafariCar-v0, CartPole-v1]
    algos: [dqn]
    budget_steps: 1500
    eval_every: 500
    eval_unit: steps
    hyperparams: {learning_starts: 200, policy_kwargs: {net_arch: [64, 64]}}
  - envs: [symseed/BrakingCar-v0]
    algos: [dqn]
    budget_steps: 1000
    eval_every: 250
    eval_unit: steps
    hyperparams: {learning_starts: 200, policy_kwargs: {net_arch: [64, 64]}}
  # PPO and A2C, zoo / SB3 settings.
  - envs: [symseed/SafariCar-v0]       # 500-step episodes: 8 episodes
    algos: [ppo, a2c]
    budget_steps: 4000
    eval_every: 1000
    eval_unit: steps
  - envs: [CartPole-v1]
    algos: [ppo, a2c]
    budget_steps: 3000
    eval_every: 750
    eval_unit: steps
  # PPO's default rollout (n_steps 2048; Pendulum's zoo 4 x 1024) is longer than these budgets:
  # it would never update. Here PPO collects 128 steps per env between updates (batch 64).
  - envs: [symseed/BrakingCar-v0]      # one step per episode: ~100-300 steps/s here
    algos: [ppo]
    budget_steps: 1000
    eval_every: 250
    eval_unit: steps
    hyperparams: {n_steps: 128, batch_size: 64}
  - envs: [symseed/BrakingCar-v0]
    algos: [a2c]
    budget_steps: 1000
    eval_every: 250
    eval_unit: steps
  - envs: [symseed/BrakingCarContinuous-v0]
    algos: [ppo]
    budget_steps: 600
    eval_every: 150
    eval_unit: steps
    hyperparams: {n_steps: 128, batch_size: 64}
  - envs: [symseed/BrakingCarContinuous-v0]
    algos: [a2c]
    budget_steps: 600
    eval_every: 150
    eval_unit: steps
  # Pendulum (200-step episodes) and Mountain Car Continuous (999): evaluating costs more than
  # training at these budgets, so they are evaluated once, at the end, with 5 standard episodes.
  - envs: [Pendulum-v1]
    algos: [ppo]
    budget_steps: 2000
    eval_every: 0
    eval_unit: steps
    eval_episodes: 5
    hyperparams: {n_steps: 128, batch_size: 64}
  - envs: [Pendulum-v1]
    algos: [a2c]
    budget_steps: 2000
    eval_every: 0
    eval_unit: steps
    eval_episodes: 5
  - envs: [MountainCarContinuous-v0]
    algos: [ppo]
    budget_steps: 1000
    eval_every: 0
    eval_unit: steps
    eval_episodes: 5
    hyperparams: {n_steps: 256, batch_size: 64, n_epochs: 4}   # the zoo's n_steps 8 x 10 epochs: ~80 steps/s
  - envs: [MountainCarContinuous-v0]
    algos: [a2c]
    budget_steps: 1000
    eval_every: 0
    eval_unit: steps
    eval_episodes: 5
  # SAC and TD3: 600 steps with cheaper settings (SAC's default update took ~45 ms here, i.e.
  # ~22 steps/s): one update every 4 steps, batch 64, [64, 64] networks, learning from step 100.
  # At this budget neither learns Pendulum or Mountain Car (the zoo uses 20K and 50K-300K steps);
  # Braking Car's 1-step episodes give them ~600 episodes.
  - envs: [symseed/BrakingCarContinuous-v0]
    algos: [sac, td3]
    budget_steps: 600
    eval_every: 150
    eval_unit: steps
    hyperparams: &offpolicy
      learning_starts: 100
      train_freq: 4
      gradient_steps: 1
      batch_size: 64
      policy_kwargs: {net_arch: [64, 64]}
  - envs: [Pendulum-v1, MountainCarContinuous-v0]
    algos: [sac, td3]
    budget_steps: 600
    eval_every: 0
    eval_unit: steps
    eval_episodes: 5
    hyperparams: *offpolicy
