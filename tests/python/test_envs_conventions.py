"""The gymnasium environment follows gymnasium's conventions (issue 36): a spec with
max_episode_steps, float32 spaces with the action in [-1, 1], a bounded observation, returns of
order 1-100, a view that follows the robot, check_env without a warning; legacy=True keeps the
spaces and reward of omnismc 0.1.0."""

import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import omnismc

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from omnismc import envs  # noqa: E402
from omnismc.envs import OmniTrackEnv  # noqa: E402

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(omnismc.__file__)))
SHORT = dict(control_period=1e-3, t_end=0.3)


def fresh(code: str) -> subprocess.CompletedProcess:
    """``code`` run by a fresh interpreter that finds this omnismc first."""
    path = os.pathsep.join([PYTHON_DIR, os.environ.get("PYTHONPATH", "")])
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg"},
    )


def episode(env: OmniTrackEnv, policy, seed: int = 0) -> tuple:  # type: ignore[no-untyped-def]
    """(return, steps, terminated, observations) of one episode."""
    obs, _ = env.reset(seed=seed)
    seen, total, done, terminated = [obs], 0.0, False, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(policy())
        seen.append(obs)
        total += reward
        done = terminated or truncated
    return total, len(seen) - 1, terminated, np.array(seen)


def test_check_env_warns_nothing_and_legacy_warns_as_documented() -> None:
    for made in (
        gymnasium.make(envs.ENV_ID, render_mode="rgb_array"),
        gymnasium.make(envs.ENV_ID, residual=True, scenario=omnismc.paper_scenario("smc", "noise", **SHORT)),
    ):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(made.unwrapped)
        assert [str(w.message) for w in caught] == []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(OmniTrackEnv(legacy=True))
    said = " ".join(str(w.message) for w in caught)
    assert "normalized" in said and "infinity" in said


def test_the_spec_has_max_episode_steps_of_the_default_episode() -> None:
    spec = gymnasium.spec(envs.ENV_ID)
    sc = envs.default_scenario()
    assert spec.max_episode_steps == envs.MAX_EPISODE_STEPS == round(sc.t_end / sc.control_period)
    envs.register()  # once: registering again changes nothing
    assert gymnasium.spec(envs.ENV_ID) == spec
    # The TimeLimit gymnasium.make adds and the scenario's own end agree on the default episode.
    made = gymnasium.make(envs.ENV_ID, residual=True)
    _, steps, terminated, _ = episode(made, lambda: np.zeros(3, dtype=np.float32))
    assert steps == envs.MAX_EPISODE_STEPS and not terminated


def test_a_fresh_interpreter_makes_the_env_from_its_module_qualified_id() -> None:
    out = fresh("""
        import sys
        import gymnasium
        before = "omnismc.envs" in sys.modules
        env = gymnasium.make("omnismc.envs:omnismc/OmniTrack-v0")
        env.reset(seed=0)
        print(before, env.spec.max_episode_steps, env.observation_space.dtype, env.action_space.high.tolist())
    """)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "5000", "float32", "[1.0,", "1.0,", "1.0]"], out.stdout


def test_the_id_alone_needs_the_import_because_gymnasium_reads_no_entry_points() -> None:
    # What the module documentation says: gymnasium >= 1.0 has no plugin entry points, so no
    # package's id resolves before its module is imported. If this fails, gymnasium reads
    # entry points again: register through [project.entry-points."gymnasium.envs"] then.
    out = fresh("""
        import gymnasium
        try:
            gymnasium.make("omnismc/OmniTrack-v0")
        except gymnasium.error.NamespaceNotFound:
            print("not found")
        import omnismc.envs
        print(gymnasium.make("omnismc/OmniTrack-v0").spec.id)
    """)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["not", "found", "omnismc/OmniTrack-v0"], out.stdout


@pytest.mark.parametrize("residual", [False, True])
def test_an_action_in_minus_one_one_is_the_legacy_action_scaled_by_the_limit(residual: bool) -> None:
    sc = omnismc.paper_scenario("smc", "noise", **SHORT, input_limit=150.0)
    kw = dict(residual=residual, residual_limit=12.5)
    new, old = OmniTrackEnv(sc, **kw), OmniTrackEnv(sc, legacy=True, **kw)
    assert new.action_space.dtype == np.float32 and (new.action_space.high == 1).all()
    assert (new.action_space.low == -1).all()
    scale = 12.5 if residual else 150.0
    assert old.action_space.high[0] == scale
    new.reset(seed=3)
    old.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(300):
        a = rng.uniform(-1.2, 1.2, 3).astype(np.float32)
        o_new, _, _, _, i_new = new.step(a)
        o_old, _, _, _, i_old = old.step(a.astype(np.float64) * scale)
        np.testing.assert_array_equal(new._stepper.state, old._stepper.state)
        np.testing.assert_array_equal(i_new["u"], i_old["u"])
        np.testing.assert_array_equal(o_new, o_old.astype(np.float32))
    if not residual:
        assert np.abs(i_new["u"]).max() <= 150.0


def test_observations_stay_in_their_bounded_float32_space_and_saturate_there() -> None:
    env = OmniTrackEnv(lost=float("inf"))
    space = env.observation_space
    assert space.dtype == np.float32 and np.isfinite(space.low).all() and np.isfinite(space.high).all()
    np.testing.assert_array_equal(space.high, envs.OBSERVATION_HIGH)
    np.testing.assert_array_equal(space.low, -envs.OBSERVATION_HIGH)
    assert space.high[2] == np.float32(np.pi)
    # Full throttle for the whole episode: the robot runs off at its top speed.
    _, _, _, seen = episode(env, lambda: np.array([1.0, -1.0, 0.3], dtype=np.float32))
    assert all(space.contains(o) for o in seen)
    assert np.abs(seen[:, :2]).max() == 1.0  # more than 1 m off: saturated at the bound
    # The speeds stay inside the bounds (the default robot's top speed, with a margin).
    assert np.abs(seen[:, 6:8]).max() < 0.9 * envs.OBSERVATION_HIGH[6]
    assert np.abs(seen[:, 8]).max() < 0.9 * envs.OBSERVATION_HIGH[8]


def test_returns_read_in_centimetres_and_being_lost_early_never_pays() -> None:
    tracking, steps, terminated, _ = episode(OmniTrackEnv(residual=True), lambda: np.zeros(3, dtype=np.float32))
    assert steps == 5000 and not terminated
    # The SMC's mean error is a millimetre or two: a return of a tenth or two.
    assert -1.0 < tracking < 0.0
    rng = np.random.default_rng(1)
    for policy in (
        lambda: np.zeros(3, dtype=np.float32),
        lambda: np.ones(3, dtype=np.float32),
        lambda: rng.uniform(-1, 1, 3).astype(np.float32),
    ):
        lost, steps, terminated, _ = episode(OmniTrackEnv(), policy)
        assert terminated and steps < 1000
        # Lost early: about the rest of the episode at lost = 0.5 m = 50 cm.
        assert -100.0 < lost < -10.0 and lost < tracking
    # Every step costs (reward <= 0), at most the bound of its terms plus the lost penalty.
    env = OmniTrackEnv(lost=0.2)
    env.reset(seed=0)
    worst = (0.2 / 0.01 + np.pi / 0.1 + 1.0) * 1e-3 / 5.0 + 0.2 / 0.01
    done = False
    while not done:
        _, reward, terminated, truncated, _ = env.step(np.ones(3, dtype=np.float32))
        assert -worst <= reward <= 0.0
        done = terminated or truncated
    # legacy=True: the squared-error reward of 0.1.0, returns of order -1e5.
    legacy, _, _, _ = episode(OmniTrackEnv(legacy=True), lambda: np.zeros(3))
    assert legacy < -1e4


def test_the_view_follows_the_robot_so_it_never_leaves_the_frame() -> None:
    pytest.importorskip("matplotlib")
    from omnismc import drawing

    env = OmniTrackEnv(
        omnismc.paper_scenario("smc", control_period=1e-3, t_end=1.5), lost=float("inf"), render_mode="rgb_array"
    )
    env.reset(seed=0)
    L = env.scenario.params["wheel_distance"]
    heading = np.array([int(drawing.HEADING[i : i + 2], 16) for i in (1, 3, 5)])
    frames = 0
    for k in range(1500):
        env.step(np.array([1.0, -1.0, 0.2], dtype=np.float32))
        if k % 50 == 0:
            frame = env.render()
            x = env._stepper.state
            # The body and its wheels inside the picture, its centre drawn (the heading triangle).
            for dx, dy in ((0, 0), (L, 0), (-L, 0), (0, L), (0, -L)):
                r, c = env._renderer.pixel(x[0] + dx, x[1] + dy)
                assert 0 <= r < 480 and 0 <= c < 480, (k, x[:2])
            r, c = env._renderer.pixel(x[0], x[1])
            assert np.abs(frame[r, c].astype(int) - heading).max() < 30, k
            frames += 1
    first = drawing.view_limits(env._stepper.reference_path(np.linspace(0, 1.5, 200)), L)
    # It ran out of the view that frames the path, far enough for the old view to lose it.
    x, (x0, x1, y0, y1) = env._stepper.state, first
    assert frames == 30 and not (x0 <= x[0] <= x1 and y0 <= x[1] <= y1)
    assert max(x0 - x[0], x[0] - x1, y0 - x[1], x[1] - y1) > (x1 - x0)


def test_follow_pans_by_the_least_that_keeps_the_point_inside() -> None:
    rng = np.random.default_rng(2)
    for _ in range(200):
        lo = rng.uniform(-5, 5, 2)
        size = rng.uniform(0.1, 3, 2)
        view = (lo[0], lo[0] + size[0], lo[1], lo[1] + size[1])
        x, y = rng.uniform(-10, 10, 2)
        margin = rng.uniform(0, 1)
        out = envs.follow(view, x, y, margin)
        np.testing.assert_allclose([out[1] - out[0], out[3] - out[2]], size)
        for p, a, b, s in ((x, out[0], out[1], size[0]), (y, out[2], out[3], size[1])):
            m = min(margin, s / 2)
            assert a + m - 1e-9 <= p <= b - m + 1e-9
    assert envs.follow((0.0, 1.0, 0.0, 1.0), 0.5, 0.5, 0.1) == (0.0, 1.0, 0.0, 1.0)
