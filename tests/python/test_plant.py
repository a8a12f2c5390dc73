"""Plant.derivative against numpy written from eqs (6)–(15); Plant.integrate against scipy."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import omnismc


def numpy_derivative(p: omnismc.RobotParams, s: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Body-frame Newton–Euler (6–11) with the wheel drive (12) and kinematics (13–15), solved
    for [v̇x, v̇y, ω̇, D1, D2, D3]; then rotated to the world frame and the disturbance added."""
    M, Iv, L, k, c, Iw, r = (
        p.mass,
        p.body_inertia,
        p.wheel_distance,
        p.drive_gain,
        p.wheel_friction,
        p.wheel_inertia,
        p.wheel_radius,
    )
    phi, om = s[2], s[5]
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    vx, vy = R.T @ s[3:5]
    h = np.sqrt(3) / 2
    J = np.array([[-0.5, h, L], [-0.5, -h, L], [1.0, 0.0, L]])
    w = J @ np.array([vx, vy, om]) / r
    A = np.zeros((6, 6))
    b = np.zeros(6)
    A[0, :] = [M, 0, 0, 0.5, 0.5, -1.0]
    b[0] = M * vy * om
    A[1, :] = [0, M, 0, -h, h, 0]
    b[1] = -M * vx * om
    A[2, :] = [0, 0, Iv, -L, -L, -L]
    A[3:, :3] = Iw * J / r
    A[3:, 3:] = r * np.eye(3)
    b[3:] = k * u - c * w
    z = np.linalg.solve(A, b)
    acc_body = np.array([z[0] - om * vy, z[1] + om * vx])
    acc = np.concatenate([R @ acc_body, [z[2]]]) + d
    return np.concatenate([s[3:], acc])


def random_params(rng: np.random.Generator) -> omnismc.RobotParams:
    return omnismc.RobotParams(
        mass=rng.uniform(1, 30),
        body_inertia=rng.uniform(0.05, 20),
        wheel_distance=rng.uniform(0.05, 0.5),
        drive_gain=rng.uniform(0.1, 2),
        wheel_friction=rng.uniform(0, 0.5),
        wheel_inertia=rng.uniform(0, 0.1),
        wheel_radius=rng.uniform(0.01, 0.1),
    )


def test_derivative_matches_numpy_newton_euler(rng: np.random.Generator) -> None:
    for _ in range(300):
        p = random_params(rng)
        plant = omnismc.Plant(p)
        s = rng.uniform([-2, -2, -10, -3, -3, -5], [2, 2, 10, 3, 3, 5])
        u = rng.uniform(-50, 50, 3)
        d = rng.uniform(-5, 5, 3)
        got = plant.derivative(s, u, d)
        want = numpy_derivative(p, s, u, d)
        assert got.shape == (6,)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10 * np.abs(want).max())


def test_matrices_and_wheels() -> None:
    plant = omnismc.Plant()
    s = np.array([0.1, 0.2, 0.7, 0.3, -0.4, 1.5])
    A, B = plant.matrices(s)
    assert A.shape == (3, 3) and B.shape == (3, 3)
    u = np.array([3.0, -1.0, 2.0])
    np.testing.assert_allclose(plant.derivative(s, u)[3:], A @ s[3:] + B @ u, rtol=1e-12)
    c = omnismc.RobotParams().coefficients()
    assert abs(np.linalg.det(B) - 6 * np.sqrt(3) * c["b1"] ** 2 * c["b2"]) < 1e-12
    w = plant.wheel_speeds(s)
    phi = s[2]
    v_body = np.array([[np.cos(phi), np.sin(phi)], [-np.sin(phi), np.cos(phi)]]) @ s[3:5]
    L, r = 0.178, 0.0245
    np.testing.assert_allclose(
        w * r,
        [
            -v_body[0] / 2 + np.sqrt(3) / 2 * v_body[1] + L * s[5],
            -v_body[0] / 2 - np.sqrt(3) / 2 * v_body[1] + L * s[5],
            v_body[0] + L * s[5],
        ],
        rtol=1e-12,
    )


@pytest.mark.parametrize("u", [[5.0, -3.0, 8.0], [0.0, 0.0, 0.0], [40.0, 40.0, -20.0]])
def test_integrate_matches_solve_ivp(u: list) -> None:
    plant = omnismc.Plant()
    x0 = np.array([0.3, 0.0, 0.1, 0.2, -0.5, 1.0])
    dt, steps = 1e-3, 2000
    traj = plant.integrate(x0, u, dt, steps)
    assert traj.shape == (steps + 1, 6)
    np.testing.assert_array_equal(traj[0], x0)
    ref = solve_ivp(
        lambda t, x: numpy_derivative(plant.params, x, np.asarray(u), np.zeros(3)),
        (0, dt * steps),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        t_eval=np.linspace(0, dt * steps, 11),
    )
    np.testing.assert_allclose(traj[::200], ref.y.T, rtol=1e-8, atol=1e-9)


def test_integrate_with_disturbance_and_lists() -> None:
    plant = omnismc.Plant()
    a = plant.integrate([0.0] * 6, [0.0] * 3, 1e-3, 10, disturbance=[1.0, 0.0, 0.0])
    assert a[-1, 3] > 0


def test_params_validation_names_the_field() -> None:
    with pytest.raises(omnismc.ParameterError, match="mass"):
        omnismc.RobotParams(mass=0.0)
    with pytest.raises(ValueError, match="wheel_radius"):
        omnismc.RobotParams(wheel_radius=float("nan"))
    assert omnismc.RobotParams(wheel_friction=0.0, wheel_inertia=0.0).wheel_inertia == 0.0
    with pytest.raises(omnismc.ParameterError, match="state"):
        omnismc.Plant().derivative([0.0] * 5, [0.0] * 3)
    with pytest.raises(omnismc.ParameterError, match="shape"):
        omnismc.Plant().derivative(np.zeros((2, 6)), [0.0] * 3)
    with pytest.raises(omnismc.ParameterError, match="dt"):
        omnismc.Plant().integrate([0.0] * 6, [0.0] * 3, -1.0, 10)


def test_coefficients_are_the_notes() -> None:
    c = omnismc.RobotParams().coefficients()
    assert c["a1"] == pytest.approx(-7.604, abs=1e-3)
    assert c["b2"] == pytest.approx(0.22312, abs=1e-5)
