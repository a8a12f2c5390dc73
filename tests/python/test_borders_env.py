"""Trust at every border (issue 22): the gymnasium environment. Actions clipped to the action
space, keywords validated, no step after the end, frames rendered, copies that continue bit for
bit, and observations that never leave the observation space."""

import copy
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import omnismc

gymnasium = pytest.importorskip("gymnasium")
from omnismc.envs import OmniTrackEnv  # noqa: E402

SHORT = dict(control_period=1e-3, t_end=0.3)


def states(env: OmniTrackEnv, actions: list) -> np.ndarray:
    out = []
    for a in actions:
        env.step(a)
        out.append(env._stepper.state)
    return np.array(out)


@pytest.mark.parametrize("legacy", [False, True])
@pytest.mark.parametrize("residual, bound", [(False, 50.0), (True, 5.0)])
def test_actions_outside_the_space_are_clipped_to_it(residual: bool, bound: float, legacy: bool) -> None:
    sc = omnismc.paper_scenario("smc", **SHORT)
    kw = dict(residual=residual, max_input=bound) if not residual else dict(residual=True, residual_limit=bound)
    wild, tame = OmniTrackEnv(sc, legacy=legacy, **kw), OmniTrackEnv(sc, legacy=legacy, **kw)
    high = bound if legacy else 1.0
    assert wild.action_space.high[0] == high and wild.action_space.low[0] == -high
    wild.reset(seed=1)
    tame.reset(seed=1)
    big = [np.array([1e4, -1e4, 0.06 * high]), np.array([-np.inf, 2 * high, -2 * high])]
    clipped = [np.clip(a, -high, high) for a in big]
    np.testing.assert_array_equal(states(wild, big * 20), states(tame, clipped * 20))
    if not residual:
        # The input in force: the action in drive input units (scaled by max_input when normalised).
        np.testing.assert_array_equal(wild._stepper.input, clipped[1] * (bound / high))


@pytest.mark.parametrize(
    "action",
    [
        [np.nan, 0, 0],
        [0, 0],
        "left",
        [[0, 0, 0]],
        None,
        [True, False, True],
        np.array([1j, 0, 0]),
        ["1", "2", "3"],
        np.zeros((1, 3)),
        object(),
        np.array([np.nan, 0, 0], dtype=np.float32),
    ],
)
def test_an_action_that_is_not_three_numbers_is_refused(action) -> None:  # type: ignore[no-untyped-def]
    env = OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT))
    env.reset()
    with pytest.raises(omnismc.ParameterError) as e:
        env.step(action)
    assert e.value.field == "action"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"max_input": 0.0}, "max_input"),
        ({"max_input": -5}, "max_input"),
        ({"max_input": float("nan")}, "max_input"),
        ({"max_input": float("inf")}, "max_input"),
        ({"max_input": "300"}, "max_input"),
        ({"max_input": True}, "max_input"),
        ({"max_input": 1e39}, "max_input"),
        ({"residual": True, "residual_limit": 1e-50}, "residual_limit"),
        ({"scenario": omnismc.paper_scenario("smc", input_limit=1e300)}, "max_input"),
        ({"residual": True, "residual_limit": 0}, "residual_limit"),
        ({"residual": True, "residual_limit": float("nan")}, "residual_limit"),
        ({"residual_limit": [1, 2]}, "residual_limit"),
        ({"lost": float("nan")}, "lost"),
        ({"lost": 0.0}, "lost"),
        ({"lost": -1.0}, "lost"),
        ({"lost": "far"}, "lost"),
        ({"scenario": "paper"}, "scenario"),
        ({"scenario": {"t_end": 1.0}}, "scenario"),
        ({"render_mode": "human"}, "render_mode"),
        ({"render_mode": "rgb"}, "render_mode"),
        ({"residual": "yes"}, "residual"),
    ],
)
def test_keywords_are_validated_naming_them(kwargs: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        OmniTrackEnv(**kwargs)
    assert e.value.field == field, str(e.value)
    # Through gymnasium.make too (but "human": gymnasium draws our rgb_array frames itself then).
    if kwargs.get("render_mode") != "human":
        with pytest.raises(omnismc.ParameterError):
            gymnasium.make("omnismc/OmniTrack-v0", **kwargs)


def test_actions_of_ints_or_float32_are_numbers() -> None:
    sc = omnismc.paper_scenario("smc", **SHORT)
    runs = []
    for a in (
        [1, 2, 3],
        (1.0, 2.0, 3.0),
        np.array([1, 2, 3]),
        np.array([1, 2, 3], dtype=np.float32),
        [np.float32(1), np.int64(2), 3.0],
    ):
        env = OmniTrackEnv(sc)
        env.reset(seed=0)
        runs.append(states(env, [a] * 5))
    for r in runs[1:]:
        np.testing.assert_array_equal(r, runs[0])


def test_lost_may_be_infinite() -> None:
    env = OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT), lost=float("inf"))
    env.reset()
    assert env.step(np.full(3, 300.0))[2] is False


def test_stepping_after_the_end_raises_until_reset() -> None:
    env = OmniTrackEnv(omnismc.paper_scenario("smc", control_period=1e-3, t_end=0.01), residual=True)
    env.reset(seed=0)
    for _ in range(10):
        _, _, terminated, truncated, _ = env.step(np.zeros(3))
    assert truncated and not terminated
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(3))
    env.reset()
    env.step(np.zeros(3))
    lost = OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT), lost=0.01)
    lost.reset()
    terminated = False
    while not terminated:
        _, _, terminated, truncated, _ = lost.step(np.full(3, 300.0))
    with pytest.raises(gymnasium.error.ResetNeeded):
        lost.step(np.zeros(3))


@pytest.mark.parametrize("legacy", [False, True])
def test_a_diverged_episode_holds_a_finite_observation_and_needs_a_reset(legacy: bool) -> None:
    env = OmniTrackEnv(
        omnismc.paper_scenario("smc", control_period=1e-3, t_end=5.0, state_bound=4.0),
        lost=float("inf"),
        legacy=legacy,
    )
    env.reset()
    info: dict = {}
    for _ in range(5000):
        obs, reward, terminated, truncated, info = env.step(np.array([300.0, -300.0, 0.0]))
        assert env.observation_space.contains(obs)
        if terminated:
            break
    assert info.get("diverged") and reward == (-1e6 if legacy else omnismc.envs.DIVERGED_REWARD)
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(3))


def test_under_sensor_dropout_the_observation_stays_in_the_space_and_says_it_was_held() -> None:
    sc = omnismc.paper_scenario(
        "smc", "noise", control_period=1e-3, t_end=1.0, sensor_dropout=0.3, seed=5, encoder_resolution=4096
    )
    env = OmniTrackEnv(sc, residual=True)
    obs, info = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    previous, held = obs, 0
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(np.zeros(3))
        done = terminated or truncated
        assert env.observation_space.contains(obs) and np.isfinite(obs).all()
        if info["lost"]:
            held += 1
            np.testing.assert_array_equal(obs, previous)
        previous = obs
    assert 200 < held < 400  # ~30 % of 1000 samples


def test_an_episode_starting_on_a_lost_sample_observes_zeros() -> None:
    for seed in range(40):
        sc = omnismc.paper_scenario("smc", control_period=1e-3, t_end=0.1, sensor_dropout=0.5, seed=seed)
        env = OmniTrackEnv(sc)
        obs, info = env.reset()
        if info["lost"]:
            np.testing.assert_array_equal(obs, np.zeros(9))
            return
    pytest.fail("no episode started on a lost sample")  # pragma: no cover - 2**-40


def sil_env() -> OmniTrackEnv:
    # Every piece of state: the ASMC-RBF's weights, noise, encoders, a delay, lost samples.
    sc = omnismc.paper_scenario(
        "asmc_rbf",
        "noise",
        control_period=1e-3,
        t_end=0.6,
        compute_delay=5e-4,
        encoder_resolution=2048,
        sensor_dropout=0.1,
        heading_wrap=True,
        seed=9,
    )
    return OmniTrackEnv(sc, residual=True, render_mode="rgb_array")


def rollout(env: OmniTrackEnv, n: int, rng_seed: int) -> list:
    rng = np.random.default_rng(rng_seed)
    out = []
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-20, 20, 3).astype(np.float32))
        out.append((obs.tobytes(), reward, terminated, truncated, info["lost"], info["u"].tobytes()))
    return out


@pytest.mark.parametrize("how", ["deepcopy", "copy", "pickle"])
def test_the_env_copies_and_pickles_mid_episode_and_continues_bit_for_bit(how: str) -> None:
    env = sil_env()
    env.reset(seed=4)
    rollout(env, 250, 0)
    env.render()  # a renderer made: it does not travel, and is made again
    if how == "deepcopy":
        twin = copy.deepcopy(env)
    elif how == "copy":
        twin = copy.copy(env)
        twin._stepper = copy.copy(env._stepper)
    else:
        twin = pickle.loads(pickle.dumps(env))
    assert twin._stepper.time == env._stepper.time
    np.testing.assert_array_equal(twin._stepper.state, env._stepper.state)
    assert rollout(twin, 300, 1) == rollout(env, 300, 1)
    np.testing.assert_array_equal(twin.render(), env.render())
    # The copies are independent: stepping one leaves the other.
    t = env._stepper.time
    twin.step(np.zeros(3))
    assert env._stepper.time == t
    # And a fresh episode of each is the same too (gymnasium's np_random travelled).
    assert twin.np_random.bit_generator.state == env.np_random.bit_generator.state


def test_the_stepper_refuses_a_malformed_state() -> None:
    s = omnismc._core.Stepper(omnismc.paper_scenario("smc", **SHORT))
    with pytest.raises(omnismc.ParameterError) as e:
        s.__setstate__((None, b"s\x00\x01"))
    assert e.value.field == "state"


def test_rgb_array_frames_show_the_robot_its_wheels_the_path_and_the_trail() -> None:
    pytest.importorskip("matplotlib")
    from omnismc import drawing

    env = OmniTrackEnv(
        omnismc.paper_scenario("smc", control_period=1e-3, t_end=2.0), residual=True, render_mode="rgb_array"
    )
    env.reset(seed=0)
    for _ in range(600):
        env.step(np.zeros(3))
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.shape == (480, 480, 3)
    renderer = env._renderer
    x = env._stepper.state
    L = omnismc.paper_scenario().plant_params["wheel_distance"]

    def colour(px: tuple) -> np.ndarray:
        return frame[px[0], px[1]].astype(int)

    def rgb(hex_: str) -> np.ndarray:
        return np.array([int(hex_[i : i + 2], 16) for i in (1, 3, 5)])

    # The heading triangle at the body's centre, the body between it and the rim.
    assert np.abs(colour(renderer.pixel(x[0], x[1])) - rgb(drawing.HEADING)).max() < 30
    behind = (x[0] - 0.7 * L * np.cos(x[2]), x[1] - 0.7 * L * np.sin(x[2]))
    assert np.abs(colour(renderer.pixel(*behind)) - rgb(drawing.BODY)).max() < 30
    # Each wheel where the plant's wheel Jacobian puts it, in its own colour.
    for centre, hex_ in zip(drawing.wheel_positions(x[:3], L), drawing.WHEELS):
        assert np.abs(colour(renderer.pixel(*centre)) - rgb(hex_)).max() < 40, hex_
    # The reference path where the robot has not been, and the trail behind it.
    path = env._stepper.reference_path(np.linspace(0, 2.0, 400))[:, :2]
    trail = np.array(env._trail)

    def clearance(p: np.ndarray) -> float:
        return min(np.hypot(*(trail - p).T).min(), np.hypot(p[0] - x[0], p[1] - x[1]) - L)

    far = max(path, key=clearance)
    assert clearance(far) > 0.05

    def near(p: np.ndarray, hex_: str) -> bool:
        r, c = renderer.pixel(*p)
        patch = frame[r - 2 : r + 3, c - 2 : c + 3].reshape(-1, 3).astype(int)
        return bool((np.abs(patch - rgb(hex_)).max(axis=1) < 60).any())

    assert near(far, drawing.PATH)
    behind_robot = max(trail, key=lambda p: np.hypot(p[0] - x[0], p[1] - x[1]))
    assert near(behind_robot, drawing.TRAIL)
    assert not near(far, drawing.TRAIL) and not near(behind_robot, drawing.WHEELS[0])
    # The frame moves with the robot.
    for _ in range(100):
        env.step(np.zeros(3))
    assert not np.array_equal(env.render(), frame)


def test_the_three_wheels_sit_where_the_plant_has_them() -> None:
    from omnismc import drawing

    # A wheel rolls along the rim's tangent: moving the body towards wheel i does not turn it,
    # moving along the tangent at wheel i turns it at the body's speed (the plant's J).
    plant = omnismc.Plant()
    r = omnismc.paper_scenario().params["wheel_radius"]
    L = omnismc.paper_scenario().params["wheel_distance"]
    for i, angle in enumerate(drawing.WHEEL_ANGLES):
        radial = [np.cos(angle), np.sin(angle)]
        tangent = [-np.sin(angle), np.cos(angle)]
        assert plant.wheel_speeds([0, 0, 0, *radial, 0])[i] == pytest.approx(0.0, abs=1e-12)
        assert plant.wheel_speeds([0, 0, 0, *tangent, 0])[i] * r == pytest.approx(1.0)
    np.testing.assert_allclose(np.degrees(drawing.WHEEL_ANGLES), [30, 150, 270])
    pos = drawing.wheel_positions([1.0, 2.0, np.pi / 2], L)
    np.testing.assert_allclose(pos[2], [1.0 + L, 2.0], atol=1e-12)  # 270° + 90° heading: along +x


def test_render_modes_and_gymnasiums_checks() -> None:
    from gymnasium.utils.env_checker import check_env

    env = OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT))
    env.reset()
    assert env.render() is None and env.render_mode is None
    assert OmniTrackEnv.metadata["render_modes"] == ["rgb_array"]
    check_env(OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT), render_mode="rgb_array"))
    made = gymnasium.make(
        "omnismc/OmniTrack-v0", render_mode="rgb_array", scenario=omnismc.paper_scenario("smc", **SHORT)
    )
    made.reset(seed=0)
    assert made.render().shape == (480, 480, 3)


def test_rendering_uses_no_pyplot_and_leaves_the_backend() -> None:
    pytest.importorskip("matplotlib")
    code = textwrap.dedent("""
        import sys
        import numpy as np
        import omnismc
        from omnismc.envs import OmniTrackEnv
        env = OmniTrackEnv(omnismc.paper_scenario("smc", control_period=1e-3, t_end=0.2), render_mode="rgb_array")
        env.reset()
        env.step(np.zeros(3))
        frame = env.render()
        import matplotlib
        print(frame.shape, "matplotlib.pyplot" in sys.modules, matplotlib.get_backend())
    """)
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "svg"},
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["(480,", "480,", "3)", "False", "svg"], out.stdout


def test_a_step_before_the_first_reset_raises() -> None:
    # gymnasium's contract; it was enforced only through gymnasium.make's checker.
    env = OmniTrackEnv()
    with pytest.raises(gymnasium.error.ResetNeeded, match="before the first step"):
        env.step(np.zeros(3))
    env.reset(seed=1)
    env.step(np.zeros(3))
