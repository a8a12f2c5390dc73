//! Fixed-step integration.

use nalgebra::SVector;

use crate::real::{lit, Real, Scalar};

/// One classical fourth-order Runge–Kutta step of `ẋ = f(t, x)` from `(t, x)` over `h`.
///
/// Everything is on the stack: `N` is the state size. Time is `S` (s), shared by the runs of
/// `T` (usually `T::Scalar`; the scenario layer's `f32` lanes keep it in `f64`).
#[inline]
pub fn rk4_step<S: Scalar, T: Real, const N: usize, F>(
    mut f: F,
    t: S,
    x: &SVector<T, N>,
    h: S,
) -> SVector<T, N>
where
    F: FnMut(S, &SVector<T, N>) -> SVector<T, N>,
{
    let half: S = lit(0.5);
    let sixth: S = lit(1.0 / 6.0);
    let two: T = lit(2.0);
    let hh = h * half;
    let to = |v: S| lit::<T>(crate::real::to_f64(v));
    let (h_t, hh_t) = (to(h), to(hh));
    let k1 = f(t, x);
    let k2 = f(t + hh, &(x + k1 * hh_t));
    let k3 = f(t + hh, &(x + k2 * hh_t));
    let k4 = f(t + h, &(x + k3 * h_t));
    x + (k1 + (k2 + k3) * two + k4) * to(h * sixth)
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
