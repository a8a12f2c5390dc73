//! RK4 shows fourth order on the nonlinear open-loop plant and on an ODE with a known solution.

#![allow(clippy::needless_range_loop)] // axis loops read like the equations

use nalgebra::{Vector2, Vector3};
use omnismc::{rk4, Plant, State};

fn plant_error(h: f64, fine: &State<f64>) -> f64 {
    let plant = Plant::<f64>::default();
    let u = Vector3::new(20.0, -5.0, 12.0);
    let x0 = State::from([0.3, 0.0, 0.2, 0.5, -1.0, 3.0]);
    let steps = (1.0 / h).round() as u64;
    let x = rk4(
        |_, x| plant.derivative(x, &u, &Vector3::zeros()),
        0.0,
        x0,
        h,
        steps,
    );
    (x - fine).norm()
}

#[test]
fn rk4_is_fourth_order_on_the_plant() {
    let plant = Plant::<f64>::default();
    let u = Vector3::new(20.0, -5.0, 12.0);
    let x0 = State::from([0.3, 0.0, 0.2, 0.5, -1.0, 3.0]);
    let fine = rk4(
        |_, x| plant.derivative(x, &u, &Vector3::zeros()),
        0.0,
        x0,
        1.0 / 8192.0,
        8192,
    );
    let errors: Vec<f64> = [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0]
        .iter()
        .map(|&h| plant_error(h, &fine))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (13.0..=19.0).contains(&ratio),
            "error ratio {ratio} ({errors:?})"
        );
    }
}

#[test]
fn rk4_is_fourth_order_on_an_oscillator_with_time_forcing() {
    // ẍ = −x + cos t with x(0) = 0, ẋ(0) = 0: x(t) = t sin(t) / 2.
    let exact = |t: f64| Vector2::new(0.5 * t * t.sin(), 0.5 * (t.sin() + t * t.cos()));
    let err = |h: f64| {
        let n = (4.0 / h).round() as u64;
        let x = rk4(
            |t, x: &Vector2<f64>| Vector2::new(x[1], -x[0] + t.cos()),
            0.0,
            Vector2::zeros(),
            h,
            n,
        );
        (x - exact(4.0)).norm()
    };
    let (e1, e2) = (err(0.1), err(0.05));
    assert!((13.0..=19.0).contains(&(e1 / e2)), "ratio {}", e1 / e2);
}

#[test]
fn rk4_runs_in_f32() {
    let plant = Plant::<f32>::default();
    let u = Vector3::new(1.0f32, 1.0, 1.0);
    let x = rk4(
        |_, x| plant.derivative(x, &u, &Vector3::zeros()),
        0.0f32,
        State::<f32>::zeros(),
        1e-3,
        1000,
    );
    let x64 = rk4(
        |_, x| Plant::<f64>::default().derivative(x, &Vector3::repeat(1.0), &Vector3::zeros()),
        0.0,
        State::<f64>::zeros(),
        1e-3,
        1000,
    );
    for i in 0..6 {
        assert!((f64::from(x[i]) - x64[i]).abs() <= 1e-4 * (1.0 + x64[i].abs()));
    }
}

#[test]
fn plant_rk4_step_equals_the_generic_step_to_rounding() {
    use omnismc::Heading;
    let plant = Plant::<f64>::default();
    let d = |t: f64, x: &State<f64>| Vector3::new(t.sin(), x[0], -0.5);
    for (i, h) in [1e-4, 1e-3, 1e-2, 0.2].iter().enumerate() {
        // 0.2 s with φ̇ = 3 rad/s exceeds the series' range and takes the direct path.
        let x = State::from([0.3, -0.1, 2.0 + i as f64, 0.5, -1.0, 3.0]);
        let u = Vector3::new(20.0, -5.0, 12.0);
        let fast = plant.rk4_step(0.7, &x, &omnismc::Heading::of(&x), &u, *h, d);
        let generic = omnismc::rk4_step(|t, s| plant.derivative(s, &u, &d(t, s)), 0.7, &x, *h);
        assert!(
            (fast - generic).amax() <= 1e-14 * (1.0 + generic.amax()),
            "h = {h}"
        );
    }
    // The addition formula against direct evaluation across its range.
    for k in -100..=100 {
        let delta = k as f64 * 1e-5;
        let h = Heading::new(1.234).offset(delta);
        let (s, c) = (1.234 + delta).sin_cos();
        assert!(
            (h.sin - s).abs() <= 4e-16 && (h.cos - c).abs() <= 4e-16,
            "δ = {delta}"
        );
    }
}
