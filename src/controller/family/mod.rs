//! The sliding-mode family composed from parts: a sliding [`Surface`], a [`Reaching`] law and an
//! [`Estimator`], on the plant model `β̈ = A β̇ + B(φ) u + d` (the paper's eq 19, corrected):
//!
//! `u = B(φ)⁻¹ (β̈_d − q − Â β̇ − d̂ − r)`,
//!
//! with `q` the surface's equivalent term, `Â` the nominal model (or 0), `d̂` the ESO's lumped
//! disturbance (or 0) and `r` the reaching term, so that `ṡ = −r` on the model (for the
//! nonsingular terminal surface `ṡ = −(γ/β)|ė|^{γ−1} r`). [`SlidingMode`] is written once over
//! [`Real`]: one run (`f64`, `f32`) or eight lanes, without branches on values.

mod estimator;
mod presets;
mod reaching;
mod surface;

pub use estimator::Estimator;
pub use reaching::{sign, Reaching};
pub use surface::{signed_power, Surface, SurfaceTerms};

use nalgebra::{SimdBool, SimdValue, Vector3};

use super::{within, Controller, Diagnostics, MAX_MEASUREMENT};
use crate::error::{check, check_each, Error, Expected};
use crate::params::RobotParams;
use crate::plant::{pose, velocity, Heading, Plant, State};
use crate::real::{lit, to_f64, zeros, Real, Scalar};
use crate::trajectory::Reference;

/// The most internal state a composition keeps: an integral (3), super-twisting's integrator
/// (3) and the ESO's two states (6).
pub const MAX_INTERNAL: usize = 12;

/// The most per-axis gains a part has (the adaptive gain's four).
pub const MAX_GAINS: usize = 4;

/// A per-axis gain with its three fields' names (`…[0]`, `…[1]`, `…[2]`).
pub type NamedGain<T> = ([&'static str; 3], Vector3<T>);

/// A composition's settings: what a scenario's `sliding_mode` table will carry.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub struct SlidingModeSettings<T: Scalar> {
    /// The sliding surface.
    pub surface: Surface<T>,
    /// The reaching law.
    pub reaching: Reaching<T>,
    /// The model and disturbance compensation (or adaptive gain).
    pub estimator: Estimator<T>,
    /// The output clip `|uᵢ| ≤ input_limit` (input units, > 0), if any.
    #[cfg_attr(
        feature = "std",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub input_limit: Option<T>,
}

impl<T: Scalar> SlidingModeSettings<T> {
    /// Checks every part, naming the field (e.g. `surface.terminal.power`).
    pub fn validate(&self) -> Result<(), Error> {
        self.surface.validate()?;
        self.reaching.validate()?;
        self.estimator.validate()?;
        if matches!(self.estimator, Estimator::AdaptiveGain { .. }) && self.reaching.eta().is_none()
        {
            return Err(Error::InvalidParameter {
                field: "estimator.adaptive_gain",
                value: f64::NAN,
                expected: Expected::Needs("a constant or exponential reaching law"),
            });
        }
        if let Some(l) = self.input_limit {
            check("input_limit", l, Expected::Positive)?;
        }
        Ok(())
    }

    /// Checks that the gains' products in the control law stay finite on `model`: each gain
    /// through `B(φ)⁻¹` on a unit error (as [`crate::SlidingSurface::check_products`]: gains so
    /// large that the output would overflow at every sample are refused, naming the gain).
    pub fn check_products(&self, model: &Plant<T>) -> Result<(), Error> {
        let b = model
            .b_body_inverse
            .iter()
            .fold(T::zero(), |m, v| m.max(v.abs()));
        let three: T = lit(3.0);
        let parts = [
            self.surface.gains(),
            self.reaching.gains(),
            self.estimator.gains(),
        ];
        for (names, gains) in parts.iter().flatten().flatten() {
            for (field, g) in names.iter().zip(gains.iter()) {
                if !(*g * b * three).is_finite() {
                    return Err(Error::InvalidParameter {
                        field,
                        value: to_f64(*g),
                        expected: Expected::NoOverflow,
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks what depends on the control period `period` (s): the ESO's forward-Euler step.
    /// Its estimation error's two poles sit at `1 − ω₀T`: they alternate in sign from
    /// `ω₀T = 1` and leave the unit circle at 2, so a bandwidth with `ω₀T ≥ 1` on an axis is
    /// refused, naming that axis (`estimator.eso.bandwidth[i]`).
    pub fn check_period(&self, period: T) -> Result<(), Error> {
        if let Estimator::Eso { bandwidth } = self.estimator {
            for (field, w) in idx3!("estimator.eso.bandwidth")
                .into_iter()
                .zip(bandwidth.iter())
            {
                if *w * period >= T::one() {
                    return Err(Error::InvalidParameter {
                        field,
                        value: to_f64(*w),
                        expected: Expected::Within(
                            "a bandwidth below 1/control_period (the observer's Euler step alternates in sign at and beyond it, and diverges from 2/control_period)",
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// The same settings in another precision (rounded to nearest).
    pub fn cast<U: Scalar>(&self) -> SlidingModeSettings<U> {
        SlidingModeSettings {
            surface: self.surface.cast(),
            reaching: self.reaching.cast(),
            estimator: self.estimator.cast(),
            input_limit: self.input_limit.map(|l| lit(to_f64(l))),
        }
    }
}

/// Where each part's state sits in [`SlidingMode::adaptation`]'s slice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Layout {
    integral: Option<usize>,
    integrator: Option<usize>,
    estimator: Option<usize>,
    len: usize,
}

impl Layout {
    fn of<T: Scalar>(s: &SlidingModeSettings<T>) -> Self {
        let mut len = 0;
        let mut take = |used: bool, n: usize| {
            let at = used.then_some(len);
            len += if used { n } else { 0 };
            at
        };
        let integral = take(s.surface.has_integral(), 3);
        let integrator = take(s.reaching.has_integrator(), 3);
        let estimator = take(s.estimator.state_len() > 0, s.estimator.state_len());
        Self {
            integral,
            integrator,
            estimator,
            len,
        }
    }
}

/// A sliding-mode controller composed of a surface, a reaching law and an estimator (see the
/// module documentation), with an optional input limit. Its state: the integral, the
/// super-twisting integrator, the ESO's states or the adapted gain (those in use, in that order:
/// [`Controller::adaptation`]), and the last output, held when a sample is refused
/// ([`crate::Status::HeldLast`]: the state is then kept as it was). Over any [`Real`]: one run,
/// or several side by side with the same settings ([`SlidingMode::splat`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingMode<T: Real> {
    model: Plant<T>,
    settings: SlidingModeSettings<T::Scalar>,
    /// `[f1, f2, f3]` of `Â`: the nominal `[a1, a2, a3]`, or zeros.
    estimate: Vector3<T>,
    layout: Layout,
    memory: [T; MAX_INTERNAL],
    initial: [T; MAX_INTERNAL],
    /// Whether a run has had an accepted sample (the ESO's `z₁` starts at the first).
    started: T::Mask,
    last: Diagnostics<T>,
}

fn get3<T: Real>(m: &[T; MAX_INTERNAL], at: Option<usize>) -> Vector3<T> {
    match at {
        Some(i) => Vector3::from_fn(|k, _| m.get(i + k).copied().unwrap_or_else(T::zero)),
        None => zeros(),
    }
}

fn put3<T: Real>(m: &mut [T; MAX_INTERNAL], at: Option<usize>, v: &Vector3<T>) {
    if let Some(i) = at {
        for (slot, x) in m.iter_mut().skip(i).zip(v.iter()) {
            *slot = *x;
        }
    }
}

/// `["f[0]", "f[1]", "f[2]"]` for a field name `"f"` (the names [`check3`] reports).
macro_rules! idx3 {
    ($f:literal) => {
        [concat!($f, "[0]"), concat!($f, "[1]"), concat!($f, "[2]")]
    };
}
pub(crate) use idx3;

/// Checks three gains, each > 0, named by `names` (see [`idx3`]).
pub(crate) fn check3<T: Scalar>(names: [&'static str; 3], v: &Vector3<T>) -> Result<(), Error> {
    check_each(names, v, Expected::Positive).map(|_| ())
}

/// `(f(x).0, f(x).1)` per component.
#[inline(always)]
pub(crate) fn map3<T: Real>(v: &Vector3<T>, f: impl Fn(T) -> (T, T)) -> (Vector3<T>, Vector3<T>) {
    let (a, b, c) = (f(v.x), f(v.y), f(v.z));
    (Vector3::new(a.0, b.0, c.0), Vector3::new(a.1, b.1, c.1))
}

impl<T: Scalar> SlidingMode<T> {
    /// A composed controller for the robot `model` (what the controller believes the plant
    /// is: `B`, and `A` when the estimator uses the model).
    pub fn new(model: RobotParams<T>, settings: SlidingModeSettings<T>) -> Result<Self, Error> {
        settings.validate()?;
        let c = Self::build(model, settings);
        settings.check_products(&c.model)?;
        Ok(c)
    }

    /// [`SlidingMode::new`] without the checks (for settings known valid).
    pub(crate) fn build(model: RobotParams<T>, settings: SlidingModeSettings<T>) -> Self {
        let model = Plant::new(model);
        let c = model.coefficients();
        let estimate = if settings.estimator.uses_model() {
            Vector3::new(c.a1, c.a2, c.a3)
        } else {
            zeros()
        };
        let layout = Layout::of(&settings);
        let mut initial = [T::zero(); MAX_INTERNAL];
        if let Estimator::AdaptiveGain { eta_min, .. } = settings.estimator {
            put3(&mut initial, layout.estimator, &eta_min);
        }
        Self {
            model,
            settings,
            estimate,
            layout,
            memory: initial,
            initial,
            started: false,
            last: Diagnostics::default(),
        }
    }

    /// The same controller, in its initial state, in another precision (every setting rounded
    /// to nearest; checked again).
    pub fn cast<U: Scalar>(&self) -> Result<SlidingMode<U>, Error> {
        SlidingMode::new(self.model.params().cast()?, self.settings.cast())
    }

    /// The same controller, in its initial state, for the runs of `U` side by side.
    pub fn splat<U: Real<Scalar = T>>(&self) -> SlidingMode<U> {
        let initial = self.initial.map(U::splat);
        SlidingMode {
            model: Plant::from_fn(|_| self.model),
            settings: self.settings,
            estimate: self.estimate.map(U::splat),
            layout: self.layout,
            memory: initial,
            initial,
            started: U::Mask::splat(false),
            last: Diagnostics::default(),
        }
    }
}

impl<T: Real> SlidingMode<T> {
    /// The settings.
    pub fn settings(&self) -> &SlidingModeSettings<T::Scalar> {
        &self.settings
    }

    /// The integral `∫e` of an integral surface (zeros otherwise), m·s, m·s, rad·s.
    pub fn integral(&self) -> Vector3<T> {
        get3(&self.memory, self.layout.integral)
    }

    /// Super-twisting's integrator `v` (zeros otherwise), units of `ṡ`.
    pub fn integrator(&self) -> Vector3<T> {
        get3(&self.memory, self.layout.integrator)
    }

    /// The ESO's `(z₁, z₂)` (velocity and lumped-disturbance estimates; zeros otherwise).
    pub fn observer(&self) -> (Vector3<T>, Vector3<T>) {
        match self.settings.estimator {
            Estimator::Eso { .. } => (
                get3(&self.memory, self.layout.estimator),
                get3(&self.memory, self.layout.estimator.map(|i| i + 3)),
            ),
            _ => (zeros(), zeros()),
        }
    }

    /// The switching gain in use: the adapted one, the reaching law's `η`, or zeros.
    pub fn eta(&self) -> Vector3<T> {
        match self.settings.estimator {
            Estimator::AdaptiveGain { .. } => get3(&self.memory, self.layout.estimator),
            _ => self
                .settings
                .reaching
                .eta()
                .map_or_else(zeros, |e| e.map(T::splat)),
        }
    }
}

impl<T: Real> Controller<T> for SlidingMode<T> {
    /// Run by run: a run's sample is refused (its output held, its state kept) when its inputs
    /// are not usable, or its output, errors, sliding variable or new internal state are not
    /// finite (the state within ±[`MAX_MEASUREMENT`]).
    #[inline(always)]
    fn update(
        &mut self,
        _t: T::Scalar,
        state: &State<T>,
        heading: &Heading<T>,
        reference: &Reference<T>,
        period: T::Scalar,
    ) -> Diagnostics<T> {
        let usable = Diagnostics::usable(state, reference, period);
        if usable.none() {
            return self.last.held();
        }
        let cfg = self.settings;
        let lay = self.layout;
        let mut e = pose(state) - reference.position;
        e.z = crate::angle::wrap_angle(e.z);
        let y = velocity(state);
        let de = y - reference.velocity;
        let integral = get3(&self.memory, lay.integral);
        let twist = get3(&self.memory, lay.integrator);
        let f = self.estimate;
        let a_hat_v = Vector3::new(
            f.x * y.x - f.y * y.z * y.y,
            f.y * y.z * y.x + f.x * y.y,
            f.z * y.z,
        );
        let mut next = self.memory;
        let terms = cfg.surface.terms(&e, &de, &integral);
        let law_eta = || cfg.reaching.eta().map_or_else(zeros, |e| e.map(T::splat));
        let mut eso = None;
        let (d_hat, eta) = match cfg.estimator {
            Estimator::Eso { bandwidth } => {
                let z1 =
                    get3(&self.memory, lay.estimator).zip_map(&y, |z, y| z.select(self.started, y));
                let z2 = get3(&self.memory, lay.estimator.map(|i| i + 3));
                // z₂'s step does not depend on the input: the control cancels the stepped one;
                // z₁'s step, which needs this sample's output, is taken once it is known.
                let (_, d_hat) = Estimator::observe(&bandwidth, (&z1, &z2), &y, &zeros(), period);
                eso = Some((bandwidth, z1, z2));
                (d_hat, law_eta())
            }
            Estimator::AdaptiveGain { .. } => {
                let eta = get3(&self.memory, lay.estimator);
                put3(
                    &mut next,
                    lay.estimator,
                    &cfg.estimator.adapt(&eta, &terms.s, period),
                );
                (zeros(), eta)
            }
            _ => (zeros(), law_eta()),
        };
        let r = cfg.reaching.term(&terms.s, &twist, &eta);
        put3(
            &mut next,
            lay.integral,
            &cfg.surface.integrate(&integral, &e, period),
        );
        put3(
            &mut next,
            lay.integrator,
            &cfg.reaching.integrate(&twist, &terms.s, period),
        );
        let v = reference.acceleration - terms.q - a_hat_v - d_hat - r;
        let mut out = Diagnostics {
            u: self.model.solve_input(heading, &v),
            error: e,
            error_rate: de,
            sliding: terms.s,
            estimate: f,
            held: T::Mask::splat(false),
        };
        // What the sample computed must be finite (before the clip, which would hide an
        // overflow), its new state plausible.
        let computed = out.finite();
        if let Some(limit) = cfg.input_limit {
            let limit = T::splat(limit);
            out.u = out.u.map(|u| u.clamp_to(-limit, limit));
        }
        if let Some((bandwidth, z1, z2)) = eso {
            // The ESO's step over the coming period, with the output held over it.
            let predicted = self.model.acceleration(heading, state, &out.u, &zeros());
            let (z1, z2) = Estimator::observe(&bandwidth, (&z1, &z2), &y, &predicted, period);
            put3(&mut next, lay.estimator, &z1);
            put3(&mut next, lay.estimator.map(|i| i + 3), &z2);
        }
        let ok =
            usable & computed & within(next.get(..lay.len).unwrap_or(&[]), lit(MAX_MEASUREMENT));
        for (m, n) in self.memory.iter_mut().zip(next.iter()) {
            *m = n.select(ok, *m);
        }
        self.started = self.started | ok;
        out.accept(ok, &mut self.last)
    }

    fn reset(&mut self) {
        self.memory = self.initial;
        self.started = T::Mask::splat(false);
        self.last = Diagnostics::default();
    }

    /// The internal state after the latest sample, flattened: the integral `∫e` (integral
    /// surface), super-twisting's `v`, then the ESO's `z₁` and `z₂` or the adapted `η`, those
    /// in use in that order; empty for a composition without state.
    fn adaptation(&self) -> &[T] {
        self.memory.get(..self.layout.len).unwrap_or(&[])
    }
}
