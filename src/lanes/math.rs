//! The transcendental functions of the lanes: those of the single run ([`Exact`]: the crate's
//! [`exp`](crate::exp::exp), which vectorises, and libm's `sin_cos` lane by lane), or with a
//! branch-free `sin_cos` over whole lanes that the compiler vectorises ([`Fast`], `f64`).

// The constants are fdlibm's, digit for digit as published.
#![allow(clippy::excessive_precision)]

use super::Lane;
use crate::exp::ROUNDER;
use crate::real::Scalar;

/// How the lanes evaluate `exp` and `sin_cos`.
pub trait LaneMath<T: Scalar>: Copy {
    /// `x ← exp(x)` for every lane of every row.
    fn exp<const N: usize, const L: usize>(self, x: &mut [Lane<T, L>; N]);
    /// `(sin x, cos x)` lane by lane.
    fn sin_cos<const L: usize>(self, x: &Lane<T, L>) -> (Lane<T, L>, Lane<T, L>);
}

/// The single run's `exp` ([`Real::rbf_exp`](crate::Real::rbf_exp), vectorised for `f64`) and libm's `sin_cos`, lane
/// by lane: every lane bit-identical to the scalar code.
#[derive(Clone, Copy, Debug, Default)]
pub struct Exact;

impl<T: Scalar> LaneMath<T> for Exact {
    #[inline(always)]
    fn exp<const N: usize, const L: usize>(self, x: &mut [Lane<T, L>; N]) {
        for row in x.iter_mut() {
            T::rbf_exp_each(row);
        }
    }

    #[inline(always)]
    fn sin_cos<const L: usize>(self, x: &Lane<T, L>) -> (Lane<T, L>, Lane<T, L>) {
        let mut s = *x;
        let mut c = *x;
        for ((s, c), v) in s.iter_mut().zip(c.iter_mut()).zip(x.iter()) {
            (*s, *c) = v.sin_cos();
        }
        (s, c)
    }
}

/// The exp of [`Exact`] and a vector `sin_cos` for `f64` lanes ([`fast_sin_cos`], within
/// [`FAST_SIN_COS_ULP`] units in the last place of libm's, measured by the tests); for `f32`
/// lanes, the `f64` exp rounded to `f32` (within [`FAST_EXPF_ULP`] of libm's `expf`) and libm's
/// `sin_cos`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Fast;

/// The largest difference of [`fast_sin_cos`] from libm's `sin_cos` for `|x| ≤ 1e5` rad, in
/// ulp, as the tests measure it (beyond [`SIN_COS_FAST_MAX`] libm's is used).
pub const FAST_SIN_COS_ULP: f64 = 1.0;
/// The largest difference of [`Fast`]'s `f32` exp from libm's `expf`, in `f32` ulp (subnormal
/// results: in units of the smallest subnormal), as the tests measure it.
pub const FAST_EXPF_ULP: f64 = 1.0;

impl LaneMath<f64> for Fast {
    #[inline(always)]
    fn exp<const N: usize, const L: usize>(self, x: &mut [Lane<f64, L>; N]) {
        Exact.exp(x)
    }

    #[inline(always)]
    fn sin_cos<const L: usize>(self, x: &Lane<f64, L>) -> (Lane<f64, L>, Lane<f64, L>) {
        if x.iter()
            .any(|v| !v.is_finite() || v.abs() > SIN_COS_FAST_MAX)
        {
            return Exact.sin_cos(x);
        }
        let mut s = *x;
        let mut c = *x;
        for ((s, c), v) in s.iter_mut().zip(c.iter_mut()).zip(x.iter()) {
            (*s, *c) = fast_sin_cos(*v);
        }
        (s, c)
    }
}

impl LaneMath<f32> for Fast {
    /// In `f64` by the crate's [`exp`](crate::exp::exp) (vectorised), rounded to `f32`: within
    /// [`FAST_EXPF_ULP`] of libm's `expf`.
    #[inline(always)]
    fn exp<const N: usize, const L: usize>(self, x: &mut [Lane<f32, L>; N]) {
        for row in x.iter_mut() {
            let mut wide = [0.0f64; L];
            for (w, v) in wide.iter_mut().zip(row.iter()) {
                *w = f64::from(*v);
            }
            f64::rbf_exp_each(&mut wide);
            for (v, w) in row.iter_mut().zip(wide.iter()) {
                *v = *w as f32;
            }
        }
    }

    #[inline(always)]
    fn sin_cos<const L: usize>(self, x: &Lane<f32, L>) -> (Lane<f32, L>, Lane<f32, L>) {
        Exact.sin_cos(x)
    }
}

/// Beyond this `|x|` (rad), [`Fast`] uses libm's `sin_cos` (the reduction below is exact up to
/// about 1.6e6 rad; headings of any realistic run stay far below).
pub const SIN_COS_FAST_MAX: f64 = 1e5;

/// `(sin x, cos x)` for `|x| ≤` [`SIN_COS_FAST_MAX`] without branches: `x = n π/2 + r` with a
/// three-part π/2 (fdlibm's, each part exact times `n`), fdlibm's kernels on `|r| ≤ π/4`, and
/// the quadrant `n mod 4` by selects. Within [`FAST_SIN_COS_ULP`] of libm's.
#[inline(always)]
pub fn fast_sin_cos(x: f64) -> (f64, f64) {
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_3: f64 = 2.022_266_248_711_166_455_8e-21;
    const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
    let k = x * core::f64::consts::FRAC_2_PI + ROUNDER;
    let n = k - ROUNDER;
    let q = k.to_bits() & 3;
    // a is exact (n · PIO2_1 is, and Sterbenz's lemma holds); each later part is subtracted
    // with its rounding error carried (Fast2Sum), then the sum renormalised into r + y.
    let a = x - n * PIO2_1;
    let (b, c) = (n * PIO2_2, n * PIO2_3);
    let r0 = a - b;
    let e0 = (a - r0) - b;
    let r1 = r0 - c;
    let e1 = (((r0 - r1) - c) + e0) - n * PIO2_3T;
    let r = r1 + e1;
    let y = e1 - (r - r1);
    let z = r * r;
    // fdlibm __kernel_sin and __kernel_cos with the tail y of the reduced argument.
    const S: [f64; 6] = [
        -1.666_666_666_666_663_243_48e-01,
        8.333_333_333_322_489_461_24e-03,
        -1.984_126_982_985_794_931_34e-04,
        2.755_731_370_707_006_767_89e-06,
        -2.505_076_025_340_686_341_95e-08,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-02,
        -1.388_888_888_887_410_957_49e-03,
        2.480_158_728_947_672_941_78e-05,
        -2.755_731_435_139_066_330_35e-07,
        2.087_572_321_298_174_827_90e-09,
        -1.135_964_755_778_819_482_65e-11,
    ];
    let v = z * r;
    let rs = S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])));
    let sin = r - ((z * (0.5 * y - v * rs) - y) - v * S[0]);
    let rc = z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cos = w + (((1.0 - w) - hz) + (z * rc - r * y));
    let swap = q & 1 == 1;
    let (s, c) = if swap { (cos, sin) } else { (sin, cos) };
    let s = if q & 2 == 2 { -s } else { s };
    let c = if (q + 1) & 2 == 2 { -c } else { c };
    (s, c)
}
