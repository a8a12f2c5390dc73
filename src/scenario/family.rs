//! The sliding-mode family in a scenario: a surface, a reaching law and an estimator
//! ([`SlidingModeSettings`] without its input limit, which is the scenario's `input_limit`).

use std::vec::Vec;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::controller::{Estimator, Reaching, SlidingModeSettings, Surface, Switching};
use crate::error::Error;

/// Settings of [`SlidingMode`](crate::SlidingMode) in a scenario. In a file:
/// `[controller.sliding_mode]` with `surface`, `reaching` and `estimator` tables (e.g.
/// `[controller.sliding_mode.surface.integral]`); a part left out takes the default's: Table
/// 2's linear surface (Λ = 25, 25, 58 1/s), its constant reaching law (η = 20, `sign`) and the
/// nominal model, the paper's SMC composed. Checked when the scenario is, each field named by
/// its path (`controller.sliding_mode.surface.terminal.power`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlidingModeSpec {
    /// The sliding surface.
    pub surface: Surface<f64>,
    /// The reaching law.
    pub reaching: Reaching<f64>,
    /// The model and disturbance compensation (or adaptive gain).
    pub estimator: Estimator<f64>,
}

impl Default for SlidingModeSpec {
    /// Table 2's SMC composed: the linear surface, the constant reaching law, the nominal model.
    fn default() -> Self {
        Self {
            surface: Surface::Linear {
                lambda: Vector3::new(25.0, 25.0, 58.0),
            },
            reaching: Reaching::Constant {
                eta: Vector3::repeat(20.0),
                switching: Switching::Sign,
            },
            estimator: Estimator::Nominal,
        }
    }
}

impl From<SlidingModeSettings<f64>> for SlidingModeSpec {
    /// Its parts (the input limit is the scenario's).
    fn from(s: SlidingModeSettings<f64>) -> Self {
        Self {
            surface: s.surface,
            reaching: s.reaching,
            estimator: s.estimator,
        }
    }
}

/// `[k, 3]` for `k` state vectors, `[0]` for none.
const SHAPES: [&[usize]; 5] = [&[0], &[1, 3], &[2, 3], &[3, 3], &[4, 3]];

impl SlidingModeSpec {
    /// The controller's settings with the scenario's input limit.
    pub fn settings(&self, input_limit: Option<f64>) -> SlidingModeSettings<f64> {
        SlidingModeSettings {
            surface: self.surface,
            reaching: self.reaching,
            estimator: self.estimator,
            input_limit,
        }
    }

    /// The names of the internal state's vectors (three values each, axes x, y, φ) in the order
    /// of [`Controller::adaptation`](crate::Controller::adaptation): `integral` (∫e, m·s,
    /// m·s, rad·s), `twist_v` (super-twisting's integrator, units of ṡ), `eso_z1` and `eso_z2`
    /// (the ESO's velocity and lumped-disturbance estimates) or `eta` (the adapted gain), those
    /// the composition has.
    pub fn state_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.surface.has_integral() {
            names.push("integral");
        }
        if self.reaching.has_integrator() {
            names.push("twist_v");
        }
        match self.estimator {
            Estimator::Eso { .. } => names.extend(["eso_z1", "eso_z2"]),
            Estimator::AdaptiveGain { .. } => names.push("eta"),
            Estimator::None | Estimator::Nominal => {}
        }
        names
    }

    /// `[k, 3]`: the internal state's `k` vectors ([`SlidingModeSpec::state_names`]) by axis;
    /// `[0]` without state.
    pub fn adaptation_shape(&self) -> &'static [usize] {
        SHAPES
            .get(self.state_names().len())
            .copied()
            .unwrap_or(&[0])
    }

    /// The paths of its per-axis gains in a scenario (`controller.sliding_mode.surface.integral.k_i`
    /// …), in the order of the parts' [`Surface::gains`], [`Reaching::gains`] and
    /// [`Estimator::gains`]: what `tune` searches by default.
    pub fn gain_paths(&self) -> Vec<std::string::String> {
        let s = self.settings(None);
        let parts = [s.surface.gains(), s.reaching.gains(), s.estimator.gains()];
        parts
            .iter()
            .flatten()
            .flatten()
            .map(|(names, _)| {
                let field = names[0].strip_suffix("[0]").unwrap_or(names[0]);
                std::format!("controller.sliding_mode.{field}")
            })
            .collect()
    }

    /// Checks what depends on the control period `period` (s): the ESO's bandwidth
    /// ([`SlidingModeSettings::check_period`]).
    pub fn check_period(&self, period: f64) -> Result<(), Error> {
        self.settings(None).check_period(period)
    }
}

/// The scenario's `surface` (the SMC and ASMC-RBF law's), which the family does not use: its
/// surface and reaching law are `controller.sliding_mode`'s. Refused at its first field changed
/// from Table 2's (the default), rather than ignored.
pub(super) fn unused_surface(
    surface: &crate::SlidingSurface<f64>,
) -> Result<(), super::ParameterError> {
    use super::{Input, ParameterError};
    let paper = crate::SlidingSurface::<f64>::paper();
    let why = |default: &str| {
        std::format!("Table 2's value, {default} (the default): the sliding_mode controller's surface and reaching law are controller.sliding_mode.surface and .reaching")
    };
    let axes = [
        ("lambda", surface.lambda, paper.lambda),
        ("eta", surface.eta, paper.eta),
    ];
    for (name, given, default) in axes {
        let differing = given.iter().zip(default.iter()).enumerate();
        if let Some((i, (g, d))) = differing
            .into_iter()
            .find(|(_, (g, d))| g.to_bits() != d.to_bits())
        {
            return Err(ParameterError::new(
                std::format!("surface.{name}[{i}]"),
                Input::Float(*g),
                why(&std::format!("{d}")),
            ));
        }
    }
    if surface.switching != paper.switching {
        let given = serde_json::to_value(surface.switching).unwrap_or_default();
        return Err(ParameterError::new(
            "surface.switching",
            Input::from(&given),
            why("\"sign\""),
        ));
    }
    Ok(())
}
