//! Scenarios as data: everything one closed-loop run needs, defined once here and read the same
//! way by Rust, Python (`to_dict`, `replace`, pickling), TOML files and the command line.
//!
//! A [`Scenario`] is plain serde data: each field once, with its unit and default in its doc
//! comment, named as the Python API and the files name it. [`Scenario::validate`] checks every
//! field once and returns a [`ValidScenario`], the only thing [`ValidScenario::run`] and
#![cfg_attr(feature = "parallel", doc = "[`run_batch`] accept.")]
#![cfg_attr(
    not(feature = "parallel"),
    doc = "`run_batch` (feature `parallel`) accept."
)]
//! Every way in — a dict, a TOML file, keyword overrides — goes through
//! [`Scenario::with`], so the rules of `docs/architecture.md` ("Override rules") hold for all:
//!
//! * a table merges into the current value key by key; a value that is not a table replaces it;
//! * a table with a key the current value does not have replaces it whole (an enum switching
//!   variant, e.g. `reference = {line = {...}}` over a circle); its missing fields take their
//!   defaults, and an unknown key is refused, naming it and listing the valid ones;
//! * `None` (a missing key in a file) unsets an optional field: every optional field defaults to
//!   `None`, so leaving a field out and setting it to `None` are the same, and round trips
//!   through dicts, pickles and TOML are exact;
//! * `controller = "smc_no_model"` (a string) is the named preset, settings and all.
//!
//! ```
//! use omnismc::scenario::{Input, Scenario};
//!
//! let sc = Scenario::paper("disturbance", "smc")?;
//! let short = sc.scenario().with(&Input::map([("t_end", Input::Float(1.0))]))?;
//! assert_eq!(short.scenario().t_end, 1.0);
//! let out = short.run(false)?;
//! assert!(out.error.is_none() && out.metrics.settling_time < 0.3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod batch;
mod buffers;
mod calibration;
mod columns;
mod controller;
mod cpu;
mod error;
mod family;
#[cfg(feature = "toml")]
mod files;
mod input;
mod isa;
mod lanes;
mod overrides;
mod parts;
mod plant;
mod precision;
mod prepare;
mod record;
mod reference;
mod run;
mod sensing;
mod sil;
mod step;
mod summary;
mod trace;
mod words;

use std::string::String;

use serde::{Deserialize, Serialize};

pub use buffers::Recorded;
pub use controller::{AnyController, AsmcRbfSpec, ControllerSpec, InputScale, SmcSpec};
pub use error::ParameterError;
pub use family::SlidingModeSpec;
/// `prefix.field`, or either alone when the other is empty (the API's paths).
pub fn join_path(prefix: &str, field: &str) -> String {
    error::join(prefix, field)
}
pub use batch::{check_precision, run_lanes};
#[cfg(feature = "parallel")]
pub use batch::{run_batch, BatchError};
pub use calibration::{calibration, lanes_path, Calibration, IsaSource, LanesPath};
pub use input::Input;
pub use isa::{env_isa, Isa, IsaError, ISA_ENV};
pub use overrides::patch;
pub use parts::{DisturbanceSpec, DriftSpec, NoiseSpec, SinusoidSpec};
pub use precision::{LaneSettings, Precision};
pub use prepare::{Feasibility, RunParts, DENSE_SAMPLES, TIGHT_MARGIN};
pub use record::RunControl;
pub use reference::{
    AnyReference, CircleSpec, FigureEightSpec, LineSpec, ReferenceSpec, SamplesSpec, WaypointsSpec,
};
pub use run::{Outcome, ValidScenario};
pub use sil::DEFAULT_ENCODER_BANDWIDTH;
pub use step::Stepper;
pub use trace::{Trace, MAX_TRACE_ROWS, TRACE_FIELDS};

use crate::controller::SlidingSurface;
use crate::metrics::MetricsSettings;
use crate::params::RobotParams;

/// Everything one closed-loop run needs. Settings only: running it does not change it.
/// Missing fields take the defaults given here (the paper's nominal scenario with its ASMC-RBF).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A name for reports and figures. Default `"nominal"`.
    pub name: String,
    /// Integration step `dt`, s (> 0). Default 1e-4.
    pub dt: f64,
    /// Duration, s (rounded to whole steps, at least one). Default 5.
    pub t_end: f64,
    /// Control period, s: a whole multiple of `dt`; the controller is sampled and its output
    /// held in between (zero-order hold). Default 1e-4 (every step).
    pub control_period: f64,
    /// Initial state `[x, y, φ, ẋ, ẏ, φ̇]` (m, m, rad, m/s, m/s, rad/s), each within
    /// `state_bound`; `None` (default): at rest on the reference's pose at t = 0.
    pub initial_state: Option<[f64; 6]>,
    /// The robot the controller believes in (its model). Default Table 1.
    pub params: RobotParams<f64>,
    /// The true plant at t = 0. Default Table 1.
    pub plant_params: RobotParams<f64>,
    /// Drift of the true plant's parameters in time; `None` (default): fixed.
    pub drift: Option<DriftSpec>,
    /// Additive disturbance on the accelerations; `None` (default): none.
    pub disturbance: Option<DisturbanceSpec>,
    /// Measurement noise on the pose; `None` (default): the controller sees the true state.
    pub noise: Option<NoiseSpec>,
    /// Seed of the run's random streams (the noise), in `[0, 2⁶³)`. Default 0.
    pub seed: u64,
    /// Sliding surface `S = ė + Λe` and reaching law `η ⊙ sw(S)`, shared by every controller
    /// here (all are sliding-mode controllers). Default Table 2: Λ = (25, 25, 58) 1/s,
    /// η = (20, 20, 20) m/s², m/s², rad/s², `sign` switching.
    pub surface: SlidingSurface<f64>,
    /// The controller: an algorithm and its settings. Default: the paper's ASMC-RBF (Table 3).
    pub controller: ControllerSpec,
    /// The reference trajectory. Default: the paper's circle (31).
    pub reference: ReferenceSpec,
    /// Metrics windows. Default: steady state from 2 s, settling band 6 mm.
    pub metrics: MetricsSettings,
    /// Keep every `record_every`-th step in the trace, and the last (≥ 1; metrics use every
    /// step). Default 10.
    pub record_every: u64,
    /// Divergence bound on every state component, SI units (> 0). Default 1e6.
    pub state_bound: f64,
    /// Wheel input saturation `|uᵢ| ≤ input_limit` in the loop (> 0; also the ASMC-RBF's
    /// anti-windup limit), input units; `None` (default): unlimited (the paper).
    pub input_limit: Option<f64>,
    /// Wheel input rate limit, input units per second (> 0); `None` (default): unlimited.
    pub rate_limit: Option<f64>,
    /// Software in the loop: computation delay, s. Each control sample's output takes effect
    /// this long after the sample (≥ 0, a whole multiple of `dt`, at most `control_period`);
    /// `None` (default): at once.
    pub compute_delay: Option<f64>,
    /// Software in the loop: wheel encoders of this many counts per revolution (≥ 1). The
    /// controller's velocities are then estimated from the quantised wheel angles by an
    /// [`EncoderObserver`](crate::EncoderObserver), as firmware does; `None` (default): the
    /// velocities are measured exactly.
    pub encoder_resolution: Option<u32>,
    /// The encoder observer's bandwidth, rad/s (> 0; only with `encoder_resolution`); `None`
    /// (default): 1000 rad/s (chosen for 1 kHz sampling of 4096-count encoders: docs/firmware.md's
    /// software-in-the-loop study).
    pub encoder_bandwidth: Option<f64>,
    /// Software in the loop: the measured yaw wrapped to (−π, π], as an IMU reports it.
    /// Default false.
    pub heading_wrap: bool,
    /// Software in the loop: PWM resolution, steps per polarity (≥ 1; needs `input_limit`).
    /// The delivered inputs are quantised to whole multiples of `input_limit / pwm_resolution`;
    /// `None` (default): continuous.
    pub pwm_resolution: Option<u32>,
    /// Software in the loop: probability in [0, 1) that a control sample's measurement is
    /// lost. The controller then gets NaN and holds its last output (seeded by `seed`);
    /// `None` (default): none lost.
    pub sensor_dropout: Option<f64>,
}

impl Default for Scenario {
    /// The paper's nominal scenario with its ASMC-RBF: Table 1 plant and model, Tables 2–3
    /// gains, circle (31), dt = 1e-4 s, 5 s, controller every step, at rest on (0.3, 0, 0).
    fn default() -> Self {
        Self {
            name: String::from("nominal"),
            dt: 1e-4,
            t_end: 5.0,
            control_period: 1e-4,
            initial_state: None,
            params: RobotParams::table1(),
            plant_params: RobotParams::table1(),
            drift: None,
            disturbance: None,
            noise: None,
            seed: 0,
            surface: SlidingSurface::paper(),
            controller: ControllerSpec::default(),
            reference: ReferenceSpec::default(),
            metrics: MetricsSettings::default(),
            record_every: 10,
            state_bound: 1e6,
            input_limit: None,
            rate_limit: None,
            compute_delay: None,
            encoder_resolution: None,
            encoder_bandwidth: None,
            heading_wrap: false,
            pwm_resolution: None,
            sensor_dropout: None,
        }
    }
}

/// The paper's scenario names, in the order of its figures.
pub const PAPER_SCENARIOS: [&str; 4] = ["nominal", "disturbance", "varying", "noise"];

impl Scenario {
    /// One of [`PAPER_SCENARIOS`] with the controller preset `controller` (one of
    /// [`ControllerSpec::PRESETS`]). The paper gives values only for the nominal one; the
    /// choices are documented in docs/paper.md's "The scenarios" section:
    ///
    /// * `nominal`: as [`Scenario::default`].
    /// * `disturbance`: `D_f = [3 sin(πt), 3 cos(πt), sin(2πt)]` (m/s², m/s², rad/s²).
    /// * `varying`: the true plant drifts from Table 1 to mass × 1.2, friction × 1.25, body
    ///   inertia × 1.1 linearly over 1 s to 3 s, the controller keeping the Table 1 model.
    /// * `noise`: band-limited white noise of power 0.001 on the measured pose, held 0.1 s
    ///   (Simulink's default sample time), seed 0.
    pub fn paper(name: &str, controller: &str) -> Result<ValidScenario, ParameterError> {
        let controller = ControllerSpec::preset(controller).ok_or_else(|| {
            ParameterError::new("controller", Input::from(controller), preset_list())
        })?;
        let mut s = Self {
            name: String::from(name),
            controller,
            ..Self::default()
        };
        match name {
            "nominal" => {}
            "disturbance" => {
                s.disturbance = Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
                    offset: [0.0; 3],
                    amplitude: [3.0, 3.0, 1.0],
                    frequency: [0.5, 0.5, 1.0],
                    phase: [0.0, core::f64::consts::FRAC_PI_2, 0.0],
                }))
            }
            "varying" => {
                let target = RobotParams::table1()
                    .scaled(1.2, 1.25, 1.1)
                    .map_err(|e| ParameterError::at("drift.target", e))?;
                s.drift = Some(DriftSpec {
                    target,
                    start: 1.0,
                    duration: 2.0,
                })
            }
            "noise" => {
                s.noise = Some(NoiseSpec {
                    power: 0.001,
                    sample_time: 0.1,
                })
            }
            _ => {
                return Err(ParameterError::new(
                    "scenario",
                    Input::from(name),
                    std::format!("one of {PAPER_SCENARIOS:?}"),
                ))
            }
        }
        s.validate()
    }

    /// This scenario with `patch` applied by the override rules of the module documentation,
    /// validated as a whole. `patch` must be a table of scenario fields.
    pub fn with(&self, patch: &Input) -> Result<ValidScenario, ParameterError> {
        overrides::apply(self, patch)?.validate()
    }

    /// A scenario from a table of fields (missing fields take their defaults), validated.
    pub fn from_input(fields: &Input) -> Result<ValidScenario, ParameterError> {
        Self::default().with(fields)
    }

    /// Every field as a generic value (`None` fields as `Null`): what Python's `to_dict` shows.
    pub fn to_value(&self) -> serde_json::Value {
        // A scenario is plain data with string keys: serialising it cannot fail.
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}

impl ValidScenario {
    /// [`Scenario::with`] on this scenario's settings: the same result, validated faster when
    /// the patch leaves the reference and the horizon as they are (their check is not repeated).
    pub fn with(&self, patch: &Input) -> Result<ValidScenario, ParameterError> {
        overrides::apply(&self.scenario, patch)?.validate_after(Some(self))
    }
}

fn preset_list() -> String {
    std::format!("one of {:?}", ControllerSpec::PRESETS)
}

#[cfg(feature = "toml")]
impl Scenario {
    /// A scenario from TOML text: the fields at the top level, the same rules as
    /// [`Scenario::from_input`] (a missing field takes its default, a typo is refused).
    pub fn from_toml(text: &str) -> Result<ValidScenario, ParameterError> {
        let (scenario, _) = Self::from_toml_with(text, &[])?;
        Ok(scenario)
    }

    /// As [`Scenario::from_toml`], with the top-level tables named in `extra` (e.g. a sweep's
    /// settings) taken out first and returned beside it.
    pub fn from_toml_with(
        text: &str,
        extra: &[&str],
    ) -> Result<(ValidScenario, std::vec::Vec<(String, Input)>), ParameterError> {
        let mut fields = files::parse_toml(text)?;
        let mut taken = std::vec::Vec::new();
        if let Input::Map(entries) = &mut fields {
            entries.retain(|(k, v)| {
                let keep = !extra.contains(&k.as_str());
                if !keep {
                    taken.push((k.clone(), v.clone()));
                }
                keep
            });
        }
        Ok((Self::from_input(&fields)?, taken))
    }

    /// The scenario as TOML (`None` fields left out: they are the defaults), followed by the
    /// `extra` top-level tables; [`Scenario::from_toml_with`] reads it back equal.
    pub fn to_toml_with(&self, extra: &[(String, Input)]) -> Result<String, ParameterError> {
        files::write_toml(self, extra)
    }

    /// The scenario as TOML; [`Scenario::from_toml`] reads it back equal.
    pub fn to_toml(&self) -> String {
        // Every number of a valid scenario is finite and every integer fits TOML's i64.
        self.to_toml_with(&[]).unwrap_or_default()
    }
}
