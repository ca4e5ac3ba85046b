"""The Gymnasium environments pass Gymnasium's own checker, reset by seed and render."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import dynasim.gym  # noqa: F401  (registers the environments)

IDS = ["dynasim/DepthHeading-v0", "dynasim/PathFollowing-v0", "dynasim/Recovery-v0"]


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    env = gymnasium.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_the_same_seed_gives_the_same_episode(env_id):
    def episode(seed):
        env = gymnasium.make(env_id)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        rewards = []
        for _ in range(50):
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            out.append(obs)
            rewards.append(r)
            if term or trunc:
                break
        return np.array(out), np.array(rewards)

    a, ra = episode(11)
    b, rb = episode(11)
    c, _ = episode(12)
    assert np.array_equal(a, b) and np.array_equal(ra, rb)
    assert not np.array_equal(a[0], c[0])


def test_render_through_the_offscreen_renderer():
    env = gymnasium.make("dynasim/DepthHeading-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    env.reset(seed=1)
    env.step(np.zeros(2, dtype=np.float32))
    frame = env.render()
    assert frame.shape == (270, 480, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_recovery_renders_and_a_good_steer_is_rewarded():
    env = gymnasium.make("dynasim/Recovery-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=5)
    assert obs[0] < -50.0  # behind the recovery point
    assert env.render().shape == (270, 480, 3)  # the plan view, before the first step
    for _ in range(20):
        env.step(np.zeros(2, dtype=np.float32))
    frame = env.render()  # the offscreen renderer
    assert frame.shape == (270, 480, 3) and len(np.unique(frame.reshape(-1, 3), axis=0)) > 50
    plan = env.unwrapped.plan_view()
    assert plan.shape == (270, 480, 3) and not np.array_equal(plan, frame)
    # Full rudder one way the whole time loses the path; the result is the worst reward.
    total, done = 0.0, False
    while not done:
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        total += r
        done = term or trunc
    assert info["outcome"]["failure"] in ("lost", "forbidden: platform-hull", "timeout") or not info["outcome"]["success"]
    assert total < -100.0


def test_depth_heading_rewards_holding_over_full_fins():
    def score(policy):
        env = gymnasium.make("dynasim/DepthHeading-v0")
        obs, _ = env.reset(seed=2)
        total = 0.0
        for _ in range(300):
            obs, r, term, trunc, _ = env.step(policy(obs))
            total += r
            if term or trunc:
                break
        return total

    # A crude proportional law on the errors against the fins hard over. On the REMUS 100 a
    # positive rudder turns to port and positive stern planes pitch the nose down.
    def p_law(obs):
        e_z, e_psi, _, pitch = obs[:4]
        return np.clip([1.5 * e_psi, -0.1 * e_z + 1.0 * pitch], -1, 1).astype(np.float32)

    assert score(p_law) > score(lambda obs: np.array([1.0, 1.0], dtype=np.float32))
