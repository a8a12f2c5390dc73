//! Reaching laws: the term `r` of `u = B⁻¹(β̈_d − q − Â β̇ − d̂ − r)`, so that `ṡ = −r` on the
//! model (per axis; `s` in the units of the surface).

use nalgebra::Vector3;

use crate::controller::Switching;
use crate::error::{check, Error, Expected};
use crate::real::{lit, Real, Scalar};

use super::surface::{signed_power, signed_sqrt};
use super::{check3, idx3};

/// A reaching law. In a scenario: a table named by its kind, e.g.
/// `reaching = { super_twisting = { k1 = [..], k2 = [..], integrator_bound = [..] } }`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        rename_all = "snake_case",
        deny_unknown_fields,
        bound(
            serialize = "T: Scalar + serde::Serialize",
            deserialize = "T: Scalar + serde::Deserialize<'de>"
        )
    )
)]
pub enum Reaching<T: Scalar> {
    /// Constant rate (Utkin; Gao & Hung 1993, IEEE TIE 40): `ṡ = −η sw(s)`, `r = η sw(s)`
    /// (today's [`crate::SlidingSurface`] law).
    Constant {
        /// `η` per axis, in the units of `ṡ` (m/s² for the linear surface), > 0.
        eta: Vector3<T>,
        /// `sw`: sign (the paper), saturation or tanh.
        switching: Switching<T>,
    },
    /// Exponential (Gao & Hung 1993): `ṡ = −η sw(s) − k s`: fast far from the surface, `η`
    /// near it.
    Exponential {
        /// `η` per axis, units of `ṡ`, > 0.
        eta: Vector3<T>,
        /// `k` per axis, 1/s, > 0.
        k: Vector3<T>,
        /// `sw`.
        switching: Switching<T>,
    },
    /// Power rate (Gao & Hung 1993): `ṡ = −k |s|^α sign(s)`, `α ∈ (0, 1)`: continuous, the
    /// rate falls as `s → 0` (reached in finite time, no chattering of a sign).
    PowerRate {
        /// `k` per axis, in (units of `s`)^{1−α}/s, > 0.
        k: Vector3<T>,
        /// `α`, in (0, 1).
        alpha: T,
    },
    /// Super-twisting (Levant 1993, 2003): `u_st = −k₁ |s|^{1/2} sign(s) + v`,
    /// `v̇ = −k₂ sign(s)`, `r = −u_st`: a continuous command that drives `s` and `ṡ` to 0 in
    /// finite time for a disturbance whose rate is below `k₂` (with `k₁` large enough:
    /// Moreno & Osorio 2012 give `k₁ > 2√k₂`-type conditions). The integrator `v` steps by
    /// forward Euler once a sample, `v ← clamp(v − T k₂ sign(s), ±integrator_bound)` (sign(0)
    /// = 0), after the output (which uses the `v` of the samples before); the clamp is its
    /// anti-windup: `v` estimates the disturbance, which is bounded, so a transient cannot
    /// wind it beyond that.
    SuperTwisting {
        /// `k₁` per axis, (units of `s`)^{1/2}/s, > 0.
        k1: Vector3<T>,
        /// `k₂` per axis, units of `s`/s², > 0.
        k2: Vector3<T>,
        /// The clamp on `v` per axis, units of `ṡ`, > 0.
        integrator_bound: Vector3<T>,
    },
}

impl<T: Scalar> Reaching<T> {
    /// Checks every gain, naming the field (`reaching.<kind>.<field>`).
    pub fn validate(&self) -> Result<(), Error> {
        match *self {
            Reaching::Constant { eta, switching } => {
                check3(idx3!("reaching.constant.eta"), &eta)?;
                switching.validate()
            }
            Reaching::Exponential { eta, k, switching } => {
                check3(idx3!("reaching.exponential.eta"), &eta)?;
                check3(idx3!("reaching.exponential.k"), &k)?;
                switching.validate()
            }
            Reaching::PowerRate { k, alpha } => {
                check3(idx3!("reaching.power_rate.k"), &k)?;
                let a = check("reaching.power_rate.alpha", alpha, Expected::Positive)?;
                if a < T::one() {
                    Ok(())
                } else {
                    Err(Error::InvalidParameter {
                        field: "reaching.power_rate.alpha",
                        value: crate::to_f64(a),
                        expected: Expected::Within("a number in (0, 1)"),
                    })
                }
            }
            Reaching::SuperTwisting {
                k1,
                k2,
                integrator_bound,
            } => {
                check3(idx3!("reaching.super_twisting.k1"), &k1)?;
                check3(idx3!("reaching.super_twisting.k2"), &k2)?;
                check3(
                    idx3!("reaching.super_twisting.integrator_bound"),
                    &integrator_bound,
                )
            }
        }
    }

    /// The same law in another precision (rounded to nearest).
    pub fn cast<U: Scalar>(&self) -> Reaching<U> {
        let c = |v: T| lit::<U>(crate::to_f64(v));
        let v = |x: Vector3<T>| x.map(c);
        match *self {
            Reaching::Constant { eta, switching } => Reaching::Constant {
                eta: v(eta),
                switching: switching.map(c),
            },
            Reaching::Exponential { eta, k, switching } => Reaching::Exponential {
                eta: v(eta),
                k: v(k),
                switching: switching.map(c),
            },
            Reaching::PowerRate { k, alpha } => Reaching::PowerRate {
                k: v(k),
                alpha: c(alpha),
            },
            Reaching::SuperTwisting {
                k1,
                k2,
                integrator_bound,
            } => Reaching::SuperTwisting {
                k1: v(k1),
                k2: v(k2),
                integrator_bound: v(integrator_bound),
            },
        }
    }

    /// The per-axis gains with their fields' names (what [`super::SlidingMode::new`] checks
    /// for overflow).
    pub fn gains(&self) -> [Option<super::NamedGain<T>>; super::MAX_GAINS] {
        match *self {
            Reaching::Constant { eta, .. } => [
                Some((idx3!("reaching.constant.eta"), eta)),
                None,
                None,
                None,
            ],
            Reaching::Exponential { eta, k, .. } => [
                Some((idx3!("reaching.exponential.eta"), eta)),
                Some((idx3!("reaching.exponential.k"), k)),
                None,
                None,
            ],
            Reaching::PowerRate { k, .. } => {
                [Some((idx3!("reaching.power_rate.k"), k)), None, None, None]
            }
            Reaching::SuperTwisting {
                k1,
                k2,
                integrator_bound,
            } => [
                Some((idx3!("reaching.super_twisting.k1"), k1)),
                Some((idx3!("reaching.super_twisting.k2"), k2)),
                Some((
                    idx3!("reaching.super_twisting.integrator_bound"),
                    integrator_bound,
                )),
                None,
            ],
        }
    }

    /// Whether the law keeps an integrator (super-twisting's `v`: 3 values of state).
    pub fn has_integrator(&self) -> bool {
        matches!(self, Reaching::SuperTwisting { .. })
    }

    /// The switching gain `η` of a constant or exponential law (what an adaptive gain replaces).
    pub fn eta(&self) -> Option<Vector3<T>> {
        match *self {
            Reaching::Constant { eta, .. } | Reaching::Exponential { eta, .. } => Some(eta),
            _ => None,
        }
    }

    /// The reaching term `r` for the sliding variable `s`, the super-twisting integrator `v`
    /// (zeros otherwise) and the switching gain `eta` (the law's own, or an adapted one).
    #[inline(always)]
    pub fn term<R: Real<Scalar = T>>(
        &self,
        s: &Vector3<R>,
        v: &Vector3<R>,
        eta: &Vector3<R>,
    ) -> Vector3<R> {
        let sp = |x: &Vector3<T>| x.map(R::splat);
        match *self {
            Reaching::Constant { switching, .. } => {
                let sw = switching.map(R::splat);
                eta.component_mul(&s.map(|s| sw.apply(s)))
            }
            Reaching::Exponential { k, switching, .. } => {
                let sw = switching.map(R::splat);
                eta.component_mul(&s.map(|s| sw.apply(s))) + sp(&k).component_mul(s)
            }
            Reaching::PowerRate { k, alpha } => {
                sp(&k).component_mul(&s.map(|s| signed_power(s, alpha)))
            }
            Reaching::SuperTwisting { k1, .. } => sp(&k1).component_mul(&s.map(signed_sqrt)) - v,
        }
    }

    /// Super-twisting's integrator after a sample of period `period` (s); `v` itself for the
    /// other laws.
    #[inline(always)]
    pub fn integrate<R: Real<Scalar = T>>(
        &self,
        v: &Vector3<R>,
        s: &Vector3<R>,
        period: T,
    ) -> Vector3<R> {
        match *self {
            Reaching::SuperTwisting {
                k2,
                integrator_bound,
                ..
            } => {
                let p = R::splat(period);
                let step = |v: R, s: R, k2: T, bound: T| {
                    let b = R::splat(bound);
                    (v - p * R::splat(k2) * sign(s)).clamp_to(-b, b)
                };
                let b = integrator_bound;
                Vector3::new(
                    step(v.x, s.x, k2.x, b.x),
                    step(v.y, s.y, k2.y, b.y),
                    step(v.z, s.z, k2.z, b.z),
                )
            }
            _ => *v,
        }
    }
}

/// `sign(x)` with `sign(±0) = 0`, by selects.
#[inline(always)]
pub fn sign<R: Real>(x: R) -> R {
    let (zero, one) = (R::zero(), R::one());
    one.select(x.simd_gt(zero), zero) - one.select(x.simd_lt(zero), zero)
}
