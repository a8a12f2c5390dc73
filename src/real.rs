//! The value types: one value per run.
//!
//! [`Real`] is what the plant, the controllers and the metrics compute with: a [`Scalar`]
//! (`f32` for firmware, `f64` for analysis), or [`F64x8`]/[`F32x8`], eight runs side by side
//! (SIMD lanes). It is nalgebra's own SIMD model: `simba`'s `SimdRealField`, with `AutoSimd`
//! arrays whose every operation is the scalar one lane by lane, so that a lane computes what
//! a single run computes, bit for bit, by construction. Settings are scalars shared by the
//! lanes; what differs between runs (the state, the true plant, the weights) is a `Real`.
//!
//! Written once for both, the code uses simba's `simd_*` methods and masks: a comparison is a
//! [`Real::Mask`] (a `bool` for a scalar), a branch on run data is a select
//! (`a.select(mask, b)`), with an early return where every run takes it (`mask.all()`), which
//! for a single run is the branch it always was.
//!
//! Two corners are decided here once, the same for scalars and lanes:
//! * `simd_max(a, b)` is `if a >= b { a } else { b }` and `simd_min(a, b)` `if a <= b { a }
//!   else { b }` (simba's): with a NaN they return the second argument, and of ±0 the first.
//!   (`f64::max` would return the number beside a NaN; where the crate's arithmetic sees no NaN,
//!   which its refusals of non-finite samples ensure, the two agree bit for bit.) The metrics'
//!   peaks use [`Real::max_num`], which is `f64::max` run by run, as they always did.
//! * [`Real::clamp_to`] is `if x < lo { lo } else if x > hi { hi } else { x }` (`f64::clamp`'s):
//!   a NaN passes through. (simba's `simd_clamp` on `AutoSimd` is `max` then `min`, which would
//!   turn a NaN into `lo`: it is not used.)

use nalgebra::{RealField, SMatrix, SimdBool, SimdRealField, SimdValue};
use simba::simd::{AutoBoolx8, AutoF32x8, AutoF64x8, AutoSimd};

/// Eight `f64` runs side by side (one AVX-512 register, two AVX2 ones).
pub type F64x8 = AutoF64x8;
/// Eight `f32` runs side by side.
pub type F32x8 = AutoF32x8;
/// A truth value for each of eight runs.
pub type Mask8 = AutoBoolx8;

/// A real scalar: `f32` (firmware) or `f64` (analysis), the value of one run.
///
/// Transcendental functions come from `std` or, in a `no_std` build, from `libm` (the crate's
/// `libm` feature), except the RBF activations' exponential ([`Real::rbf_exp`]) and the
/// heading's sine and cosine ([`Real::sin_cos_each`]): for `f64` the crate's own, for `f32`
/// the `libm` crate's with or without `std` (so that a host's `f32` run equals a firmware's).
pub trait Scalar:
    RealField + Copy + Real<Scalar = Self, Mask = bool, Wide = f64> + sealed::Sealed
{
    /// Eight runs of this scalar side by side.
    type Lanes: Real<Scalar = Self, Mask = Mask8, Wide = F64x8>;

    /// The type's name, `"f64"` or `"f32"` (what a run's outcome says it ran in).
    const NAME: &'static str;

    /// The magnitude from which every value of the type is a whole number: 2⁵² (`f64`), 2²³
    /// (`f32`).
    const WHOLE_FROM: f64;

    /// [`Real::rbf_exp`] of every element, bit for bit (for `f64` vectorised when every
    /// argument is in [`crate::exp::exp_normal`]'s range).
    #[inline(always)]
    fn rbf_exp_each<const L: usize>(x: &mut [Self; L]) {
        for v in x.iter_mut() {
            *v = Real::rbf_exp(*v);
        }
    }
}

/// One value per run: a [`Scalar`], or eight runs side by side ([`F64x8`], [`F32x8`]).
/// See the module documentation.
pub trait Real:
    SimdRealField<Element = <Self as Real>::Scalar, SimdBool = <Self as Real>::Mask>
    + Copy
    + sealed::Sealed
{
    /// The scalar of one run (the value itself for a scalar).
    type Scalar: Scalar;
    /// A truth value per run (`bool` for a scalar).
    type Mask: SimdBool
        + SimdValue<Element = bool, SimdBool = <Self as Real>::Mask>
        + core::fmt::Debug
        + PartialEq;
    /// The same runs in `f64` (what the metrics accumulate in).
    type Wide: Real<Scalar = f64>;

    /// `e^x` as the RBF activations compute it, in single runs and in lanes alike: for `f64`
    /// the crate's table-driven [`crate::exp::exp`] (branch-free, so the lanes vectorise it
    /// with the same result bit for bit), for `f32` libm's `expf`, for `f32` lanes
    /// [`crate::exp::exp_f32`] (branch-free and table-free).
    fn rbf_exp(self) -> Self;

    /// `(sin x, cos x)` of every run: for `f64` and `f64` lanes the crate's branch-free
    /// [`crate::trig::sin_cos`] (vectorised over the lanes when every lane is in its range, bit
    /// for bit the single run's); for `f32` libm's `sinf` and `cosf`; for `f32` lanes the `f64`
    /// lanes' of the widened angle, rounded (within [`crate::trig::SIN_COS_F32_ULP`] of libm's,
    /// not bit for bit an `f32` single run's).
    fn sin_cos_each(self) -> (Self, Self);

    /// Whether each run's value is finite.
    fn finite(self) -> Self::Mask;

    /// Whether each run's value is `other`'s bit for bit (±0 told apart; a NaN is only its own
    /// bits).
    fn same(self, other: Self) -> Self::Mask;

    /// The larger of the two, run by run, as `f64::max` (beside a NaN, the number): the
    /// metrics' peaks. (`simd_max` would return the NaN in the second place.)
    fn max_num(self, other: Self) -> Self;

    /// The value in `f64` (exact).
    fn widen(self) -> Self::Wide;

    /// The value of run `i` of `f(i)`, for every run (a scalar: `f(0)`).
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> Self::Scalar) -> Self {
        let mut v = Self::splat(f(0));
        for i in 1..Self::LANES {
            v.replace(i, f(i));
        }
        v
    }

    /// `if x < lo { lo } else if x > hi { hi } else { x }` run by run: a NaN passes through
    /// (see the module documentation).
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        lo.select(self.simd_lt(lo), hi.select(self.simd_gt(hi), self))
    }
}

impl Real for f64 {
    type Scalar = f64;
    type Mask = bool;
    type Wide = f64;

    #[inline(always)]
    fn rbf_exp(self) -> Self {
        crate::exp::exp(self)
    }

    #[inline(always)]
    fn sin_cos_each(self) -> (Self, Self) {
        crate::trig::sin_cos(self)
    }

    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }

    #[inline(always)]
    fn same(self, other: Self) -> bool {
        self.to_bits() == other.to_bits()
    }

    #[inline(always)]
    fn max_num(self, other: Self) -> Self {
        self.max(other)
    }

    #[inline(always)]
    fn widen(self) -> f64 {
        self
    }
}

impl Scalar for f64 {
    type Lanes = F64x8;
    const NAME: &'static str = "f64";
    const WHOLE_FROM: f64 = 4_503_599_627_370_496.0;

    #[inline(always)]
    fn rbf_exp_each<const L: usize>(x: &mut [Self; L]) {
        // `&`, not `&&`: no early exit, so that the test vectorises too.
        if x.iter()
            .fold(true, |all, v| all & (v.abs() < crate::exp::NORMAL))
        {
            for v in x.iter_mut() {
                *v = crate::exp::exp_normal(*v);
            }
        } else {
            for v in x.iter_mut() {
                *v = crate::exp::exp(*v);
            }
        }
    }
}

impl Real for f32 {
    type Scalar = f32;
    type Mask = bool;
    type Wide = f64;

    /// libm's `expf` with or without `std` (the host's equals the firmware's).
    #[inline(always)]
    fn rbf_exp(self) -> Self {
        libm::expf(self)
    }

    /// libm's `sincosf` with or without `std` (the host's equals the firmware's).
    #[inline(always)]
    fn sin_cos_each(self) -> (Self, Self) {
        libm::sincosf(self)
    }

    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }

    #[inline(always)]
    fn same(self, other: Self) -> bool {
        self.to_bits() == other.to_bits()
    }

    #[inline(always)]
    fn max_num(self, other: Self) -> Self {
        self.max(other)
    }

    #[inline(always)]
    fn widen(self) -> f64 {
        f64::from(self)
    }
}

impl Scalar for f32 {
    type Lanes = F32x8;
    const NAME: &'static str = "f32";
    const WHOLE_FROM: f64 = 8_388_608.0;
}

impl Real for F64x8 {
    type Scalar = f64;
    type Mask = Mask8;
    type Wide = F64x8;

    /// The crate's `exp` lane by lane, vectorised when every lane is in its normal range.
    #[inline(always)]
    fn rbf_exp(self) -> Self {
        let mut x = self.0;
        f64::rbf_exp_each(&mut x);
        AutoSimd(x)
    }

    #[inline(always)]
    fn sin_cos_each(self) -> (Self, Self) {
        let (mut s, mut c) = (self.0, self.0);
        // `&`, not `&&`: no early exit, so that the test vectorises too (NaN fails it).
        if self
            .0
            .iter()
            .fold(true, |all, v| all & (v.abs() <= crate::trig::RANGE))
        {
            for ((s, c), v) in s.iter_mut().zip(c.iter_mut()).zip(self.0.iter()) {
                (*s, *c) = crate::trig::sin_cos_in_range(*v);
            }
        } else {
            for ((s, c), v) in s.iter_mut().zip(c.iter_mut()).zip(self.0.iter()) {
                (*s, *c) = crate::trig::sin_cos(*v);
            }
        }
        (AutoSimd(s), AutoSimd(c))
    }

    #[inline(always)]
    fn finite(self) -> Mask8 {
        AutoSimd(self.0.map(f64::is_finite))
    }

    #[inline(always)]
    fn same(self, other: Self) -> Mask8 {
        let mut m = [false; 8];
        for ((m, a), b) in m.iter_mut().zip(self.0.iter()).zip(other.0.iter()) {
            *m = a.to_bits() == b.to_bits();
        }
        AutoSimd(m)
    }

    #[inline(always)]
    fn max_num(self, other: Self) -> Self {
        let mut m = self.0;
        for (m, o) in m.iter_mut().zip(other.0.iter()) {
            *m = m.max(*o);
        }
        AutoSimd(m)
    }

    #[inline(always)]
    fn widen(self) -> F64x8 {
        self
    }
}

impl Real for F32x8 {
    type Scalar = f32;
    type Mask = Mask8;
    type Wide = F64x8;

    /// [`crate::exp::exp_f32`], vectorised (eight lanes to an AVX2 register, no table): within
    /// [`crate::exp::EXPF_ULP`] of libm's `expf` (tests), not equal to an `f32` single run's
    /// (which uses `expf`).
    #[inline(always)]
    fn rbf_exp(self) -> Self {
        AutoSimd(self.0.map(crate::exp::exp_f32))
    }

    /// The `f64` lanes' [`crate::trig`] `sin_cos` of the widened (exact) angles, rounded to
    /// `f32`: vectorised, where libm's `sincosf` went lane by lane (5 % of an f32 lane-step's
    /// instructions); within [`crate::trig::SIN_COS_F32_ULP`] of libm's `sinf`/`cosf` (tests), not equal to
    /// an `f32` single run's (which uses them).
    #[inline(always)]
    fn sin_cos_each(self) -> (Self, Self) {
        let (s, c) = self.widen().sin_cos_each();
        (
            AutoSimd(s.0.map(|v| v as f32)),
            AutoSimd(c.0.map(|v| v as f32)),
        )
    }

    #[inline(always)]
    fn finite(self) -> Mask8 {
        AutoSimd(self.0.map(f32::is_finite))
    }

    #[inline(always)]
    fn same(self, other: Self) -> Mask8 {
        let mut m = [false; 8];
        for ((m, a), b) in m.iter_mut().zip(self.0.iter()).zip(other.0.iter()) {
            *m = a.to_bits() == b.to_bits();
        }
        AutoSimd(m)
    }

    #[inline(always)]
    fn max_num(self, other: Self) -> Self {
        let mut m = self.0;
        for (m, o) in m.iter_mut().zip(other.0.iter()) {
            *m = m.max(*o);
        }
        AutoSimd(m)
    }

    #[inline(always)]
    fn widen(self) -> F64x8 {
        AutoSimd(self.0.map(f64::from))
    }
}

mod sealed {
    /// `f32`, `f64` and their eight-lane forms only: [`super::Real`] is not for other types.
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
    impl Sealed for super::F64x8 {}
    impl Sealed for super::F32x8 {}
}

/// `|x|` rounded to the nearest whole number (ties to even) where `|x|` is below
/// [`Scalar::WHOLE_FROM`]: adding and taking off that magnitude rounds away the fraction.
#[inline(always)]
fn nearest_magnitude<T: Real>(a: T) -> T {
    let big: T = lit(T::Scalar::WHOLE_FROM);
    (a + big) - big
}

/// `x` rounded to the nearest whole number, half-way cases away from zero, run by run: as
/// `f64::round` (NaN and infinities pass through, −0 stays −0). For lanes in additions and
/// selects: simba's `simd_round` of lanes cost 2.5 times as many instructions (callgrind, AVX2
/// path); a single value keeps the instruction set's rounding.
#[inline(always)]
pub fn round<T: Real>(x: T) -> T {
    if T::LANES == 1 {
        return x.simd_round();
    }
    let a = x.simd_abs();
    let n = nearest_magnitude(a);
    let n = (n + T::one()).select((a - n).simd_eq(lit(0.5)), n);
    n.simd_copysign(x)
        .select(a.simd_lt(lit(T::Scalar::WHOLE_FROM)), x)
}

/// Converts an `f64` literal into `T`, every run (exact for `f64`, rounded to nearest for
/// `f32`).
#[inline(always)]
pub fn lit<T: Real>(x: f64) -> T {
    T::splat(nalgebra::convert::<f64, T::Scalar>(x))
}

/// Converts a scalar into `f64` for reporting (exact for both `f32` and `f64`).
#[inline]
pub fn to_f64<T: Scalar>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}

/// A matrix with every element `x`, written in place. nalgebra's `repeat` and `zeros` go
/// through an iterator, which over lanes (an element of 32 or 64 bytes) was not inlined away:
/// a copy of the element and the iterator per entry.
#[inline(always)]
pub fn filled<T: Real, const R: usize, const C: usize>(x: T) -> SMatrix<T, R, C> {
    // Not nalgebra's `from_fn` either: over lanes it was kept out of line in the step loop
    // (four calls a step, +14 % of an exact lane-step's instructions).
    SMatrix::from_array_storage(nalgebra::ArrayStorage([[x; R]; C]))
}

/// [`filled`] with zeros.
#[inline(always)]
pub fn zeros<T: Real, const R: usize, const C: usize>() -> SMatrix<T, R, C> {
    filled(T::zero())
}

#[cfg(test)]
mod tests {
    use std::vec::Vec;

    use nalgebra::SimdValue;

    use super::{round, F32x8, F64x8, Real};

    /// Whether `a` and `b` are the same number (the same bits; any NaN for a NaN).
    fn same<S: Into<f64> + Copy>(a: S, b: S) -> bool {
        let (a, b) = (a.into(), b.into());
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Ties, ±0, NaN, ±inf, subnormals, values about 2⁵²/2²³ and past them, and pseudo-random
    /// bit patterns and fractions.
    fn samples() -> Vec<f64> {
        let mut v = std::vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            0.5000000000000001,
            1.4999999999999998,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            4503599627370496.0,
            4503599627370495.5,
            -4503599627370495.5,
            2251799813685247.5,
            2251799813685248.5,
            9007199254740993.0,
            1e300,
            -1e300,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            8388607.5,
            8388608.5,
            -8388607.5,
            4194303.5,
            16777217.0,
        ];
        let mut r = 0x1234_5678_9abc_def1_u64;
        for _ in 0..20_000 {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            v.push(f64::from_bits(r));
            v.push((r >> 11) as f64 / 1024.0 - 4e12);
            v.push((r >> 40) as f64 * 0.5 - 4e6);
        }
        v
    }

    /// The lanes' rounding without libm is `f64::round` / `f32::round` of every lane, bit for
    /// bit (half-way cases away from zero, −0 kept, NaN and infinities passed through), for
    /// `f32` lanes on values rounded from `f64` and on `f32` bit patterns.
    #[test]
    fn lanes_round_as_a_single_value_does() {
        let v = samples();
        for c in v.chunks_exact(8) {
            let at = |l: usize| c.get(l).copied().unwrap_or(0.0);
            let y = round(F64x8::from_fn(at));
            for (l, &x) in c.iter().enumerate() {
                assert!(same(x.round(), y.extract(l)), "f64 {x:e}: {}", y.extract(l));
            }
            let narrow = |l: usize| at(l) as f32;
            let bits = |l: usize| f32::from_bits(at(l).to_bits() as u32);
            for f in [&narrow as &dyn Fn(usize) -> f32, &bits] {
                let y = round(F32x8::from_fn(f));
                for l in 0..8 {
                    let x = f(l);
                    assert!(same(x.round(), y.extract(l)), "f32 {x:e}: {}", y.extract(l));
                }
            }
        }
    }
}
