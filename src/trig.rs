//! The crate's `f64` `sin_cos` of the plant's heading: branch-free for `|x| ≤` [`RANGE`], the
//! same arithmetic in a single run and in every lane, so that the lanes vectorise it and stay
//! bit-identical to single runs (as [`crate::exp`] does for the RBF exponential).
//!
//! libm's `sin_cos` is a function call with branches: the lanes could only call it lane by lane,
//! and then it was about 13 % of an exact lane-step's instructions (docs/benchmarks.md). This one
//! is fdlibm's (and so glibc's and musl's) medium-range algorithm without its branches:
//! `x = n π/2 + r` with `n` the nearest integer to `x · 2/π` and π/2 in three parts of 33 bits
//! and a tail (fdlibm's `pio2_1`, `pio2_2`, `pio2_3`, `pio2_3t`: each part times `n` is exact
//! for `|n| < 2²⁰`), where fdlibm adds the later parts only when the first ones cancelled, this
//! subtracts every part always and carries each subtraction's rounding error (Fast2Sum) into
//! the tail `y` of `r + y`; then fdlibm's `__kernel_sin` and `__kernel_cos` on `|r| ≤ π/4`
//! with their published coefficients, and the quadrant `n mod 4` by selects. It is written
//! without fused multiply-adds (plain IEEE products and sums give the same result on every
//! target, in every vector width and on every instruction set the step loops are compiled for).
//! Beyond [`RANGE`], and for ±∞ and NaN, libm's `sin_cos` is called (a cold path).
//!
//! Accuracy, measured by the tests against the platform's libm for `|x| ≤` [`RANGE`] (random
//! arguments at three scales, tiny and subnormal ones, the doubles nearest to multiples of
//! π/2 and π/4, the ends of the range): within [`SIN_COS_ULP`] ulp; `sin(±0) = ±0`,
//! `cos(±0) = 1`, and `sin x = x`, `cos x = 1` for `|x| < 2⁻²⁷` as libm gives them.

// The constants are fdlibm's, digit for digit as published.
#![allow(clippy::excessive_precision)]

use crate::exp::ROUNDER;

/// The largest difference of [`sin_cos`] from libm's `sin_cos`, in ulp, as the tests measure it.
pub const SIN_COS_ULP: f64 = 1.0;

/// The largest difference of the `f32` lanes' `sin_cos` ([`sin_cos`] of the widened angle,
/// rounded to `f32`) from libm's `sinf`/`cosf`, in `f32` ulp, as the tests measure it.
pub const SIN_COS_F32_ULP: f64 = 1.0;

/// Up to this `|x|` (rad), [`sin_cos`] is [`sin_cos_in_range`]; beyond it, libm's (the reduction
/// is exact up to about 1.6e6 rad; headings of any realistic run stay far below).
pub const RANGE: f64 = 1e5;

/// `(sin x, cos x)` for `f64`: see the [module documentation](self).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= RANGE {
        sin_cos_in_range(x)
    } else {
        sin_cos_outside(x)
    }
}

/// libm's `sin_cos`, for `|x| >` [`RANGE`], ±∞ and NaN.
#[cold]
#[inline(never)]
fn sin_cos_outside(x: f64) -> (f64, f64) {
    nalgebra::ComplexField::sin_cos(x)
}

/// [`sin_cos`] for `|x| ≤` [`RANGE`], without a branch (so that the lanes vectorise it); any
/// other argument gives an unspecified value, never a panic.
#[inline(always)]
pub fn sin_cos_in_range(x: f64) -> (f64, f64) {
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
    // sin(−0) = −0 (the reduction gives r = +0 for x = −0).
    let sin = if x == 0.0 { x } else { sin };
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
