"""Steps per second of the gymnasium environment (``pip install '.[gym]'``).

python benches/env_steps.py
"""

import time

import gymnasium
import numpy as np

import omnismc.envs  # noqa: F401  (registers the environment)


def rate(residual: bool, steps: int = 50_000) -> float:
    env = gymnasium.make("omnismc/OmniTrack-v0", residual=residual)
    env.reset(seed=0)
    action = np.zeros(3, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


if __name__ == "__main__":
    for residual in (False, True):
        print(f"residual={residual}: {rate(residual):,.0f} steps/s (through gymnasium.make's wrappers)")
