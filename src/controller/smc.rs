//! Classical sliding-mode control with a fixed model.

use nalgebra::Vector3;

use super::{Controller, Diagnostics, SlidingSurface};
use crate::error::Error;
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::real::Real;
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

/// Classical SMC: `u = B⁻¹(β̈_d − Λė − Â β̇ − η sw(S))` with a fixed `Â`. It holds no state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smc<T> {
    model: Plant<T>,
    surface: SlidingSurface<T>,
    compensation: ModelCompensation,
    estimate: Vector3<T>,
}

impl<T: Real> Smc<T> {
    /// An SMC for the robot `model` (what the controller believes the plant is).
    pub fn new(
        model: RobotParams<T>,
        surface: SlidingSurface<T>,
        compensation: ModelCompensation,
    ) -> Result<Self, Error> {
        surface.validate()?;
        Ok(Self::build(model, surface, compensation))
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
            ModelCompensation::None => Vector3::zeros(),
        };
        Self {
            model,
            surface,
            compensation,
            estimate,
        }
    }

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
    #[inline]
    fn update(
        &mut self,
        _t: T,
        state: &State<T>,
        reference: &Reference<T>,
        _p: T,
    ) -> Diagnostics<T> {
        let errors = self.surface.errors(state, reference);
        self.surface
            .control(&self.model, state, reference, &errors, self.estimate)
    }

    fn reset(&mut self) {}
}
