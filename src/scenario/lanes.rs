//! Batches in lanes: compatible scenarios grouped and stepped [`LANES`] at a time (see
//! [`crate::lanes`]), each lane recorded as its own run.

// Lane indices run over `0..LANES` on arrays of that length: in bounds by construction.
#![allow(clippy::indexing_slicing, clippy::needless_range_loop)]

use std::vec::Vec;

use nalgebra::Vector3;

use super::record::{RunControl, RunRecorder};
use super::run::{Outcome, ValidScenario};
use super::sil::ScenarioSensor;
use super::{AnyController, Scenario};
use crate::controller::{Diagnostics, NEURONS};
use crate::error::Error;
use crate::lanes::{
    each, gather, scatter, ControllerLanes, DiagnosticsLanes, Exact, Fast, LaneMath, MetricsLanes,
    StateLanes, LANES,
};
use crate::plant::{Plant, State};
use crate::real::{lit, to_f64, Scalar};
use crate::sim::{delivered, Recorder, Sample, Sensor};
use crate::trajectory::{Reference, Trajectory};

/// How a batch steps its runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// Lanes with libm's `exp` and `sin_cos`: every run bit-identical to
    /// [`ValidScenario::run`] (the default).
    #[default]
    Exact,
    /// Lanes with vector `exp` and `sin_cos` ([`crate::lanes::Fast`], ≤ 1 ulp each).
    Fast,
    /// Lanes in `f32` (plant, controller and integration; time, reference, noise and metrics
    /// in `f64`). With a boundary layer each run's figures stay within 1 % of f64's; under sign
    /// switching a single run's steady-state error is chaotic at the 1e-4 m level and can differ
    /// by tens of percent, while a sweep's median and 95th percentile over 64 or more plants
    /// stay within 3 % (tests/python/test_lanes.py).
    F32,
    /// One run after another, no lanes (what a batch did before lanes; for comparison).
    Scalar,
}

impl Precision {
    /// The names as the Python API spells them.
    pub const NAMES: [&'static str; 4] = ["exact", "fast", "f32", "scalar"];

    /// From its name.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "exact" => Self::Exact,
            "fast" => Self::Fast,
            "f32" => Self::F32,
            "scalar" => Self::Scalar,
            _ => return None,
        })
    }
}

/// What must be equal for two scenarios to share lanes: everything but the true plant, the
/// start, the noise seed, the disturbance and the recording.
fn lane_key(s: &Scenario) -> Scenario {
    let d = Scenario::default();
    Scenario {
        name: d.name,
        plant_params: d.plant_params,
        initial_state: None,
        seed: 0,
        disturbance: None,
        record_every: 1,
        ..s.clone()
    }
}

impl ValidScenario {
    /// Whether the lanes can run this scenario: no drift and no software-in-the-loop sensor
    /// (those run one by one).
    fn lane_ready(&self) -> bool {
        self.plant.drift.is_none() && !matches!(self.sensor, ScenarioSensor::Sil(_))
    }
}

/// Work items of a batch: groups of at most [`LANES`] compatible scenarios (indices into the
/// batch), and the scenarios that run alone. Deterministic: a scenario's group depends only on
/// the batch.
pub(super) fn plan(scenarios: &[ValidScenario], precision: Precision) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Scenario, Vec<usize>)> = Vec::new();
    let mut items = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        if precision == Precision::Scalar || !s.lane_ready() {
            items.push(std::vec![i]);
            continue;
        }
        let key = lane_key(&s.scenario);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => groups.push((key, std::vec![i])),
        }
    }
    for (_, members) in groups {
        items.extend(members.chunks(LANES).map(<[usize]>::to_vec));
    }
    items
}

/// Runs `scenarios` on the calling thread, compatible ones together in lanes with
/// `precision`'s maths (see [`run_batch`](super::run_batch), which spreads the same work over a
/// thread pool); results in input order.
pub fn run_lanes(
    scenarios: &[ValidScenario],
    trace: bool,
    control: &RunControl,
    precision: Precision,
) -> Vec<Result<Outcome, Error>> {
    let done = plan(scenarios, precision)
        .iter()
        .flat_map(|item| run_item(scenarios, item, trace, control, precision))
        .collect();
    in_order(scenarios.len(), done)
}

/// The results of the work items in input order (every index of `0..n` is in one item).
pub(super) fn in_order(
    n: usize,
    done: Vec<(usize, Result<Outcome, Error>)>,
) -> Vec<Result<Outcome, Error>> {
    let mut out: Vec<Option<Result<Outcome, Error>>> = std::vec![None; n];
    for (i, r) in done {
        if let Some(slot) = out.get_mut(i) {
            *slot = Some(r);
        }
    }
    out.into_iter()
        .map(|r| r.unwrap_or(Err(Error::Interrupted { step: 0, time: 0.0 })))
        .collect()
}

/// Runs one work item of [`plan`]: alone, or in lanes with `precision`'s maths (dispatched to
/// the best instruction set of this CPU at run time).
pub(super) fn run_item(
    scenarios: &[ValidScenario],
    item: &[usize],
    trace: bool,
    control: &RunControl,
    precision: Precision,
) -> Vec<(usize, Result<Outcome, Error>)> {
    let members: Vec<&ValidScenario> = item.iter().filter_map(|&i| scenarios.get(i)).collect();
    let outcomes = match (members.as_slice(), precision) {
        ([one], _) => std::vec![one.run_with(trace, control)],
        (group, Precision::Scalar) => group.iter().map(|s| s.run_with(trace, control)).collect(),
        (group, Precision::Exact) => dispatch::<f64, _>(group, trace, control, Exact),
        (group, Precision::Fast) => dispatch::<f64, _>(group, trace, control, Fast),
        (group, Precision::F32) => dispatch::<f32, _>(group, trace, control, Fast),
    };
    item.iter().copied().zip(outcomes).collect()
}

/// [`step_lanes`] compiled for the best instruction set of this CPU (AVX-512, AVX2, or the
/// baseline), chosen at run time by `pulp`: the whole step loop is inlined into the function
/// that enables it, so that the lanes' arithmetic is vectorised with it.
fn dispatch<T: Scalar, M: LaneMath<T>>(
    group: &[&ValidScenario],
    trace: bool,
    control: &RunControl,
    math: M,
) -> Vec<Result<Outcome, Error>> {
    struct Job<'a, 'b, T, M> {
        group: &'a [&'b ValidScenario],
        trace: bool,
        control: &'a RunControl,
        math: M,
        real: core::marker::PhantomData<T>,
    }
    impl<T: Scalar, M: LaneMath<T>> pulp::WithSimd for Job<'_, '_, T, M> {
        type Output = Vec<Result<Outcome, Error>>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
            step_lanes::<T, M>(self.group, self.trace, self.control, self.math)
        }
    }
    pulp::Arch::new().dispatch(Job {
        group,
        trace,
        control,
        math,
        real: core::marker::PhantomData::<T>,
    })
}

/// A lane's run as it goes: its recorder, its sensor, and its end (`None` while it runs).
struct LaneRun<'a> {
    recorder: RunRecorder<'a>,
    sensor: ScenarioSensor,
    end: Option<Result<(), Error>>,
}

/// `group` (1 to [`LANES`] compatible scenarios) stepped together in lanes of `T` with the
/// maths `M`; lanes past the group's size compute and are thrown away.
#[inline(always)]
fn step_lanes<T: Scalar, M: LaneMath<T>>(
    group: &[&ValidScenario],
    trace: bool,
    control: &RunControl,
    math: M,
) -> Vec<Result<Outcome, Error>> {
    let Some(first) = group.first() else {
        return Vec::new();
    };
    let n = group.len().min(LANES);
    let lanes = group.get(..n).unwrap_or(group);
    let mut controller = match lanes_controller::<T>(&first.controller) {
        Some(c) => c,
        None => return lanes.iter().map(|s| s.run_with(trace, control)).collect(),
    };
    let width = controller.adaptation_len();
    let mut runs: Vec<LaneRun<'_>> = Vec::with_capacity(n);
    for s in lanes {
        match s.recorder(trace, control, width) {
            Ok(recorder) => runs.push(LaneRun {
                recorder,
                sensor: s.sensor.clone(),
                end: None,
            }),
            // A trace refused or out of memory: one by one, each with its own error.
            Err(_) => return lanes.iter().map(|s| s.run_with(trace, control)).collect(),
        }
    }
    let config = &first.config;
    let plant_of = |l: usize| {
        lanes
            .get(l)
            .map_or(first.plant.initial, |s| s.plant.initial)
    };
    let mut plants: [Plant<T>; LANES] = [Plant::default(); LANES];
    for (l, p) in plants.iter_mut().enumerate() {
        match plant_of(l).params().cast() {
            Ok(params) => *p = Plant::new(params),
            Err(_) => return lanes.iter().map(|s| s.run_with(trace, control)).collect(),
        }
    }
    let plant = Plant::<T::Lanes>::from_fn(|l| plants[l]);
    // Disturbances that vary in time are evaluated every step; constant ones (a Monte Carlo's
    // offsets) once, here.
    let disturbance: [Option<super::DisturbanceSpec>; LANES] = each!(LANES, l => lanes
        .get(l)
        .and_then(|s| s.plant.disturbance)
        .filter(|d| d.constant().is_none()));
    let varying = disturbance.iter().any(Option::is_some);
    let mut d = [[[T::zero(); LANES]; 3]; 3];
    for (l, s) in lanes.iter().enumerate() {
        if let Some(c) = s.plant.disturbance.and_then(|d| d.constant()) {
            for dk in d.iter_mut() {
                scatter(dk, l, &c.map(lit::<T>));
            }
        }
    }
    let start = |l: usize| lanes.get(l).map_or(State::zeros(), |s| s.start);
    let mut x: StateLanes<T, LANES> = each!(6, c => each!(LANES, l => lit(start(l)[c])));
    // Lanes that stopped (or never ran) compute from rest, unrecorded.
    let mut live: [bool; LANES] = each!(LANES, l => runs.get(l).is_some_and(|r| r.end.is_none()));
    for (l, run) in runs.iter_mut().enumerate() {
        if let Err(e) = config.check_state(0, &start(l)) {
            run.end = Some(Err(e));
            live[l] = false;
        }
    }
    rest(&mut x, &live);
    let perfect = runs
        .iter()
        .all(|r| matches!(r.sensor, ScenarioSensor::Perfect));
    let recording = runs.iter().any(|r| r.recorder.every > 0);
    let mut metrics = MetricsLanes::<LANES>::new(first.metrics);
    let period = lit::<T>(config.control_period());
    let bound = lit::<T>(config.state_bound());
    let mut diagnostics = DiagnosticsLanes::<T, LANES>::splat(&Default::default());
    let mut measured = x;
    let mut pending: Option<(u64, DiagnosticsLanes<T, LANES>)> = None;
    let shapes = config.shapes_input();
    let mut to_control = 0u64;
    let check_every = runs
        .first()
        .map_or(1, |r| r.recorder.check_interval().max(1));
    let mut to_check = check_every;
    let steps = config.steps();
    // (sin φ, cos φ) of this step's true headings, when the controller's sample computed them.
    let mut heading = None;
    for k in 0..=steps {
        let t = config.time(k);
        let reference64 = first.reference.sample(t);
        let reference = convert_reference::<T>(&reference64);
        let control_sample = to_control == 0;
        to_control = if control_sample {
            config.control_every().saturating_sub(1)
        } else {
            to_control.saturating_sub(1)
        };
        if let Some((at, next)) = &pending {
            if *at == k {
                deliver(config, shapes, next, &mut diagnostics);
                pending = None;
            }
        }
        if control_sample {
            if perfect {
                measured = x;
            } else {
                for (l, run) in runs.iter_mut().enumerate() {
                    let state = gather(&x, l).map(to_f64);
                    let m = run.sensor.measure(t, &state);
                    scatter(&mut measured, l, &m.map(lit::<T>));
                }
            }
            // sin_cos of the measured headings: also the plant's when it measures the truth.
            let sc = math.sin_cos(&measured[2]);
            if perfect {
                heading = Some(sc);
            }
            let next = controller.update(math, &measured, &sc, &reference, period);
            if config.delay_steps() == 0 {
                deliver(config, shapes, next, &mut diagnostics);
            } else {
                pending = Some((k.saturating_add(config.delay_steps()), *next));
            }
        }
        metrics.record(&live, t, &x, &reference64, &diagnostics, control_sample);
        if recording {
            for (l, run) in runs.iter_mut().enumerate() {
                if live[l] && run.recorder.due(k) {
                    let mut weights = [T::zero(); 3 * NEURONS];
                    controller.adaptation(l, &mut weights);
                    let adaptation = weights.map(to_f64);
                    run.recorder.push(&Sample {
                        step: k,
                        t,
                        state: &gather(&x, l).map(to_f64),
                        measured: &gather(&measured, l).map(to_f64),
                        reference: &reference64,
                        diagnostics: &diagnostics_f64(&diagnostics.lane(l)),
                        adaptation: adaptation.get(..width).unwrap_or(&[]),
                        control_sample,
                    });
                }
            }
        }
        if k == steps {
            break;
        }
        to_check = to_check.saturating_sub(1);
        if to_check == 0 {
            to_check = check_every;
            for (l, run) in runs.iter_mut().enumerate() {
                if live[l] && run.recorder.should_stop() {
                    run.end = Some(Err(Error::Interrupted { step: k, time: t }));
                    live[l] = false;
                }
            }
        }
        if varying {
            let hh = config.dt() * 0.5;
            for (when, dk) in [t, t + hh, t + config.dt()].iter().zip(d.iter_mut()) {
                for (l, spec) in disturbance.iter().enumerate() {
                    if let Some(spec) = spec {
                        scatter(dk, l, &spec.at(*when).map(lit::<T>));
                    }
                }
            }
        }
        let sc = heading.take().unwrap_or_else(|| math.sin_cos(&x[2]));
        x = rk4_step_lanes(&plant, t, &x, sc, &diagnostics.u, config.dt(), &d);
        // SimConfig::check_state on every lane at once; the error is built for a lane that fails.
        let mut bad = [false; LANES];
        for c in x.iter() {
            for (b, v) in bad.iter_mut().zip(c.iter()) {
                *b |= !(v.is_finite() && v.abs() <= bound);
            }
        }
        let mut died = false;
        if bad.iter().zip(live.iter()).any(|(b, l)| *b && *l) {
            for (l, run) in runs.iter_mut().enumerate() {
                if live[l] && bad[l] {
                    let state = gather(&x, l).map(to_f64);
                    if let Err(e) = config.check_state(k.saturating_add(1), &state) {
                        run.end = Some(Err(e));
                        live[l] = false;
                        died = true;
                    }
                }
            }
        }
        if died || !live.iter().all(|v| *v) {
            if !live.iter().any(|v| *v) {
                break;
            }
            rest(&mut x, &live);
        }
    }
    runs.into_iter()
        .enumerate()
        .map(|(l, run)| {
            Ok(Outcome {
                metrics: metrics.lane(l).metrics(),
                trace: run.recorder.trace,
                error: run.end.and_then(Result::err),
            })
        })
        .collect()
}

/// One RK4 step of every lane on `plant` ([`Plant::rk4_step_from`]), from lanes in arrays: `sc`
/// the `(sin φ, cos φ)` of `x`'s headings, `d` each lane's disturbance at `t`, `t + h/2` and
/// `t + h`.
#[inline(always)]
fn rk4_step_lanes<T: Scalar>(
    plant: &Plant<T::Lanes>,
    t: f64,
    x: &StateLanes<T, LANES>,
    (sin, cos): (Lane<T>, Lane<T>),
    u: &[Lane<T>; 3],
    h: f64,
    d: &[[Lane<T>; 3]; 3],
) -> StateLanes<T, LANES> {
    let v = |a: &Lane<T>| T::lanes(*a);
    let xs = State::<T::Lanes>::from_fn(|c, _| v(&x[c]));
    let heading = crate::Heading {
        phi: xs[2],
        sin: v(&sin),
        cos: v(&cos),
    };
    let u = Vector3::from_fn(|c, _| v(&u[c]));
    // The stages ask for the disturbance at t, t + h/2 twice, and t + h.
    let mut calls = 0usize;
    let next = plant.rk4_step_from(lit(t), &xs, &heading, &u, lit(h), |_, _| {
        let k = [0, 1, 1, 2][calls.min(3)];
        calls += 1;
        Vector3::from_fn(|c, _| v(&d[k][c]))
    });
    each!(6, c => T::unlanes(next[c]))
}

type Lane<T> = [T; LANES];

/// Diagnostics in `f64` (themselves for `f64` lanes).
#[inline(always)]
fn diagnostics_f64<T: Scalar>(d: &Diagnostics<T>) -> Diagnostics<f64> {
    Diagnostics {
        u: d.u.map(to_f64),
        error: d.error.map(to_f64),
        error_rate: d.error_rate.map(to_f64),
        sliding: d.sliding.map(to_f64),
        estimate: d.estimate.map(to_f64),
        status: d.status,
    }
}

/// Lanes not `live` set to rest at the origin: whatever they compute stays finite and costs
/// what a live lane's step does.
fn rest<T: Scalar>(x: &mut StateLanes<T, LANES>, live: &[bool; LANES]) {
    for c in x.iter_mut() {
        for (v, live) in c.iter_mut().zip(live.iter()) {
            if !live {
                *v = T::zero();
            }
        }
    }
}

/// `next` delivered into the diagnostics in force `now` (actuator limits and quantisation lane
/// by lane, after the previous input in force).
#[inline(always)]
fn deliver<T: Scalar>(
    config: &crate::SimConfig<f64>,
    shapes: bool,
    next: &DiagnosticsLanes<T, LANES>,
    now: &mut DiagnosticsLanes<T, LANES>,
) {
    if !shapes {
        *now = *next;
        return;
    }
    for l in 0..LANES {
        let prev: Vector3<f64> = Vector3::from_fn(|c, _| to_f64(now.u[c][l]));
        let mut d = next.lane(l);
        let command = Diagnostics {
            u: d.u.map(to_f64),
            ..Default::default()
        };
        d.u = delivered(config, true, command, &prev).u.map(lit::<T>);
        now.set_lane(l, &d);
    }
}

/// The scenario's controller in lanes of `T` (`None` when its settings do not fit `T`).
fn lanes_controller<T: Scalar>(c: &AnyController) -> Option<ControllerLanes<T, LANES>> {
    Some(match c {
        AnyController::Smc(s) => ControllerLanes::smc(s.cast().ok()?),
        AnyController::AsmcRbf(a) => ControllerLanes::asmc_rbf(a.cast().ok()?),
    })
}

#[inline(always)]
fn convert_reference<T: Scalar>(r: &Reference<f64>) -> Reference<T> {
    Reference {
        position: r.position.map(lit::<T>),
        velocity: r.velocity.map(lit::<T>),
        acceleration: r.acceleration.map(lit::<T>),
    }
}
