"""Smoke check: one tiny SB3 DQN run of each strategy on MountainCar-v0 (2,000 steps)."""
import time
from symseed.agents import default_config, run
K5 = "docs/results/beyond-mountaincar/mountaincar_k5_seeds.json"
for strategy, extra in [("fresh", {}), ("learning-progress", {}), ("k-step", {"seeds_file": K5}),
                        ("reverse-curriculum", {"seeds_file": K5})]:
    t = time.process_time()
    c = default_config("MountainCar-v0", "dqn", p_seed=0.5, base="standard", strategy=strategy,
                       budget_steps=2000, eval_every=2000, eval_episodes=1, **extra)
    r = run(c)
    s = {k: v for k, v in r.summary.items() if k.startswith("strategy_")}
    starts = r.train["episode_start"]
    print(strategy, "episodes", len(starts), "seeded", sum(x >= 0 for x in starts), s,
          f"cpu {time.process_time() - t:.1f}s", flush=True)
