//! Fixed-step integration.

use nalgebra::SVector;

use crate::real::{lit, Real, Scalar};

/// One classical fourth-order Runge–Kutta step of `ẋ = f(t, x)` from `(t, x)` over `h`.
///
/// Everything is on the stack: `N` is the state size.
#[inline]
pub fn rk4_step<T: Real, const N: usize, F>(
    mut f: F,
    t: T::Scalar,
    x: &SVector<T, N>,
    h: T::Scalar,
) -> SVector<T, N>
where
    F: FnMut(T::Scalar, &SVector<T, N>) -> SVector<T, N>,
{
    let half: T::Scalar = lit(0.5);
    let sixth: T::Scalar = lit(1.0 / 6.0);
    let two: T = lit(2.0);
    let hh = h * half;
    let (h_t, hh_t) = (T::splat(h), T::splat(hh));
    let k1 = f(t, x);
    let k2 = f(t + hh, &(x + k1 * hh_t));
    let k3 = f(t + hh, &(x + k2 * hh_t));
    let k4 = f(t + h, &(x + k3 * h_t));
    x + (k1 + (k2 + k3) * two + k4) * T::splat(h * sixth)
}

/// `steps` RK4 steps of size `h` from `(t0, x0)`; returns the final state.
pub fn rk4<T: Scalar, const N: usize, F>(
    mut f: F,
    t0: T,
    x0: SVector<T, N>,
    h: T,
    steps: u64,
) -> SVector<T, N>
where
    F: FnMut(T, &SVector<T, N>) -> SVector<T, N>,
{
    let mut x = x0;
    for k in 0..steps {
        let t = t0 + h * lit::<T>(k as f64);
        x = rk4_step(&mut f, t, &x, h);
    }
    x
}
