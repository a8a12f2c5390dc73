//! The lane loop: a group of compatible scenarios stepped [`LANES`] at a time (see
//! [`crate::lanes`]) through the one closed-loop step ([`crate::ClosedLoop`]'s), each lane
//! recorded as its own run. What is lane code here is only what is truly per lane: gathering
//! the runs' plants and sensors ([`LoopPlant`], [`LoopSensor`]), which lanes still go, each
//! lane's recorder and its outcome ([`LaneRuns`]).

use std::vec::Vec;

use nalgebra::SimdValue;

use super::isa::Isa;
use super::plant::LoopPlant;
use super::record::{RunControl, RunRecorder};
use super::run::{Outcome, ValidScenario};
use super::sensing::LoopSensor;
use super::AnyController;
use crate::controller::Controller;
use crate::error::Error;
use crate::lanes::{gather, lane_into, LANES};
use crate::metrics::MetricsRecorder;
use crate::plant::State;
use crate::real::{lit, to_f64, F64x8, Mask8, Real, Scalar};
use crate::sim::{ClosedLoop, Recorder, Runs, Sample, SimConfig};
use crate::trajectory::Reference;

/// The group's controller in lanes of `T` (`None` when its settings do not fit `T`), then
/// [`step_lanes`] with it.
pub(super) fn in_lanes<T: Scalar>(
    group: &[&ValidScenario],
    trace: bool,
    control: &RunControl,
    isa: Isa,
) -> Option<Vec<Result<Outcome, Error>>> {
    let run = Run {
        group,
        trace,
        control,
        isa,
    };
    match group.first()?.controller {
        AnyController::Smc(c) => dispatch::<T, _>(run, c.cast::<T>().ok()?.splat::<T::Lanes>()),
        AnyController::AsmcRbf(c) => dispatch::<T, _>(run, c.cast::<T>().ok()?.splat::<T::Lanes>()),
        AnyController::SlidingMode(c) => {
            dispatch::<T, _>(run, c.cast::<T>().ok()?.splat::<T::Lanes>())
        }
    }
}

/// What [`step_lanes`] runs.
struct Run<'a, 'b> {
    group: &'a [&'b ValidScenario],
    trace: bool,
    control: &'a RunControl,
    isa: Isa,
}

/// [`step_lanes`] compiled for `run.isa` (chosen by [`super::isa::lanes_path`]; the baseline
/// where this CPU does not run it): the whole step loop is inlined into the function that
/// `pulp` compiles with the instruction set enabled, so that the lanes' arithmetic is vectorised
/// with it. `None` where a lane's plant does not fit `T` or a recorder cannot be made (the runs
/// then go one by one, each with its own error).
fn dispatch<T: Scalar, C: Controller<T::Lanes>>(
    run: Run<'_, '_>,
    controller: C,
) -> Option<Vec<Result<Outcome, Error>>> {
    struct Job<'a, 'b, T, C> {
        run: Run<'a, 'b>,
        controller: C,
        real: core::marker::PhantomData<T>,
    }
    impl<T: Scalar, C: Controller<T::Lanes>> pulp::WithSimd for Job<'_, '_, T, C> {
        type Output = Option<Vec<Result<Outcome, Error>>>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
            step_lanes::<T, C>(self.run, self.controller)
        }
    }
    let isa = run.isa;
    let job = Job {
        run,
        controller,
        real: core::marker::PhantomData::<T>,
    };
    #[cfg(target_arch = "x86_64")]
    match isa {
        Isa::Avx512 => {
            if let Some(simd) = pulp::x86::V4::try_new() {
                return pulp::Simd::vectorize(simd, job);
            }
        }
        Isa::Avx2 => {
            if let Some(simd) = pulp::x86::V3::try_new() {
                return pulp::Simd::vectorize(simd, job);
            }
        }
        Isa::Baseline => {}
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = isa;
    pulp::Simd::vectorize(pulp::Scalar::new(), job)
}

/// A lane's run as it goes: its recorder, and its end (`None` while it runs).
struct LaneRun<'a> {
    recorder: RunRecorder<'a>,
    end: Option<Result<(), Error>>,
}

/// The runs of a lane group ([`Runs`]): which lanes go, the metrics of all of them in lanes, and
/// each lane's recorder (its trace rows in `f64`) and end.
struct LaneRuns<'a> {
    runs: Vec<LaneRun<'a>>,
    live: [bool; LANES],
    metrics: MetricsRecorder<F64x8>,
    config: &'a SimConfig<f64>,
    recording: bool,
    /// A trace row's adaptation state (a lane's, in `f64`).
    adaptation: Vec<f64>,
}

impl<V: Real<Mask = Mask8, Wide = F64x8>> Recorder<V> for LaneRuns<'_> {
    #[inline(always)]
    fn record(&mut self, sample: &Sample<'_, V>) {
        self.metrics.record_where(sample, Mask8::from(self.live));
        if !self.recording {
            return;
        }
        let step = sample.step;
        for (l, run) in self.runs.iter_mut().enumerate() {
            if self.live.get(l) == Some(&true) && run.recorder.due(step) {
                lane_into(sample.adaptation, l, &mut self.adaptation);
                let d = sample.diagnostics.lane(l);
                let r = sample.reference;
                let wide = |v: &nalgebra::Vector3<V>| gather(v, l).map(to_f64);
                run.recorder.push(&Sample {
                    step,
                    t: self.config.time(step),
                    state: &gather(sample.state, l).map(to_f64),
                    measured: &gather(sample.measured, l).map(to_f64),
                    reference: &Reference {
                        position: wide(&r.position),
                        velocity: wide(&r.velocity),
                        acceleration: wide(&r.acceleration),
                    },
                    diagnostics: &d.to_f64(),
                    adaptation: &self.adaptation,
                    control_sample: sample.control_sample,
                });
            }
        }
    }

    fn should_stop(&mut self) -> bool {
        let mut stop = false;
        for (run, live) in self.runs.iter_mut().zip(self.live) {
            // Every live lane's recorder asked (each counts its steps).
            stop |= live && run.recorder.should_stop();
        }
        stop
    }

    fn check_interval(&self) -> u64 {
        self.runs
            .first()
            .map_or(1, |r| Recorder::<f64>::check_interval(&r.recorder))
    }
}

impl<V: Real<Mask = Mask8, Wide = F64x8>> Runs<V> for LaneRuns<'_> {
    fn live(&self) -> Mask8 {
        Mask8::from(self.live)
    }

    fn diverged(&mut self, step: u64, state: &State<V>, fine: Mask8) {
        for (l, run) in self.runs.iter_mut().enumerate() {
            if self.live.get(l) == Some(&true) && !fine.extract(l) {
                let lane = gather(state, l).map(to_f64);
                if let Err(e) = self.config.check_state(step, &lane) {
                    run.end = Some(Err(e));
                    if let Some(live) = self.live.get_mut(l) {
                        *live = false;
                    }
                }
            }
        }
    }

    fn interrupted(&mut self, step: u64, time: f64) {
        for (run, live) in self.runs.iter_mut().zip(self.live.iter_mut()) {
            if *live {
                run.end = Some(Err(Error::Interrupted { step, time }));
                *live = false;
            }
        }
    }
}

/// The lanes' start: each live lane's scenario's, rest for the others. Never inlined: set-up,
/// once a group; inlined into the vectorised loop its per-lane loads became gathers
/// (tests/python/test_no_gathers.py).
#[inline(never)]
fn starts<T: Scalar>(lanes: &[&ValidScenario], live: &[bool; LANES]) -> State<T::Lanes> {
    State::<T::Lanes>::from_fn(|c, _| {
        T::Lanes::from_fn(|l| match (lanes.get(l), live.get(l)) {
            (Some(s), Some(true)) => lit::<T>(s.start.get(c).copied().unwrap_or(0.0)),
            _ => T::zero(),
        })
    })
}

/// `group` (1 to [`LANES`] compatible scenarios) stepped together in lanes of `T` with
/// `controller` (every lane's, in its initial state) through the one closed-loop step
/// ([`ClosedLoop`]'s), each lane recorded as its own run. Lanes past the group's size, and
/// lanes that stopped, compute from rest, unrecorded.
#[inline(always)]
fn step_lanes<T: Scalar, C: Controller<T::Lanes>>(
    run: Run<'_, '_>,
    controller: C,
) -> Option<Vec<Result<Outcome, Error>>> {
    let Run {
        group,
        trace,
        control,
        isa,
    } = run;
    let first = group.first()?;
    let lanes = group.get(..group.len().min(LANES))?;
    let width = controller.adaptation().len();
    let config = &first.config;
    let mut runs = Vec::with_capacity(lanes.len());
    let mut live = [false; LANES];
    for (l, s) in lanes.iter().enumerate() {
        let end = config.check_state(0, &s.start).err().map(Err);
        if let Some(slot) = live.get_mut(l) {
            *slot = end.is_none();
        }
        runs.push(LaneRun {
            recorder: s.recorder(trace, control, width).ok()?,
            end,
        });
    }
    let plants: Vec<_> = lanes.iter().map(|s| s.plant).collect();
    let start = starts::<T>(lanes, &live);
    let mut closed = ClosedLoop {
        plant: LoopPlant::<T::Lanes>::of(&plants)?,
        controller,
        reference: &first.reference,
        sensor: LoopSensor::of(&lanes.iter().map(|s| &s.sensor).collect::<Vec<_>>())?,
    };
    let mut runs = LaneRuns {
        recording: runs.iter().any(|r| r.recorder.traces()),
        runs,
        live,
        metrics: MetricsRecorder::<F64x8>::new(first.scenario.metrics, config.dt()).ok()?,
        config,
        adaptation: std::vec![0.0; width],
    };
    if live.iter().any(|l| *l) {
        closed.drive(&start, config, &mut runs);
    }
    let LaneRuns { runs, metrics, .. } = runs;
    let outcomes = runs.into_iter().enumerate().map(|(l, run)| {
        Ok(Outcome {
            metrics: metrics.lane(l).metrics(),
            trace: run.recorder.into_rows().unwrap_or_default(),
            error: run.end.and_then(Result::err),
            lanes: Some(isa),
            arithmetic: T::NAME,
        })
    });
    Some(outcomes.collect())
}

#[cfg(test)]
mod tests {
    //! A controller written once, over [`Real`], with no lane code of its own, runs in lanes
    //! bit for bit as it runs alone.

    use std::format;
    use std::vec::Vec;

    use nalgebra::{SimdValue, Vector3};

    use super::{dispatch, Isa, Run};
    use crate::controller::{Controller, Diagnostics};
    use crate::plant::{pose, velocity, Heading, Plant, State};
    use crate::real::{zeros, Real};
    use crate::scenario::{DisturbanceSpec, RunControl, Scenario, SinusoidSpec, ValidScenario};
    use crate::trajectory::Reference;

    /// Computed-torque PID on the nominal model, its input clipped to ±`limit`: a branch on run
    /// data (the clip) and an adaptation state (the error's integral).
    #[derive(Clone, Copy)]
    struct Pid<T: Real> {
        model: Plant<T>,
        gains: [T::Scalar; 3],
        limit: T::Scalar,
        integral: Vector3<T>,
    }

    impl<T: Real> Controller<T> for Pid<T> {
        fn update(
            &mut self,
            _: T::Scalar,
            x: &State<T>,
            heading: &Heading<T>,
            r: &Reference<T>,
            p: T::Scalar,
        ) -> Diagnostics<T> {
            let e = pose(x) - r.position;
            let de = velocity(x) - r.velocity;
            self.integral += e * T::splat(p);
            let [kp, kd, ki] = self.gains.map(T::splat);
            let v = r.acceleration
                - e * kp
                - de * kd
                - self.integral * ki
                - self.model.a_matrix(x[5]) * velocity(x);
            let limit = T::splat(self.limit);
            let u = self
                .model
                .solve_input(heading, &v)
                .map(|u| u.clamp_to(-limit, limit));
            Diagnostics {
                u,
                error: e,
                error_rate: de,
                sliding: de + e,
                estimate: zeros(),
                held: T::Mask::splat(false),
            }
        }

        fn reset(&mut self) {
            self.integral = zeros();
        }

        fn adaptation(&self) -> &[T] {
            self.integral.as_slice()
        }
    }

    /// Eight runs of the paper's circle that differ in start, disturbance and seed.
    fn group() -> Vec<ValidScenario> {
        let base = Scenario::paper("nominal", "smc").expect("preset");
        (0..8)
            .map(|i| {
                let f = i as f64;
                Scenario {
                    t_end: 3.0,
                    initial_state: Some([0.3 + 0.01 * f, -0.01 * f, 0.02 * f, 0.0, 0.1, 0.0]),
                    disturbance: Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
                        offset: [0.1 * f, -0.05 * f, 0.0],
                        amplitude: [0.5, 0.2 * f, 0.1],
                        frequency: [1.0 + 0.1 * f, 2.0, 0.5],
                        phase: [f, 0.0, 0.0],
                    })),
                    seed: 7 + i,
                    ..base.scenario().clone()
                }
                .validate()
                .expect("valid")
            })
            .collect()
    }

    #[test]
    fn a_controller_written_once_runs_in_lanes_bit_for_bit() {
        let group = group();
        let model = group[0].model_plant;
        let pid = Pid::<f64> {
            model,
            gains: [100.0, 20.0, 10.0],
            limit: 100.0,
            integral: zeros(),
        };
        let lanes = Pid {
            model: Plant::from_fn(|_| model),
            gains: pid.gains,
            limit: pid.limit,
            integral: zeros(),
        };
        let control = RunControl::default();
        let members: Vec<&ValidScenario> = group.iter().collect();
        for isa in Isa::available() {
            let run = Run {
                group: &members,
                trace: true,
                control: &control,
                isa,
            };
            let mut clipped = 0;
            let together = dispatch::<f64, _>(run, lanes).expect("lanes run");
            for (s, lane) in group.iter().zip(together) {
                let alone = s
                    .run_parts(true, &control, pid, &s.reference, &s.start)
                    .expect("runs");
                let lane = lane.expect("runs");
                assert_eq!(lane.lanes, Some(isa));
                assert!(alone.error.is_none(), "{:?}", alone.error);
                // It tracks (the disturbance leaves millimetres), and some runs clip, others not.
                assert!(
                    alone.metrics.steady_state_error < 0.01,
                    "{:?}",
                    alone.metrics
                );
                clipped += usize::from(alone.metrics.max_control == pid.limit);
                assert_eq!(
                    format!("{:?}", lane.metrics),
                    format!("{:?}", alone.metrics)
                );
                let bits = |o: super::Outcome| -> Vec<Vec<u64>> {
                    o.trace
                        .into_columns()
                        .iter()
                        .map(|c| c.iter().map(|v| v.to_bits()).collect())
                        .collect()
                };
                let n = alone.trace.len();
                assert!(n > 100);
                assert_eq!(bits(lane), bits(alone));
            }
            assert!(
                (1..8).contains(&clipped),
                "{isa}: {clipped} of 8 runs clipped"
            );
        }
    }
}
