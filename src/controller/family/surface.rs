//! Sliding surfaces of the family, per axis on the error `e = β − β_d` (m, m, rad) and its rate
//! `ė` (m/s, m/s, rad/s).
//!
//! Each surface gives the sliding variable `s` and the *equivalent term* `q` of the control law
//! `u = B⁻¹(β̈_d − q − Â β̇ − d̂ − r)` (r the reaching term): `q` is what `ë` must cancel so that
//! the surface's dynamics are the reaching law's. For the surfaces of the form `s = ė + σ(e)`,
//! `ṡ = ë + σ'(e) ė` and `q = σ'(e) ė`, so that `ṡ = −r` on the model.

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{lit, Real, Scalar};

use super::{check3, idx3, map3};

/// `|x|^r sign(x)`, run by run, for `r` > 0: 0 at `x = ±0` (and `+0` then, never NaN), finite for
/// subnormal `x` (`|x|^r` of a positive subnormal is a positive number ≤ 1 for `r` > 0), NaN only
/// for a NaN `x`. The sign is a select, not a product with `sign(x)`: no `0 · ∞` can arise.
#[inline(always)]
pub fn signed_power<T: Real>(x: T, r: T::Scalar) -> T {
    let m = x.simd_abs().simd_powf(T::splat(r));
    (-m).select(x.simd_lt(T::zero()), m)
}

/// `|x|^½ sign(x)` by the square root, correctly rounded everywhere: `powf(·, 0.5)` with a
/// constant exponent is turned into a square root by LLVM in some inlining contexts and left to
/// libm's `pow` in others, so a lane differed from its run alone in the last bit.
#[inline(always)]
pub fn signed_sqrt<T: Real>(x: T) -> T {
    let m = x.simd_abs().simd_sqrt();
    (-m).select(x.simd_lt(T::zero()), m)
}

/// A sliding surface. In a scenario: a table named by its kind, e.g.
/// `surface = { integral = { lambda = [25, 25, 58], k_i = [100, 100, 400], integral_bound = [0.01, 0.01, 0.01] } }`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum Surface<T: Scalar> {
    /// Linear (Utkin 1977; the paper's eq 21): `s = ė + λ e`, `q = λ ė`.
    Linear {
        /// `λ` per axis, 1/s, > 0.
        lambda: Vector3<T>,
    },
    /// Integral sliding surface (ISMC; Utkin & Shi 1996): `s = ė + λ e + k_i ∫e dt`,
    /// `q = λ ė + k_i e`. The integral `∫e` (m·s, m·s, rad·s) is a forward-Euler sum of the
    /// accepted samples' errors times their period, clamped to `±integral_bound` (anti-windup:
    /// a long transient cannot wind it beyond what a constant disturbance needs). A constant
    /// disturbance `d` inside a boundary layer of width `φ` leaves `s = φ d/η`, which the linear
    /// surface turns into an error `e = s/λ`; here it is absorbed by `k_i ∫e`, and `e → 0`.
    Integral {
        /// `λ` per axis, 1/s, > 0.
        lambda: Vector3<T>,
        /// `k_i` per axis, 1/s², > 0.
        k_i: Vector3<T>,
        /// The clamp on `∫e` per axis, m·s, m·s, rad·s, > 0.
        integral_bound: Vector3<T>,
    },
    /// Terminal (Venkataraman & Gulati 1993; Man, Paplinski & Wu 1994):
    /// `s = ė + β |e|^ρ sign(e)`, `ρ = q/p ∈ (0, 1)`. Its equivalent term
    /// `β ρ |e|^{ρ−1} ė` is singular at `e = 0`. As in Yang & Yang (2011, "Nonsingular fast
    /// terminal sliding-mode control for nonlinear dynamical systems", IJRNC 21) the power is
    /// replaced inside `|e| < ε` by its C¹ continuation `l₁ e + l₂ e |e|`,
    /// `l₁ = (2−ρ) ε^{ρ−1}`, `l₂ = (ρ−1) ε^{ρ−2}` (equal value and slope at `|e| = ε`): near
    /// the origin the surface is linear with slope `l₁`, and `q`'s factor is bounded by
    /// `β l₁` everywhere.
    Terminal {
        /// `β` per axis, m^{1−ρ}/s (rad^{1−ρ}/s), > 0.
        beta: Vector3<T>,
        /// `ρ = q/p`, in (0, 1).
        power: T,
        /// `ε`, the half-width of the linear region, m (rad), > 0.
        region: T,
    },
    /// Nonsingular terminal (Feng, Yu & Man 2002, Automatica 38): `s = e + (1/β) |ė|^γ sign(ė)`,
    /// `γ = p/q ∈ (1, 2)`, in m (rad). Then `ṡ = (γ/β) |ė|^{γ−1} (ë + (β/γ) |ė|^{2−γ} sign(ė))`:
    /// `q = (β/γ) |ė|^{2−γ} sign(ė)`, a positive power (no singularity), and the reaching term
    /// acts on `ë` directly (Feng's law), so `ṡ = −(γ/β) |ė|^{γ−1} r`.
    NonsingularTerminal {
        /// `β` per axis, m^{γ−1}/s^γ (rad^{γ−1}/s^γ: `s` is a length), > 0.
        beta: Vector3<T>,
        /// `γ = p/q`, in (1, 2).
        power: T,
    },
    /// Fast terminal (Yu & Man 2002, IEEE TCAS-I 49): `s = ė + α e + β |e|^ρ sign(e)`,
    /// `ρ ∈ (0, 1)`: linear far from the origin, terminal near it. The power is continued
    /// inside `|e| < ε` as for [`Surface::Terminal`]; `q = α ė + β σ'(e) ė`.
    FastTerminal {
        /// `α` per axis, 1/s, > 0.
        alpha: Vector3<T>,
        /// `β` per axis, > 0.
        beta: Vector3<T>,
        /// `ρ = q/p`, in (0, 1).
        power: T,
        /// `ε`, m (rad), > 0.
        region: T,
    },
}

/// The surface's value `s` and its equivalent term `q`, per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceTerms<T> {
    /// The sliding variable `s` (m/s, m/s, rad/s; m, m, rad for the nonsingular terminal surface).
    pub s: Vector3<T>,
    /// The equivalent term `q`, m/s², m/s², rad/s².
    pub q: Vector3<T>,
}

/// `(σ(e), σ'(e))` of the continued power `|e|^ρ sign(e)` (see [`Surface::Terminal`]).
#[inline(always)]
fn continued_power<T: Real>(e: T, power: T::Scalar, region: T::Scalar) -> (T, T) {
    let one = nalgebra::one::<T::Scalar>();
    let two = one + one;
    let l1 = T::splat((two - power) * nalgebra::ComplexField::powf(region, power - one));
    let l2 = T::splat((power - one) * nalgebra::ComplexField::powf(region, power - two));
    let a = e.simd_abs();
    let inside = a.simd_lt(T::splat(region));
    // Outside the region |e| ≥ ε > 0: the power and its derivative are finite there. Inside,
    // |e| is replaced by ε before the power, so that no |e|^{ρ−1} of a small |e| is formed.
    let far = a.simd_max(T::splat(region));
    let p = signed_power(e, power);
    let dp = T::splat(power) * far.simd_powf(T::splat(power - one));
    let poly = l1 * e + l2 * e * a;
    let dpoly = l1 + T::splat(two) * l2 * a;
    (poly.select(inside, p), dpoly.select(inside, dp))
}

impl<T: Scalar> Surface<T> {
    /// Checks the gains and exponents, naming the field (`surface.<kind>.<field>`).
    pub fn validate(&self) -> Result<(), Error> {
        let exponent = |field, v: T, lo: f64, hi: f64, says| {
            if v.is_finite() && v > lit(lo) && v < lit(hi) {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    field,
                    value: crate::to_f64(v),
                    expected: Expected::Within(says),
                })
            }
        };
        match *self {
            Surface::Linear { lambda } => check3(idx3!("surface.linear.lambda"), &lambda),
            Surface::Integral {
                lambda,
                k_i,
                integral_bound,
            } => {
                check3(idx3!("surface.integral.lambda"), &lambda)?;
                check3(idx3!("surface.integral.k_i"), &k_i)?;
                check3(idx3!("surface.integral.integral_bound"), &integral_bound)
            }
            Surface::Terminal {
                beta,
                power,
                region,
            } => {
                check3(idx3!("surface.terminal.beta"), &beta)?;
                exponent(
                    "surface.terminal.power",
                    power,
                    0.0,
                    1.0,
                    "a number in (0, 1)",
                )?;
                check("surface.terminal.region", region, Expected::Positive)?;
                finite_continuation("surface.terminal.region", power, region)
            }
            Surface::NonsingularTerminal { beta, power } => {
                check3(idx3!("surface.nonsingular_terminal.beta"), &beta)?;
                exponent(
                    "surface.nonsingular_terminal.power",
                    power,
                    1.0,
                    2.0,
                    "a number in (1, 2)",
                )
            }
            Surface::FastTerminal {
                alpha,
                beta,
                power,
                region,
            } => {
                check3(idx3!("surface.fast_terminal.alpha"), &alpha)?;
                check3(idx3!("surface.fast_terminal.beta"), &beta)?;
                exponent(
                    "surface.fast_terminal.power",
                    power,
                    0.0,
                    1.0,
                    "a number in (0, 1)",
                )?;
                check("surface.fast_terminal.region", region, Expected::Positive)?;
                finite_continuation("surface.fast_terminal.region", power, region)
            }
        }
    }

    /// The same surface in another precision (rounded to nearest).
    pub fn cast<U: Scalar>(&self) -> Surface<U> {
        let c = |v: T| lit::<U>(crate::to_f64(v));
        let v = |x: Vector3<T>| x.map(c);
        match *self {
            Surface::Linear { lambda } => Surface::Linear { lambda: v(lambda) },
            Surface::Integral {
                lambda,
                k_i,
                integral_bound,
            } => Surface::Integral {
                lambda: v(lambda),
                k_i: v(k_i),
                integral_bound: v(integral_bound),
            },
            Surface::Terminal {
                beta,
                power,
                region,
            } => Surface::Terminal {
                beta: v(beta),
                power: c(power),
                region: c(region),
            },
            Surface::NonsingularTerminal { beta, power } => Surface::NonsingularTerminal {
                beta: v(beta),
                power: c(power),
            },
            Surface::FastTerminal {
                alpha,
                beta,
                power,
                region,
            } => Surface::FastTerminal {
                alpha: v(alpha),
                beta: v(beta),
                power: c(power),
                region: c(region),
            },
        }
    }

    /// The per-axis gains with their fields' names (what [`super::SlidingMode::new`] checks
    /// for overflow), up to [`super::MAX_GAINS`].
    pub fn gains(&self) -> [Option<super::NamedGain<T>>; super::MAX_GAINS] {
        match *self {
            Surface::Linear { lambda } => [
                Some((idx3!("surface.linear.lambda"), lambda)),
                None,
                None,
                None,
            ],
            Surface::Integral {
                lambda,
                k_i,
                integral_bound,
            } => [
                Some((idx3!("surface.integral.lambda"), lambda)),
                Some((idx3!("surface.integral.k_i"), k_i)),
                Some((idx3!("surface.integral.integral_bound"), integral_bound)),
                None,
            ],
            Surface::Terminal { beta, .. } => [
                Some((idx3!("surface.terminal.beta"), beta)),
                None,
                None,
                None,
            ],
            Surface::NonsingularTerminal { beta, .. } => [
                Some((idx3!("surface.nonsingular_terminal.beta"), beta)),
                None,
                None,
                None,
            ],
            Surface::FastTerminal { alpha, beta, .. } => [
                Some((idx3!("surface.fast_terminal.alpha"), alpha)),
                Some((idx3!("surface.fast_terminal.beta"), beta)),
                None,
                None,
            ],
        }
    }

    /// Whether the surface keeps an integral (3 values of internal state).
    pub fn has_integral(&self) -> bool {
        matches!(self, Surface::Integral { .. })
    }

    /// `s` and `q` for errors `e`, `ė` and the integral `∫e` (zeros unless integral).
    #[inline(always)]
    pub fn terms<R: Real<Scalar = T>>(
        &self,
        e: &Vector3<R>,
        de: &Vector3<R>,
        integral: &Vector3<R>,
    ) -> SurfaceTerms<R> {
        let sp = |v: &Vector3<T>| v.map(R::splat);
        match *self {
            Surface::Linear { lambda } => {
                let l = sp(&lambda);
                SurfaceTerms {
                    s: de + l.component_mul(e),
                    q: l.component_mul(de),
                }
            }
            Surface::Integral { lambda, k_i, .. } => {
                let (l, k) = (sp(&lambda), sp(&k_i));
                SurfaceTerms {
                    s: de + l.component_mul(e) + k.component_mul(integral),
                    q: l.component_mul(de) + k.component_mul(e),
                }
            }
            Surface::Terminal {
                beta,
                power,
                region,
            } => {
                let b = sp(&beta);
                let (g, dg) = map3(e, |e| continued_power(e, power, region));
                SurfaceTerms {
                    s: de + b.component_mul(&g),
                    q: b.component_mul(&dg).component_mul(de),
                }
            }
            Surface::NonsingularTerminal { beta, power } => {
                let b = sp(&beta);
                let one = nalgebra::one::<T>();
                let s = e + de.map(|d| signed_power(d, power)).component_div(&b);
                let q = (b / R::splat(power))
                    .component_mul(&de.map(|d| signed_power(d, one + one - power)));
                SurfaceTerms { s, q }
            }
            Surface::FastTerminal {
                alpha,
                beta,
                power,
                region,
            } => {
                let (a, b) = (sp(&alpha), sp(&beta));
                let (g, dg) = map3(e, |e| continued_power(e, power, region));
                SurfaceTerms {
                    s: de + a.component_mul(e) + b.component_mul(&g),
                    q: (a + b.component_mul(&dg)).component_mul(de),
                }
            }
        }
    }

    /// The integral after a sample of period `period` (s) with error `e`, clamped.
    #[inline(always)]
    pub fn integrate<R: Real<Scalar = T>>(
        &self,
        integral: &Vector3<R>,
        e: &Vector3<R>,
        period: T,
    ) -> Vector3<R> {
        match *self {
            Surface::Integral { integral_bound, .. } => {
                let p = R::splat(period);
                let step = |i: R, e: R, bound: T| {
                    let b = R::splat(bound);
                    (i + e * p).clamp_to(-b, b)
                };
                let b = integral_bound;
                Vector3::new(
                    step(integral.x, e.x, b.x),
                    step(integral.y, e.y, b.y),
                    step(integral.z, e.z, b.z),
                )
            }
            _ => *integral,
        }
    }
}

/// The continuation's `l₂ = (ρ−1) ε^{ρ−2}` must be finite (a tiny `ε` overflows it).
fn finite_continuation<T: Scalar>(field: &'static str, power: T, region: T) -> Result<(), Error> {
    let one = T::one();
    let l2 = (power - one) * region.powf(power - one - one);
    if l2.is_finite() && region.powf(power - one).is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field,
            value: crate::to_f64(region),
            expected: Expected::NoOverflow,
        })
    }
}
