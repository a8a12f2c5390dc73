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
                let d = c.sample(lit(t), &measured(t), &circle.sample(lit(t)), period);
                assert_eq!(d.status(), Status::Ok, "{name}");
            }
            (name, c)
        };
        for (what, x, r, p) in &glitches {
            let (name, mut c) = fresh();
            let (_, mut clean) = fresh();
            let weights = c.adaptation().to_vec();
            let d = c.sample(lit(t), x, r, *p);
            let after = c.adaptation().to_vec();
            assert!(d.is_finite(), "{name}, {what}: {d:?}");
            let must_refuse = !p.is_finite() || *p <= T::zero() || !r.velocity.y.is_finite();
            if must_refuse {
                assert_eq!(d.status(), Status::HeldLast, "{name}, {what}");
            }
            let next = c.sample(lit(t), &good, &circle.sample(lit(t)), period);
            assert_eq!(next.status(), Status::Ok, "{name}, after {what}");
            assert!(next.is_finite(), "{name}, after {what}");
            if d.status() == Status::HeldLast {
                assert_eq!(
                    after, weights,
                    "{name}, {what}: a refused sample changed the weights"
                );
                let expected = clean.sample(lit(t), &good, &circle.sample(lit(t)), period);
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
    let ok = asmc.sample(0.1, &good, &r, 1e-3);
    for v in [1e155, 1e170, 1e200] {
        for i in 3..6 {
            let mut x = good;
            x[i] = v;
            let d = asmc.sample(0.1, &x, &r, 1e-3);
            assert_eq!(d.status(), Status::HeldLast, "velocity[{i}] = {v:e}");
            assert_eq!(d.u, ok.u);
            assert!(asmc.adaptation().iter().all(|w| w.is_finite()));
        }
    }
    let mut smc = Smc::<f64>::paper(ModelCompensation::Nominal);
    let ok = smc.sample(0.1, &good, &r, 1e-3);
    for i in 0..6 {
        let mut x = good;
        x[i] = 1e308;
        let d = smc.sample(0.1, &x, &r, 1e-3);
        assert_eq!(d.status(), Status::HeldLast, "state[{i}] = 1e308");
        assert_eq!(d.u, ok.u);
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
    let cases: [(&str, AsmcRbfSettings<f64>); 7] = [
        (
            "initial_weights[0][0]",
            AsmcRbfSettings {
                initial_weights: nalgebra::SMatrix::repeat(1e7),
                ..paper
            },
        ),
        (
            "weight_bound",
            AsmcRbfSettings {
                weight_bound: Some(1e7),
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
            // A rate whose every step leaves ±MAX_WEIGHT: each sample would be refused and the
            // first output held for good (found by a hostile pass: 1e100 ran "fine", 1.7 m off).
            "learning_rate[0]",
            AsmcRbfSettings {
                learning_rate: nalgebra::Vector3::new(1e100, 1.0, 1.0),
                ..paper
            },
        ),
        (
            "learning_rate[2]",
            AsmcRbfSettings {
                learning_rate: nalgebra::Vector3::new(0.5, 0.5, 1.1e6),
                ..paper
            },
        ),
        (
            "widths[0]",
            AsmcRbfSettings {
                widths: nalgebra::SVector::repeat(1e-200),
                ..paper
            },
        ),
        (
            "input_scale[0][0]",
            AsmcRbfSettings {
                input_scale: nalgebra::SMatrix::repeat(1e-310),
                ..paper
            },
        ),
    ];
    for (field, settings) in cases {
        let (named, why) = refused(AsmcRbf::new(model, surface, settings));
        assert_eq!(named, field);
        assert!(
            matches!(
                why,
                Expected::NoOverflow | Expected::PlausibleWeight | Expected::PlausibleRate
            ),
            "{field}: {why:?}"
        );
    }
    // In f32 the same settings overflow sooner: 1e30 · B⁻¹ fits f64 but not f32.
    let mut eta32 = SlidingSurface::<f32>::paper();
    eta32.eta.y = 1e38;
    assert!(Smc::new(RobotParams::table1(), eta32, ModelCompensation::None).is_err());
}

/// What a glitch puts in a measurement.
#[derive(Clone, Copy, PartialEq)]
enum Glitch {
    /// A component NaN (a lost sample).
    Lost,
    /// A component at ±1e80 to ±1e300 (f32: ±1e20 to ±3e38), finite but absurd.
    Absurd,
    /// A component at ±1e3 to ±1e5: finite, within the plausible range, still wrong.
    Large,
}

/// Glitches of a lossy sensor, measurement by measurement: 10 % lost, and `extra` (if any) in
/// 2 %. `as_lost` puts NaN where the extra glitch would have gone (the same positions).
/// Returns the glitch, if any.
fn glitch<T: Scalar>(
    rng: &mut Rng,
    x: &mut State<T>,
    extra: Option<Glitch>,
    as_lost: bool,
) -> Option<Glitch> {
    let p = rng.next();
    let component = (rng.next() * 6.0) as usize % 6;
    let m = rng.next();
    let sign = if rng.next() < 0.5 { -1.0 } else { 1.0 };
    let lost = omnismc::lit(f64::NAN);
    if p < 0.10 {
        x[component] = lost;
        return Some(Glitch::Lost);
    }
    let kind = extra.filter(|_| p < 0.12)?;
    let values: &[f64] = match (kind, core::mem::size_of::<T>()) {
        (Glitch::Absurd, 4) => &[1e20, 1e25, 1e30, 3e38],
        (Glitch::Absurd, _) => &[1e80, 1e100, 1e150, 1e200, 1e300],
        _ => &[1e3, 1e4, 1e5],
    };
    let v = values[(m * values.len() as f64) as usize % values.len()];
    x[component] = if as_lost {
        lost
    } else {
        omnismc::lit(sign * v)
    };
    Some(kind)
}

/// One run of 20 000 control samples at 1 kHz in the user's own loop (the plant in f64, the
/// output clipped to the actuators' limit, as firmware bounds it): every output, the worst
/// position error after 2 s at samples at least 100 ms after the last `extra` glitch and how
/// many samples that measured, the glitches and the refused samples.
struct Loop {
    outputs: Vec<[f64; 3]>,
    worst: f64,
    measured: u32,
    glitches: u32,
    refused: u32,
}

fn run_loop<T: Scalar>(
    c: &mut dyn Controller<T>,
    seed: Option<u64>,
    extra: Option<Glitch>,
    as_lost: bool,
) -> Loop {
    let circle64 = Circle::<f64>::paper();
    let circle = Circle::<T>::paper();
    let plant = Plant::new(RobotParams::<f64>::table1());
    let limit = 68.24;
    let mut rng = seed.map(Rng);
    let p0 = circle64.sample(0.0).position;
    let mut x = State::<f64>::from([p0.x, p0.y, p0.z, 0.0, 0.0, 0.0]);
    let mut out = Loop {
        outputs: Vec::new(),
        worst: 0.0,
        measured: 0,
        glitches: 0,
        refused: 0,
    };
    let mut since = 0u32;
    for k in 0..20_000u32 {
        let t = 1e-3 * f64::from(k);
        let mut m: State<T> = x.map(omnismc::lit::<T>);
        let g = rng
            .as_mut()
            .and_then(|rng| glitch(rng, &mut m, extra, as_lost));
        let r = circle.sample(omnismc::lit(t));
        let d = c.sample(omnismc::lit(t), &m, &r, omnismc::lit(1e-3));
        assert!(d.is_finite(), "sample {k}: {d:?}");
        out.glitches += u32::from(g.is_some());
        out.refused += u32::from(d.status() == Status::HeldLast);
        since = if g.is_some() && g != Some(Glitch::Lost) {
            0
        } else {
            since.saturating_add(1)
        };
        let e = x.fixed_rows::<3>(0) - circle64.sample(t).position;
        if t >= 2.0 && since >= 100 {
            out.worst = out.worst.max(e.x.abs().max(e.y.abs()));
            out.measured += 1;
        }
        let u: Vector3<f64> = d.u.map(|v| omnismc::to_f64(v).clamp(-limit, limit));
        out.outputs.push(u.into());
        for j in 0..10 {
            let tt = t + 1e-4 * f64::from(j);
            x = plant.rk4_step(tt, &x, &omnismc::Heading::of(&x), &u, 1e-4, |_, _| {
                Vector3::zeros()
            });
        }
        assert!(
            x.iter().all(|v| v.is_finite() && v.abs() < 1e3),
            "lost at {t} s"
        );
    }
    out
}

/// 20 000 samples with 10 % NaN and 2 % finite but absurd measurements (±1e80 to ±1e300): every
/// output finite, and each absurd glitch handled exactly as a lost one (the same outputs, bit
/// for bit, as the run with NaN in its place); the lost samples cost at most 3× a clean run's
/// worst error after 2 s and a millimetre.
fn absurd_glitches_are_lost_samples<T: Scalar>() {
    for (name, mut c) in controllers::<T>() {
        let seed = Some(0x5eed + name.len() as u64);
        let glitched = run_loop(&mut *c, seed, Some(Glitch::Absurd), false);
        c.reset();
        let lost = run_loop(&mut *c, seed, Some(Glitch::Absurd), true);
        c.reset();
        let clean = run_loop(&mut *c, None, None, false);
        assert!(
            glitched.glitches > 2_000,
            "{name}: {} glitches",
            glitched.glitches
        );
        assert_eq!(
            glitched.refused, glitched.glitches,
            "{name}: every glitch refused"
        );
        assert!(
            glitched.outputs == lost.outputs,
            "{name}: an absurd glitch is a lost sample"
        );
        assert!(
            lost.worst <= 3.0 * clean.worst + 1e-3,
            "{name}: {} m with lost samples, {} m clean",
            lost.worst,
            clean.worst
        );
    }
}

/// 20 000 samples with 10 % NaN and 2 % large but plausible glitches (a component at ±1e3 to
/// ±1e5): every output finite, and 100 ms after each large glitch the tracking as good as with
/// NaN in its place (within 1.5× its worst error after 2 s, plus 0.1 mm), measured at
/// thousands of samples. The law computes with such a glitch (the output clipped to the
/// actuators' limit kicks the robot for one period, and the tracking takes a few of Λ's time
/// constants, 1/25 s, to recover). The paper's ASMC-RBF adapts from such a glitch too, and its
/// law has no projection to bound what a run of them does to its weights: for it, only the
/// outputs' finiteness and the weights' plausible range (`MAX_WEIGHT`) hold; a controller whose
/// adaptation such glitches must not run away with sets `weight_bound` (the normalised one does).
fn large_glitches_are_recovered_from<T: Scalar>() {
    for (name, mut c) in controllers::<T>() {
        let seed = Some(0x9e37 + name.len() as u64);
        let glitched = run_loop(&mut *c, seed, Some(Glitch::Large), false);
        let limit = omnismc::rbf::MAX_WEIGHT;
        assert!(c
            .adaptation()
            .iter()
            .all(|w| omnismc::to_f64(*w).abs() <= limit));
        if name == "asmc_rbf" {
            continue;
        }
        c.reset();
        let lost = run_loop(&mut *c, seed, Some(Glitch::Large), true);
        assert!(
            glitched.measured > 1_000,
            "{name}: measured at {} samples",
            glitched.measured
        );
        assert!(
            glitched.worst <= 1.5 * lost.worst + 1e-4,
            "{name}: {} m 100 ms after a large glitch, {} m with NaN in its place",
            glitched.worst,
            lost.worst
        );
    }
}

#[test]
fn absurd_glitches_are_held_as_lost_samples_f64() {
    absurd_glitches_are_lost_samples::<f64>();
}

#[test]
fn absurd_glitches_are_held_as_lost_samples_f32() {
    absurd_glitches_are_lost_samples::<f32>();
}

#[test]
fn tracking_recovers_after_large_glitches_f64() {
    large_glitches_are_recovered_from::<f64>();
}

#[test]
fn tracking_recovers_after_large_glitches_f32() {
    large_glitches_are_recovered_from::<f32>();
}

/// One finite glitch (a position of 1e100) used to leave the paper's ASMC-RBF with weights of
/// 6.7e71 and outputs of 7e45 for good; it is refused, and the controller goes on as if it had
/// never been.
#[test]
fn one_finite_glitch_leaves_no_trace_in_the_weights() {
    let r = Circle::<f64>::paper();
    let good = State::from([0.3, 0.0, 0.0, 0.0, 1.9, -0.6]);
    for glitch in [
        State::from([0.3, 1e100, 0.0, 0.0, 1.9, -0.6]),
        State::from([0.3, 0.0, 0.0, 1e80, 1.9, -0.6]),
        State::from([1e150, 0.0, 0.0, 0.0, 1.9, -0.6]),
    ] {
        let (mut a, mut clean) = (
            AsmcRbf::<f64>::paper().unwrap(),
            AsmcRbf::<f64>::paper().unwrap(),
        );
        a.sample(0.0, &good, &r.sample(0.0), 1e-3);
        clean.sample(0.0, &good, &r.sample(0.0), 1e-3);
        assert_eq!(
            a.sample(0.0, &glitch, &r.sample(0.0), 1e-3).status(),
            Status::HeldLast
        );
        for k in 1..1000 {
            let t = 1e-3 * f64::from(k);
            let (da, dc) = (
                a.sample(t, &good, &r.sample(t), 1e-3),
                clean.sample(t, &good, &r.sample(t), 1e-3),
            );
            assert_eq!(da, dc, "{glitch:?}, sample {k}");
        }
    }
    // An absurd period or reference makes a step of that size: refused too.
    let mut a = AsmcRbf::<f64>::paper().unwrap();
    a.sample(0.0, &good, &r.sample(0.0), 1e-3);
    let w = a.adaptation().to_vec();
    assert_eq!(
        a.sample(0.0, &good, &r.sample(0.0), 1e100).status(),
        Status::HeldLast
    );
    let mut far = r.sample(0.0);
    far.velocity.x = 1e150;
    assert_eq!(a.sample(0.0, &good, &far, 1e-3).status(), Status::HeldLast);
    assert_eq!(a.adaptation(), &w[..]);
}

/// Settings that would make the momentum grow without bound, or weights beyond the plausible
/// range, are refused at construction.
#[test]
fn momentum_and_weights_beyond_their_range_are_refused() {
    let model = RobotParams::<f64>::table1();
    let surface = SlidingSurface::<f64>::paper();
    let paper = AsmcRbfSettings::<f64>::paper();
    let field = |s: AsmcRbfSettings<f64>| match AsmcRbf::new(model, surface, s) {
        Err(Error::InvalidParameter { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        field(AsmcRbfSettings {
            momentum: 1.0,
            ..paper
        }),
        "momentum"
    );
    assert_eq!(
        field(AsmcRbfSettings {
            momentum: 2.0,
            ..paper
        }),
        "momentum"
    );
    let mut w = paper;
    w.initial_weights[(3, 1)] = 1e308;
    assert_eq!(field(w), "initial_weights[1][3]");
    assert_eq!(
        field(AsmcRbfSettings {
            weight_bound: Some(1e9),
            ..paper
        }),
        "weight_bound"
    );
    let mut s = paper;
    s.input_scale[(4, 2)] = -1.0;
    assert_eq!(field(s), "input_scale[2][4]");
    let mut c = paper;
    c.widths[3] = 0.0;
    assert_eq!(field(c), "widths[3]");
}
