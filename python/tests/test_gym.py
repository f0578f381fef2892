"""The gymnasium environments pass gymnasium's `check_env`, run 10 episodes of a random policy,
are registered under `supertwist/`, and are deterministic under gymnasium's seeding."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import supertwist.gym as sgym

ENVS = [(cls, action) for cls in (sgym.HoverEnv, sgym.WaypointEnv)
        for action in ("rotor", "attitude")]


@pytest.mark.parametrize("cls,action", ENVS, ids=[f"{c.__name__}-{a}" for c, a in ENVS])
def test_check_env_passes_and_a_random_policy_runs_10_episodes(cls, action):
    env = cls(action=action)
    check_env(env, skip_render_check=True)
    env.action_space.seed(0)
    for episode in range(10):
        obs, info = env.reset(seed=episode)
        assert env.observation_space.contains(obs)
        steps, done = 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            assert np.isfinite(reward) and env.observation_space.contains(obs)
            done = terminated or truncated
            steps += 1
        assert info["status"] in {"crashed", "diverged", "flyaway", "out_of_bounds",
                                  "completed", "done"}
        assert steps <= 1000 * (2 if cls is sgym.WaypointEnv else 1)


def test_the_same_seed_gives_the_same_episode():
    def episode(seed):
        env = gymnasium.make("supertwist/Hover-v0", action="rotor")
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(20):
            obs, *_ = env.step(env.action_space.sample())
            out.append(obs)
        return np.array(out)

    np.testing.assert_array_equal(episode(3), episode(3))
    assert not np.array_equal(episode(3), episode(4))


def test_holding_the_hover_action_hovers_and_truncates_at_the_end():
    env = gymnasium.make("supertwist/Hover-v0", action="attitude")
    obs, _ = env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and info["status"] == "completed" and steps == 1000
    assert info["distance_m"] < 1.0 and total > 800


def test_a_failure_terminates_with_the_penalty():
    env = sgym.WaypointEnv(action="rotor")
    env.reset(seed=0)
    while True:
        _, reward, terminated, truncated, info = env.step(-np.ones(4, dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated and info["status"] == "crashed" and reward == sgym.FAILURE_PENALTY
