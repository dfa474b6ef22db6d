"""A worked RL example: REINFORCE with a numpy policy on the SuperSuit-vectorised env.

Both seats learn one shared linear-Gaussian policy to bring their open hand
to the ball, which rests in the middle (``reward_fn``: minus the hand's
distance from the ball, in metres, each step). The policy sets reach and
height; the hand stays open. The env is vectorised with SuperSuit (each seat of each copy is
one row), so the loop is the one a single-agent RL library would run. No
torch: the policy is a 17 x 3 matrix, and its gradient is written out.

Run it with ``python examples/rl_reach_policy_gradient.py``; it prints the
mean reward per step of each episode, which rises as the hands learn to
go to the ball. ``tests/test_rl_example.py`` runs it in CI.
"""

from __future__ import annotations

import numpy as np
import supersuit as ss

import cocreate_ma
from cocreate_ma.world.state import WorldState


class HandAtBall:
    """Reward each seat with minus the distance of its hand from the ball (metres)."""

    def __call__(self, state: WorldState, events: object) -> dict[str, float]:
        """The step's rewards."""
        gap = np.linalg.norm(state.hand_pos_m - state.ball_pos_m, axis=1)
        return {"seat_0": -float(gap[0]), "seat_1": -float(gap[1])}


def make_vec_env(copies: int, episode_s: float):
    """``copies`` envs, both seats of each a row: ``2 * copies`` rows."""
    # A fixed start (ball in the middle, no posture jitter) makes the
    # vectoriser's unseeded automatic resets repeat the same start.
    env = cocreate_ma.parallel_env(
        duration_s=episode_s, ball_start="middle", posture_jitter=0.0, reward_fn=HandAtBall()
    )
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    return ss.concat_vec_envs_v1(vec, copies, num_cpus=0, base_class="gymnasium")


def train(
    episodes: int = 20,
    copies: int = 2,
    episode_s: float = 1.5,
    learning_rate: float = 0.05,
    sigma: float = 0.15,
    seed: int = 0,
) -> list[float]:
    """Train the policy; return the mean reward per step of each episode.

    Args:
        episodes: Episodes to train for (one update after each).
        copies: Env copies in the vector env (two rows each).
        episode_s: Simulated seconds per episode (20 steps per second).
        learning_rate: Step size of the gradient ascent.
        sigma: Standard deviation of the Gaussian exploration noise.
        seed: Seed of the env and of the noise.
    """
    rng = np.random.default_rng(seed)
    vec = make_vec_env(copies, episode_s)
    obs, _ = vec.reset(seed=seed)
    n_obs = obs.shape[1]
    weights = np.zeros((n_obs + 1, 2))  # mean target (reach, height) = features @ weights
    weights[-1] = [0.3, 0.5]  # start at the rest posture
    steps = round(episode_s * 20)
    history = []
    for _ in range(episodes):
        features, noises, rewards = [], [], []
        for _ in range(steps):
            x = np.hstack([obs, np.ones((len(obs), 1))])
            noise = rng.normal(0.0, sigma, (len(obs), 2))
            target = np.clip(x @ weights + noise, 0.0, 1.0)
            action = np.hstack([target, np.zeros((len(obs), 1))]).astype(np.float32)  # open
            obs, reward, _, _, _ = vec.step(action)
            features.append(x)
            noises.append(noise)
            rewards.append(reward)
        r = np.array(rewards)  # (steps, rows)
        returns = np.cumsum(r[::-1], axis=0)[::-1]  # reward-to-go per row
        advantage = returns - returns.mean(axis=1, keepdims=True)  # baseline: the rows' mean
        advantage /= advantage.std() + 1e-8
        # d log N(a; mu, sigma) / d weights = x^T (a - mu) / sigma^2, with a - mu = noise.
        grad = sum(
            f.T @ (n * adv[:, None]) for f, n, adv in zip(features, noises, advantage, strict=True)
        )
        weights += learning_rate * grad / (sigma**2 * steps * len(obs))
        history.append(float(r.mean()))
    vec.close()
    return history


if __name__ == "__main__":
    for episode, mean in enumerate(train()):
        print(f"episode {episode:2d}: mean reward per step {mean:+.3f}")
