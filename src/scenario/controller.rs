//! The controller of a scenario: an algorithm with its settings, the named presets, and the
//! controller they build. A new controller is a module in `src/controller/` plus one variant
//! here (its settings, its `build` arm and its `AnyController` arm).

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use super::ParameterError;
use crate::controller::{
    AsmcRbf, AsmcRbfSettings, Controller, Diagnostics, ModelCompensation, SlidingSurface, Smc,
    NET_INPUTS, NEURONS,
};
use crate::params::RobotParams;
use crate::plant::State;
use crate::trajectory::Reference;

/// A controller and its settings. In a file: `[controller.smc]` or `[controller.asmc_rbf]`
/// with the settings, or `controller = "<preset>"` for one of [`ControllerSpec::PRESETS`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)] // plain settings, copied once per scenario
pub enum ControllerSpec {
    /// Classical sliding-mode control with a fixed model `Â`.
    Smc(SmcSpec),
    /// The paper's ASMC-RBF: `Â` estimated online by three RBF networks.
    AsmcRbf(AsmcRbfSpec),
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self::AsmcRbf(AsmcRbfSpec::default())
    }
}

/// Settings of [`Smc`].
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmcSpec {
    /// The fixed model: `"nominal"` (Â = A of the controller's `params`, default) or `"none"`
    /// (Â = 0).
    pub model: ModelCompensation,
}

/// Settings of [`AsmcRbf`] (see [`AsmcRbfSettings`]); missing fields take Table 3's values.
/// Net `i` (x, y, φ) is fed `[eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i]`, divided by its input scales.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AsmcRbfSpec {
    /// Learning rates μ of the nets `[W (f1 ≈ a1), V (f2 ≈ a2), Z (f3 ≈ a3)]`, ≥ 0.
    /// Table 3: 0.5 each.
    pub learning_rate: [f64; 3],
    /// Momentum factor α ≥ 0. Table 3: 0.05.
    pub momentum: f64,
    /// Neuron centres in scaled input units: row `k` for input `k`, column `j` for neuron `j`.
    /// Table 3: −1, −0.5, 0, 0.5, 1 on every input.
    pub centers: [[f64; NEURONS]; NET_INPUTS],
    /// Neuron widths `b_j` > 0, scaled input units. Table 3: 1.
    pub widths: [f64; NEURONS],
    /// Initial output weights, row `i` for net `i` (W, V, Z). Table 3: 0.5 everywhere.
    pub initial_weights: [[f64; NEURONS]; 3],
    /// What each net input is divided by: `"auto"` (the operating ranges of the run, see
    /// [`ValidScenario::input_ranges`](super::ValidScenario::input_ranges)) or row `i` for
    /// net `i`, each > 0. The paper: 1 (raw SI inputs).
    pub input_scale: InputScale,
    /// σ-modification (leakage) σ ≥ 0, 1/s: `ΔW = μ T h g − σ T W`. The paper: 0.
    pub leakage: f64,
    /// Projection of every weight onto `[−bound, bound]` (> 0); `None`: none (the paper).
    pub weight_bound: Option<f64>,
    /// Adaptation band `s₀`, m/s (> 0): the gradient scaled by `s₀ / max(s₀, |S|)`, so that
    /// the nets do not learn from the reaching transient; `None`: none (the paper).
    pub adaptation_band: Option<f64>,
    /// e-modification `σₑ ≥ 0`, 1/m: a leakage `σₑ ‖S‖` that pulls the weights back while far
    /// from the sliding surface (the paper: 0).
    pub e_modification: f64,
    /// Physical range of the estimates `κ ≥ 1`: `f1 ∈ [κ·a1 − 1, 0]`, `f2 ∈ [0, 1]`,
    /// `f3 ∈ [κ·a3 − 1, 0]` from the controller's model (`None`: none, the paper).
    pub estimate_range: Option<f64>,
}

impl Default for AsmcRbfSpec {
    /// Table 3 of the paper.
    fn default() -> Self {
        let paper = AsmcRbfSettings::<f64>::paper();
        Self::from_settings(
            &paper,
            InputScale::Fixed(rows(&paper.input_scale.transpose())),
        )
    }
}

impl AsmcRbfSpec {
    /// The settings of a core [`AsmcRbfSettings`] as data, with `input_scale` in its place
    /// (its anti-windup limit is the scenario's `input_limit`).
    pub fn from_settings(s: &AsmcRbfSettings<f64>, input_scale: InputScale) -> Self {
        Self {
            learning_rate: s.learning_rate.into(),
            momentum: s.momentum,
            centers: rows(&s.centers),
            widths: s.widths.into(),
            initial_weights: rows(&s.initial_weights.transpose()),
            input_scale,
            leakage: s.leakage,
            weight_bound: s.weight_bound,
            adaptation_band: s.adaptation_band,
            e_modification: s.e_modification,
            estimate_range: s.estimate_range,
        }
    }
}

/// The input scales of [`AsmcRbfSpec`]: `"auto"` or one row of 5 per net.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputScale {
    /// Derived from the run's operating ranges; written `"auto"`.
    Auto,
    /// Row `i` divides net `i`'s inputs.
    Fixed([[f64; NET_INPUTS]; 3]),
}

impl Serialize for InputScale {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Auto => s.serialize_str("auto"),
            Self::Fixed(rows) => rows.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for InputScale {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = InputScale;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("\"auto\" or 3 rows of 5 numbers")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<InputScale, E> {
                if v == "auto" {
                    Ok(InputScale::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<InputScale, A::Error> {
                Deserialize::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(InputScale::Fixed)
            }
        }
        d.deserialize_any(Visitor)
    }
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> [[f64; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| m.get((i, j)).copied().unwrap_or(0.0)))
}

fn matrix<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| a.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0))
}

impl ControllerSpec {
    /// The named presets, in the order of the docs (docs/getting-started.md).
    pub const PRESETS: [&'static str; 4] =
        ["asmc_rbf", "smc", "smc_no_model", "asmc_rbf_normalized"];

    /// A named preset: `asmc_rbf` (the paper, Table 3), `smc` (nominal model), `smc_no_model`
    /// (Â = 0), `asmc_rbf_normalized` (inputs scaled by their operating ranges, weights from
    /// zero, μ = 1000, σ = 0.01/s, projection onto ±100).
    pub fn preset(name: &str) -> Option<Self> {
        Some(match name {
            "asmc_rbf" => Self::AsmcRbf(AsmcRbfSpec::default()),
            "smc" => Self::Smc(SmcSpec {
                model: ModelCompensation::Nominal,
            }),
            "smc_no_model" => Self::Smc(SmcSpec {
                model: ModelCompensation::None,
            }),
            "asmc_rbf_normalized" => Self::AsmcRbf(AsmcRbfSpec::from_settings(
                &AsmcRbfSettings::normalized(SMatrix::repeat(1.0)),
                InputScale::Auto,
            )),
            _ => return None,
        })
    }

    /// The algorithm's name (the variant's key in a file).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Smc(_) => "smc",
            Self::AsmcRbf(_) => "asmc_rbf",
        }
    }

    /// Shape of one sample of the controller's adaptation state ([`Controller::adaptation`]):
    /// `[0]` for SMC, `[3, 5]` (nets × neurons) for ASMC-RBF.
    pub fn adaptation_shape(&self) -> &'static [usize] {
        match self {
            Self::Smc(_) => &[0],
            Self::AsmcRbf(_) => &[3, NEURONS],
        }
    }

    /// Whether building needs the operating ranges of the net inputs.
    pub(crate) fn needs_ranges(&self) -> bool {
        matches!(
            self,
            Self::AsmcRbf(AsmcRbfSpec {
                input_scale: InputScale::Auto,
                ..
            })
        )
    }

    /// The controller, for the model `params`, sampled every `period` s; `ranges` are the
    /// operating ranges used by `input_scale = "auto"` (column `i` for net `i`).
    pub(crate) fn build(
        &self,
        params: RobotParams<f64>,
        surface: SlidingSurface<f64>,
        input_limit: Option<f64>,
        period: f64,
        ranges: Option<SMatrix<f64, NET_INPUTS, 3>>,
    ) -> Result<AnyController, ParameterError> {
        let at = |e| ParameterError::at(&std::format!("controller.{}", self.kind()), e);
        if let Self::AsmcRbf(a) = self {
            // W ← W (1 − σT) + …: past σT = 1 the leakage overshoots zero every sample; the
            // e-modification's σₑ‖S‖T likewise, for a sliding variable of 1 m/s.
            for (field, rate) in [("leakage", a.leakage), ("e_modification", a.e_modification)] {
                if rate.is_finite() && rate * period > 1.0 {
                    return Err(at(crate::Error::InvalidParameter {
                        field,
                        value: rate,
                        expected: crate::Expected::StableLeakage,
                    }));
                }
            }
        }
        if let Some(r) = ranges.filter(|r| r.iter().any(|v| !v.is_finite())) {
            let bad = r
                .iter()
                .copied()
                .find(|v| !v.is_finite())
                .unwrap_or(f64::NAN);
            return Err(ParameterError::new(
                "reference",
                super::Input::Float(bad),
                "a reference whose position, velocity and acceleration stay finite over the run (input_scale = \"auto\" divides by their peaks)",
            ));
        }
        Ok(match self {
            Self::Smc(s) => {
                let smc = Smc::new(params, surface, s.model).map_err(at)?;
                AnyController::Smc(match input_limit {
                    Some(limit) => smc.with_input_limit(limit).map_err(at)?,
                    None => smc,
                })
            }
            Self::AsmcRbf(a) => {
                let input_scale = match (&a.input_scale, ranges) {
                    (InputScale::Fixed(rows), _) => matrix(rows).transpose(),
                    (InputScale::Auto, Some(r)) => r,
                    (InputScale::Auto, None) => SMatrix::repeat(1.0),
                };
                let settings = AsmcRbfSettings {
                    learning_rate: a.learning_rate.into(),
                    momentum: a.momentum,
                    centers: matrix(&a.centers),
                    widths: a.widths.into(),
                    initial_weights: matrix(&a.initial_weights).transpose(),
                    input_scale,
                    leakage: a.leakage,
                    weight_bound: a.weight_bound,
                    adaptation_band: a.adaptation_band,
                    e_modification: a.e_modification,
                    estimate_range: a.estimate_range,
                    input_limit,
                };
                AnyController::AsmcRbf(AsmcRbf::new(params, surface, settings).map_err(at)?)
            }
        })
    }
}

/// One of the scenario's controllers, dispatched statically (built once per run).
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum AnyController {
    /// See [`Smc`].
    Smc(Smc<f64>),
    /// See [`AsmcRbf`].
    AsmcRbf(AsmcRbf<f64>),
}

impl Controller<f64> for AnyController {
    #[inline]
    fn update(
        &mut self,
        t: f64,
        state: &State<f64>,
        reference: &Reference<f64>,
        period: f64,
    ) -> Diagnostics<f64> {
        match self {
            Self::Smc(c) => c.update(t, state, reference, period),
            Self::AsmcRbf(c) => c.update(t, state, reference, period),
        }
    }

    #[inline]
    fn update_at(
        &mut self,
        t: f64,
        state: &State<f64>,
        heading: &crate::Heading<f64>,
        reference: &Reference<f64>,
        period: f64,
    ) -> Diagnostics<f64> {
        match self {
            Self::Smc(c) => c.update_at(t, state, heading, reference, period),
            Self::AsmcRbf(c) => c.update_at(t, state, heading, reference, period),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Smc(c) => c.reset(),
            Self::AsmcRbf(c) => c.reset(),
        }
    }

    #[inline]
    fn adaptation(&self) -> &[f64] {
        match self {
            Self::Smc(c) => c.adaptation(),
            Self::AsmcRbf(c) => c.adaptation(),
        }
    }
}
