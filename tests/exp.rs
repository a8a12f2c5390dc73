//! The crate's `f64` exponential against the platform's libm (an independent implementation):
//! its error bound over the whole domain, its special values, and the lane path (vectorised
//! `exp_normal` under a range test) equal to the scalar one bit for bit.

mod common;

use common::{ulps, Rng};
use omnismc::exp::{exp, exp_normal, EXP_ULP, NORMAL};
use omnismc::{Real, Scalar};
use proptest::prelude::*;

#[test]
fn within_its_bound_of_libm_over_the_whole_domain() {
    let mut r = Rng(42);
    let (mut worst, mut differ) = (0.0f64, 0usize);
    let n = 1_000_000;
    for i in 0..n {
        // The RBF exponents (≤ 0, mostly small), the whole domain, subnormal results, and
        // the neighbourhood of the largest double.
        let x = match i % 5 {
            0 => -r.next() * 2.0,
            1 => -r.next() * 60.0,
            2 => (2.0 * r.next() - 1.0) * 709.0,
            3 => -708.0 - r.next() * 37.5,
            _ => 708.0 + r.next() * 1.78,
        };
        let d = ulps(exp(x), x.exp());
        worst = worst.max(d);
        differ += usize::from(d > 0.0);
    }
    eprintln!("exp: worst {worst} ulp from libm, {differ} of {n} differ");
    assert!(worst <= EXP_ULP, "exp: {worst} ulp");
    // Both are within about half an ulp of e^x, so they differ only near rounding
    // midpoints: a wrong table entry or coefficient would show here long before the bound.
    assert!(differ < n / 200, "{differ} of {n} differ from libm");
}

#[test]
fn special_values() {
    assert_eq!(exp(0.0), 1.0);
    assert_eq!(exp(-0.0), 1.0);
    assert_eq!(exp(1.0), core::f64::consts::E);
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    assert!(exp(f64::NAN).is_nan());
    assert_eq!(exp(-746.0), 0.0);
    assert_eq!(exp(-1e300), 0.0);
    assert_eq!(exp(710.0), f64::INFINITY);
    // The largest finite results, and the smallest subnormal.
    let ln_max = f64::MAX.ln();
    assert!(exp(ln_max - 1e-13).is_finite());
    assert!(ulps(exp(ln_max - 1e-13), (ln_max - 1e-13).exp()) <= EXP_ULP);
    assert_eq!(exp(709.79), f64::INFINITY);
    assert_eq!(exp(-745.1), f64::from_bits(1));
    // Tiny arguments: 1 + x rounded.
    assert_eq!(exp(1e-300), 1.0);
    assert_eq!(exp(-1e-17), 1.0);
}

#[test]
fn continuous_across_the_normal_range_limit() {
    for x in [NORMAL, -NORMAL] {
        let (below, above) = (x.next_down(), x.next_up());
        for y in [below, x, above] {
            assert!(ulps(exp(y), y.exp()) <= EXP_ULP, "exp({y})");
        }
    }
}

proptest! {
    /// The lanes' path (a range test over the lane, then `exp_normal` in every element, or
    /// `exp` lane by lane) equals `exp` element by element, whatever mix of arguments.
    #[test]
    fn lanes_equal_the_scalar_exp(
        x in proptest::array::uniform8(prop_oneof![
            4 => -50.0f64..0.0,
            1 => -800.0f64..800.0,
            1 => Just(f64::NAN),
            1 => Just(-NORMAL),
        ])
    ) {
        let mut lanes = x;
        f64::rbf_exp_each(&mut lanes);
        for (l, v) in lanes.iter().zip(&x) {
            prop_assert_eq!(l.to_bits(), exp(*v).to_bits(), "exp({})", v);
            prop_assert_eq!(v.rbf_exp().to_bits(), exp(*v).to_bits());
            if v.abs() < NORMAL {
                prop_assert_eq!(exp_normal(*v).to_bits(), exp(*v).to_bits());
            }
        }
    }
}

/// The same difference in `f32` ulp.
fn ulps32(a: f32, b: f32) -> f64 {
    if a == b {
        return 0.0;
    }
    let spacing = (f32::from_bits(b.abs().to_bits() + 1) - b.abs()).max(f32::from_bits(1));
    f64::from((a - b).abs() / spacing)
}

#[test]
fn f32_lanes_exp_within_its_bound_of_libm() {
    use omnismc::exp::EXPF_ULP;
    use omnismc::{F32x8, Real};
    let exp8 = |x: &mut [[f32; 8]; 1]| x[0] = F32x8::from(x[0]).rbf_exp().0;
    let mut r = Rng(3);
    let (mut worst, mut differ) = (0.0f64, 0usize);
    let rows = 50_000;
    for i in 0..rows {
        // Eight lanes a row; every 50th row has an argument past f32's range.
        let mut x = [[0.0f32; 8]; 1];
        for v in x[0].iter_mut() {
            *v = match i % 3 {
                0 => -r.next() * 2.0,
                1 => -r.next() * 60.0,
                _ => (2.0 * r.next() - 1.0) * 104.0,
            } as f32;
        }
        if i % 50 == 0 {
            x[0][3] = -1e30;
        }
        let args = x;
        exp8(&mut x);
        for (y, a) in x[0].iter().zip(&args[0]) {
            let d = ulps32(*y, a.exp());
            worst = worst.max(d);
            differ += usize::from(d > 0.0);
        }
    }
    eprintln!(
        "f32 lanes exp: worst {worst} ulp from libm's expf, {differ} of {} differ",
        rows * 8
    );
    assert!(worst <= EXPF_ULP, "{worst} ulp");
    let mut x = [[
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        89.0,
        -110.0,
        1.0,
        -0.0,
    ]];
    exp8(&mut x);
    assert!(x[0][0].is_nan());
    assert_eq!(
        &x[0][1..],
        &[
            f32::INFINITY,
            0.0,
            1.0,
            f32::INFINITY,
            0.0,
            core::f32::consts::E,
            1.0
        ]
    );
}
