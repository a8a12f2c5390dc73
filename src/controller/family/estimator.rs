//! Estimators and compensators: the model `Â` and the disturbance estimate `d̂` of
//! `u = B⁻¹(β̈_d − q − Â β̇ − d̂ − r)`, or an adapted switching gain.

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{lit, Real, Scalar};

use super::{check3, idx3};

/// What the law knows of the plant beyond `B`. In a scenario: `"none"`, `"nominal"`,
/// `{ eso = { bandwidth = [..] } }` or `{ adaptive_gain = { .. } }`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum Estimator<T: Scalar> {
    /// `Â = 0`, `d̂ = 0`: the reaching term covers `A β̇` and the disturbance.
    None,
    /// `Â = A(φ̇)` of the controller's model (today's [`crate::ModelCompensation::Nominal`]).
    Nominal,
    /// A linear extended state observer (Gao 2003, "Scaling and bandwidth-parameterization
    /// based controller tuning", ACC; Han 2009, IEEE TIE 56), one per axis on the velocity
    /// channel `y = β̇ᵢ`, over the nominal model: `β̈ = Â β̇ + B u + f`, with the lumped
    /// disturbance `f = (A − Â) β̇ + d` (m/s², m/s², rad/s²) as the extended state.
    /// Per sample of period `T`, with `ê = y − z₁`:
    ///
    /// * `z₁ ← z₁ + T (Â β̇ + B u + z₂ + l₁ ê)`
    /// * `z₂ ← z₂ + T l₂ ê`
    ///
    /// with `u` this sample's output (after the input limit; held over the coming period, of
    /// which this is the forward-Euler step) and the observer's poles both at `−ω₀`:
    /// `l₁ = 2ω₀`, `l₂ = ω₀²`. The control cancels `d̂ = z₂` after the step (which does not
    /// depend on `u`). `z₁` starts at the first sample's measured velocity, `z₂` at 0. Forward
    /// Euler puts both poles of the estimation error at `1 − ω₀T`: it converges without
    /// alternating in sign for `ω₀T` < 1 (at the paper's 1e-4 s: `ω₀` up to 10⁴ rad/s), and a
    /// larger bandwidth is refused ([`super::SlidingModeSettings::check_period`]).
    Eso {
        /// `ω₀` per axis, rad/s, > 0.
        bandwidth: Vector3<T>,
    },
    /// An adaptive switching gain over the nominal model (Plestan, Shtessel, Brégeault &
    /// Poznyak 2010, "New methodologies for adaptive sliding mode control", IJC 83, eq (8)):
    /// per axis, `η̇ = γ |s|` while `|s| > ε`, `η̇ = −δ |s|` inside (δ = γ is Plestan's
    /// `sign(|s| − ε)` law; δ = 0 holds the gain, Huang, Kuo & Chang 2008's law with a dead
    /// zone), clamped to `[η_min, η_max]`, from `η_min`. Forward Euler once a sample. The
    /// adapted `η` replaces the reaching law's (constant or exponential laws only).
    AdaptiveGain {
        /// `γ` per axis, 1/s² (η in m/s², s in m/s), > 0.
        gamma: Vector3<T>,
        /// `δ` per axis, 1/s², ≥ 0.
        decay: Vector3<T>,
        /// `ε`, the band in the units of `s`, > 0.
        band: T,
        /// `η_min` per axis (the start), units of `ṡ`, > 0.
        eta_min: Vector3<T>,
        /// `η_max` per axis, ≥ `η_min`.
        eta_max: Vector3<T>,
    },
}

impl<T: Scalar> Estimator<T> {
    /// Checks every gain, naming the field (`estimator.<kind>.<field>`).
    pub fn validate(&self) -> Result<(), Error> {
        match *self {
            Estimator::None | Estimator::Nominal => Ok(()),
            Estimator::Eso { bandwidth } => {
                let names = idx3!("estimator.eso.bandwidth");
                check3(names, &bandwidth)?;
                // `l₂ = ω₀²` must be finite.
                for (field, w) in names.into_iter().zip(bandwidth.iter()) {
                    if !(*w * *w).is_finite() {
                        return Err(Error::InvalidParameter {
                            field,
                            value: crate::to_f64(*w),
                            expected: Expected::NoOverflow,
                        });
                    }
                }
                Ok(())
            }
            Estimator::AdaptiveGain {
                gamma,
                decay,
                band,
                eta_min,
                eta_max,
            } => {
                check3(idx3!("estimator.adaptive_gain.gamma"), &gamma)?;
                for (field, d) in [
                    "estimator.adaptive_gain.decay[0]",
                    "estimator.adaptive_gain.decay[1]",
                    "estimator.adaptive_gain.decay[2]",
                ]
                .into_iter()
                .zip(decay.iter())
                {
                    check(field, *d, Expected::NonNegative)?;
                }
                check("estimator.adaptive_gain.band", band, Expected::Positive)?;
                check3(idx3!("estimator.adaptive_gain.eta_min"), &eta_min)?;
                let names = idx3!("estimator.adaptive_gain.eta_max");
                check3(names, &eta_max)?;
                // The axis whose bounds are inverted, with its own η_max.
                let inverted = names.into_iter().zip(eta_max.iter().zip(eta_min.iter()));
                for (field, (hi, lo)) in inverted {
                    if hi < lo {
                        return Err(Error::InvalidParameter {
                            field,
                            value: crate::to_f64(*hi),
                            expected: Expected::Within("a gain >= eta_min on the same axis"),
                        });
                    }
                }
                Ok(())
            }
        }
    }

    /// The same estimator in another precision (rounded to nearest).
    pub fn cast<U: Scalar>(&self) -> Estimator<U> {
        let c = |v: T| lit::<U>(crate::to_f64(v));
        let v = |x: Vector3<T>| x.map(c);
        match *self {
            Estimator::None => Estimator::None,
            Estimator::Nominal => Estimator::Nominal,
            Estimator::Eso { bandwidth } => Estimator::Eso {
                bandwidth: v(bandwidth),
            },
            Estimator::AdaptiveGain {
                gamma,
                decay,
                band,
                eta_min,
                eta_max,
            } => Estimator::AdaptiveGain {
                gamma: v(gamma),
                decay: v(decay),
                band: c(band),
                eta_min: v(eta_min),
                eta_max: v(eta_max),
            },
        }
    }

    /// The per-axis gains with their fields' names (what [`super::SlidingMode::new`] checks
    /// for overflow).
    pub fn gains(&self) -> [Option<super::NamedGain<T>>; super::MAX_GAINS] {
        match *self {
            Estimator::None | Estimator::Nominal => [None; super::MAX_GAINS],
            Estimator::Eso { bandwidth } => [
                Some((
                    idx3!("estimator.eso.bandwidth"),
                    bandwidth.component_mul(&bandwidth),
                )),
                None,
                None,
                None,
            ],
            Estimator::AdaptiveGain {
                gamma,
                decay,
                eta_min,
                eta_max,
                ..
            } => [
                Some((idx3!("estimator.adaptive_gain.gamma"), gamma)),
                Some((idx3!("estimator.adaptive_gain.decay"), decay)),
                Some((idx3!("estimator.adaptive_gain.eta_min"), eta_min)),
                Some((idx3!("estimator.adaptive_gain.eta_max"), eta_max)),
            ],
        }
    }

    /// Whether the law uses the nominal `Â` (every estimator but `None`).
    pub fn uses_model(&self) -> bool {
        !matches!(self, Estimator::None)
    }

    /// How many values of state the estimator keeps (the ESO's `z₁, z₂`: 6; the gain: 3).
    pub fn state_len(&self) -> usize {
        match self {
            Estimator::None | Estimator::Nominal => 0,
            Estimator::Eso { .. } => 6,
            Estimator::AdaptiveGain { .. } => 3,
        }
    }

    /// The ESO step: `(z₁, z₂)` after a sample with measured velocity `y`, the model's
    /// prediction `predicted = Â β̇ + B u` and the period `period` (s).
    #[inline(always)]
    pub fn observe<R: Real<Scalar = T>>(
        bandwidth: &Vector3<T>,
        z: (&Vector3<R>, &Vector3<R>),
        y: &Vector3<R>,
        predicted: &Vector3<R>,
        period: T,
    ) -> (Vector3<R>, Vector3<R>) {
        let p = R::splat(period);
        let two: R = lit(2.0);
        let (z1, z2) = z;
        // One axis: `(z₁, z₂)` after the step.
        let step = |w: T, z1: R, z2: R, y: R, predicted: R| {
            let (w, innovation) = (R::splat(w), y - z1);
            (
                z1 + p * (predicted + z2 + two * w * innovation),
                z2 + p * (w * w * innovation),
            )
        };
        let b = bandwidth;
        let (x, yy, r) = (
            step(b.x, z1.x, z2.x, y.x, predicted.x),
            step(b.y, z1.y, z2.y, y.y, predicted.y),
            step(b.z, z1.z, z2.z, y.z, predicted.z),
        );
        (Vector3::new(x.0, yy.0, r.0), Vector3::new(x.1, yy.1, r.1))
    }

    /// The adaptive gain after a sample with sliding variable `s` and period `period` (s);
    /// `eta` itself for the other estimators.
    #[inline(always)]
    pub fn adapt<R: Real<Scalar = T>>(
        &self,
        eta: &Vector3<R>,
        s: &Vector3<R>,
        period: T,
    ) -> Vector3<R> {
        match *self {
            Estimator::AdaptiveGain {
                gamma,
                decay,
                band,
                eta_min,
                eta_max,
            } => {
                let p = R::splat(period);
                // One axis: the gain after the step.
                let step = |eta: R, s: R, gamma: T, decay: T, lo: T, hi: T| {
                    let a = s.simd_abs();
                    let outside = a.simd_gt(R::splat(band));
                    let rate = R::splat(gamma).select(outside, -R::splat(decay));
                    (eta + p * rate * a).clamp_to(R::splat(lo), R::splat(hi))
                };
                let (g, d, lo, hi) = (gamma, decay, eta_min, eta_max);
                Vector3::new(
                    step(eta.x, s.x, g.x, d.x, lo.x, hi.x),
                    step(eta.y, s.y, g.y, d.y, lo.y, hi.y),
                    step(eta.z, s.z, g.z, d.z, lo.z, hi.z),
                )
            }
            _ => *eta,
        }
    }
}
