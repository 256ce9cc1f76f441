# Tabular Q-learning (the paper's eq. 3), symseed/agents/tabular.py. Schema 1.
# rl-zoo3 has no tabular algorithm: these values are ours unless a comment says otherwise.
# grid: bins per real state variable over its bounds (integer variables: their lattice).
# batch: episodes stepped in lockstep (vectorised numpy).
# n_timesteps / episodes / eval_every: the default run budget and evaluation schedule.
schema: 1
defaults:
  alpha: 0.1            # ours (a common tabular learning rate)
  gamma: 0.99           # as CAT-RL's code (environments.md)
  epsilon_start: 1.0    # as CAT-RL's code
  epsilon_min: 0.05     # as CAT-RL's code
  epsilon_decay: 0.999  # per episode, as CAT-RL's 27x27 office map
  batch: 64             # ours: 64 lockstep episodes (throughput: benchmarks/agents.py)
  q_init: 0.0
  grid: 20              # ours: 20 bins per real variable
  episodes: 5000        # the paper's Office World budget (Fig. 9, 10)
  eval_every: 100       # the paper: every 100 training episodes

symseed/SafariCar-v0:
  grid: [60, 40]        # ours: p in 0.06 steps, v in 0.0035 steps

symseed/BrakingCar-v0:
  grid: [30, 20]        # ours: v in 0.5 m/s, p in 0.5 m
  gamma: 1.0            # ours: episodes end within 100 steps; undiscounted braking cost

CartPole-v1:
  grid: [3, 3, 12, 12]  # ours: the pole angle and its velocity matter most
  epsilon_decay: 0.995

symseed/OfficeWorld1-v0:
  gamma: 0.99           # CAT-RL's office domain
symseed/OfficeWorld2-v0:
  gamma: 0.99
symseed/OfficeWorld3-v0:
  gamma: 0.99

# Gymnasium's toy-text ids (symseed/envs/toy_text.py): the state is one integer variable s, so
# the table has one cell per state (no grid). Chosen once, before any run, and the same for
# every ratio, base and strategy (none tuned to make seeding win): the defaults above, i.e.
# alpha 0.1, gamma 0.99, epsilon from 1.0 down by 0.999 per episode to 0.05 (reached after
# ~3,000 of the 5,000 default episodes), Q initialised at 0.
FrozenLake-v1:
  episodes: 5000        # the defaults' budget; 100-step episodes (the registration's limit)
FrozenLake8x8-v1:
  # 200-step episodes (the registration's limit). Slippery, its one reward at the far corner:
  # from the standard start, epsilon-greedy exploration rarely reaches it within 5,000
  # episodes. Kept at the defaults' budget and decay on purpose: the sparse-reward case the
  # comparison is about (issue 19), not a budget tuned until the baseline solves it.
  episodes: 5000
  epsilon_decay: 0.999
CliffWalking-v1:
  # registered without a time limit: symseed runs cap its episodes at 1,000 steps
  # (symseed.agents.run.DEFAULT_MAX_STEPS); rewards -1 per step, -100 per fall
  episodes: 5000
CliffWalkingSlippery-v1:
  episodes: 5000        # as CliffWalking-v1 (capped at 1,000 steps)
Taxi-v4:
  episodes: 5000        # 200-step episodes (the registration's limit)
