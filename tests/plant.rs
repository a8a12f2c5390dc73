//! The plant against an independent derivation from the paper's eqs (6)–(15), the energy
//! balance, the wheel kinematics and the input matrix.

#![allow(clippy::needless_range_loop)] // axis loops read like the equations

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use omnismc::{Heading, Plant, RobotParams, State};
use proptest::prelude::*;

/// Body-frame Newton–Euler (eqs 6–11) with the wheel drive (eq 12) and inverse kinematics
/// (eqs 13–15), solved as one linear system for `[v̇_x, v̇_y, ω̇, D₁, D₂, D₃]`, then rotated to
/// the world frame. Written from the equations, not from the crate's coefficients.
fn reference_acceleration(p: &RobotParams<f64>, s: &State<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    let (m, iv, l, k, c, iw, r) = (
        p.mass(),
        p.body_inertia(),
        p.wheel_distance(),
        p.drive_gain(),
        p.wheel_friction(),
        p.wheel_inertia(),
        p.wheel_radius(),
    );
    let phi = s[2];
    let (sn, cs) = phi.sin_cos();
    // Body velocity v = Rᵀ [ẋ, ẏ].
    let vx = cs * s[3] + sn * s[4];
    let vy = -sn * s[3] + cs * s[4];
    let om = s[5];
    let h = 3f64.sqrt() / 2.0;
    // r wᵢ = jᵢ · [vx, vy, ω]  (eqs 13–15).
    let jac = [[-0.5, h, l], [-0.5, -h, l], [1.0, 0.0, l]];
    let w: Vec<f64> = jac
        .iter()
        .map(|j| (j[0] * vx + j[1] * vy + j[2] * om) / r)
        .collect();
    // Unknowns z = [v̇x, v̇y, ω̇, D1, D2, D3].
    let mut a = Matrix6::<f64>::zeros();
    let mut b = Vector6::<f64>::zeros();
    // (6) M (v̇x − vy ω) = fx = −D1/2 − D2/2 + D3
    a[(0, 0)] = m;
    a[(0, 3)] = 0.5;
    a[(0, 4)] = 0.5;
    a[(0, 5)] = -1.0;
    b[0] = m * vy * om;
    // (7) M (v̇y + vx ω) = fy = √3/2 (D1 − D2)
    a[(1, 1)] = m;
    a[(1, 3)] = -h;
    a[(1, 4)] = h;
    b[1] = -m * vx * om;
    // (8), (11) I_v ω̇ = L (D1 + D2 + D3)
    a[(2, 2)] = iv;
    a[(2, 3)] = -l;
    a[(2, 4)] = -l;
    a[(2, 5)] = -l;
    // (12) I_w ẇᵢ + c wᵢ = k uᵢ − r Dᵢ with ẇᵢ = jᵢ · [v̇x, v̇y, ω̇] / r
    for i in 0..3 {
        for q in 0..3 {
            a[(3 + i, q)] = iw * jac[i][q] / r;
        }
        a[(3 + i, 3 + i)] = r;
        b[3 + i] = k * u[i] - c * w[i];
    }
    let z = a
        .lu()
        .solve(&b)
        .expect("the Newton–Euler system is regular");
    // World acceleration: R (v̇ + ω × v).
    let ax_b = z[0] - om * vy;
    let ay_b = z[1] + om * vx;
    Vector3::new(cs * ax_b - sn * ay_b, sn * ax_b + cs * ay_b, z[2])
}

fn params() -> impl Strategy<Value = RobotParams<f64>> {
    (
        1.0..30.0f64,
        0.05..20.0f64,
        0.05..0.5f64,
        0.1..2.0f64,
        0.0..0.5f64,
        0.0..0.1f64,
        0.01..0.1f64,
    )
        .prop_map(|(m, iv, l, k, c, iw, r)| RobotParams::new(m, iv, l, k, c, iw, r).unwrap())
}

fn state() -> impl Strategy<Value = State<f64>> {
    (
        -2.0..2.0f64,
        -2.0..2.0f64,
        -10.0..10.0f64,
        -3.0..3.0f64,
        -3.0..3.0f64,
        -5.0..5.0f64,
    )
        .prop_map(|(x, y, p, vx, vy, w)| State::from([x, y, p, vx, vy, w]))
}

fn input() -> impl Strategy<Value = Vector3<f64>> {
    (-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn plant_matches_newton_euler(p in params(), s in state(), u in input()) {
        let plant = Plant::new(p);
        let got = plant.acceleration(&Heading::of(&s), &s, &u, &Vector3::zeros());
        let want = reference_acceleration(&p, &s, &u);
        // Scale: the separate contributions of input and motion, so that a cancellation
        // between them cannot make the bound vacuous or impossible.
        let mut still = s;
        still.fixed_rows_mut::<3>(3).fill(0.0);
        let scale = want.norm()
            + reference_acceleration(&p, &still, &u).norm()
            + reference_acceleration(&p, &s, &Vector3::zeros()).norm();
        prop_assert!((got - want).norm() <= 1e-12 * scale, "got {got}, want {want}");
    }

    #[test]
    fn energy_balance_holds(p in params(), s in state(), u in input()) {
        let plant = Plant::new(p);
        let acc = plant.acceleration(&Heading::of(&s), &s, &u, &Vector3::zeros());
        // dE/dt by the chain rule, with ẇ from differentiating r w = J R(φ)ᵀ [ẋ, ẏ, φ̇]:
        // d/dt (Rᵀ v) = Rᵀ a + (dRᵀ/dφ) φ̇ v.
        let (sn, cs) = s[2].sin_cos();
        let om = s[5];
        let body_acc = Vector3::new(
            cs * acc[0] + sn * acc[1] + om * (-sn * s[3] + cs * s[4]),
            -sn * acc[0] + cs * acc[1] + om * (-cs * s[3] - sn * s[4]),
            acc[2],
        );
        let h = 3f64.sqrt() / 2.0;
        let l = p.wheel_distance();
        let jac = Matrix3::new(-0.5, h, l, -0.5, -h, l, 1.0, 0.0, l);
        let w = plant.wheel_speeds(&s);
        let w_dot = jac * body_acc / p.wheel_radius();
        let de_dt = p.mass() * (s[3] * acc[0] + s[4] * acc[1])
            + p.body_inertia() * om * acc[2]
            + p.wheel_inertia() * w.dot(&w_dot);
        let power = plant.drive_power(&s, &u);
        let scale: f64 = (0..3)
            .map(|i| (p.drive_gain() * u[i] * w[i]).abs() + p.wheel_friction() * w[i] * w[i])
            .sum::<f64>()
            + 1e-300;
        prop_assert!((de_dt - power).abs() <= 1e-10 * scale, "dE/dt {de_dt} vs power {power}");
    }

    #[test]
    fn wheel_speed_round_trip(p in params(), s in state()) {
        let plant = Plant::new(p);
        let w = plant.wheel_speeds(&s);
        let v = plant.velocity_from_wheel_speeds(s[2], &w);
        let want = Vector3::new(s[3], s[4], s[5]);
        prop_assert!((v - want).norm() <= 1e-12 * (1.0 + want.norm()));
    }

    #[test]
    fn b_matrix_is_eq_19_and_always_invertible(p in params(), phi in -20.0..20.0f64) {
        let plant = Plant::new(p);
        let c = plant.coefficients();
        let b = plant.b_matrix(phi);
        let (sn, cs) = phi.sin_cos();
        let r3 = 3f64.sqrt();
        let printed = Matrix3::new(
            c.b1 * (-r3 * sn - cs), c.b1 * (r3 * sn - cs), 2.0 * c.b1 * cs,
            c.b1 * (r3 * cs - sn), c.b1 * (-r3 * cs - sn), 2.0 * c.b1 * sn,
            c.b2, c.b2, c.b2,
        );
        prop_assert!((b - printed).norm() <= 1e-14 * printed.norm());
        let det = 6.0 * r3 * c.b1 * c.b1 * c.b2;
        prop_assert!((b.determinant() - det).abs() <= 1e-12 * det);
        prop_assert!((b * plant.b_inverse(phi) - Matrix3::identity()).norm() <= 1e-12);
        // B u as a matrix agrees with the plant's written-out product.
        let s = State::from([0.0, 0.0, phi, 0.0, 0.0, 0.0]);
        let u = Vector3::new(1.0, -2.0, 0.5);
        let acc = plant.acceleration(&Heading::of(&s), &s, &u, &Vector3::zeros());
        prop_assert!((acc - b * u).norm() <= 1e-13 * (b * u).norm().max(1.0));
    }

    #[test]
    fn a_matrix_and_disturbance_enter_additively(p in params(), s in state(), d in input()) {
        let plant = Plant::new(p);
        let v = Vector3::new(s[3], s[4], s[5]);
        let u = Vector3::zeros();
        let acc = plant.acceleration(&Heading::of(&s), &s, &u, &d);
        let want = plant.a_matrix(s[5]) * v + d;
        prop_assert!((acc - want).norm() <= 1e-13 * (1.0 + want.norm()));
        let dx = plant.derivative(&s, &u, &d);
        prop_assert_eq!(dx.fixed_rows::<3>(0).into_owned(), v);
        prop_assert_eq!(dx.fixed_rows::<3>(3).into_owned(), acc);
    }
}

#[test]
fn table1_coefficients_match_the_notes() {
    let c = RobotParams::<f64>::table1().coefficients();
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
    assert!(close(c.a1, -7.604, 1e-3), "a1 = {}", c.a1);
    assert!(close(c.a2, 0.8486, 1e-4), "a2 = {}", c.a2);
    assert!(close(c.a2_body, 1.0 - c.a2, 1e-15));
    assert!(close(c.a3, -2.0505, 1e-4), "a3 = {}", c.a3);
    assert!(close(c.b1, 0.14728, 1e-5), "b1 = {}", c.b1);
    assert!(close(c.b2, 0.22312, 1e-5), "b2 = {}", c.b2);
}

#[test]
fn body_frame_eq_17_has_a_minus_sign() {
    // Moving along body x while turning: the printed (17) would give +a2' ẋ_m φ̇ for ÿ_m.
    let p = RobotParams::<f64>::table1();
    let c = p.coefficients();
    let s = State::from([0.0, 0.0, 0.0, 1.0, 0.0, 2.0]);
    let acc = reference_acceleration(&p, &s, &Vector3::zeros());
    // At φ = 0 the body frame is the world frame: ÿ_m = ÿ − ω ẋ.
    let y_body = acc[1] - s[5] * s[3];
    assert!(
        (y_body - (-c.a2_body * 1.0 * 2.0)).abs() < 1e-12,
        "{y_body}"
    );
}

#[test]
fn b_is_equally_conditioned_at_every_heading() {
    let plant = Plant::<f64>::default();
    let conds: Vec<f64> = (0..64)
        .map(|i| {
            let svd = plant.b_matrix(i as f64 * 0.1).svd(false, false);
            svd.singular_values.max() / svd.singular_values.min()
        })
        .collect();
    for c in &conds {
        assert!((c - conds[0]).abs() < 1e-9);
    }
    assert!((conds[0] - 1.07).abs() < 0.01, "cond(B) = {}", conds[0]);
}

#[test]
fn invalid_parameters_name_the_field() {
    let t = RobotParams::<f64>::table1();
    let bad = RobotParams::new(0.0, 1.0, 0.1, 0.4, 0.1, 0.01, 0.02).unwrap_err();
    assert!(bad.to_string().contains("mass"), "{bad}");
    let bad = RobotParams::new(1.0, 1.0, 0.1, 0.4, -0.1, 0.01, 0.02).unwrap_err();
    assert!(bad.to_string().contains("wheel_friction"), "{bad}");
    let bad = RobotParams::new(1.0, 1.0, 0.1, 0.4, 0.1, 0.01, f64::NAN).unwrap_err();
    assert!(bad.to_string().contains("wheel_radius"), "{bad}");
    // Idealisations are allowed.
    assert!(RobotParams::new(1.0, 1.0, 0.1, 0.4, 0.0, 0.0, 0.02).is_ok());
    assert!(t.scaled(1.3, 2.0, 1.2).is_ok());
    assert!(t.scaled(-1.0, 1.0, 1.0).is_err());
}

#[test]
fn parameters_whose_coefficients_overflow_are_refused() {
    // Found by cargo fuzz: each value positive, but 3 I_w + 2 M r² underflows to 0.
    let e = RobotParams::new(6.5e-319, 3.7e-294, 1.6e-311, 5e-324, 0.0, 0.0, 2.5e-319).unwrap_err();
    assert!(e.to_string().contains("parameters"), "{e}");
    assert!(e.to_string().contains("coefficient a1"), "{e}");
    // A single huge value: the message names the coefficient that breaks (a3 = inf/inf).
    let t = RobotParams::<f64>::table1();
    let e = RobotParams::new(
        t.mass(),
        t.body_inertia(),
        1e300,
        t.drive_gain(),
        t.wheel_friction(),
        t.wheel_inertia(),
        t.wheel_radius(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("coefficient a3"), "{e}");
}

#[test]
fn parameters_whose_input_gains_leave_the_gain_range_are_refused() {
    // Found by a hostile pass: a mass of 1e300 kg left b1 ≈ 1e-300 finite and > 0, and the
    // model-based control 1/b1 · (...) overflowed to NaN at the first step.
    let t = RobotParams::<f64>::table1();
    let with_mass = |m: f64| {
        RobotParams::new(
            m,
            t.body_inertia(),
            t.wheel_distance(),
            t.drive_gain(),
            t.wheel_friction(),
            t.wheel_inertia(),
            t.wheel_radius(),
        )
    };
    let e = with_mass(1e300).unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
    assert!(e.to_string().contains("within [1e-12, 1e12]"), "{e}");
    // A heavy but physical robot (a tonne, a hundred tonnes) is kept.
    assert!(with_mass(1e3).is_ok() && with_mass(1e5).is_ok());
    let e = t.scaled(1e300, 1.0, 1.0).unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
    // The same bound in f32 (its range holds 1e12).
    assert!(RobotParams::<f32>::table1().scaled(1e3, 1.0, 1.0).is_ok());
}

#[test]
fn parameters_whose_other_coefficients_leave_the_range_are_refused() {
    // Found by a hostile pass: a wheel friction of 1e300 left a1 ≈ -1e302 finite, and the run
    // failed at its first step naming the NaN state, not the friction.
    let t = RobotParams::<f64>::table1();
    let e = t.scaled(1.0, 1e300, 1.0).unwrap_err();
    assert!(e.to_string().contains("wheel_friction"), "{e}");
    assert!(e.to_string().contains("within ±1e12"), "{e}");
    assert!(t.scaled(1.0, 1e3, 1.0).is_ok());
}
