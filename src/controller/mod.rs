//! Controllers: the sliding-mode law of the paper, classical SMC, the paper's ASMC-RBF, and the
//! sliding-mode family ([`family`]: other surfaces, reaching laws and estimators composed).
//!
//! SMC and ASMC-RBF use the sliding surface of eq (21), `S = ė + Λ e` with `e = β − β_d`,
//! and the control law (the paper's garbled eq (22), corrected)
//!
//! `u = B(φ)⁻¹ (β̈_d − Λ ė − Â β̇ − η ⊙ sw(S))`,
//!
//! which gives `Ṡ = (A − Â) β̇ + d − η ⊙ sw(S)` on the plant. The controllers differ in the model
//! estimate `Â = [[f1, −f2 φ̇, 0], [f2 φ̇, f1, 0], [0, 0, f3]]`: the nominal coefficients, zero, or
//! three RBF networks trained online.

mod asmc_rbf;
pub mod family;
mod smc;

/// The table of [`AsmcRbfSettings`] as serde reads and writes it (a scenario's too).
#[cfg(feature = "std")]
pub(crate) use asmc_rbf::data as asmc_rbf_data;
pub use asmc_rbf::{
    AsmcRbf, AsmcRbfSettings, INITIAL_WEIGHT_NAMES, INPUT_SCALE_NAMES, NET_INPUTS, NEURONS,
};
pub use family::{Estimator, Reaching, SlidingMode, SlidingModeSettings, Surface};
pub use smc::{ModelCompensation, Smc};

use crate::error::{check, check_each, Error, Expected};
use crate::plant::{Heading, Plant, State};
use crate::real::{zeros, Real, Scalar};
use crate::trajectory::Reference;
use nalgebra::{SimdBool, SimdValue, Vector3};

/// The largest magnitude a measured or reference pose (m, rad), velocity (m/s, rad/s) or
/// acceleration (m/s², rad/s²) may have: beyond any robot's range (a heading of 1e6 rad is 18
/// days of turning at the paper's rate; firmware keeps its reference's in a phase
/// accumulator), and the largest divergence bound a scenario may set (`state_bound`). A
/// controller refuses a sample beyond it as a glitch (a finite but absurd measurement, e.g. a
/// velocity of 1e100, which its law would otherwise compute with).
pub const MAX_MEASUREMENT: f64 = 1e6;

/// What a controller computed at one sample (for each run, when `T` is several side by side):
/// the input and the signals every sliding-mode controller has. Adaptation state (e.g. RBF
/// weights) is the controller's own, read through [`Controller::adaptation`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<T: Real> {
    /// Wheel inputs `u = [u₁, u₂, u₃]` to hold until the next sample.
    pub u: Vector3<T>,
    /// Tracking error `e = β − β_d`, m, m, rad.
    pub error: Vector3<T>,
    /// Its rate `ė`, m/s, m/s, rad/s.
    pub error_rate: Vector3<T>,
    /// Sliding variable: `S = ė + Λ e` (m/s, m/s, rad/s) for SMC and ASMC-RBF; the family's
    /// surface otherwise (see [`Surface`]: the nonsingular terminal one is in m, m, rad).
    pub sliding: Vector3<T>,
    /// The model estimate `[f1, f2, f3]` behind `Â` (≈ a1, a2, a3): nominal, zero, or the RBF
    /// network outputs.
    pub estimate: Vector3<T>,
    /// Whether this sample's measurement was refused and the last safe output held
    /// ([`Status::HeldLast`]), run by run; see [`Diagnostics::status`].
    pub held: T::Mask,
}

/// What a controller did with a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Status {
    /// The sample was used: a new output.
    #[default]
    Ok,
    /// The sample was refused and the last good output is held (zero before any good sample);
    /// the controller's state (e.g. its RBF weights) is as it was before the sample. A sample
    /// is refused when what it is given is not usable (a measured state, reference value or
    /// period that is not finite, a period ≤ 0, or a position, velocity or acceleration beyond
    /// ±[`MAX_MEASUREMENT`]: a sensor dropout, a NaN from a driver, a glitch) or when what it
    /// computes is not finite or not plausible (the output, the errors, the sliding variable
    /// overflow; a new RBF weight beyond ±[`crate::rbf::MAX_WEIGHT`]). Never NaN.
    HeldLast,
}

impl<T: Real> Diagnostics<T> {
    /// Whether `state`, `reference` and the sample `period` (s, shared by the runs) can be
    /// used, run by run: every value within ±[`MAX_MEASUREMENT`] (so finite; a value beyond it
    /// is no robot's: a glitch), the period a finite number > 0.
    #[inline(always)]
    pub fn usable(state: &State<T>, reference: &Reference<T>, period: T::Scalar) -> T::Mask {
        let limit: T = crate::lit(MAX_MEASUREMENT);
        let r = reference;
        let period_ok =
            period > nalgebra::zero::<T::Scalar>() && nalgebra::ComplexField::is_finite(&period);
        within(state.as_slice(), limit)
            & within(r.position.as_slice(), limit)
            & within(r.velocity.as_slice(), limit)
            & within(r.acceleration.as_slice(), limit)
            & T::Mask::splat(period_ok)
    }

    /// Whether every value computed is finite, run by run: the output, the errors, the
    /// sliding variable and the estimate (the held flags are not looked at).
    #[inline(always)]
    pub fn finite(&self) -> T::Mask {
        let probe = zero_if_finite(self.u.as_slice())
            + zero_if_finite(self.error.as_slice())
            + zero_if_finite(self.error_rate.as_slice())
            + zero_if_finite(self.sliding.as_slice())
            + zero_if_finite(self.estimate.as_slice());
        probe.simd_eq(T::zero())
    }

    /// These diagnostics held for a refused sample: the same output, held.
    #[inline(always)]
    pub fn held(&self) -> Self {
        Self {
            held: T::Mask::splat(true),
            ..*self
        }
    }

    /// Run by run, `self` where `pick` is set, `other` elsewhere: each value's
    /// [`SimdValue::select`]. (Not nalgebra's `select` of its vectors: without an inline hint it
    /// stayed out of line in the lanes' step loop, 132 instructions more a step of 8 lanes.)
    #[inline(always)]
    pub fn select(self, pick: T::Mask, other: Self) -> Self {
        let v = |a: Vector3<T>, b: Vector3<T>| a.zip_map(&b, |a, b| a.select(pick, b));
        Self {
            u: v(self.u, other.u),
            error: v(self.error, other.error),
            error_rate: v(self.error_rate, other.error_rate),
            sliding: v(self.sliding, other.sliding),
            estimate: v(self.estimate, other.estimate),
            held: self.held.select(pick, other.held),
        }
    }

    /// Run `l`'s diagnostics (of several side by side; `l` < [`SimdValue::LANES`]): field by
    /// field, simba's [`SimdValue::extract`]. (`Diagnostics` does not implement
    /// [`SimdValue`] itself: the trait's `extract_unchecked` and `replace_unchecked` are
    /// `unsafe fn`, which the crate's `forbid(unsafe_code)` refuses.)
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Diagnostics<T::Scalar> {
        Diagnostics {
            u: self.u.extract(l),
            error: self.error.extract(l),
            error_rate: self.error_rate.extract(l),
            sliding: self.sliding.extract(l),
            estimate: self.estimate.extract(l),
            held: self.held.extract(l),
        }
    }

    /// The sample's result where `ok` (which becomes the output to hold next), the last
    /// output held elsewhere (`last` as it was there): what a controller returns.
    #[inline(always)]
    pub fn accept(self, ok: T::Mask, last: &mut Self) -> Self {
        if ok.all() {
            *last = self;
            return self;
        }
        let held = last.held();
        if ok.none() {
            return held;
        }
        *last = self.select(ok, *last);
        self.select(ok, held)
    }
}

impl<T: Scalar> Diagnostics<T> {
    /// Whether every value computed is finite ([`Diagnostics::finite`] of one run).
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.finite()
    }

    /// The same diagnostics in `f64` (exact): a lane's trace row.
    #[inline]
    pub fn to_f64(&self) -> Diagnostics<f64> {
        let w = |v: &Vector3<T>| v.map(crate::to_f64);
        Diagnostics {
            u: w(&self.u),
            error: w(&self.error),
            error_rate: w(&self.error_rate),
            sliding: w(&self.sliding),
            estimate: w(&self.estimate),
            held: self.held,
        }
    }

    /// What the controller did with the sample.
    #[inline]
    pub fn status(&self) -> Status {
        if self.held {
            Status::HeldLast
        } else {
            Status::Ok
        }
    }
}

/// Whether every value is within ±`limit` (so finite), run by run, without a branch: the
/// values beyond it (or NaN) counted in a floating-point sum, 0 when there is none.
///
/// For lanes, not a fold of `&` over the masks: that is a reduction the compiler may reorder,
/// and over the weights it vectorised it across the values, loading each run's values with
/// gather instructions on AVX-512 (docs/architecture.md, lanes). A floating-point sum it may not
/// reorder, so it vectorises over the runs (split into partial sums, it was vectorised across the
/// values again). A single run keeps the fold (the sum's chain of additions cost it 3 % of a
/// step's instructions); both give the same answer.
#[inline(always)]
pub(crate) fn within<T: Real>(values: &[T], limit: T) -> T::Mask {
    // Loops, not folds: over lanes `Iter::fold` was kept out of line in the step loop.
    if T::LANES == 1 {
        let mut all = T::Mask::splat(true);
        for v in values {
            all = all & v.simd_abs().simd_le(limit);
        }
        return all;
    }
    let (zero, one) = (T::zero(), T::one());
    let mut beyond = zero;
    for v in values {
        beyond += zero.select(v.simd_abs().simd_le(limit), one);
    }
    beyond.simd_eq(zero)
}

/// `Σ (v − v)`: 0 when every value is finite, NaN otherwise (no branch per value).
#[inline(always)]
#[allow(clippy::eq_op)] // `v − v` is the test itself: NaN exactly when `v` is not finite
pub(crate) fn zero_if_finite<T: Real>(values: &[T]) -> T {
    let mut sum = T::zero();
    for v in values {
        sum += *v - *v;
    }
    sum
}

impl<T: Real> Default for Diagnostics<T> {
    fn default() -> Self {
        Self {
            u: zeros(),
            error: zeros(),
            error_rate: zeros(),
            sliding: zeros(),
            estimate: zeros(),
            held: T::Mask::splat(false),
        }
    }
}

/// A sampled tracking controller: settings fixed at construction, state advanced by `update`.
/// `T` is one value per run: one run (a [`Scalar`]) or several side by side (lanes), which a
/// controller written once over [`Real`] serves alike.
pub trait Controller<T: Real> {
    /// One control sample at time `t` (s), from the measured `state` and its heading
    /// (`heading` is [`Heading::new`] of `state`'s φ: the closed loop computes it once a sample
    /// for the controller and, when it measures the true state, the plant), the `reference`
    /// sample at `t` and the sample period `period` (s, the time until the next call). Returns
    /// the input to hold until then, with the signals behind it. The built-in controllers
    /// refuse a sample whose inputs are not usable ([`Diagnostics::usable`]) or whose computed
    /// output, errors, sliding variable or new adaptation state are not finite or plausible:
    /// they then hold their last output and keep their state ([`Status::HeldLast`]), so that one
    /// glitched sample never disables them. Time and period are shared by the runs.
    ///
    /// The heading is not checked against `state`: the built-in controllers take the errors
    /// from `state`'s φ and invert the model's input matrix at `heading`, so a heading of
    /// another angle (or a sine and cosine not of its φ) gives a wrong input, used and not
    /// refused; a heading whose sine or cosine is not finite refuses the sample as a NaN
    /// measurement does (tests/controller_heading.rs). Build it with [`Heading::of`] `state`
    /// (or [`Heading::new`] of its φ), never field by field.
    ///
    /// The one method a controller implements; called by hand, [`Controller::sample`] computes
    /// the heading.
    fn update(
        &mut self,
        t: T::Scalar,
        state: &State<T>,
        heading: &Heading<T>,
        reference: &Reference<T>,
        period: T::Scalar,
    ) -> Diagnostics<T>;

    /// [`Controller::update`] with the heading computed from `state` ([`Heading::of`]): a
    /// controller called by hand (firmware, a test, a notebook). Not meant to be overridden.
    #[inline]
    fn sample(
        &mut self,
        t: T::Scalar,
        state: &State<T>,
        reference: &Reference<T>,
        period: T::Scalar,
    ) -> Diagnostics<T> {
        self.update(t, state, &Heading::of(state), reference, period)
    }

    /// Back to the state at construction (adaptation history cleared).
    fn reset(&mut self);

    /// The adaptation state after the latest sample, flattened (for [`AsmcRbf`]: the output
    /// weights `[W, V, Z]`, net by net); empty for a controller that does not adapt.
    fn adaptation(&self) -> &[T] {
        &[]
    }
}

impl<T: Real, C: Controller<T> + ?Sized> Controller<T> for &mut C {
    fn update(
        &mut self,
        t: T::Scalar,
        s: &State<T>,
        h: &Heading<T>,
        r: &Reference<T>,
        p: T::Scalar,
    ) -> Diagnostics<T> {
        (**self).update(t, s, h, r, p)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn adaptation(&self) -> &[T] {
        (**self).adaptation()
    }
}

/// The switching function `sw(S)` of the reaching term. In a scenario file: `"sign"`,
/// `{ saturation = 0.05 }` or `{ tanh = 0.02 }` (the boundary-layer width).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Switching<T> {
    /// `sgn(S)` (the paper), with `sgn(0) = 0`.
    Sign,
    /// `sat(S / φ)`: linear inside the boundary layer `|S| < φ`, sign outside. `φ` > 0 in the
    /// units of `S` (m/s, rad/s).
    Saturation(T),
    /// `tanh(S / ε)`, `ε` > 0 in the units of `S`.
    Tanh(T),
}

impl<T: Real> Switching<T> {
    /// `sw(s)` for one axis.
    #[inline(always)]
    pub fn apply(&self, s: T) -> T {
        match *self {
            Switching::Sign => {
                // Two selects rather than a branch: S changes sign every few samples on the
                // sliding surface, which a branch predictor cannot follow.
                let (zero, one) = (T::zero(), T::one());
                let pos = one.select(s.simd_gt(zero), zero);
                let neg = one.select(s.simd_lt(zero), zero);
                pos - neg
            }
            Switching::Saturation(width) => (s / width).clamp_to(-T::one(), T::one()),
            Switching::Tanh(width) => (s / width).simd_tanh(),
        }
    }

    /// The same switching with its width in `U` (`f` converts it).
    pub fn map<U>(&self, f: impl Fn(T) -> U) -> Switching<U> {
        match *self {
            Switching::Sign => Switching::Sign,
            Switching::Saturation(w) => Switching::Saturation(f(w)),
            Switching::Tanh(w) => Switching::Tanh(f(w)),
        }
    }
}

impl<T: Scalar> Switching<T> {
    fn validate(&self) -> Result<(), Error> {
        match *self {
            Switching::Sign => Ok(()),
            Switching::Saturation(w) => {
                check("switching.saturation", w, Expected::Positive).map(|_| ())
            }
            Switching::Tanh(w) => check("switching.tanh", w, Expected::Positive).map(|_| ()),
        }
    }
}

/// `(e, ė, S)`: tracking error, its rate and the sliding variable.
pub type Errors<T> = (Vector3<T>, Vector3<T>, Vector3<T>);

/// The sliding surface and reaching law: `S = ė + Λ e`, reaching term `η ⊙ sw(S)`.
/// Missing fields of a scenario's `surface` table take Table 2's values.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        deny_unknown_fields,
        default,
        bound(
            serialize = "T: Scalar + serde::Serialize",
            deserialize = "T: Scalar + serde::Deserialize<'de>"
        )
    )
)]
pub struct SlidingSurface<T> {
    /// `Λ = diag(k_x, k_y, k_φ)`, 1/s, each > 0 (Table 2: 25, 25, 58).
    pub lambda: Vector3<T>,
    /// `η = diag(η_x, η_y, η_φ)`, m/s², m/s², rad/s², each > 0 (Table 2: 20, 20, 20).
    pub eta: Vector3<T>,
    /// The switching function (the paper: sign).
    pub switching: Switching<T>,
}

impl<T: Scalar> SlidingSurface<T> {
    /// Table 2 of the paper: Λ = diag(25, 25, 58), η = diag(20, 20, 20), sign switching.
    pub fn paper() -> Self {
        Self {
            lambda: Vector3::new(crate::lit(25.0), crate::lit(25.0), crate::lit(58.0)),
            eta: Vector3::new(crate::lit(20.0), crate::lit(20.0), crate::lit(20.0)),
            switching: Switching::Sign,
        }
    }

    /// The same surface in another precision (rounded to nearest), or for several runs side
    /// by side (each run the same).
    pub fn cast<U: Real>(&self) -> SlidingSurface<U> {
        let c = |v: T| crate::lit::<U>(crate::to_f64(v));
        SlidingSurface {
            lambda: self.lambda.map(c),
            eta: self.eta.map(c),
            switching: self.switching.map(c),
        }
    }

    /// Checks every gain.
    pub fn validate(&self) -> Result<(), Error> {
        check_each(
            ["lambda[0]", "lambda[1]", "lambda[2]"],
            &self.lambda,
            Expected::Positive,
        )?;
        check_each(
            ["eta[0]", "eta[1]", "eta[2]"],
            &self.eta,
            Expected::Positive,
        )?;
        self.switching.validate()
    }

    /// Checks that the gains' products in the control law stay finite on `model`: the
    /// reaching term `η ⊙ sw(S)` and a unit error's `Λ e` through `B(φ)⁻¹` (gains so large that
    /// a controller's output would overflow at every sample are refused, naming the gain).
    pub fn check_products(&self, model: &Plant<T>) -> Result<(), Error> {
        let b = model
            .b_body_inverse
            .iter()
            .fold(T::zero(), |m, v| m.max(v.abs()));
        let three: T = crate::lit(3.0);
        for (fields, gains) in [
            (["lambda[0]", "lambda[1]", "lambda[2]"], &self.lambda),
            (["eta[0]", "eta[1]", "eta[2]"], &self.eta),
        ] {
            for (field, g) in fields.iter().zip(gains.iter()) {
                if !(*g * b * three).is_finite() {
                    return Err(Error::InvalidParameter {
                        field,
                        value: crate::to_f64(*g),
                        expected: Expected::NoOverflow,
                    });
                }
            }
        }
        Ok(())
    }
}

impl<T: Real> SlidingSurface<T> {
    /// `(e, ė, S)` for a measured state and reference sample. The heading error is taken
    /// modulo 2π, in (−π, π] ([`crate::angle_error`]): a measured yaw wrapped to ±π (an IMU's)
    /// works as well as a continuous one, and a heading far off turns the short way. (The
    /// paper's `e = β − β_d` is the same while |e_φ| < π, bit for bit.)
    #[inline(always)]
    pub fn errors(&self, state: &State<T>, reference: &Reference<T>) -> Errors<T> {
        use crate::vec3::{add, mul_each, sub};
        let mut e = sub(&crate::plant::pose(state), &reference.position);
        e.z = crate::angle::wrap_angle(e.z);
        let de = sub(&crate::plant::velocity(state), &reference.velocity);
        let s = add(&de, &mul_each(&self.lambda, &e));
        (e, de, s)
    }

    /// The control law `u = B(φ)⁻¹ (β̈_d − Λ ė − Â β̇ − η ⊙ sw(S))`, with `B` from `model`,
    /// `(e, ė, S)` from [`SlidingSurface::errors`], `Â` built from `estimate = [f1, f2, f3]`
    /// and the measured yaw rate, and `heading` the measured heading ([`Heading::of`] `state`).
    #[inline(always)]
    pub fn control(
        &self,
        model: &Plant<T>,
        state: &State<T>,
        heading: &Heading<T>,
        reference: &Reference<T>,
        errors: &Errors<T>,
        estimate: Vector3<T>,
    ) -> Diagnostics<T> {
        let (e, de, s) = *errors;
        let rate = crate::plant::velocity(state);
        let (vx, vy, w) = (rate.x, rate.y, rate.z);
        let a_hat_v = Vector3::new(
            estimate.x * vx - estimate.y * w * vy,
            estimate.y * w * vx + estimate.x * vy,
            estimate.z * w,
        );
        let sw = Vector3::new(
            self.switching.apply(s.x),
            self.switching.apply(s.y),
            self.switching.apply(s.z),
        );
        // Written out (`crate::vec3`): nalgebra's operators stayed out of line over lanes.
        use crate::vec3::{mul_each, sub};
        let v = sub(
            &sub(
                &sub(&reference.acceleration, &mul_each(&self.lambda, &de)),
                &a_hat_v,
            ),
            &mul_each(&self.eta, &sw),
        );
        Diagnostics {
            u: model.solve_input(heading, &v),
            error: e,
            error_rate: de,
            sliding: s,
            estimate,
            held: T::Mask::splat(false),
        }
    }
}

impl<T: Scalar> Default for SlidingSurface<T> {
    fn default() -> Self {
        Self::paper()
    }
}
