//! The crate's `f64` `sin_cos` against the platform's libm (an independent implementation): its
//! error bound over its range, where reductions are hardest (next to multiples of π/2) and at its
//! ends, its special values, and the lane path (vectorised under a range test) equal to the
//! scalar one bit for bit.

mod common;

use common::{ulps, Rng};
use omnismc::trig::{sin_cos, sin_cos_in_range, RANGE, SIN_COS_F32_ULP, SIN_COS_ULP};
use omnismc::{F32x8, F64x8, Real};
use proptest::prelude::*;

/// The worst difference of [`sin_cos`] from libm's over `xs`, in ulp, and how many differ.
fn worst_of(xs: impl Iterator<Item = f64>) -> (f64, usize, usize) {
    let (mut worst, mut differ, mut n) = (0.0f64, 0usize, 0usize);
    for x in xs {
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        let d = ulps(s, s0).max(ulps(c, c0));
        worst = worst.max(d);
        differ += usize::from(d > 0.0);
        n += 1;
    }
    (worst, differ, n)
}

#[test]
fn within_its_bound_of_libm_over_its_range() {
    let mut r = Rng(7);
    // Headings (a few turns), long runs' headings, and the whole range.
    let (worst, differ, n) = worst_of((0..1_200_000).map(|i| match i % 3 {
        0 => r.sym(4.0),
        1 => r.sym(200.0),
        _ => r.sym(RANGE),
    }));
    eprintln!("sin_cos: worst {worst} ulp from libm, {differ} of {n} differ");
    assert!(worst <= SIN_COS_ULP, "sin_cos: {worst} ulp");
    // Both are within about half an ulp of the true values (glibc's closer), so they differ by
    // an ulp near rounding midpoints only (about 6 % of the arguments, measured): a wrong
    // coefficient or reduction constant would show long before the bound.
    assert!(differ < n / 10, "{differ} of {n} differ from libm");
}

#[test]
fn within_its_bound_next_to_multiples_of_pi_over_4() {
    // The doubles nearest to k π/4 and their neighbours, every k up to the range's end: where
    // the reduction cancels most (even k: sin or cos near 0) and where the quadrant changes
    // (odd k: r near ±π/4).
    let pio4 = core::f64::consts::FRAC_PI_4;
    let kmax = (RANGE / pio4) as i64;
    let (worst, differ, n) = worst_of((-kmax..=kmax).flat_map(|k| {
        let x = k as f64 * pio4;
        let (mut below, mut above) = (x, x);
        let mut near = vec![x];
        for _ in 0..3 {
            below = below.next_down();
            above = above.next_up();
            near.extend([below, above]);
        }
        near
    }));
    eprintln!("sin_cos next to k π/4: worst {worst} ulp from libm, {differ} of {n} differ");
    assert!(worst <= SIN_COS_ULP, "sin_cos: {worst} ulp");
}

#[test]
fn special_values_and_the_ends_of_the_range() {
    let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
    assert_eq!(bits(sin_cos(0.0)), bits((0.0, 1.0)));
    // sin(−0) = −0, as libm's.
    assert_eq!(bits(sin_cos(-0.0)), bits((-0.0, 1.0)));
    assert_eq!(bits(sin_cos_in_range(-0.0)), bits((-0.0, 1.0)));
    // Tiny and subnormal arguments: sin x = x and cos x = 1, as libm's.
    for x in [
        1e-300,
        -1e-300,
        f64::from_bits(1),
        -f64::from_bits(1),
        f64::MIN_POSITIVE,
        1e-9,
        -1e-9,
        7e-9,
    ] {
        assert_eq!(bits(sin_cos(x)), bits(x.sin_cos()), "sin_cos({x:e})");
        assert_eq!(bits(sin_cos(x)), bits((x, 1.0)), "sin_cos({x:e})");
    }
    // ±∞ and NaN: NaN, as libm's.
    for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "sin_cos({x})");
    }
    // Beyond the range, libm's bit for bit; at its end within the bound on either side.
    for x in [RANGE.next_up(), -RANGE.next_up(), 1e6, -3e7, 1e300] {
        assert_eq!(bits(sin_cos(x)), bits(x.sin_cos()), "sin_cos({x:e})");
    }
    let (worst, _, _) = worst_of([RANGE, -RANGE, RANGE.next_down(), RANGE.next_up()].into_iter());
    assert!(worst <= SIN_COS_ULP, "sin_cos at ±RANGE: {worst} ulp");
}

/// `f32` ulps of `a` from `b`.
fn ulps_f32(a: f32, b: f32) -> f64 {
    if a == b {
        return 0.0;
    }
    let spacing = (f32::from_bits(b.abs().to_bits() + 1) - b.abs()).max(f32::from_bits(1));
    f64::from((a - b).abs()) / f64::from(spacing)
}

#[test]
fn f32_lanes_within_their_bound_of_libms_sinf_cosf() {
    // Headings (a few turns), long runs' headings, the range's end and beyond, next to
    // multiples of π/2 in f32, tiny and special values, eight at a time.
    let mut r = Rng(11);
    let mut xs: Vec<f32> = (0..600_000)
        .map(|i| match i % 3 {
            0 => r.sym(4.0) as f32,
            1 => r.sym(300.0) as f32,
            _ => r.sym(2.0 * RANGE) as f32,
        })
        .collect();
    for k in -400i32..=400 {
        let x = (f64::from(k) * core::f64::consts::FRAC_PI_2) as f32;
        xs.extend([x.next_down(), x, x.next_up()]);
    }
    xs.extend([
        0.0,
        -0.0,
        1e-30,
        -1e-30,
        f32::from_bits(1),
        f32::MAX,
        f32::MIN,
    ]);
    xs.extend([RANGE as f32, -(RANGE as f32), 1e30]);
    xs.resize(xs.len().next_multiple_of(8), 0.5);
    let (mut worst, mut differ) = (0.0f64, 0usize);
    for chunk in xs.chunks_exact(8) {
        let x: [f32; 8] = chunk.try_into().unwrap();
        let (s, c) = F32x8::from(x).sin_cos_each();
        for ((s, c), v) in s.0.iter().zip(&c.0).zip(&x) {
            let (s0, c0) = (v.sin(), v.cos());
            let d = ulps_f32(*s, s0).max(ulps_f32(*c, c0));
            assert!(
                d <= SIN_COS_F32_ULP,
                "sin_cos({v:e}): {d} ulp ({s}, {c} against {s0}, {c0})"
            );
            worst = worst.max(d);
            differ += usize::from(d > 0.0);
        }
    }
    eprintln!(
        "f32 lanes' sin_cos: worst {worst} ulp from libm, {differ} of {} differ",
        xs.len()
    );
    // ±∞ and NaN: NaN, as libm's; sin(−0) = −0.
    let (s, c) = F32x8::from([
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -0.0,
        0.0,
        1.0,
        2.0,
        3.0,
    ])
    .sin_cos_each();
    assert!(s.0[..3].iter().chain(&c.0[..3]).all(|v| v.is_nan()));
    assert_eq!((s.0[3].to_bits(), c.0[3]), ((-0.0f32).to_bits(), 1.0));
}

proptest! {
    /// The lanes' path (a range test over the lane, then the branch-free function in every
    /// element, or [`sin_cos`] lane by lane) equals [`sin_cos`] element by element, whatever mix
    /// of arguments, and so does `f64`'s own (what single runs use).
    #[test]
    fn lanes_equal_the_scalar_sin_cos(
        x in proptest::array::uniform8(prop_oneof![
            4 => -10.0f64..10.0,
            1 => -2e5f64..2e5,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(-0.0),
            1 => Just(RANGE),
        ])
    ) {
        let (s, c) = F64x8::from(x).sin_cos_each();
        for ((s, c), v) in s.0.iter().zip(&c.0).zip(&x) {
            let (s0, c0) = sin_cos(*v);
            prop_assert_eq!(s.to_bits(), s0.to_bits(), "sin({})", v);
            prop_assert_eq!(c.to_bits(), c0.to_bits(), "cos({})", v);
            let (s1, c1) = v.sin_cos_each();
            prop_assert_eq!((s1.to_bits(), c1.to_bits()), (s0.to_bits(), c0.to_bits()));
            if v.abs() <= RANGE {
                let (s2, c2) = sin_cos_in_range(*v);
                prop_assert_eq!((s2.to_bits(), c2.to_bits()), (s0.to_bits(), c0.to_bits()));
            }
        }
    }
}
