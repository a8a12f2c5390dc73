//! The controller of a scenario: an algorithm with its settings, the named presets, and the
//! controller they build. A new controller is a module in `src/controller/` plus one variant
//! here (its settings, its `build` arm and its `AnyController` arm). The sliding-mode family's
//! settings are in [`super::family`].

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use super::family::SlidingModeSpec;
use super::ParameterError;
use crate::controller::asmc_rbf_data as data;
use crate::controller::{
    AsmcRbf, AsmcRbfSettings, Controller, Diagnostics, ModelCompensation, SlidingMode,
    SlidingModeSettings, SlidingSurface, Smc, NET_INPUTS, NEURONS,
};
use crate::params::RobotParams;
use crate::plant::State;
use crate::trajectory::Reference;

/// A controller and its settings. In a file: `[controller.smc]`, `[controller.asmc_rbf]` or
/// `[controller.sliding_mode]` with the settings, or `controller = "<preset>"` for one of
/// [`ControllerSpec::PRESETS`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)] // plain settings, copied once per scenario
pub enum ControllerSpec {
    /// Classical sliding-mode control with a fixed model `Â`.
    Smc(SmcSpec),
    /// The paper's ASMC-RBF: `Â` estimated online by three RBF networks.
    AsmcRbf(AsmcRbfSpec),
    /// The sliding-mode family: a surface, a reaching law and an estimator
    /// ([`SlidingModeSettings`]).
    SlidingMode(SlidingModeSpec),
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

/// Settings of [`AsmcRbf`] in a scenario: the core [`AsmcRbfSettings`] (missing fields take
/// Table 3's values) and how the net inputs are scaled. Net `i` (x, y, φ) is fed
/// `[eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i]`, divided by its input scales.
///
/// In a file, the settings' table (see [`AsmcRbfSettings`]) without `input_limit`: the
/// controller's anti-windup limit is the scenario's `input_limit`, which
/// building the controller puts in `settings` (whatever `settings.input_limit` holds);
/// `input_scale` is `"auto"` or the rows of `settings.input_scale`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AsmcRbfSpec {
    /// The network and adaptation settings.
    pub settings: AsmcRbfSettings<f64>,
    /// What each net input is divided by: the run's operating ranges (`"auto"`) or
    /// `settings.input_scale`.
    pub input_scale: InputScale,
}

impl AsmcRbfSpec {
    /// `settings` with its input scales, or with the run's operating ranges.
    pub fn new(settings: AsmcRbfSettings<f64>, input_scale: InputScale) -> Self {
        Self {
            settings,
            input_scale,
        }
    }
}

/// The input scales of [`AsmcRbfSpec`]: `"auto"` or one row of 5 per net.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InputScale {
    /// Derived from the run's operating ranges (see
    /// [`ValidScenario::input_ranges`](super::ValidScenario::input_ranges)); written `"auto"`.
    /// The settings' own `input_scale` is not used (and is read back as Table 3's 1).
    Auto,
    /// The settings' `input_scale`: row `i` divides net `i`'s inputs (the paper: 1, raw SI
    /// inputs).
    #[default]
    Fixed,
}

impl Serialize for AsmcRbfSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut out = s.serialize_struct("AsmcRbfSpec", data::without_input_limit().len())?;
        match self.input_scale {
            InputScale::Auto => self.settings.write(&mut out, &"auto")?,
            InputScale::Fixed => self
                .settings
                .write(&mut out, &data::net_rows(&self.settings.input_scale))?,
        }
        out.end()
    }
}

impl<'de> Deserialize<'de> for AsmcRbfSpec {
    /// The settings' fields (their reader), `input_scale` also `"auto"`, `input_limit` an
    /// unknown field; checked as they are read.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Table;
        impl<'de> serde::de::Visitor<'de> for Table {
            type Value = AsmcRbfSpec;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("struct AsmcRbfSpec")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<AsmcRbfSpec, A::Error> {
                let mut spec = AsmcRbfSpec::default();
                while let Some(key) = map.next_key_seed(data::Key(data::without_input_limit()))? {
                    match key {
                        "input_scale" => {
                            spec.input_scale = match map.next_value()? {
                                ScaleValue::Auto => InputScale::Auto,
                                ScaleValue::Rows(rows) => {
                                    spec.settings.input_scale = data::from_net_rows(&rows);
                                    InputScale::Fixed
                                }
                            }
                        }
                        _ => spec.settings.read(key, &mut map)?,
                    }
                }
                spec.settings.validate().map_err(serde::de::Error::custom)?;
                Ok(spec)
            }
        }
        d.deserialize_struct("AsmcRbfSpec", data::without_input_limit(), Table)
    }
}

/// An `input_scale` as given: `"auto"` or 3 rows of 5 numbers.
enum ScaleValue {
    Auto,
    Rows([[f64; NET_INPUTS]; 3]),
}

impl<'de> Deserialize<'de> for ScaleValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = ScaleValue;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("\"auto\" or 3 rows of 5 numbers")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ScaleValue, E> {
                if v == "auto" {
                    Ok(ScaleValue::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<ScaleValue, A::Error> {
                Deserialize::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(ScaleValue::Rows)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl ControllerSpec {
    /// The named presets, in the order of the docs (docs/getting-started.md): the paper's and
    /// SMC's, then the sliding-mode family's ([`SlidingModeSettings::presets`]).
    pub const PRESETS: [&'static str; 13] = [
        "asmc_rbf",
        "smc",
        "smc_no_model",
        "asmc_rbf_normalized",
        "super_twisting",
        "integral_smc",
        "terminal_smc",
        "nonsingular_terminal_smc",
        "fast_terminal_smc",
        "exponential_reaching_smc",
        "power_rate_smc",
        "eso_smc",
        "adaptive_gain_smc",
    ];

    /// A named preset: `asmc_rbf` (the paper, Table 3), `smc` (nominal model), `smc_no_model`
    /// (Â = 0), `asmc_rbf_normalized` (inputs scaled by their operating ranges, weights from
    /// zero, μ = 1000, σ = 0.01/s, projection onto ±100), or one of the sliding-mode family's
    /// (see [`SlidingModeSettings::presets`] for their gains and how they were chosen).
    pub fn preset(name: &str) -> Option<Self> {
        if let Some((_, s)) = SlidingModeSettings::presets()
            .into_iter()
            .find(|(n, _)| *n == name)
        {
            return Some(Self::SlidingMode(SlidingModeSpec::from(s)));
        }
        Some(match name {
            "asmc_rbf" => Self::AsmcRbf(AsmcRbfSpec::default()),
            "smc" => Self::Smc(SmcSpec {
                model: ModelCompensation::Nominal,
            }),
            "smc_no_model" => Self::Smc(SmcSpec {
                model: ModelCompensation::None,
            }),
            "asmc_rbf_normalized" => Self::AsmcRbf(AsmcRbfSpec::new(
                AsmcRbfSettings::normalized(SMatrix::repeat(1.0)),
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
            Self::SlidingMode(_) => "sliding_mode",
        }
    }

    /// The preset these settings are, if any (the family's presets share one kind).
    pub fn preset_name(&self) -> Option<&'static str> {
        Self::PRESETS
            .into_iter()
            .find(|n| Self::preset(n).as_ref() == Some(self))
    }

    /// Shape of one sample of the controller's adaptation state ([`Controller::adaptation`]):
    /// `[0]` for SMC, `[3, 5]` (nets × neurons) for ASMC-RBF, `[k, 3]` (the internal state's
    /// `k` vectors × axes x, y, φ: [`SlidingModeSpec::state_names`]) for the sliding-mode
    /// family, `[0]` when it keeps none.
    pub fn adaptation_shape(&self) -> &'static [usize] {
        match self {
            Self::Smc(_) => &[0],
            Self::AsmcRbf(_) => &[3, NEURONS],
            Self::SlidingMode(f) => f.adaptation_shape(),
        }
    }

    /// The names of the rows of [`ControllerSpec::adaptation_shape`]: `["W", "V", "Z"]` (the
    /// nets) for ASMC-RBF, the state vectors' for the family (`integral`, `twist_v`, `eso_z1`,
    /// `eso_z2`, `eta`), none for SMC.
    pub fn adaptation_names(&self) -> std::vec::Vec<&'static str> {
        match self {
            Self::Smc(_) => std::vec::Vec::new(),
            Self::AsmcRbf(_) => std::vec!["W", "V", "Z"],
            Self::SlidingMode(f) => f.state_names(),
        }
    }

    /// The names of the adaptation state's values, in the order of
    /// [`Controller::adaptation`] ([`ControllerSpec::adaptation_len`] of them): `W0` … `Z4` (net,
    /// neuron) for ASMC-RBF, `integral[0]` … `eta[2]` (vector, axis x, y, φ) for the family.
    pub fn adaptation_columns(&self) -> std::vec::Vec<std::string::String> {
        let names = self.adaptation_names();
        let per_row = self.adaptation_len() / names.len().max(1);
        let mut out = std::vec::Vec::with_capacity(self.adaptation_len());
        for name in names {
            for i in 0..per_row {
                out.push(match self {
                    Self::SlidingMode(_) => std::format!("{name}[{i}]"),
                    _ => std::format!("{name}{i}"),
                });
            }
        }
        out
    }

    /// Values of the adaptation state (the product of [`ControllerSpec::adaptation_shape`]).
    pub fn adaptation_len(&self) -> usize {
        self.adaptation_shape().iter().product()
    }

    /// The paths of the controller's per-axis gains in a scenario: `surface.lambda` and
    /// `surface.eta` for SMC and ASMC-RBF (and `controller.asmc_rbf.learning_rate`), the
    /// family's parts' gains for it ([`SlidingModeSpec::gain_paths`]).
    pub fn gain_paths(&self) -> std::vec::Vec<std::string::String> {
        let mut out: std::vec::Vec<std::string::String> = match self {
            Self::SlidingMode(f) => return f.gain_paths(),
            _ => ["surface.lambda", "surface.eta"].map(Into::into).to_vec(),
        };
        if let Self::AsmcRbf(_) = self {
            out.push("controller.asmc_rbf.learning_rate".into());
        }
        out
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
        if let Self::SlidingMode(f) = self {
            super::family::unused_surface(&surface)?;
            f.check_period(period).map_err(at)?;
        }
        if let Self::AsmcRbf(a) = self {
            // W ← W (1 − σT) + …: past σT = 1 the leakage overshoots zero every sample; the
            // e-modification's σₑ‖S‖T likewise, for a sliding variable of 1 m/s.
            let a = &a.settings;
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
                let input_scale = match (a.input_scale, ranges) {
                    (InputScale::Fixed, _) => a.settings.input_scale,
                    (InputScale::Auto, Some(r)) => r,
                    (InputScale::Auto, None) => SMatrix::repeat(1.0),
                };
                let settings = AsmcRbfSettings {
                    input_scale,
                    input_limit,
                    ..a.settings
                };
                AnyController::AsmcRbf(AsmcRbf::new(params, surface, settings).map_err(at)?)
            }
            // The family's surface is its own: the scenario's `surface` does not apply.
            Self::SlidingMode(f) => AnyController::SlidingMode(
                SlidingMode::new(params, f.settings(input_limit)).map_err(at)?,
            ),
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
    /// See [`SlidingMode`].
    SlidingMode(SlidingMode<f64>),
}

impl Controller<f64> for AnyController {
    #[inline]
    fn update(
        &mut self,
        t: f64,
        state: &State<f64>,
        heading: &crate::Heading<f64>,
        reference: &Reference<f64>,
        period: f64,
    ) -> Diagnostics<f64> {
        match self {
            Self::Smc(c) => c.update(t, state, heading, reference, period),
            Self::AsmcRbf(c) => c.update(t, state, heading, reference, period),
            Self::SlidingMode(c) => c.update(t, state, heading, reference, period),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Smc(c) => c.reset(),
            Self::AsmcRbf(c) => c.reset(),
            Self::SlidingMode(c) => c.reset(),
        }
    }

    #[inline]
    fn adaptation(&self) -> &[f64] {
        match self {
            Self::Smc(c) => c.adaptation(),
            Self::AsmcRbf(c) => c.adaptation(),
            Self::SlidingMode(c) => c.adaptation(),
        }
    }
}
