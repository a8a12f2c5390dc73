//! Classical sliding-mode control with a fixed model.

use nalgebra::Vector3;

use super::{Controller, Diagnostics, SlidingSurface};
use crate::error::{check, Error, Expected};
use crate::params::RobotParams;
use crate::plant::{Heading, Plant, State};
use nalgebra::SimdBool;

use crate::real::{lit, to_f64, zeros, Real, Scalar};
use crate::trajectory::Reference;

/// Which fixed model `Â` a classical SMC compensates. The paper's "traditional SMC" does not say;
/// both readings are offered. In a scenario: `"nominal"` or `"none"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum ModelCompensation {
    /// `Â = A(φ̇)` of the controller's model parameters (equivalent-control SMC).
    #[default]
    Nominal,
    /// `Â = 0`: only `B` is known; the reaching term must cover `A β̇`.
    None,
}

/// Classical SMC: `u = B⁻¹(β̈_d − Λė − Â β̇ − η sw(S))` with a fixed `Â`, the output clipped to
/// an optional input limit. Its only state is the last output, held when a measurement is
/// refused ([`crate::Status::HeldLast`]). Over any [`Real`]: one run, or several side by side
/// with the same settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smc<T: Real> {
    pub(crate) model: Plant<T>,
    pub(crate) surface: SlidingSurface<T>,
    compensation: ModelCompensation,
    pub(crate) estimate: Vector3<T>,
    pub(crate) input_limit: Option<T>,
    last: Diagnostics<T>,
}

impl<T: Scalar> Smc<T> {
    /// An SMC for the robot `model` (what the controller believes the plant is).
    pub fn new(
        model: RobotParams<T>,
        surface: SlidingSurface<T>,
        compensation: ModelCompensation,
    ) -> Result<Self, Error> {
        surface.validate()?;
        let smc = Self::build(model, surface, compensation);
        surface.check_products(&smc.model)?;
        Ok(smc)
    }

    /// The paper's gains (Table 2) on the Table 1 model, with the given compensation.
    pub fn paper(compensation: ModelCompensation) -> Self {
        Self::build(RobotParams::table1(), SlidingSurface::paper(), compensation)
    }

    fn build(
        model: RobotParams<T>,
        surface: SlidingSurface<T>,
        compensation: ModelCompensation,
    ) -> Self {
        let model = Plant::new(model);
        let c = model.coefficients();
        let estimate = match compensation {
            ModelCompensation::Nominal => Vector3::new(c.a1, c.a2, c.a3),
            ModelCompensation::None => zeros(),
        };
        Self {
            model,
            surface,
            compensation,
            estimate,
            input_limit: None,
            last: Diagnostics::default(),
        }
    }

    /// The same controller, in its initial state, in another precision (every setting rounded
    /// to nearest; checked again).
    pub fn cast<U: Scalar>(&self) -> Result<Smc<U>, Error> {
        let smc = Smc::new(
            self.model.params().cast()?,
            self.surface.cast(),
            self.compensation,
        )?;
        match self.input_limit {
            Some(l) => smc.with_input_limit(lit(to_f64(l))),
            None => Ok(smc),
        }
    }

    /// The same controller, in its initial state, for the runs of `U` side by side (eight lanes
    /// of `T`): every run with these settings.
    pub fn splat<U: Real<Scalar = T>>(&self) -> Smc<U> {
        Smc {
            model: Plant::from_fn(|_| self.model),
            surface: self.surface.cast(),
            compensation: self.compensation,
            estimate: self.estimate.map(U::splat),
            input_limit: self.input_limit.map(U::splat),
            last: Diagnostics::default(),
        }
    }

    /// The same controller with its output clipped to `|uᵢ| ≤ limit` (> 0, input units), the
    /// actuators' range.
    pub fn with_input_limit(mut self, limit: T) -> Result<Self, Error> {
        self.input_limit = Some(check("input_limit", limit, Expected::Positive)?);
        Ok(self)
    }

    /// The output limit, if any.
    pub fn input_limit(&self) -> Option<T> {
        self.input_limit
    }
}

impl<T: Real> Smc<T> {
    /// The sliding surface and reaching law.
    pub fn surface(&self) -> &SlidingSurface<T> {
        &self.surface
    }

    /// The model compensation in use.
    pub fn compensation(&self) -> ModelCompensation {
        self.compensation
    }
}

impl<T: Real> Controller<T> for Smc<T> {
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
        let errors = self.surface.errors(state, reference);
        let mut out = self.surface.control(
            &self.model,
            state,
            heading,
            reference,
            &errors,
            self.estimate,
        );
        // What the law computed must be finite (before the clip, which would hide an
        // overflow): a finite but absurd measurement is refused like a NaN one.
        let ok = usable & out.finite();
        if let Some(limit) = self.input_limit {
            out.u = out.u.map(|u| u.clamp_to(-limit, limit));
        }
        out.accept(ok, &mut self.last)
    }

    fn reset(&mut self) {
        self.last = Diagnostics::default();
    }
}
