//! The scalar type: everything in the crate is generic over `f32` (firmware) and `f64` (analysis).

use nalgebra::RealField;

/// A real scalar the plant, the controllers and the integrator can run on: `f32` or `f64`.
///
/// Any `nalgebra::RealField + Copy` qualifies; transcendental functions come from `std` or, in a
/// `no_std` build, from `libm` (the crate's `libm` feature).
pub trait Real: RealField + Copy {}

impl<T: RealField + Copy> Real for T {}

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
