//! Scenarios as data: everything a run needs, defined once here for Rust and Python, with the
//! paper's four set-ups (nominal, disturbance, parameter drift, measurement noise).

use std::string::String;
use std::vec::Vec;

use nalgebra::Vector3;

use crate::controller::{
    AsmcRbf, AsmcRbfSettings, Controller, Diagnostics, ModelCompensation, SlidingSurface, Smc,
    NEURONS,
};
use crate::error::{check, Error, Expected};
use crate::metrics::{Metrics, MetricsRecorder, MetricsSettings};
use crate::noise::PoseNoise;
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::sim::{ClosedLoop, Dynamics, PerfectSensor, Recorder, Sample, Sensor, SimConfig};
use crate::spline::{SampledReference, Waypoints};
use crate::trajectory::{Circle, FigureEight, Line, Reference, Trajectory};

/// The reference of a scenario: one of the built-in trajectories or data.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSpec {
    /// The paper's circle (31), generalised.
    Circle(Circle<f64>),
    /// A straight line at constant velocity.
    Line(Line<f64>),
    /// A figure-eight.
    FigureEight(FigureEight<f64>),
    /// Waypoints with a minimum-jerk time law.
    Waypoints(Waypoints),
    /// User samples through a natural cubic spline.
    Samples(SampledReference),
}

impl ReferenceSpec {
    /// The names of the kinds, as the Python API spells them.
    pub const KINDS: [&'static str; 5] = ["circle", "line", "figure_eight", "waypoints", "samples"];

    /// This reference's kind name.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Circle(_) => "circle",
            Self::Line(_) => "line",
            Self::FigureEight(_) => "figure_eight",
            Self::Waypoints(_) => "waypoints",
            Self::Samples(_) => "samples",
        }
    }
}

impl Trajectory<f64> for ReferenceSpec {
    #[inline]
    fn sample(&self, t: f64) -> Reference<f64> {
        match self {
            Self::Circle(c) => c.sample(t),
            Self::Line(l) => l.sample(t),
            Self::FigureEight(f) => f.sample(t),
            Self::Waypoints(w) => w.sample(t),
            Self::Samples(s) => s.sample(t),
        }
    }
}

/// Which controller a scenario runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// The paper's ASMC-RBF.
    AsmcRbf,
    /// Classical SMC compensating the nominal `A` of the controller's model.
    Smc,
    /// Classical SMC with `Â = 0`.
    SmcNoModel,
    /// ASMC-RBF with each net input scaled by its operating range, σ-modification and
    /// projection ([`AsmcRbfSettings::normalized`]).
    AsmcRbfNormalized,
}

impl ControllerKind {
    /// The names accepted by [`ControllerKind::from_name`], in the order of the variants.
    pub const NAMES: [&'static str; 4] = ["asmc_rbf", "smc", "smc_no_model", "asmc_rbf_normalized"];

    /// The kind of a name in [`ControllerKind::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "asmc_rbf" => Some(Self::AsmcRbf),
            "smc" => Some(Self::Smc),
            "smc_no_model" => Some(Self::SmcNoModel),
            "asmc_rbf_normalized" => Some(Self::AsmcRbfNormalized),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::AsmcRbf => "asmc_rbf",
            Self::Smc => "smc",
            Self::SmcNoModel => "smc_no_model",
            Self::AsmcRbfNormalized => "asmc_rbf_normalized",
        }
    }

    /// The name used in tables and figures.
    pub fn label(&self) -> &'static str {
        match self {
            Self::AsmcRbf => "ASMC-RBF",
            Self::Smc => "SMC",
            Self::SmcNoModel => "SMC (no model)",
            Self::AsmcRbfNormalized => "ASMC-RBF (normalised)",
        }
    }
}

/// A disturbance on the accelerations, per axis `[x, y, φ]`:
/// `dᵢ(t) = offsetᵢ + amplitudeᵢ · sin(2π frequencyᵢ t + phaseᵢ)` (m/s², rad/s²; Hz; rad).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DisturbanceSpec {
    /// Constant part, m/s², m/s², rad/s².
    pub offset: [f64; 3],
    /// Sinusoid amplitude, same units.
    pub amplitude: [f64; 3],
    /// Sinusoid frequency, Hz (≥ 0).
    pub frequency: [f64; 3],
    /// Sinusoid phase, rad.
    pub phase: [f64; 3],
}

impl DisturbanceSpec {
    /// The disturbance at time `t`, s.
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        Vector3::from_iterator(
            self.offset
                .iter()
                .zip(&self.amplitude)
                .zip(&self.frequency)
                .zip(&self.phase)
                .map(|(((o, a), f), p)| o + a * (core::f64::consts::TAU * f * t + p).sin()),
        )
    }

    /// Whether it is identically zero.
    pub fn is_zero(&self) -> bool {
        self.offset
            .iter()
            .chain(self.amplitude.iter())
            .all(|v| *v == 0.0)
    }

    fn validate(&self) -> Result<(), Error> {
        for (((o, a), f), p) in self
            .offset
            .iter()
            .zip(&self.amplitude)
            .zip(&self.frequency)
            .zip(&self.phase)
        {
            check("disturbance.offset", *o, Expected::Finite)?;
            check("disturbance.amplitude", *a, Expected::Finite)?;
            check("disturbance.frequency", *f, Expected::NonNegative)?;
            check("disturbance.phase", *p, Expected::Finite)?;
        }
        Ok(())
    }
}

/// The true plant's parameters drifting in time: from `Scenario::plant_params` to `target`,
/// linearly over `[start, start + duration]`, then held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterDrift {
    /// Parameters at the end of the drift.
    pub target: RobotParams<f64>,
    /// Drift start, s (≥ 0).
    pub start: f64,
    /// Drift duration, s (≥ 0; 0 is a step change).
    pub duration: f64,
}

/// Everything one closed-loop run needs. Settings only: running it does not change it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// A name for reports.
    pub name: String,
    /// The controller.
    pub controller: ControllerKind,
    /// Integration step, s.
    pub dt: f64,
    /// Duration, s.
    pub t_end: f64,
    /// Control period, s (a whole multiple of `dt`).
    pub control_period: f64,
    /// Initial state `[x, y, φ, ẋ, ẏ, φ̇]`; `None`: at rest on the reference's start pose.
    pub initial_state: Option<[f64; 6]>,
    /// The robot the controller believes in (its model).
    pub params: RobotParams<f64>,
    /// The true plant at `t = 0`.
    pub plant_params: RobotParams<f64>,
    /// Optional drift of the true plant's parameters.
    pub drift: Option<ParameterDrift>,
    /// Additive disturbance on the accelerations.
    pub disturbance: DisturbanceSpec,
    /// Measurement-noise power on the pose (0 = none), see [`PoseNoise`].
    pub noise_power: f64,
    /// Hold time of the noise, s.
    pub noise_sample_time: f64,
    /// Seed of the noise stream.
    pub seed: u64,
    /// Sliding surface and reaching law.
    pub surface: SlidingSurface<f64>,
    /// RBF network and adaptation (used by `asmc_rbf` and `asmc_rbf_normalized`).
    pub asmc: AsmcRbfSettings<f64>,
    /// Replace `asmc.input_scale` at run time by [`Scenario::input_ranges`] (the default of
    /// `asmc_rbf_normalized`; an explicit `input_scale` turns it off).
    pub derive_input_scale: bool,
    /// The reference.
    pub reference: ReferenceSpec,
    /// Metrics windows.
    pub metrics: MetricsSettings,
    /// Keep every `record_every`-th step in the trace (≥ 1; metrics use every step).
    pub record_every: u64,
    /// Divergence bound on every state component (SI units).
    pub state_bound: f64,
    /// Wheel input saturation `|uᵢ| ≤ input_limit` in the loop (also the ASMC-RBF's
    /// anti-windup limit); `None`: unlimited (the paper).
    pub input_limit: Option<f64>,
    /// Wheel input rate limit, input units per second; `None`: unlimited (the paper).
    pub rate_limit: Option<f64>,
}

/// The most rows a recorded trace may have (37 `f64` a row: about 3 GB).
pub const MAX_TRACE_ROWS: u64 = 10_000_000;

/// The paper's scenario names, in the order of its figures.
pub const PAPER_SCENARIOS: [&str; 4] = ["nominal", "disturbance", "varying", "noise"];

impl Scenario {
    /// The paper's nominal scenario for `controller`: Table 1 plant and model, Tables 2–3 gains,
    /// circle (31), dt = 1e-4 s, 5 s, controller every step, at rest on (0.3, 0, 0).
    pub fn nominal(controller: ControllerKind) -> Self {
        Self {
            name: String::from("nominal"),
            controller,
            dt: 1e-4,
            t_end: 5.0,
            control_period: 1e-4,
            initial_state: None,
            params: RobotParams::table1(),
            plant_params: RobotParams::table1(),
            drift: None,
            disturbance: DisturbanceSpec::default(),
            noise_power: 0.0,
            noise_sample_time: 0.1,
            seed: 0,
            surface: SlidingSurface::paper(),
            asmc: Self::preset(controller),
            derive_input_scale: controller == ControllerKind::AsmcRbfNormalized,
            reference: ReferenceSpec::Circle(Circle::paper()),
            metrics: MetricsSettings::default(),
            record_every: 10,
            state_bound: 1e6,
            input_limit: None,
            rate_limit: None,
        }
    }

    /// The initial state: `initial_state`, or at rest on the reference's pose at t = 0.
    pub fn start_state(&self) -> [f64; 6] {
        self.initial_state.unwrap_or_else(|| {
            let p = self.reference.sample(0.0).position;
            [p.x, p.y, p.z, 0.0, 0.0, 0.0]
        })
    }

    /// The RBF settings a controller kind starts from: Table 3, or the normalised preset.
    pub fn preset(controller: ControllerKind) -> AsmcRbfSettings<f64> {
        match controller {
            ControllerKind::AsmcRbfNormalized => {
                AsmcRbfSettings::normalized(nalgebra::SMatrix::repeat(1.0))
            }
            _ => AsmcRbfSettings::paper(),
        }
    }

    /// Switches the controller; switching between the paper's and the normalised ASMC-RBF
    /// also switches their RBF presets.
    pub fn set_controller(&mut self, controller: ControllerKind) {
        let normalized = ControllerKind::AsmcRbfNormalized;
        if (controller == normalized) != (self.controller == normalized) {
            self.asmc = Self::preset(controller);
            self.derive_input_scale = controller == normalized;
        }
        self.controller = controller;
    }

    /// Operating ranges of the net inputs over the run, column `i` for axis `i`:
    /// `[e, ė, β_d, β̇_d, β̈_d]` ranges. The errors' are fixed at 1 cm (0.01 rad) and 10 cm/s
    /// (0.1 rad/s), the tracking band the controller should work in; the reference's are the
    /// largest magnitudes it takes on `[0, t_end]` (sampled at 2001 points; 1 where it is
    /// identically 0).
    pub fn input_ranges(&self) -> nalgebra::SMatrix<f64, 5, 3> {
        let mut peak = nalgebra::SMatrix::<f64, 3, 3>::zeros();
        for k in 0..=2000u32 {
            let r = self.reference.sample(self.t_end * f64::from(k) / 2000.0);
            let sample = nalgebra::Matrix3::from_columns(&[r.position, r.velocity, r.acceleration]);
            peak = peak.sup(&sample.abs());
        }
        let peak = peak.map(|v| if v > 1e-9 { v } else { 1.0 });
        nalgebra::SMatrix::<f64, 5, 3>::from_rows(&[
            nalgebra::RowVector3::repeat(0.01),
            nalgebra::RowVector3::repeat(0.1),
            peak.column(0).transpose(),
            peak.column(1).transpose(),
            peak.column(2).transpose(),
        ])
    }

    /// The feed-forward input the reference needs on the controller's model,
    /// `u_ff = B(φ_d)⁻¹ (β̈_d − A(φ̇_d) β̇_d)`, sampled at 2001 points over `[0, t_end]`: its
    /// peak magnitude and peak rate (finite differences). A limit below these cannot be met
    /// by any controller once on the reference.
    pub fn feedforward(&self) -> Feedforward {
        let model = Plant::new(self.params);
        let n = 2000u32;
        let h = self.t_end / f64::from(n);
        let mut out = Feedforward::default();
        let mut previous: Option<Vector3<f64>> = None;
        for k in 0..=n {
            let r = self.reference.sample(h * f64::from(k));
            let v = r.acceleration - model.a_matrix(r.velocity.z) * r.velocity;
            let u = model.solve_input(r.position.z, &v);
            out.peak_input = out.peak_input.max(u.amax());
            if let Some(p) = previous {
                out.peak_rate = out.peak_rate.max((u - p).amax() / h);
            }
            previous = Some(u);
        }
        out
    }

    /// One of [`PAPER_SCENARIOS`] (the paper gives no values for any but the nominal one; the
    /// choices are documented in the README's "Scenarios" section):
    ///
    /// * `nominal`: as [`Scenario::nominal`].
    /// * `disturbance`: `D_f = [3 sin(πt), 3 cos(πt), sin(2πt)]` (m/s², m/s², rad/s²).
    /// * `varying`: the true plant drifts from Table 1 to mass × 1.2, friction × 1.25, body
    ///   inertia × 1.1 linearly over 1 s to 3 s, the controller keeping the Table 1 model.
    /// * `noise`: band-limited white noise of power 0.001 on the measured pose, held 0.1 s
    ///   (Simulink's default sample time), seed 0.
    pub fn paper(name: &str, controller: ControllerKind) -> Option<Self> {
        let mut s = Self::nominal(controller);
        match name {
            "nominal" => {}
            "disturbance" => {
                s.disturbance = DisturbanceSpec {
                    offset: [0.0; 3],
                    amplitude: [3.0, 3.0, 1.0],
                    frequency: [0.5, 0.5, 1.0],
                    phase: [0.0, core::f64::consts::FRAC_PI_2, 0.0],
                };
            }
            "varying" => {
                s.drift = Some(ParameterDrift {
                    target: RobotParams::table1().scaled(1.2, 1.25, 1.1).ok()?,
                    start: 1.0,
                    duration: 2.0,
                });
            }
            "noise" => {
                s.noise_power = 0.001;
                s.noise_sample_time = 0.1;
            }
            _ => return None,
        }
        s.name = String::from(name);
        Some(s)
    }

    /// Checks every setting and returns the run's timing.
    pub fn validate(&self) -> Result<SimConfig<f64>, Error> {
        let config = SimConfig::new(self.dt, self.t_end, self.control_period)?
            .with_state_bound(self.state_bound)?
            .with_actuator_limits(self.input_limit, self.rate_limit)?;
        const NAMES: [&str; 6] = [
            "initial_state[0]",
            "initial_state[1]",
            "initial_state[2]",
            "initial_state[3]",
            "initial_state[4]",
            "initial_state[5]",
        ];
        for (name, v) in NAMES.iter().zip(self.start_state().iter()) {
            check(name, *v, Expected::Finite)?;
            if v.abs() > self.state_bound {
                return Err(Error::InvalidParameter {
                    field: name,
                    value: *v,
                    expected: Expected::WithinStateBound,
                });
            }
        }
        if let Some(d) = &self.drift {
            check("drift.start", d.start, Expected::NonNegative)?;
            check("drift.duration", d.duration, Expected::NonNegative)?;
        }
        self.disturbance.validate()?;
        PoseNoise::new(self.noise_power, self.noise_sample_time, self.seed)?;
        self.surface.validate()?;
        self.asmc.validate()?;
        self.metrics.validate()?;
        let limited = self.input_limit.is_some() || self.rate_limit.is_some();
        let ff = if limited {
            self.feedforward()
        } else {
            Feedforward::default()
        };
        if let Some(limit) = self.input_limit {
            if ff.peak_input > limit {
                return Err(Error::InvalidParameter {
                    field: "input_limit",
                    value: limit,
                    expected: Expected::Feasible,
                });
            }
        }
        if let Some(limit) = self.rate_limit {
            if ff.peak_rate > limit {
                return Err(Error::InvalidParameter {
                    field: "rate_limit",
                    value: limit,
                    expected: Expected::Feasible,
                });
            }
        }
        if self.record_every == 0 {
            return Err(Error::InvalidParameter {
                field: "record_every",
                value: 0.0,
                expected: Expected::Positive,
            });
        }
        Ok(config)
    }

    /// Runs the scenario, recording the trace (every `record_every`-th step and the last) and
    /// the metrics (every step). A divergence ends the run early: the outcome then holds the
    /// partial trace and the error.
    pub fn run(&self) -> Result<Outcome, Error> {
        self.run_with(true)
    }

    /// As [`Scenario::run`]; with `trace = false` only the metrics are kept (about 300 bytes
    /// a run).
    pub fn run_with(&self, trace: bool) -> Result<Outcome, Error> {
        let config = self.validate()?;
        let rows = (config.steps() / self.record_every.max(1)).saturating_add(2);
        if trace && rows > MAX_TRACE_ROWS {
            return Err(Error::InvalidParameter {
                field: "record_every",
                value: self.record_every as f64,
                expected: Expected::TraceFits,
            });
        }
        let capacity = if trace { rows as usize } else { 0 };
        let mut rec = RunRecorder {
            metrics: MetricsRecorder::new(self.metrics, self.dt)?,
            trace: Trace::with_capacity(capacity),
            every: if trace { self.record_every } else { 0 },
            to_record: 0,
            last: config.steps(),
        };
        let plant = ScenarioPlant::new(self);
        let x0 = State::from(self.start_state());
        let controller = AnyController::new(self)?;
        let result = if self.noise_power > 0.0 {
            let sensor = PoseNoise::new(self.noise_power, self.noise_sample_time, self.seed)?;
            run_loop(
                plant,
                controller,
                &self.reference,
                sensor,
                &x0,
                &config,
                &mut rec,
            )
        } else {
            run_loop(
                plant,
                controller,
                &self.reference,
                PerfectSensor,
                &x0,
                &config,
                &mut rec,
            )
        };
        Ok(Outcome {
            metrics: rec.metrics.metrics(),
            trace: rec.trace,
            error: result.err(),
        })
    }
}

/// Runs every scenario on a rayon pool of `threads` threads (`None`: one per core), results in
/// input order. Each run is independent and deterministic, so the results are bit-identical to
/// running the scenarios one by one, whatever the thread count.
#[cfg(feature = "parallel")]
pub fn run_batch(
    scenarios: &[Scenario],
    threads: Option<usize>,
    trace: bool,
) -> Result<Vec<Result<Outcome, Error>>, rayon::ThreadPoolBuildError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    Ok(pool.install(|| scenarios.par_iter().map(|s| s.run_with(trace)).collect()))
}

fn run_loop<S: Sensor<f64>>(
    plant: ScenarioPlant,
    controller: AnyController,
    reference: &ReferenceSpec,
    sensor: S,
    x0: &State<f64>,
    config: &SimConfig<f64>,
    rec: &mut RunRecorder,
) -> Result<State<f64>, Error> {
    ClosedLoop {
        plant,
        controller,
        reference,
        sensor,
    }
    .run(x0, config, rec)
}

/// What a reference asks of the actuators ([`Scenario::feedforward`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Feedforward {
    /// `max |u_ff,i|` over the run, input units.
    pub peak_input: f64,
    /// `max |du_ff,i/dt|`, input units per second.
    pub peak_rate: f64,
}

/// The result of [`Scenario::run`].
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The recorded trace (empty in summary-only runs).
    pub trace: Trace,
    /// Metrics over every step run.
    pub metrics: Metrics,
    /// Why the run stopped early, if it did.
    pub error: Option<Error>,
}

/// A recorded run, row-major: row `k` of a field with `m` columns is `[k·m, (k+1)·m)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time, s (N).
    pub t: Vec<f64>,
    /// True state `[x, y, φ, ẋ, ẏ, φ̇]` (N × 6).
    pub state: Vec<f64>,
    /// Reference `β_d` (N × 3).
    pub reference: Vec<f64>,
    /// True tracking error `β − β_d` (N × 3).
    pub error: Vec<f64>,
    /// Input in force (N × 3).
    pub control: Vec<f64>,
    /// Sliding variable at the latest control sample (N × 3).
    pub sliding: Vec<f64>,
    /// Model estimate `[f1, f2, f3]` (N × 3).
    pub estimate: Vec<f64>,
    /// RBF weights, for each row the columns `W, V, Z` one after the other (N × 3 × 5).
    pub weights: Vec<f64>,
}

impl Trace {
    fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            state: Vec::with_capacity(6 * n),
            reference: Vec::with_capacity(3 * n),
            error: Vec::with_capacity(3 * n),
            control: Vec::with_capacity(3 * n),
            sliding: Vec::with_capacity(3 * n),
            estimate: Vec::with_capacity(3 * n),
            weights: Vec::with_capacity(3 * NEURONS * n),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn push(&mut self, s: &Sample<'_, f64>) {
        self.t.push(s.t);
        self.state.extend_from_slice(s.state.as_slice());
        self.reference
            .extend_from_slice(s.reference.position.as_slice());
        self.error.extend_from_slice(s.error().as_slice());
        let d = &s.diagnostics;
        self.control.extend_from_slice(d.u.as_slice());
        self.sliding.extend_from_slice(d.sliding.as_slice());
        self.estimate.extend_from_slice(d.estimate.as_slice());
        // Column-major storage: W, then V, then Z.
        self.weights.extend_from_slice(d.weights.as_slice());
    }
}

struct RunRecorder {
    metrics: MetricsRecorder,
    trace: Trace,
    every: u64,
    to_record: u64,
    last: u64,
}

impl Recorder<f64> for RunRecorder {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.metrics.record(sample);
        if self.every == 0 {
            return;
        }
        // Steps arrive in order from 0: a countdown instead of a division per step.
        if self.to_record == 0 || sample.step == self.last {
            self.trace.push(sample);
        }
        self.to_record = if self.to_record == 0 {
            self.every.saturating_sub(1)
        } else {
            self.to_record.saturating_sub(1)
        };
    }
}

/// The scenario's true plant: fixed or drifting parameters, plus the disturbance.
#[derive(Clone, Copy, Debug)]
struct ScenarioPlant {
    initial: Plant<f64>,
    drift: Option<(ParameterDrift, Plant<f64>)>,
    disturbance: DisturbanceSpec,
    disturbed: bool,
}

impl ScenarioPlant {
    fn new(s: &Scenario) -> Self {
        Self {
            initial: Plant::new(s.plant_params),
            drift: s.drift.map(|d| (d, Plant::new(d.target))),
            disturbance: s.disturbance,
            disturbed: !s.disturbance.is_zero(),
        }
    }
}

impl Dynamics<f64> for ScenarioPlant {
    #[inline]
    fn derivative(&self, t: f64, x: &State<f64>, u: &Vector3<f64>) -> State<f64> {
        let d = if self.disturbed {
            self.disturbance.at(t)
        } else {
            Vector3::zeros()
        };
        match &self.drift {
            Some((drift, target)) if t >= drift.start => {
                if t >= drift.start + drift.duration {
                    target.derivative(x, u, &d)
                } else {
                    let s = (t - drift.start) / drift.duration;
                    Plant::new(self.initial.params().lerp(target.params(), s)).derivative(x, u, &d)
                }
            }
            _ => self.initial.derivative(x, u, &d),
        }
    }

    #[inline]
    fn rk4_step(&self, t: f64, x: &State<f64>, u: &Vector3<f64>, h: f64) -> State<f64> {
        let dist = |tt: f64, _: &State<f64>| {
            if self.disturbed {
                self.disturbance.at(tt)
            } else {
                Vector3::zeros()
            }
        };
        match &self.drift {
            // Parameters change within the step: the generic RK4 on the drifting derivative.
            Some((drift, _)) if t + h > drift.start && t < drift.start + drift.duration => {
                crate::integrate::rk4_step(|tt, xx| self.derivative(tt, xx, u), t, x, h)
            }
            Some((drift, target)) if t >= drift.start + drift.duration => {
                target.rk4_step(t, x, u, h, dist)
            }
            _ => self.initial.rk4_step(t, x, u, h, dist),
        }
    }
}

/// One of the scenario's controllers, dispatched statically (built once per run, so the size
/// difference of the variants costs nothing).
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)]
enum AnyController {
    Smc(Smc<f64>),
    AsmcRbf(AsmcRbf<f64>),
}

impl AnyController {
    fn new(s: &Scenario) -> Result<Self, Error> {
        Ok(match s.controller {
            ControllerKind::AsmcRbf | ControllerKind::AsmcRbfNormalized => {
                let mut settings = s.asmc;
                settings.input_limit = s.input_limit;
                if s.derive_input_scale {
                    settings.input_scale = s.input_ranges();
                }
                Self::AsmcRbf(AsmcRbf::new(s.params, s.surface, settings)?)
            }
            ControllerKind::Smc => {
                Self::Smc(Smc::new(s.params, s.surface, ModelCompensation::Nominal)?)
            }
            ControllerKind::SmcNoModel => {
                Self::Smc(Smc::new(s.params, s.surface, ModelCompensation::None)?)
            }
        })
    }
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

    fn reset(&mut self) {
        match self {
            Self::Smc(c) => c.reset(),
            Self::AsmcRbf(c) => c.reset(),
        }
    }
}
