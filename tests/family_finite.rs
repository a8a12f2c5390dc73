//! No NaN or infinity from the family's laws at and near the origin: s = 0, e = 0, ė = 0, −0.0
//! and subnormal values, in f32 and f64, for every surface, reaching law and preset.

use nalgebra::Vector3;
use omnismc::{
    Controller, Estimator, Reaching, Reference, RobotParams, Scalar, SlidingMode,
    SlidingModeSettings, State, Surface, Switching,
};
use proptest::prelude::*;

/// The values near the origin that break careless fractional powers, and a few ordinary ones.
fn corner<T: Scalar>(k: usize, scale: f64) -> T {
    let tiny = if T::NAME == "f32" {
        f32::from_bits(1) as f64
    } else {
        f64::from_bits(1)
    };
    let min_normal = if T::NAME == "f32" {
        f32::MIN_POSITIVE as f64
    } else {
        f64::MIN_POSITIVE
    };
    let v = [
        0.0,
        -0.0,
        tiny,
        -tiny,
        min_normal,
        -min_normal * 0.5,
        1e-30,
        -1e-9,
        scale,
        -scale,
    ];
    omnismc::lit(v[k % v.len()])
}

fn surfaces<T: Scalar>() -> Vec<Surface<T>> {
    let mut all: Vec<Surface<T>> = SlidingModeSettings::<f64>::presets()
        .iter()
        .map(|(_, s)| s.surface.cast())
        .collect();
    // A terminal power with a tiny continuation region (its l₂ is large but finite).
    all.push(Surface::Terminal {
        beta: Vector3::repeat(omnismc::lit(25.0)),
        power: omnismc::lit(0.5),
        region: omnismc::lit(1e-6),
    });
    all
}

fn reachings<T: Scalar>() -> Vec<Reaching<T>> {
    let mut all: Vec<Reaching<T>> = SlidingModeSettings::<f64>::presets()
        .iter()
        .map(|(_, s)| s.reaching.cast())
        .collect();
    all.push(Reaching::Constant {
        eta: Vector3::repeat(omnismc::lit(20.0)),
        switching: Switching::Tanh(omnismc::lit(1e-3)),
    });
    all.push(Reaching::PowerRate {
        k: Vector3::repeat(omnismc::lit(60.0)),
        alpha: omnismc::lit(0.1),
    });
    all
}

fn finite<T: Scalar>(v: &Vector3<T>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn parts_are_finite<T: Scalar>(e: [usize; 3], de: [usize; 3], scale: f64) {
    let e = Vector3::from_fn(|i, _| corner::<T>(e[i], scale));
    let de = Vector3::from_fn(|i, _| corner::<T>(de[i], scale));
    let i = Vector3::from_fn(|k, _| corner::<T>(k + 3, scale * 1e-3));
    for surface in surfaces::<T>() {
        let t = surface.terms(&e, &de, &i);
        assert!(
            finite(&t.s) && finite(&t.q),
            "{surface:?} at e {e:?}, ė {de:?}: {t:?}"
        );
        let eta = Vector3::repeat(omnismc::lit(20.0));
        for reaching in reachings::<T>() {
            for s in [t.s, e, de] {
                let r = reaching.term(&s, &i, &eta);
                assert!(finite(&r), "{reaching:?} at s {s:?}: {r:?}");
                assert!(finite(&reaching.integrate(&i, &s, omnismc::lit(1e-4))));
            }
        }
    }
}

/// Every preset, at a state on the reference up to the corner offsets: finite, not refused.
fn presets_are_finite<T: Scalar>(e: [usize; 3], de: [usize; 3], scale: f64) {
    let position = Vector3::new(omnismc::lit(0.3), T::zero(), omnismc::lit(-0.5));
    let velocity = Vector3::new(T::zero(), omnismc::lit(1.885), omnismc::lit(-0.628));
    let reference = Reference {
        position,
        velocity,
        acceleration: Vector3::new(omnismc::lit(-11.8), T::zero(), T::zero()),
    };
    for (name, settings) in SlidingModeSettings::<f64>::presets() {
        let mut c = SlidingMode::new(RobotParams::table1(), settings.cast::<T>()).unwrap();
        for k in 0..3 {
            let p = position + Vector3::from_fn(|i, _| corner::<T>(e[i] + k, scale));
            let v = velocity + Vector3::from_fn(|i, _| corner::<T>(de[i] + k, scale));
            let state = State::from([p.x, p.y, p.z, v.x, v.y, v.z]);
            let out = c.sample(T::zero(), &state, &reference, omnismc::lit(1e-4));
            assert!(out.is_finite(), "{name} ({}): {out:?}", T::NAME);
            assert_eq!(out.status(), omnismc::Status::Ok, "{name} ({})", T::NAME);
            assert!(c.adaptation().iter().all(|x| x.is_finite()), "{name}");
        }
        if let Estimator::AdaptiveGain { .. } = settings.estimator {
            assert!(c.eta().iter().all(|x| x.is_finite() && *x > T::zero()));
        }
    }
}

#[test]
fn exactly_at_the_origin() {
    for k in 0..10 {
        parts_are_finite::<f64>([k; 3], [k; 3], 1.0);
        parts_are_finite::<f32>([k; 3], [k; 3], 1.0);
    }
    presets_are_finite::<f64>([0; 3], [1; 3], 1e-3);
    presets_are_finite::<f32>([1; 3], [0; 3], 1e-3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn parts_near_the_origin(
        e in proptest::array::uniform3(0usize..10),
        de in proptest::array::uniform3(0usize..10),
        scale in 1e-12f64..1.0,
    ) {
        parts_are_finite::<f64>(e, de, scale);
        parts_are_finite::<f32>(e, de, scale);
    }

    #[test]
    fn presets_near_the_reference(
        e in proptest::array::uniform3(0usize..10),
        de in proptest::array::uniform3(0usize..10),
        scale in 1e-12f64..1e-2,
    ) {
        presets_are_finite::<f64>(e, de, scale);
        presets_are_finite::<f32>(e, de, scale);
    }
}
