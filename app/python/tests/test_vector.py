"""VectorSession and the native vector environment: a batch is its runs alone, bit for bit;
the vector env is Gymnasium's vector API (spaces, autoreset) and each of its environments is
the single environment with the matching seed."""

import gymnasium
import numpy as np
import pytest

import dynasim
import dynasim.gym  # noqa: F401  (registers the environments)
from dynasim.gym import DepthHeadingEnv, DepthHeadingVectorEnv


def scenario(yaw_deg):
    return dynasim.Scenario.build(
        "remus100",
        3.0,
        initial={"z_m": 10.0, "u_mps": 1.5, "rpm": 1500.0, "yaw_deg": yaw_deg},
        current={"speed_mps": 0.3, "direction_deg": 40.0},
    )


def test_a_vector_session_is_its_sessions_alone_bit_for_bit():
    scenarios = [scenario(30.0 * i) for i in range(5)]
    rudders = np.linspace(-8.0, 8.0, 5)
    vs = dynasim.VectorSession(scenarios)
    vs.command(rudder_deg=rudders, stern_plane_deg=2.0)
    taken = np.zeros(5, dtype=np.int64)
    for n in (1, 9, 120, 400):  # past the scenarios' 3 s
        taken += vs.step(n)
    assert list(taken) == [300] * 5
    states = vs.states()
    assert states.shape == (5, 17) and states.dtype == np.float64
    for i, s in enumerate(scenarios):
        alone = dynasim.Session(s)
        alone.command(rudder_deg=float(rudders[i]), stern_plane_deg=2.0)
        alone.step(1000)
        assert np.array_equal(states[i], alone.state_vector()[:17]), i
    assert vs.errors() == [None] * 5


def test_states_go_into_the_buffer_given_and_restart_starts_over():
    vs = dynasim.VectorSession([scenario(0.0)] * 3, endless=True)
    out = np.zeros((3, 17))
    start = vs.states(out).copy()
    vs.step(50)
    moved = vs.states(out)
    assert moved is out and not np.array_equal(out, start)
    vs.restart(1)
    again = vs.states()
    assert np.array_equal(again[1], start[1])
    assert np.array_equal(again[0], out[0]) and np.array_equal(again[2], out[2])
    vs.restart(2, scenario(90.0))
    assert vs.states()[2, vs.column("yaw")] == pytest.approx(np.pi / 2)


def test_bad_vector_calls_are_input_errors():
    vs = dynasim.VectorSession([scenario(0.0)] * 2)
    with pytest.raises(dynasim.InputError, match="one per run"):
        vs._v.command_group("rudder", [0.1])
    with pytest.raises(dynasim.InputError, match="finite"):
        vs.command(rudder_rad=[0.1, float("nan")])
    with pytest.raises(dynasim.InputError, match="no `flaps`"):
        vs.command(flaps=1.0)
    with pytest.raises(dynasim.InputError, match="has 2 runs"):
        vs.restart(2)
    with pytest.raises(dynasim.InputError, match="steps >= 0"):
        vs.step(-1)
    with pytest.raises(dynasim.InputError, match="1 to"):
        dynasim.VectorSession([])


def test_make_vec_gives_the_native_vector_env():
    env = gymnasium.make_vec(
        "dynasim/DepthHeading-v0", num_envs=8, vectorization_mode="vector_entry_point"
    )
    assert isinstance(env.unwrapped, DepthHeadingVectorEnv)
    assert env.unwrapped.max_episode_steps == 600
    obs, info = env.reset(seed=3)
    assert obs.shape == (8, 9) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    assert info["target_depth_m"].shape == (8,)
    env.action_space.seed(3)
    for _ in range(5):
        obs, rew, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert rew.shape == (8,) and rew.dtype == np.float64
        assert term.dtype == bool and trunc.dtype == bool
    env.close()


def run_single(seed, actions, max_time_s):
    env = DepthHeadingEnv(max_time_s=max_time_s)
    obs, _ = env.reset(seed=seed)
    out = [(obs, 0.0, False, False)]
    for a in actions:
        if out[-1][2] or out[-1][3]:
            obs, _ = env.reset()  # what NEXT_STEP autoreset does
            out.append((obs, 0.0, False, False))
            continue
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
    return out


def test_each_vector_env_is_the_single_env_with_its_seed_autoreset_included():
    n, steps, max_time_s = 4, 45, 2.0  # two episodes and a bit (20 control periods each)
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1.2, 1.2, size=(steps, n, 2)).astype(np.float32)
    env = DepthHeadingVectorEnv(num_envs=n, max_time_s=max_time_s)
    obs, _ = env.reset(seed=100)
    got = [[(obs[i].copy(), 0.0, False, False)] for i in range(n)]
    for k in range(steps):
        obs, rew, term, trunc, _ = env.step(actions[k])
        for i in range(n):
            got[i].append((obs[i].copy(), rew[i], term[i], trunc[i]))
    for i in range(n):
        want = run_single(100 + i, actions[:, i], max_time_s)
        assert len(want) == len(got[i])
        for k, (w, g) in enumerate(zip(want, got[i])):
            assert np.array_equal(w[0], g[0]), (i, k)
            assert w[1] == g[1] and bool(w[2]) == bool(g[2]) and bool(w[3]) == bool(g[3]), (i, k)
    # The episodes did end and start again.
    assert any(g[3] for g in got[0]) and got[0][21][1] == 0.0


def test_the_vector_env_matches_gymnasiums_sync_vector_env():
    n = 3
    native = gymnasium.make_vec(
        "dynasim/DepthHeading-v0", num_envs=n, vectorization_mode="vector_entry_point"
    )
    sync = gymnasium.make_vec("dynasim/DepthHeading-v0", num_envs=n, vectorization_mode="sync")
    a_obs, _ = native.reset(seed=9)
    b_obs, _ = sync.reset(seed=9)
    assert np.array_equal(a_obs, b_obs)
    native.action_space.seed(9)
    for _ in range(30):
        act = native.action_space.sample()
        a = native.step(act)
        b = sync.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert np.array_equal(x, y)


def test_reset_options_set_targets_and_start_in_both_envs_alike():
    options = {"target_depth_m": 12.5, "target_heading_rad": 0.75, "initial": {"z_m": 20.0, "yaw_deg": 30.0}}
    single = DepthHeadingEnv()
    obs, info = single.reset(seed=4, options=options)
    assert info["target_depth_m"] == 12.5 and info["target_heading_rad"] == 0.75
    assert obs[0] == np.float32(20.0 - 12.5)
    assert single.observation_space.contains(obs)
    vec = DepthHeadingVectorEnv(num_envs=2)
    vobs, vinfo = vec.reset(seed=4, options=options)
    assert np.array_equal(vobs[0], obs)
    assert list(vinfo["target_depth_m"]) == [12.5, 12.5]
    actions = np.full((2, 2), 0.3, dtype=np.float32)
    for _ in range(10):
        obs, r, *_ = single.step(actions[0])
        vobs, vr, *_ = vec.step(actions)
        assert np.array_equal(vobs[0], obs) and vr[0] == r
    # A plain reset starts from the default start again.
    vobs, _ = vec.reset(seed=4)
    obs, _ = single.reset(seed=4)
    assert np.array_equal(vobs[0], obs) and obs[0] == np.float32(10.0 - single.target_depth_m)
    with pytest.raises(dynasim.InputError, match="unknown"):
        single.reset(options={"initial": {"depth": 3.0}})
    with pytest.raises(dynasim.InputError, match="finite"):
        vec.reset(options={"target_depth_m": [1.0, float("inf")]})


def test_drive_commands_steps_and_reports_in_one_call():
    vs = dynasim.VectorSession([scenario(0.0)] * 3, endless=True)
    other = dynasim.VectorSession([scenario(0.0)] * 3, endless=True)
    fins = np.array([[0.1, 0.0], [0.0, 0.05], [-0.1, -0.05]])
    raw, stopped = vs._v.drive(["rudder", "stern_plane"], fins.tobytes(), 25)
    other.command(rudder_rad=fins[:, 0], stern_plane_rad=fins[:, 1])
    other.step(25)
    assert stopped == 0
    assert np.array_equal(np.frombuffer(raw).reshape(3, -1), other.states())
    with pytest.raises(dynasim.InputError, match="3 × 2 float64"):
        vs._v.drive(["rudder", "stern_plane"], fins[:2].tobytes(), 1)
    bad = fins.copy()
    bad[1, 1] = np.nan
    with pytest.raises(dynasim.InputError, match="run 1: expected a finite"):
        vs._v.drive(["rudder", "stern_plane"], bad.tobytes(), 1)
    with pytest.raises(dynasim.InputError, match="no actuator group `flaps`"):
        vs._v.drive(["flaps"], np.zeros(3).tobytes(), 1)


def test_each_path_following_vector_env_is_the_single_env_with_its_seed():
    from dynasim.gym import PathFollowingEnv, PathFollowingVectorEnv

    n, steps, max_time_s = 2, 900, 70.0  # an episode of 700 control periods, then a new one

    def policy(obs):  # steer onto the leg: the heading error and the cross-track
        rudder = np.clip(1.2 * obs[..., 1] + 0.05 * obs[..., 0], -1.0, 1.0)
        planes = np.clip(-0.1 * obs[..., 2] + 1.0 * obs[..., 5], -1.0, 1.0)
        return np.stack([rudder, planes], axis=-1).astype(np.float32)

    env = PathFollowingVectorEnv(num_envs=n, max_time_s=max_time_s)
    obs, _ = env.reset(seed=40)
    got = [[(obs[i].copy(), 0.0, False, False)] for i in range(n)]
    legs = []
    for _ in range(steps):
        obs, rew, term, trunc, info = env.step(policy(obs))
        legs.append(info["leg"].copy())
        for i in range(n):
            got[i].append((obs[i].copy(), rew[i], term[i], trunc[i]))
    assert max(int(l.max()) for l in legs) >= 1, "a leg was passed"
    for i in range(n):
        single = PathFollowingEnv(max_time_s=max_time_s)
        o, _ = single.reset(seed=40 + i)
        want = [(o, 0.0, False, False)]
        for _ in range(steps):
            if want[-1][2] or want[-1][3]:
                o, _ = single.reset()
                want.append((o, 0.0, False, False))
                continue
            o, r, te, tr, _ = single.step(policy(want[-1][0]))
            want.append((o, r, te, tr))
        for k, (w, g) in enumerate(zip(want, got[i])):
            assert np.array_equal(w[0], g[0]), (i, k)
            assert w[1] == g[1] and bool(w[2]) == bool(g[2]) and bool(w[3]) == bool(g[3]), (i, k)
    made = gymnasium.make_vec(
        "dynasim/PathFollowing-v0", num_envs=3, vectorization_mode="vector_entry_point"
    )
    o, _ = made.reset(seed=1)
    assert made.observation_space.contains(o) and made.unwrapped.max_episode_steps == 3000


def test_each_recovery_vector_env_is_the_single_env_with_its_seed():
    from dynasim.gym import RecoveryEnv, RecoveryVectorEnv

    n = 2
    rng = np.random.default_rng(3)
    # Rudder and planes hard over lose the path in about 620 control periods: episodes end
    # (lost) and start again.
    actions = np.concatenate(
        [np.tile([1.0, 1.0], (700, n, 1)), rng.uniform(-1, 1, (200, n, 2))]
    ).astype(np.float32)
    env = RecoveryVectorEnv(num_envs=n)
    obs, info = env.reset(seed=21)
    got = [[(obs[i].copy(), 0.0, False, False)] for i in range(n)]
    ends = 0
    for k in range(len(actions)):
        obs, rew, term, trunc, info = env.step(actions[k])
        ends += int(np.sum(term | trunc))
        for i in range(n):
            got[i].append((obs[i].copy(), rew[i], term[i], trunc[i]))
    assert ends >= n, "every flight ended at least once"
    for i in range(n):
        single = RecoveryEnv()
        o, _ = single.reset(seed=21 + i)
        want = [(o, 0.0, False, False)]
        for k in range(len(actions)):
            if want[-1][2] or want[-1][3]:
                o, _ = single.reset()
                want.append((o, 0.0, False, False))
                continue
            o, r, te, tr, _ = single.step(actions[k, i])
            want.append((o, r, te, tr))
        for k, (w, g) in enumerate(zip(want, got[i])):
            assert np.array_equal(w[0], g[0]), (i, k)
            assert w[1] == g[1] and bool(w[2]) == bool(g[2]) and bool(w[3]) == bool(g[3]), (i, k)
    made = gymnasium.make_vec("dynasim/Recovery-v0", num_envs=2, vectorization_mode="vector_entry_point")
    o, _ = made.reset(seed=2)
    assert made.observation_space.contains(o)


def test_a_command_while_missions_fly_warns_and_the_readme_example_turns():
    free = dynasim.Scenario.build("remus100", 60.0, z_m=10.0, u_mps=1.5, rpm=1500.0)
    vs = dynasim.VectorSession([free] * 4)
    vs.command(rudder_deg=np.linspace(-10, 10, 4))
    vs.step(500)
    yaw = vs.states()[:, vs.column("yaw")]
    assert len(set(yaw.tolist())) == 4, "each run turns as its rudder says"
    flying = dynasim.examples.scenario("pool-box")
    vm = dynasim.VectorSession([flying, free])
    with pytest.warns(dynasim.MissionOverrideWarning, match="1 of the 2 runs"):
        vm.command(rudder_deg=5.0)
