//! The scalar type: everything in the crate is generic over `f32` (firmware) and `f64` (analysis).

use nalgebra::RealField;

/// A real scalar the plant, the controllers and the integrator can run on: `f32` or `f64`.
///
/// Transcendental functions come from `std` or, in a `no_std` build, from `libm` (the crate's
/// `libm` feature), except the RBF activations' exponential ([`Real::rbf_exp`]).
pub trait Real: RealField + Copy + sealed::Sealed {
    /// `e^x` as the RBF activations compute it, in single runs and in lanes alike: for `f64`
    /// the crate's table-driven [`crate::exp::exp`] (branch-free, so the lanes vectorise it
    /// with the same result bit for bit), for `f32` libm's `expf`.
    fn rbf_exp(self) -> Self;

    /// [`Real::rbf_exp`] of every element, bit for bit (for `f64` vectorised when every
    /// argument is in [`crate::exp::exp_normal`]'s range).
    #[inline(always)]
    fn rbf_exp_each<const L: usize>(x: &mut [Self; L]) {
        for v in x.iter_mut() {
            *v = v.rbf_exp();
        }
    }
}

impl Real for f64 {
    #[inline(always)]
    fn rbf_exp(self) -> Self {
        crate::exp::exp(self)
    }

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
    #[inline(always)]
    fn rbf_exp(self) -> Self {
        nalgebra::ComplexField::exp(self)
    }
}

mod sealed {
    /// `f32` and `f64` only: [`super::Real`] is not for other types to implement.
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// Converts an `f64` literal into `T` (exact for `f64`, rounded to nearest for `f32`).
#[inline(always)]
pub fn lit<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Converts a `T` into `f64` for reporting (exact for both `f32` and `f64`).
#[inline]
pub fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}
