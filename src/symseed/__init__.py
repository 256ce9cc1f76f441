"""symseed: symbolic state seeding for reinforcement learning."""

from __future__ import annotations

from symseed.envs import register as _register_envs

__version__ = "0.1.0"

_register_envs()
