# CAT-RL (symseed/agents/catrl.py). Schema 1. Sources: "catrl" = AAIR-lab/CAT-RL's
# src/hyper_param.py (office domain 27x27) and method_catrl.py; "ours" = our choice.
# lattice: cells per real state variable over its bounds, the integer scale CAT-RL's intervals
# live on (integer variables: their own values).
schema: 1
defaults:
  alpha: 0.05           # catrl
  gamma: 0.99           # catrl (office domain)
  epsilon_start: 1.0    # catrl
  epsilon_min: 0.05     # catrl
  epsilon_decay: 0.999  # catrl (27x27 office map), per episode
  refine_every: 100     # catrl (do_abs_every)
  refine_below: 0.8     # catrl: refine while the success rate of the last 100 is below 0.8
  k_cap: 20             # catrl
  max_abstract_steps: 100  # ours: cap on the repeats of one abstract action
  batch: 8              # ours: episodes in lockstep
  lattice: 64           # ours
  episodes: 5000        # the paper's Office World budget
  eval_every: 100       # the paper

symseed/SafariCar-v0:
  lattice: [360, 140]   # ours: p in 0.01 steps, v in 0.001 (CAT-RL scales Mountain Car by 1/0.001)

symseed/BrakingCar-v0:
  lattice: [150, 100]   # ours: 0.1 m/s, 0.1 m
  gamma: 1.0

CartPole-v1:
  lattice: [24, 20, 21, 20]   # ours (the visit grid)
  epsilon_decay: 0.995

# Gymnasium's toy-text ids (FrozenLake-v1, FrozenLake8x8-v1, CliffWalking-v1,
# CliffWalkingSlippery-v1, Taxi-v4) take the defaults above: their state s is one integer
# variable, so the lattice is its own values (a CAT-RL interval is a range of cell indices,
# which on a grid map joins cells of a row, then of neighbouring rows).
