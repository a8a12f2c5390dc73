//! The headings' `sin_cos` in lanes: for `f64` lanes the single run's ([`Exact`] and, since the
//! single runs share the crate's branch-free `sin_cos` ([`crate::trig`]), [`Fast`] too); for
//! `f32` lanes the `f64` one of the widened angle, rounded ([`Real::sin_cos_each`]).

use crate::real::{Real, Scalar};

/// How the lanes evaluate the headings' `sin_cos` (the RBF `exp` is each lane type's own,
/// [`Real::rbf_exp`]).
pub trait LaneMath<T: Scalar>: Copy {
    /// `(sin x, cos x)` lane by lane.
    fn sin_cos(self, x: T::Lanes) -> (T::Lanes, T::Lanes);
}

/// The lane type's `sin_cos` ([`Real::sin_cos_each`]): for `f64` lanes the crate's
/// [`crate::trig`], vectorised, every lane bit-identical to the single run; for `f32` lanes the
/// `f64` one of the widened angle, rounded (within [`crate::trig::SIN_COS_F32_ULP`] of libm's
/// `sinf`/`cosf`, which an `f32` single run uses).
#[derive(Clone, Copy, Debug, Default)]
pub struct Exact;

impl<T: Scalar> LaneMath<T> for Exact {
    #[inline(always)]
    fn sin_cos(self, x: T::Lanes) -> (T::Lanes, T::Lanes) {
        x.sin_cos_each()
    }
}

/// The vector `sin_cos` of `f64` lanes, which was theirs alone ([`fast_sin_cos`], within
/// [`FAST_SIN_COS_ULP`] units in the last place of libm's, measured by the tests): the single
/// runs now share it ([`crate::trig`]), so for `f64` `Fast` computes what [`Exact`] does, bit
/// for bit (kept so that code and batches that ask for it keep working). For `f32` lanes the
/// same as [`Exact`] too (their `exp` is [`crate::exp::exp_f32`], within [`FAST_EXPF_ULP`] of
/// libm's `expf`: [`Real::rbf_exp`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Fast;

/// [`crate::trig::SIN_COS_ULP`] under its name before the single runs shared the `sin_cos`:
/// the largest difference of [`fast_sin_cos`] from libm's, in ulp, as the tests measure it.
pub const FAST_SIN_COS_ULP: f64 = crate::trig::SIN_COS_ULP;
/// [`crate::exp::EXPF_ULP`]: the largest difference of the `f32` lanes' exp ([`crate::F32x8`]'s
/// [`Real::rbf_exp`]) from libm's `expf`, in `f32` ulp, as the tests measure it.
pub const FAST_EXPF_ULP: f64 = crate::exp::EXPF_ULP;

impl<T: Scalar> LaneMath<T> for Fast {
    #[inline(always)]
    fn sin_cos(self, x: T::Lanes) -> (T::Lanes, T::Lanes) {
        x.sin_cos_each()
    }
}

/// [`crate::trig::RANGE`] under its name before the single runs shared the branch-free
/// `sin_cos`: up to this `|x|` the lanes (and single runs) use [`fast_sin_cos`].
pub const SIN_COS_FAST_MAX: f64 = crate::trig::RANGE;

/// [`crate::trig::sin_cos_in_range`] under its name before the single runs shared it: within
/// [`FAST_SIN_COS_ULP`] of libm's for `|x| ≤` [`SIN_COS_FAST_MAX`].
#[inline(always)]
pub fn fast_sin_cos(x: f64) -> (f64, f64) {
    crate::trig::sin_cos_in_range(x)
}
