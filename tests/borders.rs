//! Trust at the controller's border: a glitched sample (a NaN, a finite but absurd
//! measurement, a bad period) is refused and held, never disables the controller, and settings
//! whose products overflow are refused at construction, naming the field.

mod common;

use common::Rng;
use nalgebra::Vector3;
use omnismc::{
    AsmcRbf, AsmcRbfSettings, Circle, Controller, Error, Expected, ModelCompensation, Plant,
    Reference, RobotParams, Scalar, SlidingSurface, Smc, State, Status, Trajectory,
};

/// The built-in controllers in `T`: both SMCs, the paper's ASMC-RBF, and the normalised one
/// with an input limit (the firmware operating point's).
fn controllers<T: Scalar>() -> Vec<(&'static str, Box<dyn Controller<T>>)> {
    let model = RobotParams::<T>::table1();
    let surface = SlidingSurface::<T>::paper();
    let ranges = AsmcRbfSettings::operating_ranges(&Circle::<T>::paper(), omnismc::lit(5.0));
    let normalized = AsmcRbfSettings {
        input_limit: Some(omnismc::lit(68.24)),
        ..AsmcRbfSettings::normalized(ranges)
    };
    vec![
        ("smc", Box::new(Smc::paper(ModelCompensation::Nominal))),
        (
            "smc_no_model",
            Box::new(Smc::paper(ModelCompensation::None)),
        ),
        ("asmc_rbf", Box::new(AsmcRbf::<T>::paper().unwrap())),
        (
            "asmc_rbf_normalized",
            Box::new(AsmcRbf::new(model, surface, normalized).unwrap()),
        ),
    ]
}

/// Glitches of every kind at one sample: each is refused (held, the state as it was: the next
/// good sample gives what it would have given without the glitch) or, for the finite ones a
/// controller can compute with, gives a finite output; a bad period or reference is always
/// refused. Then good samples work again.
fn glitches_are_refused_and_held<T: Scalar>(huge: &[f64]) {
    let lit = omnismc::lit::<T>;
    let circle = Circle::<T>::paper();
    let measured = |t: f64| {
        let r = circle.sample(lit(t));
        State::<T>::from([
            r.position.x + lit(2e-3),
            r.position.y - lit(1e-3),
            r.position.z + lit(0.01),
            r.velocity.x + lit(0.05),
            r.velocity.y,
            r.velocity.z - lit(0.1),
        ])
    };
    let period = lit(1e-3);
    let t = 0.02;
    let (good, r) = (measured(t), circle.sample(lit(t)));
    let mut glitches: Vec<(String, State<T>, Reference<T>, T)> = Vec::new();
    for &v in huge {
        for i in 0..6 {
            for sign in [1.0, -1.0] {
                let mut x = good;
                x[i] = lit(sign * v);
                glitches.push((format!("state[{i}] = {:e}", sign * v), x, r, period));
            }
        }
    }
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1e-3] {
        glitches.push((format!("period = {v}"), good, r, lit(v)));
    }
    let mut bad_ref = r;
    bad_ref.velocity.y = lit(f64::INFINITY);
    glitches.push(("reference velocity inf".into(), good, bad_ref, period));
    let n = controllers::<T>().len();
    for which in 0..n {
        let fresh = || {
            let (name, mut c) = controllers::<T>().swap_remove(which);
            for k in 0..20 {
                let t = 1e-3 * f64::from(k);
                let d = c.update(lit(t), &measured(t), &circle.sample(lit(t)), period);
                assert_eq!(d.status, Status::Ok, "{name}");
            }
            (name, c)
        };
        for (what, x, r, p) in &glitches {
            let (name, mut c) = fresh();
            let (_, mut clean) = fresh();
            let weights = c.adaptation().to_vec();
            let d = c.update(lit(t), x, r, *p);
            let after = c.adaptation().to_vec();
            assert!(d.is_finite(), "{name}, {what}: {d:?}");
            let must_refuse = !p.is_finite() || *p <= T::zero() || !r.velocity.y.is_finite();
            if must_refuse {
                assert_eq!(d.status, Status::HeldLast, "{name}, {what}");
            }
            let next = c.update(lit(t), &good, &circle.sample(lit(t)), period);
            assert_eq!(next.status, Status::Ok, "{name}, after {what}");
            assert!(next.is_finite(), "{name}, after {what}");
            if d.status == Status::HeldLast {
                assert_eq!(
                    after, weights,
                    "{name}, {what}: a refused sample changed the weights"
                );
                let expected = clean.update(lit(t), &good, &circle.sample(lit(t)), period);
                assert_eq!(next, expected, "{name}, {what}: the glitch left a trace");
            }
        }
    }
}

#[test]
fn a_glitched_sample_is_refused_or_finite_and_never_leaves_a_trace_f64() {
    glitches_are_refused_and_held::<f64>(&[1e155, 1e200, 1e300, 1e308, f64::MAX]);
}

#[test]
fn a_glitched_sample_is_refused_or_finite_and_never_leaves_a_trace_f32() {
    glitches_are_refused_and_held::<f32>(&[1e20, 1e30, 3e38]);
}

#[test]
fn the_issues_glitches_are_refused() {
    let r = Circle::<f64>::paper().sample(0.1);
    let good = State::from([0.29, 0.02, -0.05, 0.1, 1.8, -0.6]);
    let mut asmc = AsmcRbf::<f64>::paper().unwrap();
    let ok = asmc.update(0.1, &good, &r, 1e-3);
    for v in [1e155, 1e170, 1e200] {
        for i in 3..6 {
            let mut x = good;
            x[i] = v;
            let d = asmc.update(0.1, &x, &r, 1e-3);
            assert_eq!(d.status, Status::HeldLast, "velocity[{i}] = {v:e}");
            assert_eq!(d.u, ok.u);
            assert!(asmc.adaptation().iter().all(|w| w.is_finite()));
        }
    }
    let mut smc = Smc::<f64>::paper(ModelCompensation::Nominal);
    let mut ok = smc.update(0.1, &good, &r, 1e-3);
    for i in 0..6 {
        let mut x = good;
        x[i] = 1e308;
        let d = smc.update(0.1, &x, &r, 1e-3);
        if i == 2 {
            // A heading of 1e308 rad is finite and its error, modulo 2π, too: a finite output.
            assert!(d.status == Status::Ok && d.is_finite());
            ok = d;
        } else {
            assert_eq!(d.status, Status::HeldLast, "state[{i}] = 1e308");
            assert_eq!(d.u, ok.u);
        }
    }
}

/// Settings whose products with the controller's other factors overflow are refused when the
/// controller is built, naming the field.
#[test]
fn settings_that_overflow_are_refused_naming_the_field() {
    let model = RobotParams::<f64>::table1();
    let paper = AsmcRbfSettings::<f64>::paper();
    let surface = SlidingSurface::<f64>::paper();
    let refused = |e: Result<AsmcRbf<f64>, Error>| match e {
        Err(Error::InvalidParameter {
            field, expected, ..
        }) => (field, expected),
        Ok(_) => panic!("accepted"),
        Err(other) => panic!("{other}"),
    };
    let mut eta = surface;
    eta.eta.x = 1e308;
    assert_eq!(
        refused(AsmcRbf::new(model, eta, paper)),
        ("eta[0]", Expected::NoOverflow)
    );
    let smc = Smc::new(model, eta, ModelCompensation::Nominal);
    assert!(matches!(
        smc,
        Err(Error::InvalidParameter {
            field: "eta[0]",
            ..
        })
    ));
    let mut lambda = surface;
    lambda.lambda.z = 1e308;
    assert_eq!(
        refused(AsmcRbf::new(model, lambda, paper)),
        ("lambda[2]", Expected::NoOverflow)
    );
    let cases: [(&str, AsmcRbfSettings<f64>); 5] = [
        (
            "initial_weights",
            AsmcRbfSettings {
                initial_weights: nalgebra::SMatrix::repeat(1e308),
                ..paper
            },
        ),
        (
            "weight_bound",
            AsmcRbfSettings {
                weight_bound: Some(1e308),
                ..paper
            },
        ),
        (
            "estimate_range",
            AsmcRbfSettings {
                estimate_range: Some(1e308),
                ..paper
            },
        ),
        (
            "widths",
            AsmcRbfSettings {
                widths: nalgebra::SVector::repeat(1e-200),
                ..paper
            },
        ),
        (
            "input_scale",
            AsmcRbfSettings {
                input_scale: nalgebra::SMatrix::repeat(1e-310),
                ..paper
            },
        ),
    ];
    for (field, settings) in cases {
        assert_eq!(
            refused(AsmcRbf::new(model, surface, settings)),
            (field, Expected::NoOverflow),
            "{field}"
        );
    }
    // In f32 the same settings overflow sooner: 1e30 · B⁻¹ fits f64 but not f32.
    let mut eta32 = SlidingSurface::<f32>::paper();
    eta32.eta.y = 1e38;
    assert!(Smc::new(RobotParams::table1(), eta32, ModelCompensation::None).is_err());
}

/// Glitches of a lossy sensor, measurement by measurement: 10 % NaN, 2 % a component at
/// ±1e300 (f32: ±1e30).
fn glitch<T: Scalar>(rng: &mut Rng, x: &mut State<T>) -> bool {
    let p = rng.next();
    if p < 0.10 {
        x[(rng.next() * 6.0) as usize % 6] = omnismc::lit(f64::NAN);
        true
    } else if p < 0.12 {
        let huge = if core::mem::size_of::<T>() == 4 {
            1e30
        } else {
            1e300
        };
        let sign = if rng.next() < 0.5 { -1.0 } else { 1.0 };
        x[(rng.next() * 6.0) as usize % 6] = omnismc::lit(sign * huge);
        true
    } else {
        false
    }
}

/// The loop of [`glitched_loop`] for one controller: the worst position error after 2 s at
/// samples at least 100 ms after the last glitch, the glitches and the refused samples.
fn run_loop<T: Scalar>(c: &mut dyn Controller<T>, seed: Option<u64>) -> (f64, u32, u32) {
    let circle64 = Circle::<f64>::paper();
    let circle = Circle::<T>::paper();
    let plant = Plant::new(RobotParams::<f64>::table1());
    // SMC without a limit would turn a finite 1e300 velocity into a finite 1e301 output:
    // firmware bounds its output, so every controller here runs with the actuators' limit.
    let limit = 68.24;
    let mut rng = seed.map(Rng);
    let p0 = circle64.sample(0.0).position;
    let mut x = State::<f64>::from([p0.x, p0.y, p0.z, 0.0, 0.0, 0.0]);
    let (mut glitches, mut refused, mut since_glitch) = (0u32, 0u32, 0u32);
    let mut worst = 0.0f64;
    for k in 0..20_000u32 {
        let t = 1e-3 * f64::from(k);
        let mut m: State<T> = x.map(omnismc::lit::<T>);
        let glitched = rng.as_mut().is_some_and(|rng| glitch(rng, &mut m));
        let r = circle.sample(omnismc::lit(t));
        let d = c.update(omnismc::lit(t), &m, &r, omnismc::lit(1e-3));
        assert!(d.is_finite(), "sample {k}: {d:?}");
        glitches += u32::from(glitched);
        refused += u32::from(d.status == Status::HeldLast);
        since_glitch = if glitched {
            0
        } else {
            since_glitch.saturating_add(1)
        };
        let e = x.fixed_rows::<3>(0) - circle64.sample(t).position;
        if t >= 2.0 && since_glitch >= 100 {
            worst = worst.max(e.x.abs().max(e.y.abs()));
        }
        let u: Vector3<f64> = d.u.map(|v| omnismc::to_f64(v).clamp(-limit, limit));
        for j in 0..10 {
            let tt = t + 1e-4 * f64::from(j);
            x = plant.rk4_step(tt, &x, &u, 1e-4, |_, _| Vector3::zeros());
        }
        assert!(
            x.iter().all(|v| v.is_finite() && v.abs() < 1e3),
            "lost at {t} s"
        );
    }
    (worst, glitches, refused)
}

/// 20 000 control samples at 1 kHz with 10 % NaN and 2 % ±1e300 measurements, in the user's
/// own loop: every output finite, most glitches refused, and 100 ms after each glitch the
/// tracking as good as a clean run's (within 1.5× its worst error after 2 s, plus 0.1 mm).
/// A finite glitch that the law can compute with (a velocity of 1e300 into the SMC) is used:
/// its output, clipped to the actuators' limit, kicks the robot for one period, and the
/// tracking takes a few of Λ's time constants (1/25 s) to recover.
fn glitched_loop<T: Scalar>() {
    for (name, mut c) in controllers::<T>() {
        let (glitched, glitches, refused) = run_loop(&mut *c, Some(0x5eed + name.len() as u64));
        c.reset();
        let (clean, none, _) = run_loop(&mut *c, None);
        assert_eq!(none, 0);
        assert!(glitches > 2_000, "{name}: {glitches} glitches");
        assert!(
            refused >= glitches * 8 / 10,
            "{name}: {refused} of {glitches} refused"
        );
        assert!(
            glitched <= 1.5 * clean + 1e-4,
            "{name}: {glitched} m 100 ms after a glitch, {clean} m clean"
        );
    }
}

#[test]
fn twenty_thousand_glitched_samples_keep_every_output_finite_and_tracking_recovers_f64() {
    glitched_loop::<f64>();
}

#[test]
fn twenty_thousand_glitched_samples_keep_every_output_finite_and_tracking_recovers_f32() {
    glitched_loop::<f32>();
}
