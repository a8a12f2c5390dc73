"""python-control and gymnasium: the plant as a NonlinearIOSystem, the tracking environment."""

import numpy as np
import pytest

import omnismc


def test_the_control_system_linearises_like_finite_differences() -> None:
    pytest.importorskip("control")
    from omnismc.interop import INPUTS, STATES, control_system

    rng = np.random.default_rng(3)
    params = omnismc.RobotParams(mass=12.0, wheel_friction=0.3)
    sys_ = control_system(params)
    assert sys_.nstates == 6 and sys_.ninputs == 3 and sys_.noutputs == 6
    assert [sys_.state_labels, sys_.input_labels] == [list(STATES), list(INPUTS)]
    plant = omnismc.Plant(params)
    for _ in range(5):
        x0, u0 = rng.uniform(-1, 1, 6) * [1, 1, 3, 1, 1, 2], rng.uniform(-50, 50, 3)
        lin = sys_.linearize(x0, u0)
        h = 1e-6
        a = np.column_stack(
            [(plant.derivative(x0 + h * e, u0) - plant.derivative(x0 - h * e, u0)) / (2 * h) for e in np.eye(6)]
        )
        b = np.column_stack(
            [(plant.derivative(x0, u0 + h * e) - plant.derivative(x0, u0 - h * e)) / (2 * h) for e in np.eye(3)]
        )
        np.testing.assert_allclose(lin.A, a, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(lin.B, b, rtol=1e-5, atol=1e-6)
    with_d = control_system(disturbance=True)
    assert with_d.ninputs == 6


def test_the_environment_passes_gymnasiums_checks_and_reproduces_seeded_episodes() -> None:
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import omnismc.envs

    noisy = omnismc.paper_scenario("smc", "noise", control_period=1e-3, t_end=0.5)
    env = gymnasium.make(omnismc.envs.ENV_ID, scenario=noisy, residual=True)
    check_env(env.unwrapped, skip_render_check=True)

    def episode(seed: int) -> np.ndarray:
        obs, _ = env.reset(seed=seed)
        out = [obs]
        done = False
        while not done:
            obs, _, terminated, truncated, _ = env.step(np.zeros(3, dtype=np.float32))
            out.append(obs)
            done = terminated or truncated
        return np.array(out)

    a, b, c = episode(1), episode(1), episode(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c) and len(a) == 501


@pytest.mark.parametrize(
    "sil",
    [
        {},
        # Software in the loop applies to the environment as to a run: delay (a whole period and a
        # part of one), encoders, wrapped yaw, PWM and lost samples.
        dict(
            compute_delay=1e-3,
            encoder_resolution=4096,
            heading_wrap=True,
            pwm_resolution=500,
            sensor_dropout=0.1,
            seed=3,
        ),
        dict(compute_delay=5e-4, encoder_resolution=1024, encoder_bandwidth=500.0),
    ],
)
def test_a_zero_residual_is_the_built_in_controller(sil: dict) -> None:
    pytest.importorskip("gymnasium")
    from omnismc.envs import OmniTrackEnv

    sc = omnismc.paper_scenario("smc", "disturbance", control_period=1e-3, t_end=1.0, input_limit=150.0, **sil)
    env = OmniTrackEnv(sc, residual=True)
    env.reset()
    states = []
    for _ in range(1000):
        env.step(np.zeros(3))
        states.append(env._stepper.state)
    run = omnismc.simulate(sc)  # every 10th step of dt = 1e-4: one row per control period
    np.testing.assert_array_equal(np.array(states), run.state[1:])


def test_losing_the_robot_terminates() -> None:
    pytest.importorskip("gymnasium")
    from omnismc.envs import OmniTrackEnv

    env = OmniTrackEnv(lost=0.05)
    env.reset(seed=0)
    for _ in range(2000):
        _, reward, terminated, truncated, _ = env.step(np.full(3, 300.0, dtype=np.float32))
        assert reward < 0
        if terminated:
            break
    assert terminated and not truncated
