//! Lanes: [`LANES`] independent simulations stepped together, so that one instruction advances
//! every one of them (SIMD) while each does exactly the arithmetic of a single run.
//!
//! The plant, the controllers and the metrics are written once over [`Real`], one value per
//! run: a lane group runs the very code of a single run with `T` = [`F64x8`](crate::F64x8) or
//! [`F32x8`](crate::F32x8) (simba's `AutoSimd` arrays, whose every operation is the scalar one
//! lane by lane), so a lane is bit-identical to the single run by
//! construction (tested). What only lanes have is here: their width, and moving one run's
//! vectors in and out of them.
//!
//! The scenario layer groups compatible scenarios into lanes (`run_batch`); the kernel is
//! `no_std` and allocation-free.

use nalgebra::{SVector, SimdValue};

use crate::real::{to_f64, Real};

/// Simulations per lane group: 8 `f64` fill an AVX-512 register (two AVX2 ones).
pub const LANES: usize = 8;

/// Run `l`'s vector of a vector of runs side by side (`l` < [`LANES`]): simba's
/// [`SimdValue::extract`] as nalgebra implements it for its vectors, compiled apart.
///
/// Never inlined, as [`lane_into`]: in the vectorised step loop a lane's components of an
/// `f32` state were loaded with a gather instruction on AVX-512 (tests/python/test_no_gathers.py).
/// (Writing run `l` of a vector is the trait's [`SimdValue::replace`].)
#[inline(never)]
pub fn gather<V: Real, const N: usize>(v: &SVector<V, N>, l: usize) -> SVector<V::Scalar, N> {
    v.extract(l)
}

/// Run `l`'s value of each of `values` in `f64`, into `out` (as far as both go), such as a
/// controller's adaptation state in a lane's trace row.
///
/// Never inlined: in the vectorised step loop, run `l`'s values of consecutive lane values were
/// loaded with a gather instruction on AVX-512 (docs/architecture.md, lanes); compiled apart,
/// without the step loop's instruction set, it loads them one by one.
#[inline(never)]
pub fn lane_into<V: Real>(values: &[V], l: usize, out: &mut [f64]) {
    for (o, v) in out.iter_mut().zip(values) {
        *o = to_f64(v.extract(l));
    }
}
