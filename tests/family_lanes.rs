//! The composed controller in lanes: lane `l` of a splat fed lane `l`'s inputs returns exactly
//! the scalar controller's result, bit for bit, in f64 ([`F64x8`]) and f32 ([`F32x8`]), for
//! every preset and every switching function, through refused samples.

use nalgebra::{SimdValue, Vector3};
use omnismc::{
    Circle, Controller, Diagnostics, F32x8, F64x8, Heading, Reaching, Real, Reference, RobotParams,
    Scalar, SlidingMode, SlidingModeSettings, State, Switching, Trajectory,
};

fn settings() -> Vec<(String, SlidingModeSettings<f64>)> {
    let mut all: Vec<(String, SlidingModeSettings<f64>)> = SlidingModeSettings::presets()
        .into_iter()
        .map(|(n, s)| (n.to_string(), s))
        .collect();
    for (n, switching) in [
        ("tanh", Switching::Tanh(0.02)),
        ("saturation", Switching::Saturation(0.05)),
    ] {
        let mut s = SlidingModeSettings::exponential_reaching_smc();
        s.reaching = Reaching::Exponential {
            eta: Vector3::repeat(20.0),
            k: Vector3::repeat(50.0),
            switching,
        };
        s.input_limit = Some(60.0);
        all.push((format!("exponential, {n}, limited"), s));
    }
    all
}

/// Run `l`'s sample `k`: near the paper's circle, each run off it by its own amount; run 3's
/// sample 5 is a dropout (NaN), run 6 sits on the reference (e = ė = 0).
fn input<T: Scalar>(l: usize, k: usize) -> (State<T>, Reference<T>) {
    let t: T = omnismc::lit(k as f64 * 1e-3);
    let r = Circle::<T>::paper().sample(t);
    let off = |i: usize| {
        if l == 6 {
            return T::zero();
        }
        let x = ((l * 7 + k * 13 + i * 5) % 17) as f64 / 17.0 - 0.5;
        omnismc::lit(x * 1e-2 * (1.0 + l as f64))
    };
    let mut s = State::from_fn(|i, _| {
        if i < 3 {
            r.position[i]
        } else {
            r.velocity[i - 3]
        }
    });
    for i in 0..6 {
        s[i] += off(i);
    }
    if l == 3 && k == 5 {
        s[4] = omnismc::lit(f64::NAN);
    }
    (s, r)
}

/// A sample of eight runs: state, heading and reference.
type LaneSample<L> = (State<L>, Heading<L>, Reference<L>);

fn lanes_of<T: Scalar>(k: usize) -> LaneSample<T::Lanes> {
    let each: Vec<_> = (0..8).map(|l| input::<T>(l, k)).collect();
    let headings: Vec<_> = each.iter().map(|(s, _)| Heading::new(s[2])).collect();
    let state = State::from_fn(|i, _| T::Lanes::from_fn(|l| each[l].0[i]));
    let heading = Heading {
        phi: T::Lanes::from_fn(|l| headings[l].phi),
        sin: T::Lanes::from_fn(|l| headings[l].sin),
        cos: T::Lanes::from_fn(|l| headings[l].cos),
    };
    let v = |f: &dyn Fn(&Reference<T>) -> Vector3<T>| {
        Vector3::from_fn(|i, _| T::Lanes::from_fn(|l| f(&each[l].1)[i]))
    };
    let reference = Reference {
        position: v(&|r| r.position),
        velocity: v(&|r| r.velocity),
        acceleration: v(&|r| r.acceleration),
    };
    (state, heading, reference)
}

fn same<T: Scalar>(name: &str, k: usize, l: usize, lane: &Diagnostics<T>, one: &Diagnostics<T>) {
    assert_eq!(
        format!("{lane:?}"),
        format!("{one:?}"),
        "{name}: sample {k}, lane {l}"
    );
}

fn lanes_equal_single_runs<T: Scalar>() {
    for (name, s) in settings() {
        let one = SlidingMode::new(RobotParams::table1(), s)
            .unwrap()
            .cast::<T>()
            .unwrap();
        let mut lanes: SlidingMode<T::Lanes> = one.splat();
        let mut runs: Vec<SlidingMode<T>> = (0..8).map(|_| one).collect();
        let period: T = omnismc::lit(1e-3);
        for k in 0..40 {
            let (state, heading, reference) = lanes_of::<T>(k);
            let out = lanes.update(T::zero(), &state, &heading, &reference, period);
            for (l, run) in runs.iter_mut().enumerate() {
                let (s1, r1) = input::<T>(l, k);
                let single = run.update(T::zero(), &s1, &Heading::new(s1[2]), &r1, period);
                same(&name, k, l, &out.lane(l), &single);
                let bits = |v: T| format!("{v:?}");
                let lane_state: Vec<String> = lanes
                    .adaptation()
                    .iter()
                    .map(|v| bits(v.extract(l)))
                    .collect();
                let run_state: Vec<String> = run.adaptation().iter().map(|v| bits(*v)).collect();
                assert_eq!(
                    lane_state, run_state,
                    "{name}: state at sample {k}, lane {l}"
                );
            }
        }
        assert_eq!(
            runs[3]
                .sample(T::zero(), &input::<T>(3, 5).0, &input::<T>(3, 5).1, period)
                .status(),
            omnismc::Status::HeldLast,
            "{name}: the dropout is refused"
        );
    }
}

#[test]
fn f64_lanes_equal_single_runs() {
    lanes_equal_single_runs::<f64>();
}

#[test]
fn f32_lanes_equal_single_runs() {
    lanes_equal_single_runs::<f32>();
}

#[test]
fn lane_types_are_the_eight_lane_ones() {
    // The splat of an f64 controller is F64x8, of an f32 one F32x8 (the types the batch runs in).
    let _: SlidingMode<F64x8> = SlidingMode::<f64>::super_twisting().splat();
    let _: SlidingMode<F32x8> = SlidingMode::<f64>::super_twisting()
        .cast::<f32>()
        .unwrap()
        .splat();
    assert_eq!(<F64x8 as Real>::Scalar::NAME, "f64");
}
