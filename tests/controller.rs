//! The controllers do what their equations say: RBF activations, the momentum term, the
//! adaptation direction, the sign conventions of the sliding-mode law.

#![allow(clippy::needless_range_loop)] // axis loops read like the equations

use nalgebra::{SMatrix, SVector, Vector3};
use omnismc::rbf::{MomentumWeights, RbfNet};
use omnismc::{
    AsmcRbf, AsmcRbfSettings, Circle, Controller, Heading, ModelCompensation, Plant, Reference,
    RobotParams, SlidingSurface, Smc, State, Switching, Trajectory,
};

fn paper_net() -> RbfNet<f64, 5, 5> {
    *AsmcRbf::<f64>::paper().unwrap().net()
}

#[test]
fn rbf_activation_at_hand_computed_points() {
    let net = paper_net();
    // At a centre its neuron fires 1.
    for (j, c) in [-1.0, -0.5, 0.0, 0.5, 1.0].iter().enumerate() {
        let h = net.activations(&SVector::repeat(*c));
        assert!((h[j] - 1.0).abs() < 1e-15);
    }
    // At the origin: ‖0 − c_j‖² = 5 c², b = 1 → exp(−5c²/2).
    let h = net.activations(&SVector::zeros());
    let want = [-1.0f64, -0.5, 0.0, 0.5, 1.0].map(|c| (-5.0 * c * c / 2.0).exp());
    for j in 0..5 {
        assert!((h[j] - want[j]).abs() < 1e-15, "h[{j}] = {}", h[j]);
    }
    assert!((h[1] - (-0.625f64).exp()).abs() < 1e-15);
    // An off-grid point, width 2: x = [1, 0, 0, 0, 0], centre 0: exp(−1/8).
    let wide = RbfNet::new(SMatrix::<f64, 5, 5>::zeros(), SVector::repeat(2.0)).unwrap();
    let h = wide.activations(&SVector::from([1.0, 0.0, 0.0, 0.0, 0.0]));
    assert!((h[0] - (-0.125f64).exp()).abs() < 1e-15);
    assert!((wide.widths()[0] - 2.0).abs() < 1e-15);
    // The paper's inputs sit far from the centres: at peak reference acceleration the
    // x-net's activations vanish.
    let r = Circle::<f64>::paper().sample(0.0);
    let x = SVector::from([0.0, 0.0, r.position[0], r.velocity[0], r.acceleration[0]]);
    assert!(net.activations(&x).max() < 1e-20);
}

#[test]
fn rbf_rejects_bad_widths() {
    let e = RbfNet::<f64, 2, 2>::new(SMatrix::zeros(), SVector::from([1.0, 0.0])).unwrap_err();
    assert!(e.to_string().contains("widths"));
}

#[test]
fn momentum_term_is_alpha_times_last_step() {
    let mut w = MomentumWeights::new(SVector::<f64, 3>::repeat(0.5)).unwrap();
    let alpha = 0.05;
    let d1 = SVector::from([0.1, -0.2, 0.3]);
    let d2 = SVector::from([0.01, 0.02, -0.03]);
    assert_eq!(w.momentum_term(alpha), SVector::<f64, 3>::zeros());
    let w1 = w.step(&d1, alpha);
    assert_eq!(w1, SVector::<f64, 3>::repeat(0.5) + d1);
    let m = w.momentum_term(alpha);
    assert!(
        m.norm() > 0.0,
        "the momentum term must not vanish after a step"
    );
    assert!((m - d1 * alpha).norm() < 1e-16);
    let w0 = *w.previous();
    let w2 = w.step(&d2, alpha);
    assert!((w2 - (w1 + d2 + (w1 - w0) * alpha)).norm() < 1e-16);
    assert_eq!(*w.previous(), w1);
    w.reset();
    assert_eq!(*w.current(), SVector::<f64, 3>::repeat(0.5));
}

#[test]
fn a_step_discarded_for_one_net_keeps_its_weights_and_history_only() {
    let init = SMatrix::<f64, 2, 3>::from_fn(|r, c| 0.1 * (r + 3 * c) as f64);
    let mut w = MomentumWeights::new(init).unwrap();
    let d = |k: f64| SMatrix::<f64, 2, 3>::from_fn(|r, c| k * (1.0 + r as f64 - c as f64));
    w.step(&d(0.3), 0.05);
    let before = w;
    let next = w.proposal(&d(-0.7), 0.05).map(|x| x.clamp(-0.4, 0.4)); // projected
    let mut all = w;
    all.commit(&next, &[true; 3]);
    assert_eq!(*all.current(), next);
    assert_eq!(all.previous(), before.current());
    w.commit(&next, &[true, false, true]);
    for c in 0..3 {
        let expected = if c == 1 { &before } else { &all };
        assert_eq!(
            w.current().column(c),
            expected.current().column(c),
            "column {c}"
        );
        assert_eq!(
            w.previous().column(c),
            expected.previous().column(c),
            "column {c}"
        );
    }
    // No column kept: the weights before the step, bit for bit.
    let mut none = before;
    none.commit(&next, &[false; 3]);
    assert_eq!(none, before);
}

/// The same step for eight runs side by side, each run keeping or discarding each net's step
/// on its own, lands on each run's weights as one run's commit does.
#[test]
fn a_step_committed_in_lanes_is_each_runs_commit() {
    use omnismc::nalgebra::SimdValue;
    use omnismc::{F64x8, Mask8, Real};
    let init = SMatrix::<f64, 2, 3>::from_fn(|r, c| 0.1 * (r + 3 * c) as f64);
    let d = |k: f64| SMatrix::<f64, 2, 3>::from_fn(|r, c| k * (1.0 + r as f64 - c as f64));
    let one = {
        let mut w = MomentumWeights::new(init).unwrap();
        w.step(&d(0.3), 0.05);
        w
    };
    let mut lanes = one.splat::<F64x8>();
    let delta = d(-0.7).map(|v| F64x8::from_fn(|l| v * (1.0 + l as f64)));
    let next = lanes.proposal(&delta, F64x8::splat(0.05));
    let keep = |i: usize, l: usize| !(l + i).is_multiple_of(3);
    let masks: [Mask8; 3] =
        core::array::from_fn(|i| Mask8::from(core::array::from_fn(|l| keep(i, l))));
    lanes.commit(&next, &masks);
    for l in 0..8 {
        let mut w = one;
        let next_l = w.proposal(&d(-0.7).map(|v| v * (1.0 + l as f64)), 0.05);
        w.commit(&next_l, &core::array::from_fn(|i| keep(i, l)));
        assert_eq!(
            lanes.current().map(|v| v.extract(l)),
            *w.current(),
            "run {l}"
        );
        assert_eq!(
            lanes.previous().map(|v| v.extract(l)),
            *w.previous(),
            "run {l}"
        );
    }
}

/// A state and reference where the paper's net is active (inputs near the centres), so that
/// adaptation has a visible effect.
fn active_sample() -> (State<f64>, Reference<f64>) {
    let state = State::from([0.1, -0.2, 0.05, 0.4, -0.3, 0.8]);
    let reference = Reference {
        position: Vector3::new(0.2, -0.1, 0.0),
        velocity: Vector3::new(0.1, 0.2, 0.3),
        acceleration: Vector3::new(-0.2, 0.1, 0.0),
    };
    (state, reference)
}

#[test]
fn adaptation_step_lowers_the_lyapunov_rate_as_derived() {
    // V̇ = Sᵀ Ṡ with Ṡ = (A − Â)β̇ + d − η sw(S) depends on the weights only through −Sᵀ Â β̇.
    // One step from a history-free start (no momentum) changes it by
    // −T (μ₁|h₁|²g₁² + μ₂|h₂|²g₂² + μ₃|h₃|²g₃²) ≤ 0.
    let (state, reference) = active_sample();
    let mut c = AsmcRbf::<f64>::paper().unwrap();
    let period = 1e-2;
    let surface = *c.surface();
    let errors = surface.errors(&state, &reference);
    let s = errors.2;
    let h = c.activations(&errors, &reference);
    let a_hat_v = |f: &Vector3<f64>| {
        Vector3::new(
            f[0] * state[3] - f[1] * state[5] * state[4],
            f[1] * state[5] * state[3] + f[0] * state[4],
            f[2] * state[5],
        )
    };
    let f_before = Vector3::from_fn(|i, _| c.weights().current().column(i).dot(&h.column(i)));
    let out = c.sample(0.0, &state, &reference, period);
    let f_after = out.estimate;
    let term_before = -s.dot(&a_hat_v(&f_before));
    let term_after = -s.dot(&a_hat_v(&f_after));
    let (vx, vy, w) = (state[3], state[4], state[5]);
    let g = [s[0] * vx + s[1] * vy, w * (s[1] * vx - s[0] * vy), s[2] * w];
    let predicted: f64 = (0..3)
        .map(|i| -period * 0.5 * h.column(i).norm_squared() * g[i] * g[i])
        .sum();
    assert!(
        predicted < -1e-6,
        "the sample must adapt visibly ({predicted})"
    );
    let change = term_after - term_before;
    assert!(
        (change - predicted).abs() <= 1e-12 * predicted.abs(),
        "change {change} vs predicted {predicted}"
    );
    // The reported S is the surface's, and the estimate is Wᵀh with the new weights, which
    // are the controller's adaptation state (W, V, Z one after the other).
    assert_eq!(out.sliding, s);
    let w = *c.weights().current();
    assert_eq!(c.adaptation(), w.as_slice());
    for i in 0..3 {
        assert!((out.estimate[i] - w.column(i).dot(&h.column(i))).abs() < 1e-15);
    }
}

#[test]
fn asmc_second_step_carries_momentum() {
    let (state, reference) = active_sample();
    let mut c = AsmcRbf::<f64>::paper().unwrap();
    let period = 1e-2;
    c.sample(0.0, &state, &reference, period);
    let w1 = *c.weights().current();
    let w0 = *c.weights().previous();
    assert!((w1 - w0).norm() > 0.0);
    let errors = c.surface().errors(&state, &reference);
    let h = c.activations(&errors, &reference);
    let delta = c.gradient(&h, &errors.2, &state, period);
    c.sample(period, &state, &reference, period);
    let w2 = *c.weights().current();
    let momentum = w2 - w1 - delta;
    assert!((momentum - (w1 - w0) * 0.05).norm() < 1e-15);
    assert!(momentum.norm() > 0.0);
    c.reset();
    assert_eq!(*c.weights().current(), SMatrix::<f64, 5, 3>::repeat(0.5));
}

#[test]
fn sliding_law_gives_the_designed_surface_dynamics() {
    // Plugging u into the true plant, Ṡ = β̈ − β̈_d + Λ ė must equal (A − Â)β̇ − η sw(S).
    let (state, reference) = active_sample();
    let plant = Plant::<f64>::default();
    for compensation in [ModelCompensation::Nominal, ModelCompensation::None] {
        let mut smc = Smc::paper(compensation);
        let out = smc.sample(0.0, &state, &reference, 1e-4);
        let acc = plant.acceleration(&Heading::of(&state), &state, &out.u, &Vector3::zeros());
        let lambda = Vector3::new(25.0, 25.0, 58.0);
        let s_dot = acc - reference.acceleration + lambda.component_mul(&out.error_rate);
        let v = Vector3::new(state[3], state[4], state[5]);
        let a = plant.a_matrix(state[5]);
        let a_hat = match compensation {
            ModelCompensation::Nominal => a,
            ModelCompensation::None => nalgebra::Matrix3::zeros(),
        };
        let sw = out.sliding.map(f64::signum);
        let want = (a - a_hat) * v - sw * 20.0;
        assert!(
            (s_dot - want).norm() < 1e-10,
            "{compensation:?}: {s_dot} vs {want}"
        );
        // Sign convention: e = β − β_d.
        assert_eq!(out.error, state.fixed_rows::<3>(0) - reference.position);
        // The reaching term drives S toward zero wherever the model is exact.
        if compensation == ModelCompensation::Nominal {
            for i in 0..3 {
                assert!(out.sliding[i] * s_dot[i] < 0.0);
            }
        }
    }
}

#[test]
fn switching_functions() {
    assert_eq!(Switching::Sign.apply(0.0), 0.0);
    assert_eq!(Switching::Sign.apply(-3.0), -1.0);
    assert_eq!(Switching::Saturation(0.1).apply(0.05), 0.5);
    assert_eq!(Switching::Saturation(0.1).apply(-7.0), -1.0);
    assert!((Switching::Tanh(0.5).apply(0.5) - 1f64.tanh()).abs() < 1e-15);
    let mut surface = SlidingSurface::<f64>::paper();
    surface.switching = Switching::Tanh(0.0);
    assert!(
        Smc::new(RobotParams::table1(), surface, ModelCompensation::None)
            .unwrap_err()
            .to_string()
            .contains("switching.tanh")
    );
}

#[test]
fn settings_are_validated_with_field_names() {
    let mut surface = SlidingSurface::<f64>::paper();
    surface.eta[1] = -1.0;
    let e = AsmcRbf::new(RobotParams::table1(), surface, AsmcRbfSettings::paper()).unwrap_err();
    assert!(e.to_string().contains("eta[1]"), "{e}");
    let mut s = AsmcRbfSettings::<f64>::paper();
    s.momentum = f64::INFINITY;
    assert!(
        AsmcRbf::new(RobotParams::table1(), SlidingSurface::paper(), s)
            .unwrap_err()
            .to_string()
            .contains("momentum")
    );
    let mut s = AsmcRbfSettings::<f64>::paper();
    s.input_scale[(2, 1)] = 0.0;
    assert!(
        AsmcRbf::new(RobotParams::table1(), SlidingSurface::paper(), s)
            .unwrap_err()
            .to_string()
            .contains("input_scale")
    );
}

#[test]
fn leakage_projection_and_anti_windup() {
    let (state, reference) = active_sample();
    let surface = SlidingSurface::<f64>::paper();
    // σ-modification alone (no learning): W₁ = W₀ (1 − σT).
    let mut s = AsmcRbfSettings::<f64>::paper();
    s.learning_rate = Vector3::zeros();
    s.leakage = 2.0;
    let mut c = AsmcRbf::new(RobotParams::table1(), surface, s).unwrap();
    c.sample(0.0, &state, &reference, 0.01);
    let want = SMatrix::<f64, 5, 3>::repeat(0.5 * (1.0 - 2.0 * 0.01));
    assert!((c.weights().current() - want).amax() < 1e-15);
    // Projection: huge learning rate, weights stay in the box.
    let mut s = AsmcRbfSettings::<f64>::paper();
    s.learning_rate = Vector3::repeat(1e9);
    s.weight_bound = Some(0.75);
    let mut c = AsmcRbf::new(RobotParams::table1(), surface, s).unwrap();
    for k in 0..5 {
        c.sample(k as f64 * 0.01, &state, &reference, 0.01);
        assert!(c.weights().current().amax() <= 0.75);
    }
    assert!(c.weights().current().amax() == 0.75, "the bound is reached");
    // Anti-windup: when the input would exceed the limit, it is clipped and nothing adapts.
    let mut s = AsmcRbfSettings::<f64>::paper();
    s.input_limit = Some(1.0);
    let mut c = AsmcRbf::new(RobotParams::table1(), surface, s).unwrap();
    let out = c.sample(0.0, &state, &reference, 0.01);
    assert!(out.u.amax() <= 1.0);
    assert_eq!(*c.weights().current(), SMatrix::<f64, 5, 3>::repeat(0.5));
    // Without the limit the same sample adapts and asks for more than 1.
    let mut free = AsmcRbf::paper().unwrap();
    let out = free.sample(0.0, &state, &reference, 0.01);
    assert!(out.u.amax() > 1.0);
    assert_ne!(*free.weights().current(), SMatrix::<f64, 5, 3>::repeat(0.5));
}

#[test]
fn normalized_inputs_reach_the_centres() {
    // With the inputs divided by their ranges, the paper's reference excites the nets.
    let r = Circle::<f64>::paper().sample(0.1);
    let mut scale = SMatrix::<f64, 5, 3>::repeat(1.0);
    for i in 0..2 {
        scale[(2, i)] = 0.3;
        scale[(3, i)] = 0.3 * std::f64::consts::TAU;
        scale[(4, i)] = 0.3 * std::f64::consts::TAU.powi(2);
    }
    let c = AsmcRbf::new(
        RobotParams::table1(),
        SlidingSurface::paper(),
        AsmcRbfSettings::normalized(scale),
    )
    .unwrap();
    let state = State::from([r.position[0], r.position[1], r.position[2], 0.0, 0.0, 0.0]);
    let errors = c.surface().errors(&state, &r);
    let h = c.activations(&errors, &r);
    assert!(
        h.column(0).max() > 0.05,
        "x-net activations {}",
        h.column(0)
    );
    let raw = AsmcRbf::<f64>::paper().unwrap().activations(&errors, &r);
    assert!(raw.column(0).max() < 1e-10);
}

#[test]
fn the_estimates_stay_in_their_physical_range() {
    // A far start under an input limit wound f2 up to -20 (true a2 = 0.85) before the range.
    let model = RobotParams::<f64>::table1();
    let c = model.coefficients();
    let mut settings = AsmcRbfSettings::normalized(SMatrix::repeat(1.0));
    settings.estimate_range = Some(5.0);
    let mut ctl = AsmcRbf::new(model, SlidingSurface::paper(), settings).unwrap();
    let reference = omnismc::Reference {
        position: Vector3::new(0.3, 0.0, 0.0),
        velocity: Vector3::new(0.0, 1.9, -0.6),
        acceleration: Vector3::new(-11.8, 0.0, 0.0),
    };
    for k in 0..2000 {
        // Far off the surface, moving: the gradient is large and of one sign.
        let state = State::from([1.3, 0.0, 0.5, 0.5 * (k as f64 * 1e-3).sin(), -1.5, 1.2]);
        let out = ctl.sample(k as f64 * 1e-4, &state, &reference, 1e-4);
        assert!(
            out.estimate.x <= 0.0 && out.estimate.x >= 5.0 * c.a1 - 1.0,
            "{}",
            out.estimate
        );
        assert!((0.0..=1.0).contains(&out.estimate.y), "{}", out.estimate);
        assert!(
            out.estimate.z <= 0.0 && out.estimate.z >= 5.0 * c.a3 - 1.0,
            "{}",
            out.estimate
        );
    }
}

#[test]
fn e_modification_and_the_adaptation_band_act_as_written() {
    let model = RobotParams::<f64>::table1();
    let mut base = AsmcRbfSettings::<f64>::paper();
    base.learning_rate = Vector3::zeros();
    let state = State::from([0.35, 0.0, 0.0, 0.2, 0.1, 0.3]);
    let reference = omnismc::Reference::at_rest(Vector3::new(0.3, 0.0, 0.0));
    // e-modification alone (no gradient): W ← W − σₑ T ‖S_xy‖ W on W and V, |S_φ| on Z.
    let mut e = base;
    e.e_modification = 2.0;
    let mut ctl = AsmcRbf::new(model, SlidingSurface::paper(), e).unwrap();
    let (_, _, s) = SlidingSurface::<f64>::paper().errors(&state, &reference);
    ctl.sample(0.0, &state, &reference, 1e-3);
    let w = *ctl.weights().current();
    let xy = (s.x * s.x + s.y * s.y).sqrt();
    assert!((w[(0, 0)] - 0.5 * (1.0 - 2.0 * 1e-3 * xy)).abs() < 1e-15);
    assert!((w[(0, 2)] - 0.5 * (1.0 - 2.0 * 1e-3 * s.z.abs())).abs() < 1e-15);
    // The band scales the gradient by s₀ / max(s₀, ‖S‖).
    let mut plain = AsmcRbfSettings::<f64>::paper();
    plain.momentum = 0.0;
    let mut banded = plain;
    banded.adaptation_band = Some(0.1);
    let mut a = AsmcRbf::new(model, SlidingSurface::paper(), plain).unwrap();
    let mut b = AsmcRbf::new(model, SlidingSurface::paper(), banded).unwrap();
    a.sample(0.0, &state, &reference, 1e-3);
    b.sample(0.0, &state, &reference, 1e-3);
    let da = a.weights().current() - SMatrix::<f64, 5, 3>::repeat(0.5);
    let db = b.weights().current() - SMatrix::<f64, 5, 3>::repeat(0.5);
    let scale = 0.1 / xy.max(0.1);
    assert!((db.column(0) - da.column(0) * scale).amax() < 1e-15);
    assert!(AsmcRbf::new(
        model,
        SlidingSurface::paper(),
        AsmcRbfSettings {
            e_modification: -1.0,
            ..plain
        }
    )
    .is_err());
}
