//! A validated scenario and its runs: the true plant, the controller, the sensor, the trace.

use nalgebra::SMatrix;

use super::buffers::{room, write_rows, Recorded};
use super::cpu::run_for_cpu;
use super::isa::Isa;
use super::plant::{LoopPlant, ScenarioPlant};
use super::prepare::{
    build_controller, check_limits, check_reference, feasibility_of, input_ranges, start_state,
    Feasibility, RunParts,
};
use super::record::{RunControl, RunRecorder};
use super::sensing::LoopSensor;
use super::sil::{with_output_effects, ScenarioSensor};
use super::trace::{Rows, Trace, COLUMNS, MAX_TRACE_ROWS};
use super::{controller::AnyController, reference::AnyReference};
use super::{Input, ParameterError, Scenario};
use crate::controller::{Controller, NET_INPUTS};
use crate::error::{Error, Expected};
use crate::metrics::{Metrics, MetricsRecorder};
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::sim::{ClosedLoop, Decimate, Recorder, SimConfig};
use crate::trajectory::Trajectory;

/// `$body` with `$c` and `$r` bound to the scenario's controller and reference, each its
/// concrete type (the paper's circle apart): chosen once per run, so that the step loop
/// dispatches statically and inlines them.
macro_rules! with_builtin {
    ($s:expr, $c:ident, $r:ident => $body:expr) => {
        match ($s.controller, &$s.reference) {
            (
                $crate::scenario::AnyController::AsmcRbf($c),
                $crate::scenario::AnyReference::Circle($r),
            ) => $body,
            (
                $crate::scenario::AnyController::Smc($c),
                $crate::scenario::AnyReference::Circle($r),
            ) => $body,
            (
                $crate::scenario::AnyController::SlidingMode($c),
                $crate::scenario::AnyReference::Circle($r),
            ) => $body,
            ($crate::scenario::AnyController::AsmcRbf($c), $r) => $body,
            ($crate::scenario::AnyController::Smc($c), $r) => $body,
            ($crate::scenario::AnyController::SlidingMode($c), $r) => $body,
        }
    };
}

/// A scenario whose every field was checked, with what its runs need built once: the timing,
/// the plant, the controller, the reference, the sensor. Obtained from [`Scenario::validate`]
/// (or [`Scenario::with`]); the only input of [`ValidScenario::run`] and
#[cfg_attr(feature = "parallel", doc = "[`run_batch`](super::run_batch).")]
#[cfg_attr(not(feature = "parallel"), doc = "`run_batch` (feature `parallel`).")]
#[derive(Clone, Debug)]
pub struct ValidScenario {
    pub(super) scenario: Scenario,
    pub(super) config: SimConfig<f64>,
    model: RobotParams<f64>,
    pub(super) start: State<f64>,
    pub(super) plant: ScenarioPlant,
    pub(super) controller: AnyController,
    pub(super) reference: AnyReference,
    /// What the controller sees (seeded by the scenario's `seed`).
    pub(super) sensor: ScenarioSensor,
    /// The controller's model as a plant (the encoders' kinematics).
    pub(super) model_plant: Plant<f64>,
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
        self.validate_after(None)
    }

    /// [`Scenario::validate`], where `known` (a valid scenario this one was derived from) lets
    /// it skip the check of the reference's peaks when the reference, the horizon and the state
    /// bound it depends on are the same: 2001 samples of the reference, 99 % of a validation and
    /// most of a Monte Carlo draw's cost (each run's scenario is the base with a plant, a seed
    /// and a disturbance of its own).
    pub(super) fn validate_after(
        &self,
        known: Option<&ValidScenario>,
    ) -> Result<ValidScenario, ParameterError> {
        let top = |e| ParameterError::at("", e);
        let whole = |field: &str, v: u64| {
            ParameterError::new(
                field,
                Input::Int(v.into()),
                super::words::integer_range(field).unwrap_or("a whole number"),
            )
        };
        if self.seed > i64::MAX as u64 {
            return Err(whole("seed", self.seed));
        }
        if self.record_every == 0 || self.record_every > i64::MAX as u64 {
            return Err(whole("record_every", self.record_every));
        }
        let config = SimConfig::new(self.dt, self.t_end, self.control_period)
            .and_then(|c| c.with_state_bound(self.state_bound))
            .and_then(|c| c.with_actuator_limits(self.input_limit, self.rate_limit))
            .map_err(top)?;
        let config = with_output_effects(self, config)?;
        let model = self.params;
        let plant = ScenarioPlant {
            initial: Plant::new(self.plant_params),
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
        // The gains' products on the model too, here, so that an overflowing gain is named
        // where the user gave it (`surface.lambda[0]`), not under the controller built from it.
        self.surface
            .validate()
            .and_then(|()| self.surface.check_products(&Plant::new(model)))
            .map_err(|e| ParameterError::at("surface", e))?;
        self.metrics
            .validate()
            .map_err(|e| ParameterError::at("metrics", e))?;
        let reference = self.reference.build()?;
        let checked = known.is_some_and(|k| {
            let k = &k.scenario;
            k.reference == self.reference
                && k.t_end.to_bits() == self.t_end.to_bits()
                && k.state_bound.to_bits() == self.state_bound.to_bits()
        });
        if !checked {
            check_reference(self, &reference)?;
        }
        let plants = plant.plants();
        let start = start_state(self, &reference)?;
        let controller = build_controller(self, model, config.control_period(), &reference)?;
        let feasibility = check_limits(self, model, &plants, config.control_period(), &reference)?;
        let model_plant = Plant::new(model);
        let sensor = ScenarioSensor::of(self, self.seed, plant.initial, model_plant)?;
        let valid = ValidScenario {
            scenario: self.clone(),
            config,
            model,
            start,
            plant,
            controller,
            reference,
            sensor,
            model_plant,
            feasibility,
        };
        Ok(valid)
    }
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
    /// below [`TIGHT_MARGIN`](super::TIGHT_MARGIN) or the true plant needs more than a limit (computed once, in
    /// `validate`); `None` otherwise.
    pub fn tight_limits(&self) -> Option<Feasibility> {
        self.feasibility.and_then(Feasibility::tight)
    }

    /// Shape of one trace row of the controller's adaptation state.
    pub fn adaptation_shape(&self) -> &'static [usize] {
        self.scenario.controller.adaptation_shape()
    }

    /// The names of the adaptation state's values in a trace row, in their order
    /// ([`ControllerSpec::adaptation_columns`](super::ControllerSpec::adaptation_columns)).
    pub fn adaptation_columns(&self) -> std::vec::Vec<std::string::String> {
        self.scenario.controller.adaptation_columns()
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

    /// The rows of a run's trace and their size in bytes; over [`MAX_TRACE_ROWS`] rows, the
    /// error a run gives (`record_every`, [`Expected::TraceFits`]).
    pub fn trace_room(&self) -> Result<(usize, u64), Error> {
        let rows = self.trace_rows(true);
        if rows > MAX_TRACE_ROWS {
            return Err(Error::InvalidParameter {
                field: "record_every",
                value: self.scenario.record_every as f64,
                expected: Expected::TraceFits,
            });
        }
        Ok((rows as usize, Trace::bytes(rows, self.adaptation_len())))
    }

    /// As [`ValidScenario::run`], stopped by `control` ([`Error::Interrupted`] in the outcome,
    /// with the partial trace) and counting its steps there.
    pub fn run_with(&self, trace: bool, control: &RunControl) -> Result<Outcome, Error> {
        let start = &self.start;
        with_builtin!(self, c, r => self.run_parts(trace, control, c, r, start))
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
        let width = controller.adaptation().len();
        if trace {
            // Zeroed (its pages mapped lazily) and written in place (a long one's pages touched
            // ahead of the writer on a helper thread), then cut to the rows written.
            let mut trace = Trace::try_zeroed(self.trace_room()?.0, width)?;
            let r =
                self.record_into(trace.rows_mut(width), control, controller, reference, start)?;
            trace.truncate(r.rows, width);
            return Ok(Outcome {
                metrics: r.metrics,
                trace,
                error: r.error,
                lanes: None,
                arithmetic: "f64",
            });
        }
        let mut rec = self.recorder(false, control, width)?;
        let result = self.closed_loop(controller, reference, start, &mut rec);
        Ok(Outcome {
            metrics: rec.metrics.metrics(),
            trace: rec.into_rows().unwrap_or_default(),
            error: result.err(),
            lanes: None,
            arithmetic: "f64",
        })
    }
}

impl ValidScenario {
    /// The scenario's closed loop with `controller` and `reference` from `start`, recorded
    /// into `rec`: each kind of sensor its own loop (static dispatch in the step loop).
    pub(super) fn closed_loop<C: Controller<f64>, R: Trajectory<f64> + ?Sized, K: Recorder<f64>>(
        &self,
        controller: C,
        reference: &R,
        start: &State<f64>,
        rec: &mut K,
    ) -> Result<State<f64>, Error> {
        let closed = ClosedLoop {
            plant: LoopPlant::alone(&self.plant),
            controller,
            reference,
            sensor: LoopSensor::alone(&self.sensor),
        };
        run_for_cpu(closed, start, &self.config, rec)
    }

    /// Values per trace row of the controller's adaptation state (the product of
    /// [`ValidScenario::adaptation_shape`]).
    pub fn adaptation_len(&self) -> usize {
        self.adaptation_shape().iter().product()
    }

    /// As [`ValidScenario::run_with`] with a trace, written into `buffers`: one per field of
    /// [`TRACE_FIELDS`](super::TRACE_FIELDS), in that order, each with room for [`ValidScenario::trace_rows`] rows
    /// of the field's values (row-major; the adaptation state's are
    /// [`ValidScenario::adaptation_len`]). Nothing is allocated for the trace: reused buffers
    /// make repeated runs allocation-free, and a caller's memory (numpy arrays) is filled in
    /// place. A buffer too short is refused, naming its field ([`Expected::TraceRoom`]).
    pub fn run_into(
        &self,
        buffers: [&mut [f64]; COLUMNS],
        control: &RunControl,
    ) -> Result<Recorded, Error> {
        let rows = room(
            buffers,
            self.trace_rows(true) as usize,
            self.adaptation_len(),
        )?;
        let start = &self.start;
        with_builtin!(self, c, r => self.record_into(rows, control, c, r, start))
    }

    /// The run of [`ValidScenario::run_parts`] with its trace written into `rows` (room for
    /// every row).
    fn record_into<C: Controller<f64>, R: Trajectory<f64> + ?Sized>(
        &self,
        rows: Rows<'_>,
        control: &RunControl,
        controller: C,
        reference: &R,
        start: &State<f64>,
    ) -> Result<Recorded, Error> {
        let metrics = self.metrics_recorder()?;
        let ((result, metrics), written) = write_rows(rows, |writer| {
            let mut rec = RunRecorder::new(metrics, Some(self.decimate(writer)), control);
            let result = self.closed_loop(controller, reference, start, &mut rec);
            (result, rec.metrics.metrics())
        });
        Ok(Recorded {
            metrics,
            rows: written,
            error: result.err(),
        })
    }

    /// The recorder of a run: metrics, and with `trace` the trace (room for every row, an
    /// adaptation state of `width` values a row). A trace over [`MAX_TRACE_ROWS`] is refused
    /// (`record_every`, [`Expected::TraceFits`]), one that cannot be allocated is
    /// [`Error::OutOfMemory`].
    pub(super) fn recorder<'a>(
        &self,
        trace: bool,
        control: &'a RunControl,
        width: usize,
    ) -> Result<RunRecorder<'a>, Error> {
        let rows = if trace {
            Some(self.trace_room()?.0)
        } else {
            None
        };
        let metrics = self.metrics_recorder()?;
        let trace = match rows {
            Some(n) => Some(self.decimate(Trace::try_with_capacity(n, width)?)),
            None => None,
        };
        Ok(RunRecorder::new(metrics, trace, control))
    }

    /// The recorder of this scenario's metrics.
    fn metrics_recorder(&self) -> Result<MetricsRecorder, Error> {
        // Its settings checked by `validate`; `dt` once, from the run's timing.
        MetricsRecorder::new(self.scenario.metrics, self.config.dt())
    }

    /// The steps of a run that go into its trace, to `rows`: every `record_every`-th and the
    /// last.
    fn decimate<W>(&self, rows: W) -> Decimate<W> {
        Decimate::new(self.scenario.record_every, self.config.steps(), rows)
    }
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
    /// The instruction set of the lanes it ran in (`None`: it ran alone).
    pub lanes: Option<Isa>,
    /// The floating-point type its plant, controller and integration ran in: `"f64"` (a single
    /// run, and lanes with [`Precision::Exact`](super::Precision::Exact) or
    /// [`Precision::Fast`](super::Precision::Fast)) or `"f32"` ([`Precision::F32`](super::Precision::F32)
    /// lanes; time, reference, noise and metrics stay `f64`).
    pub arithmetic: &'static str,
}
