//! Lanes: `L` independent simulations stepped together, structure of arrays, so that one
//! instruction advances every lane (SIMD) while each lane does exactly the arithmetic of a
//! single run.
//!
//! Every value that differs between simulations is an array `[T; L]` (lane `l` at index `l`);
//! what they share (timing, reference, controller settings) is a scalar. Each lane's operations
//! are those of the scalar code, in the same order ([`Plant::rk4_step`](crate::Plant::rk4_step),
//! [`AsmcRbf`](crate::AsmcRbf)'s update, …), so with [`Exact`] maths a lane is bit-identical
//! to the single run (tested): its `exp` is the crate's own, which vectorises
//! ([`crate::exp`]); the vector `sin_cos` of [`Fast`] trades that for speed within a documented
//! error.
//!
//! The scenario layer groups compatible scenarios into lanes (`run_batch`); the kernel here is
//! `no_std`, allocation-free and generic over `f32` and `f64`.

// Lane indices run over `0..L` on arrays of length `L`: in bounds by construction (the compiler
// removes the checks), so indexing cannot panic.
#![allow(clippy::indexing_slicing)]
// Lane loops index several arrays by the lane, as the equations do.
#![allow(clippy::needless_range_loop)]

/// `[e(0), e(1), …, e(N − 1)]` for an expression `e` of the index (`N ≥ 1`): `each!(N, i =>
/// e)`. A macro, not a function taking a closure: closures are not always inlined, and the
/// lanes' code must be, to be compiled for the instruction set chosen at run time.
macro_rules! each {
    ($n:expr, $i:ident => $e:expr) => {{
        #[allow(unused_variables)]
        let $i = 0usize;
        #[allow(unused_mut)]
        let mut out = [$e; $n];
        #[allow(unused_variables, clippy::indexing_slicing)]
        for $i in 1..$n {
            out[$i] = $e;
        }
        out
    }};
}
#[allow(unused_imports)] // used by the scenario layer, behind `std`
pub(crate) use each;

mod controller;
mod law;
mod math;
mod metrics;

pub use controller::ControllerLanes;
pub use law::DiagnosticsLanes;
pub use math::{
    fast_sin_cos, Exact, Fast, LaneMath, FAST_EXPF_ULP, FAST_SIN_COS_ULP, SIN_COS_FAST_MAX,
};
pub use metrics::MetricsLanes;

use crate::real::Scalar;

/// Simulations per lane group: 8 `f64` fill an AVX-512 register (two AVX2 ones). Measured on
/// AVX-512 against 4 and 16: 4 leaves the wide registers half empty, 16 spills registers.
pub const LANES: usize = 8;

/// One value per lane.
pub type Lane<T, const L: usize> = [T; L];

/// The lanes of a 6-state `[x, y, φ, ẋ, ẏ, φ̇]`, component-major: `x[c][l]` is component `c`
/// of lane `l`.
pub type StateLanes<T, const L: usize> = [Lane<T, L>; 6];

/// The lanes of a 3-vector, component-major.
pub type Vector3Lanes<T, const L: usize> = [Lane<T, L>; 3];

/// Lane `l` of component-major lanes as a vector.
#[inline(always)]
pub fn gather<T: Scalar, const N: usize, const L: usize>(
    v: &[Lane<T, L>; N],
    l: usize,
) -> nalgebra::SVector<T, N> {
    nalgebra::SVector::<T, N>::from_fn(|c, _| v[c][l])
}

/// Writes the vector `x` into lane `l`.
#[inline(always)]
pub fn scatter<T: Scalar, const N: usize, const L: usize>(
    v: &mut [Lane<T, L>; N],
    l: usize,
    x: &nalgebra::SVector<T, N>,
) {
    for (c, xc) in x.iter().enumerate() {
        v[c][l] = *xc;
    }
}
