//! A validated scenario and its runs: the true plant, the controller, the sensor, the trace.

use std::string::ToString;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::vec::Vec;

use nalgebra::{Matrix3, RowVector3, SMatrix, Vector3};

use super::{controller::AnyController, parts::DisturbanceSpec, reference::AnyReference};
use super::{Input, ParameterError, Scenario};
use crate::controller::{Controller, NET_INPUTS};
use crate::error::{Error, Expected};
use crate::metrics::{Metrics, MetricsRecorder};
use crate::noise::PoseNoise;
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::sim::{ClosedLoop, Dynamics, PerfectSensor, Recorder, Sample, SimConfig, CHECK_EVERY};
use crate::trajectory::Trajectory;

/// The most rows a recorded trace may have (about 3 GB at 37 `f64` a row).
pub const MAX_TRACE_ROWS: u64 = 10_000_000;

/// A limit whose margin over the feed-forward's need is below this leaves little for feedback
/// (Python warns with `FeasibilityWarning`).
pub const TIGHT_MARGIN: f64 = 1.25;

/// What a caller sees of runs under way and how it stops them: shared between threads (the
/// Python binding's Ctrl-C watcher sets `stop`; runs add their steps to `steps`).
#[derive(Debug)]
pub struct RunControl {
    stop: AtomicBool,
    steps: AtomicU64,
    check_every: u64,
}

impl Default for RunControl {
    fn default() -> Self {
        Self {
            stop: AtomicBool::new(false),
            steps: AtomicU64::new(0),
            check_every: CHECK_EVERY,
        }
    }
}

impl RunControl {
    /// A control its runs read at every step: for runs whose callbacks may ask to stop (a
    /// user's Python code), so that nothing runs past the request.
    pub fn every_step() -> Self {
        Self {
            check_every: 1,
            ..Self::default()
        }
    }

    /// Asks every run using this control to stop ([`Error::Interrupted`]) within
    /// [`CHECK_EVERY`] steps.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether [`RunControl::stop`] was called.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Integration steps done so far by the runs using this control (counted in blocks of
    /// [`CHECK_EVERY`]).
    pub fn steps_done(&self) -> u64 {
        self.steps.load(Ordering::Relaxed)
    }

    /// Counts `n` more steps done.
    pub fn add_steps(&self, n: u64) {
        self.steps.fetch_add(n, Ordering::Relaxed);
    }
}

/// What a reference asks of the actuators: the feed-forward `u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)`,
/// on the controller's model and on the true plant. Sampled at every control period over the
/// first [`DENSE_SAMPLES`] periods and at as many more instants spread over the whole run (a
/// Kronecker sequence, so that a periodic reference is seen at all its phases however long the
/// run); the rate is the change over one control period, which is what a rate limit bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Feasibility {
    /// `max |u_ff,i|` on the controller's model, input units.
    pub peak_input: f64,
    /// `max |Δu_ff,i| / control_period` on the controller's model, input units per second.
    pub peak_rate: f64,
    /// The same peaks on the true plant (`plant_params`; the larger of its start and drift
    /// target).
    pub plant_peak_input: f64,
    /// See `plant_peak_input`.
    pub plant_peak_rate: f64,
    /// The smallest limit / need ratio over `input_limit` and `rate_limit` on the model;
    /// `None` without limits. Below 1 the scenario is refused; below [`TIGHT_MARGIN`] it is
    /// tight.
    pub margin: Option<f64>,
    /// The same ratio on the true plant: below 1 the reference is out of reach of the real
    /// actuators although the controller's model thinks otherwise (a warning, not an error).
    pub plant_margin: Option<f64>,
}

/// Instants of the feasibility check at the control period from t = 0 (and as many more over
/// the whole run).
pub const DENSE_SAMPLES: u32 = 50_000;

/// `(max |u_ff|, max |Δu_ff| / period)` of `reference` on `plant` (see [`Feasibility`]).
fn feedforward_peaks<R: Trajectory<f64> + ?Sized>(
    plant: &Plant<f64>,
    reference: &R,
    t_end: f64,
    period: f64,
) -> (f64, f64) {
    let u = |t: f64| {
        let r = reference.sample(t);
        let v = r.acceleration - plant.a_matrix(r.velocity.z) * r.velocity;
        plant.solve_input(r.position.z, &v)
    };
    let (mut input, mut rate) = (0.0f64, 0.0f64);
    let mut at = |t: f64| {
        let (a, b) = (u(t), u(t + period));
        input = input.max(a.amax()).max(b.amax());
        rate = rate.max((b - a).amax() / period);
    };
    let dense = (t_end / period).min(f64::from(DENSE_SAMPLES)) as u32;
    for k in 0..=dense {
        at(period * f64::from(k));
    }
    // The golden ratio's fractional part: t_k = frac(k·α)·t_end covers [0, t_end] evenly, and
    // so do the phases of any period incommensurate with α·t_end.
    let alpha = 0.618_033_988_749_894_8;
    for k in 1..=DENSE_SAMPLES {
        at((f64::from(k) * alpha).fract() * (t_end - period).max(0.0));
    }
    (input, rate)
}

/// A scenario whose every field was checked, with what its runs need built once: the timing,
/// the plant, the controller, the reference, the sensor. Obtained from [`Scenario::validate`]
/// (or [`Scenario::with`]); the only input of [`ValidScenario::run`] and [`run_batch`].
#[derive(Clone, Debug)]
pub struct ValidScenario {
    pub(super) scenario: Scenario,
    pub(super) config: SimConfig<f64>,
    model: RobotParams<f64>,
    metrics: MetricsRecorder,
    start: State<f64>,
    pub(super) plant: ScenarioPlant,
    controller: AnyController,
    pub(super) reference: AnyReference,
    pub(super) noise: Option<PoseNoise<f64>>,
    feasibility: Option<Feasibility>,
}

impl PartialEq for ValidScenario {
    /// Equal settings (everything else is built from them).
    fn eq(&self, other: &Self) -> bool {
        self.scenario == other.scenario
    }
}

impl Scenario {
    /// Checks every field once; errors name the field as the API spells it.
    pub fn validate(&self) -> Result<ValidScenario, ParameterError> {
        let top = |e| ParameterError::at("", e);
        if self.seed > i64::MAX as u64 {
            return Err(ParameterError::new(
                "seed",
                Input::Int(self.seed.into()),
                "a whole number in [0, 2**63)",
            ));
        }
        let config = SimConfig::new(self.dt, self.t_end, self.control_period)
            .and_then(|c| c.with_state_bound(self.state_bound))
            .and_then(|c| c.with_actuator_limits(self.input_limit, self.rate_limit))
            .map_err(top)?;
        if self.record_every == 0 {
            return Err(ParameterError::new(
                "record_every",
                Input::Int(0),
                "a whole number >= 1",
            ));
        }
        let model = self.params.build("params")?;
        let plant = ScenarioPlant {
            initial: Plant::new(self.plant_params.build("plant_params")?),
            drift: match &self.drift {
                None => None,
                Some(d) => {
                    let (target, start, duration) = d.build()?;
                    Some((Plant::new(target), start, duration))
                }
            },
            disturbance: match &self.disturbance {
                None => None,
                Some(d) => {
                    d.validate()?;
                    Some(*d)
                }
            },
        };
        let noise = match &self.noise {
            None => None,
            Some(n) => Some(n.build(self.seed)?),
        };
        self.surface
            .validate()
            .map_err(|e| ParameterError::at("surface", e))?;
        self.metrics
            .validate()
            .map_err(|e| ParameterError::at("metrics", e))?;
        let metrics = MetricsRecorder::new(self.metrics, self.dt)
            .map_err(|e| ParameterError::at("metrics", e))?;
        let reference = self.reference.build()?;
        let plants = plant.plants();
        let start = start_state(self, &reference)?;
        let controller = build_controller(self, model, config.control_period(), &reference)?;
        let feasibility = check_limits(self, model, &plants, config.control_period(), &reference)?;
        let valid = ValidScenario {
            scenario: self.clone(),
            config,
            model,
            metrics,
            start,
            plant,
            controller,
            reference,
            noise,
            feasibility,
        };
        Ok(valid)
    }
}

/// The initial state: `initial_state`, or at rest on `reference`'s pose at t = 0; each
/// component within `state_bound`.
fn start_state<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    reference: &R,
) -> Result<State<f64>, ParameterError> {
    let start = match s.initial_state {
        Some(x) => x,
        None => {
            let p = reference.sample(0.0).position;
            [p.x, p.y, p.z, 0.0, 0.0, 0.0]
        }
    };
    for (i, v) in start.iter().enumerate() {
        if v.is_nan() || v.abs() > s.state_bound {
            return Err(ParameterError::new(
                std::format!("initial_state[{i}]"),
                Input::Float(*v),
                Expected::WithinStateBound.to_string(),
            ));
        }
    }
    Ok(State::from(start))
}

/// The scenario's controller for `reference` (`input_scale = "auto"` takes its ranges).
fn build_controller<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    period: f64,
    reference: &R,
) -> Result<AnyController, ParameterError> {
    let ranges = if s.controller.needs_ranges() {
        Some(input_ranges(reference, s.t_end))
    } else {
        None
    };
    s.controller
        .build(model, s.surface, s.input_limit, period, ranges)
}

/// The feasibility of `reference` on the model and the true `plants` (see [`Feasibility`]).
fn feasibility_of<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    plants: &[Plant<f64>],
    period: f64,
    reference: &R,
) -> Feasibility {
    let (peak_input, peak_rate) = feedforward_peaks(&Plant::new(model), reference, s.t_end, period);
    let (plant_peak_input, plant_peak_rate) = plants
        .iter()
        .map(|p| feedforward_peaks(p, reference, s.t_end, period))
        .fold((0.0f64, 0.0f64), |(a, b), (c, d)| (a.max(c), b.max(d)));
    let margin = |input: f64, rate: f64| {
        [
            s.input_limit.map(|l| l / input.max(1e-300)),
            s.rate_limit.map(|l| l / rate.max(1e-300)),
        ]
        .into_iter()
        .flatten()
        .reduce(f64::min)
    };
    Feasibility {
        peak_input,
        peak_rate,
        plant_peak_input,
        plant_peak_rate,
        margin: margin(peak_input, peak_rate),
        plant_margin: margin(plant_peak_input, plant_peak_rate),
    }
}

/// With actuator limits: the feasibility, or the limit the reference's feed-forward exceeds
/// on the model refused. Without: `None` (nothing to check).
fn check_limits<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    plants: &[Plant<f64>],
    period: f64,
    reference: &R,
) -> Result<Option<Feasibility>, ParameterError> {
    if s.input_limit.is_none() && s.rate_limit.is_none() {
        return Ok(None);
    }
    let f = feasibility_of(s, model, plants, period, reference);
    let refuse = |field: &str, v: f64| {
        ParameterError::new(field, Input::Float(v), Expected::Feasible.to_string())
    };
    if let Some(limit) = s.input_limit.filter(|l| f.peak_input > *l) {
        return Err(refuse("input_limit", limit));
    }
    if let Some(limit) = s.rate_limit.filter(|l| f.peak_rate > *l) {
        return Err(refuse("rate_limit", limit));
    }
    Ok(Some(f))
}

/// What a run needs that depends on its reference (see [`ValidScenario::parts_for`]).
#[derive(Clone, Debug)]
pub struct RunParts {
    /// The initial state.
    pub start: State<f64>,
    /// The scenario's controller for this reference.
    pub controller: AnyController,
    /// The feasibility of the actuator limits (`None` without limits).
    pub feasibility: Option<Feasibility>,
}

/// Operating ranges of the net inputs over `[0, t_end]`, column `i` for axis `i`:
/// `[e, ė, β_d, β̇_d, β̈_d]` ranges. The errors' are fixed at 1 cm (0.01 rad) and 10 cm/s
/// (0.1 rad/s), the tracking band the controller should work in; the reference's are the
/// largest magnitudes it takes (sampled at 2001 points; 1 where it is identically 0).
fn input_ranges<R: Trajectory<f64> + ?Sized>(
    reference: &R,
    t_end: f64,
) -> SMatrix<f64, NET_INPUTS, 3> {
    let mut peak = Matrix3::<f64>::zeros();
    for k in 0..=2000u32 {
        let r = reference.sample(t_end * f64::from(k) / 2000.0);
        let sample = Matrix3::from_columns(&[r.position, r.velocity, r.acceleration]);
        peak = peak.sup(&sample.abs());
    }
    let peak = peak.map(|v| if v > 1e-9 { v } else { 1.0 });
    SMatrix::<f64, NET_INPUTS, 3>::from_rows(&[
        RowVector3::repeat(0.01),
        RowVector3::repeat(0.1),
        peak.column(0).transpose(),
        peak.column(1).transpose(),
        peak.column(2).transpose(),
    ])
}

impl ValidScenario {
    /// The settings.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The built reference.
    pub fn reference(&self) -> &AnyReference {
        &self.reference
    }

    /// The built controller, in its initial state.
    pub fn controller(&self) -> AnyController {
        self.controller
    }

    /// The run's timing and limits.
    pub fn config(&self) -> &SimConfig<f64> {
        &self.config
    }

    /// The initial state `[x, y, φ, ẋ, ẏ, φ̇]`.
    pub fn start_state(&self) -> [f64; 6] {
        self.start.into()
    }

    /// The controller's model.
    pub fn model(&self) -> RobotParams<f64> {
        self.model
    }

    /// The operating ranges `input_scale = "auto"` divides the net inputs by (column `i` for
    /// net `i`, rows `[e, ė, β_d, β̇_d, β̈_d]`).
    pub fn input_ranges(&self) -> SMatrix<f64, NET_INPUTS, 3> {
        input_ranges(&self.reference, self.scenario.t_end)
    }

    /// What the reference asks of the actuators, against the scenario's limits (computed in
    /// `validate` when there are limits).
    pub fn feasibility(&self) -> Feasibility {
        self.feasibility.unwrap_or_else(|| {
            let period = self.config.control_period();
            feasibility_of(
                &self.scenario,
                self.model,
                &self.plant.plants(),
                period,
                &self.reference,
            )
        })
    }

    /// The start, controller and limit check of this scenario with another `reference` (a
    /// user's, e.g. a Python function): the same rules as `validate` applies to its own.
    pub fn parts_for<R: Trajectory<f64> + ?Sized>(
        &self,
        reference: &R,
    ) -> Result<RunParts, ParameterError> {
        let period = self.config.control_period();
        Ok(RunParts {
            start: start_state(&self.scenario, reference)?,
            controller: build_controller(&self.scenario, self.model, period, reference)?,
            feasibility: check_limits(
                &self.scenario,
                self.model,
                &self.plant.plants(),
                period,
                reference,
            )?,
        })
    }

    /// The feasibility of a scenario with actuator limits when its margin on the model is
    /// below [`TIGHT_MARGIN`] or the true plant needs more than a limit (computed once, in
    /// `validate`); `None` otherwise.
    pub fn tight_limits(&self) -> Option<Feasibility> {
        self.feasibility.filter(|f| {
            f.margin.is_some_and(|m| m < TIGHT_MARGIN) || f.plant_margin.is_some_and(|m| m < 1.0)
        })
    }

    /// Shape of one trace row of the controller's adaptation state.
    pub fn adaptation_shape(&self) -> &'static [usize] {
        self.scenario.controller.adaptation_shape()
    }

    /// Runs the scenario, recording the metrics (every step) and, with `trace`, the trace
    /// (every `record_every`-th step and the last). A divergence ends the run early: the
    /// outcome then holds the partial trace and the error. A trace over [`MAX_TRACE_ROWS`]
    /// is refused before running (`record_every`, [`Expected::TraceFits`]), one that cannot be
    /// allocated is [`Error::OutOfMemory`].
    pub fn run(&self, trace: bool) -> Result<Outcome, Error> {
        self.run_with(trace, &RunControl::default())
    }

    /// Rows the trace of a run would have (0 without a trace).
    pub fn trace_rows(&self, trace: bool) -> u64 {
        if trace {
            (self.config.steps() / self.scenario.record_every).saturating_add(2)
        } else {
            0
        }
    }

    /// As [`ValidScenario::run`], stopped by `control` ([`Error::Interrupted`] in the outcome,
    /// with the partial trace) and counting its steps there.
    pub fn run_with(&self, trace: bool, control: &RunControl) -> Result<Outcome, Error> {
        self.run_parts(
            trace,
            control,
            self.controller,
            &self.reference,
            &self.start,
        )
    }

    /// The scenario's run (its plant, timing, sensor, actuator limits, metrics and trace)
    /// with any `controller` and `reference` from `start`: the built-in ones are one case, a
    /// user's controller or reference another (see [`ValidScenario::parts_for`]).
    pub fn run_parts<C: Controller<f64>, R: Trajectory<f64> + ?Sized>(
        &self,
        trace: bool,
        control: &RunControl,
        controller: C,
        reference: &R,
        start: &State<f64>,
    ) -> Result<Outcome, Error> {
        let s = &self.scenario;
        let rows = self.trace_rows(trace);
        if rows > MAX_TRACE_ROWS {
            return Err(Error::InvalidParameter {
                field: "record_every",
                value: s.record_every as f64,
                expected: Expected::TraceFits,
            });
        }
        let width = controller.adaptation().len();
        let mut rec = RunRecorder {
            metrics: self.metrics,
            trace: Trace::try_with_capacity(rows as usize, width)?,
            every: if trace { s.record_every } else { 0 },
            to_record: 0,
            last: self.config.steps(),
            control,
        };
        let mut closed = ClosedLoop {
            plant: self.plant,
            controller,
            reference,
            sensor: PerfectSensor,
        };
        let result = match self.noise.clone() {
            Some(sensor) => closed
                .with_sensor(sensor)
                .run(start, &self.config, &mut rec),
            None => closed.run(start, &self.config, &mut rec),
        };
        Ok(Outcome {
            metrics: rec.metrics.metrics(),
            trace: rec.trace,
            error: result.err(),
        })
    }
}

/// Why a batch did not start.
#[cfg(feature = "parallel")]
#[derive(Debug)]
pub enum BatchError {
    /// The traces together would exceed [`MAX_TRACE_ROWS`] (`record_every`,
    /// [`Expected::TraceFits`]).
    Refused(Error),
    /// The thread pool could not be built.
    ThreadPool(rayon::ThreadPoolBuildError),
}

/// Runs every scenario on a rayon pool of `threads` threads (`None`: one per core), results in
/// input order, stopped and counted by `control`. Each run is independent and deterministic, so
/// the results are bit-identical to running the scenarios one by one, whatever the thread
/// count. The traces together may have at most [`MAX_TRACE_ROWS`] rows.
#[cfg(feature = "parallel")]
pub fn run_batch(
    scenarios: &[ValidScenario],
    threads: Option<usize>,
    trace: bool,
    control: &RunControl,
) -> Result<Vec<Result<Outcome, Error>>, BatchError> {
    use rayon::prelude::*;
    let rows = scenarios
        .iter()
        .map(|s| s.trace_rows(trace))
        .fold(0u64, u64::saturating_add);
    if rows > MAX_TRACE_ROWS {
        return Err(BatchError::Refused(Error::InvalidParameter {
            field: "record_every",
            value: rows as f64,
            expected: Expected::TraceFits,
        }));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(BatchError::ThreadPool)?;
    Ok(pool.install(|| {
        scenarios
            .par_iter()
            .map(|s| s.run_with(trace, control))
            .collect()
    }))
}

/// The result of [`ValidScenario::run`].
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The recorded trace (empty in metrics-only runs).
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
    /// The pose the controller measured at its latest sample (N × 3; the true pose without
    /// noise).
    pub measured: Vec<f64>,
    /// True tracking error `β − β_d` (N × 3).
    pub error: Vec<f64>,
    /// Input in force (N × 3).
    pub control: Vec<f64>,
    /// Sliding variable at the latest control sample (N × 3).
    pub sliding: Vec<f64>,
    /// Model estimate `[f1, f2, f3]` (N × 3).
    pub estimate: Vec<f64>,
    /// The controller's adaptation state (N × its length; for ASMC-RBF the weights W, V, Z
    /// one after the other, 5 each; nothing for SMC).
    pub adaptation: Vec<f64>,
}

impl Trace {
    /// Room for `n` rows, or [`Error::OutOfMemory`] with the whole size (never an abort).
    fn try_with_capacity(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        let bytes = (n as u64)
            .saturating_mul(22u64.saturating_add(width as u64))
            .saturating_mul(8);
        let oom = |_| Error::OutOfMemory { bytes };
        t.t.try_reserve_exact(n).map_err(oom)?;
        for (v, m) in [
            (&mut t.state, 6),
            (&mut t.reference, 3),
            (&mut t.measured, 3),
            (&mut t.error, 3),
            (&mut t.control, 3),
            (&mut t.sliding, 3),
            (&mut t.estimate, 3),
            (&mut t.adaptation, width),
        ] {
            v.try_reserve_exact(n.saturating_mul(m)).map_err(oom)?;
        }
        Ok(t)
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
        self.measured
            .extend_from_slice(s.measured.fixed_rows::<3>(0).as_slice());
        self.error.extend_from_slice(s.error().as_slice());
        let d = &s.diagnostics;
        self.control.extend_from_slice(d.u.as_slice());
        self.sliding.extend_from_slice(d.sliding.as_slice());
        self.estimate.extend_from_slice(d.estimate.as_slice());
        self.adaptation.extend_from_slice(s.adaptation);
    }
}

struct RunRecorder<'a> {
    metrics: MetricsRecorder,
    trace: Trace,
    every: u64,
    to_record: u64,
    last: u64,
    control: &'a RunControl,
}

impl Recorder<f64> for RunRecorder<'_> {
    #[inline]
    fn should_stop(&mut self) -> bool {
        self.control.add_steps(self.control.check_every);
        self.control.stopped()
    }

    #[inline]
    fn check_interval(&self) -> u64 {
        self.control.check_every
    }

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
pub(super) struct ScenarioPlant {
    initial: Plant<f64>,
    /// The plant at the end of the drift, its start and its duration (s).
    drift: Option<(Plant<f64>, f64, f64)>,
    disturbance: Option<DisturbanceSpec>,
}

impl ScenarioPlant {
    /// The true plant's parameter sets: at the start, and at the end of a drift.
    fn plants(&self) -> Vec<Plant<f64>> {
        let mut v = std::vec![self.initial];
        v.extend(self.drift.map(|(target, _, _)| target));
        v
    }

    #[inline]
    fn disturbance(&self, t: f64) -> Vector3<f64> {
        match &self.disturbance {
            Some(d) => d.at(t),
            None => Vector3::zeros(),
        }
    }
}

impl Dynamics<f64> for ScenarioPlant {
    #[inline]
    fn derivative(&self, t: f64, x: &State<f64>, u: &Vector3<f64>) -> State<f64> {
        let d = self.disturbance(t);
        match &self.drift {
            Some((target, start, duration)) if t >= *start => {
                if t >= start + duration {
                    target.derivative(x, u, &d)
                } else {
                    let s = (t - start) / duration;
                    Plant::new(self.initial.params().lerp(target.params(), s)).derivative(x, u, &d)
                }
            }
            _ => self.initial.derivative(x, u, &d),
        }
    }

    #[inline]
    fn rk4_step(&self, t: f64, x: &State<f64>, u: &Vector3<f64>, h: f64) -> State<f64> {
        let dist = |tt: f64, _: &State<f64>| self.disturbance(tt);
        match &self.drift {
            // Parameters change within the step: the generic RK4 on the drifting derivative.
            Some((_, start, duration)) if t + h > *start && t < start + duration => {
                crate::integrate::rk4_step(|tt, xx| self.derivative(tt, xx, u), t, x, h)
            }
            Some((target, start, duration)) if t >= start + duration => {
                target.rk4_step(t, x, u, h, dist)
            }
            _ => self.initial.rk4_step(t, x, u, h, dist),
        }
    }
}
