//! Fixed-step integration.

use nalgebra::SVector;

use crate::real::{lit, Scalar};

/// One classical fourth-order Runge–Kutta step of `ẋ = f(t, x)` from `(t, x)` over `h`.
///
/// Everything is on the stack: `N` is the state size.
#[inline]
pub fn rk4_step<T: Scalar, const N: usize, F>(
    mut f: F,
    t: T,
    x: &SVector<T, N>,
    h: T,
) -> SVector<T, N>
where
    F: FnMut(T, &SVector<T, N>) -> SVector<T, N>,
{
    let half: T = lit(0.5);
    let sixth: T = lit(1.0 / 6.0);
    let two: T = lit(2.0);
    let hh = h * half;
    let k1 = f(t, x);
    let k2 = f(t + hh, &(x + k1 * hh));
    let k3 = f(t + hh, &(x + k2 * hh));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + (k2 + k3) * two + k4) * (h * sixth)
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
