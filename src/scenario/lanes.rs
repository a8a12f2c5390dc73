//! The lane loop: a group of compatible scenarios stepped [`LANES`] at a time (see
//! [`crate::lanes`]), each lane recorded as its own run.

use std::vec::Vec;

use nalgebra::{SimdBool, SimdValue, Vector3};

use super::isa::Isa;
use super::record::{RunControl, RunRecorder};
use super::run::{Outcome, ValidScenario};
use super::sil::ScenarioSensor;
use super::{AnyController, DisturbanceSpec};
use crate::controller::{within, Controller, Diagnostics};
use crate::error::Error;
use crate::lanes::{gather, lane_into, scatter, LaneMath, LANES};
use crate::metrics::MetricsRecorder;
use crate::plant::{Heading, Plant, State};
use crate::real::{lit, to_f64, F64x8, Mask8, Real, Scalar};
use crate::sim::{Recorder, Sample, Sensor};
use crate::trajectory::{Reference, Trajectory};

/// The group's controller in lanes of `T` (`None` when its settings do not fit `T`), then
/// [`step_lanes`] with it.
pub(super) fn in_lanes<T: Scalar, M: LaneMath<T>>(
    group: &[&ValidScenario],
    trace: bool,
    control: &RunControl,
    math: M,
    isa: Isa,
) -> Option<Vec<Result<Outcome, Error>>> {
    let run = Run {
        group,
        trace,
        control,
        math,
        isa,
    };
    match group.first()?.controller {
        AnyController::Smc(c) => dispatch(run, c.cast::<T>().ok()?.splat::<T::Lanes>()),
        AnyController::AsmcRbf(c) => dispatch(run, c.cast::<T>().ok()?.splat::<T::Lanes>()),
    }
}

/// What [`step_lanes`] runs, with what.
struct Run<'a, 'b, M> {
    group: &'a [&'b ValidScenario],
    trace: bool,
    control: &'a RunControl,
    math: M,
    isa: Isa,
}

/// [`step_lanes`] compiled for `run.isa` (chosen by [`super::isa::lanes_path`]; the baseline
/// where this CPU does not run it): the whole step loop is inlined into the function that
/// `pulp` compiles with the instruction set enabled, so that the lanes' arithmetic is vectorised
/// with it. `None` where a lane's
/// plant does not fit `T` or a recorder cannot be made (the runs then go one by one, each with
/// its own error).
fn dispatch<T: Scalar, M: LaneMath<T>, C: Controller<T::Lanes>>(
    run: Run<'_, '_, M>,
    controller: C,
) -> Option<Vec<Result<Outcome, Error>>> {
    struct Job<'a, 'b, T, M, C> {
        run: Run<'a, 'b, M>,
        controller: C,
        real: core::marker::PhantomData<T>,
    }
    impl<T: Scalar, M: LaneMath<T>, C: Controller<T::Lanes>> pulp::WithSimd for Job<'_, '_, T, M, C> {
        type Output = Option<Vec<Result<Outcome, Error>>>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
            step_lanes::<T, M, C>(self.run, self.controller)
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

/// A lane's run as it goes: its recorder, its sensor, and its end (`None` while it runs).
struct LaneRun<'a> {
    recorder: RunRecorder<'a>,
    sensor: ScenarioSensor,
    end: Option<Result<(), Error>>,
}

/// `group` (1 to [`LANES`] compatible scenarios) stepped together in lanes of `T` with the
/// maths `M` and `controller` (every lane's, in its initial state): the closed loop of
/// [`crate::ClosedLoop::run`] lane by lane, on the same plant, controller and metrics code.
/// Lanes past the group's size, and lanes that stopped, compute from rest, unrecorded.
// Every index is a lane `l < LANES` (from enumerating `runs`, at most LANES long, or a
// `0..LANES` range) into a `[_; LANES]`, or a component `c < 3` of a 3-vector.
#[allow(clippy::indexing_slicing)]
#[inline(always)]
fn step_lanes<T: Scalar, M: LaneMath<T>, C: Controller<T::Lanes>>(
    run: Run<'_, '_, M>,
    mut controller: C,
) -> Option<Vec<Result<Outcome, Error>>> {
    let Run {
        group,
        trace,
        control,
        math,
        isa,
    } = run;
    let first = group.first()?;
    let lanes = group.get(..group.len().min(LANES))?;
    let width = controller.adaptation().len();
    let mut runs: Vec<LaneRun<'_>> = Vec::with_capacity(lanes.len());
    for s in lanes {
        runs.push(LaneRun {
            recorder: s.recorder(trace, control, width).ok()?,
            sensor: s.sensor.clone(),
            end: None,
        });
    }
    let config = &first.config;
    let scenario = |l: usize| lanes.get(l).unwrap_or(first);
    let mut plants = [Plant::<T>::default(); LANES];
    for (l, p) in plants.iter_mut().enumerate() {
        *p = Plant::new(scenario(l).plant.initial.params().cast().ok()?);
    }
    let plant = Plant::<T::Lanes>::from_fn(|l| plants.get(l).copied().unwrap_or_default());
    // Disturbances that vary in time are evaluated every step; constant ones (a Monte Carlo's
    // offsets) once, here.
    let varying: [Option<DisturbanceSpec>; LANES] = core::array::from_fn(|l| {
        let d = lanes.get(l).and_then(|s| s.plant.disturbance);
        d.filter(|d| d.constant().is_none())
    });
    let constant = Vector3::from_fn(|c, _| {
        T::Lanes::from_fn(|l| {
            let d = lanes.get(l).and_then(|s| s.plant.disturbance?.constant());
            d.map_or(T::zero(), |d| lit(d[c]))
        })
    });
    let mut d = [constant; 3];
    let start = |l: usize| lanes.get(l).map_or(State::zeros(), |s| s.start);
    let mut x = State::<T::Lanes>::from_fn(|c, _| T::Lanes::from_fn(|l| lit(start(l)[c])));
    let mut live = [false; LANES];
    for (l, run) in runs.iter_mut().enumerate() {
        match config.check_state(0, &start(l)) {
            Ok(()) => live[l] = true,
            Err(e) => run.end = Some(Err(e)),
        }
    }
    park_idle_lanes(&mut x, &live);
    let perfect = runs
        .iter()
        .all(|r| matches!(r.sensor, ScenarioSensor::Perfect));
    let recording = runs.iter().any(|r| r.recorder.traces());
    let mut adaptation = std::vec![0.0; width];
    let mut metrics = MetricsRecorder::<F64x8>::new(first.scenario.metrics, config.dt()).ok()?;
    let (period, bound) = (
        config.control_period(),
        lit::<T::Lanes>(config.state_bound()),
    );
    let mut diagnostics = Diagnostics::<T::Lanes>::default();
    let mut measured = x;
    let mut pending: Option<(u64, Diagnostics<T::Lanes>)> = None;
    let shapes = config.shapes_input();
    let mut to_control = 0u64;
    let check_every = runs
        .first()
        .map_or(1, |r| r.recorder.check_interval().max(1));
    let mut to_check = check_every;
    let steps = config.steps();
    // The true headings' sin and cos, when the controller's sample computed them.
    let mut heading = None;
    for k in 0..=steps {
        let t = config.time(k);
        let reference64 = first.reference.sample(t);
        let reference = Reference {
            position: reference64.position.map(lit),
            velocity: reference64.velocity.map(lit),
            acceleration: reference64.acceleration.map(lit),
        };
        let control_sample = to_control == 0;
        to_control = if control_sample {
            config.control_every().saturating_sub(1)
        } else {
            to_control.saturating_sub(1)
        };
        if let Some((at, next)) = pending {
            if at == k {
                deliver(config, shapes, &next, &mut diagnostics);
                pending = None;
            }
        }
        if control_sample {
            if perfect {
                if recording {
                    measured = x;
                }
            } else {
                for (l, run) in runs.iter_mut().enumerate() {
                    let m = run.sensor.measure(t, &gather(&x, l).map(to_f64));
                    scatter(&mut measured, l, &m.map(lit));
                }
            }
            let sample = if perfect { &x } else { &measured };
            let (sin, cos) = math.sin_cos(sample[2]);
            let h = Heading {
                phi: sample[2],
                sin,
                cos,
            };
            if perfect {
                heading = Some(h);
            }
            let next = controller.update_at(lit(t), sample, &h, &reference, lit(period));
            if config.delay_steps() == 0 {
                deliver(config, shapes, &next, &mut diagnostics);
            } else {
                pending = Some((k.saturating_add(config.delay_steps()), next));
            }
        }
        metrics.record_where(
            &Sample {
                step: k,
                t: lit(t),
                state: &x,
                measured: &measured,
                reference: &reference,
                diagnostics: &diagnostics,
                adaptation: controller.adaptation(),
                control_sample,
            },
            Mask8::from(live),
        );
        if recording {
            for (l, run) in runs.iter_mut().enumerate() {
                if live[l] && run.recorder.due(k) {
                    lane_into(controller.adaptation(), l, &mut adaptation);
                    let d = diagnostics.lane(l);
                    run.recorder.push(&Sample {
                        step: k,
                        t,
                        state: &gather(&x, l).map(to_f64),
                        measured: &gather(&measured, l).map(to_f64),
                        reference: &reference64,
                        diagnostics: &Diagnostics {
                            u: d.u.map(to_f64),
                            error: d.error.map(to_f64),
                            error_rate: d.error_rate.map(to_f64),
                            sliding: d.sliding.map(to_f64),
                            estimate: d.estimate.map(to_f64),
                            held: d.held,
                        },
                        adaptation: &adaptation,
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
        if varying.iter().any(Option::is_some) {
            let half = config.dt() * 0.5;
            for (when, dk) in [t, t + half, t + config.dt()].iter().zip(d.iter_mut()) {
                for (l, spec) in varying.iter().enumerate() {
                    if let Some(spec) = spec {
                        scatter(dk, l, &spec.at(*when).map(lit));
                    }
                }
            }
        }
        let h = heading.take().unwrap_or_else(|| {
            let (sin, cos) = math.sin_cos(x[2]);
            Heading {
                phi: x[2],
                sin,
                cos,
            }
        });
        // The stages ask for the disturbance at t, t + h/2 twice, and t + h.
        let mut stage = 0usize;
        x = plant.rk4_step_from(lit(t), &x, &h, &diagnostics.u, lit(config.dt()), |_, _| {
            let dk = [d[0], d[1], d[1], d[2]][stage.min(3)];
            stage += 1;
            dk
        });
        // SimConfig::check_state on every lane at once; the error is built for a lane that fails.
        let fine = within(x.as_slice(), bound);
        if !fine.all() {
            for (l, run) in runs.iter_mut().enumerate() {
                if live[l] && !fine.extract(l) {
                    let state = gather(&x, l).map(to_f64);
                    if let Err(e) = config.check_state(k.saturating_add(1), &state) {
                        run.end = Some(Err(e));
                        live[l] = false;
                    }
                }
            }
        }
        if !live.iter().all(|v| *v) {
            if !live.iter().any(|v| *v) {
                break;
            }
            park_idle_lanes(&mut x, &live);
        }
    }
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

/// Lanes not `live` set to rest at the origin: whatever they compute stays finite and costs
/// what a live lane's step does.
fn park_idle_lanes<V: Real>(x: &mut State<V>, live: &[bool; LANES]) {
    for (l, live) in live.iter().enumerate() {
        if !live {
            scatter(x, l, &State::zeros());
        }
    }
}

/// `next` delivered into the diagnostics in force `now` (actuator limits and quantisation lane
/// by lane, after the previous input in force, as [`crate::SimConfig::actuate`] in `f64`).
#[inline(always)]
fn deliver<V: Real>(
    config: &crate::SimConfig<f64>,
    shapes: bool,
    next: &Diagnostics<V>,
    now: &mut Diagnostics<V>,
) {
    let previous = now.u;
    *now = *next;
    if shapes {
        for l in 0..LANES {
            let command = gather(&next.u, l).map(to_f64);
            let u = config.actuate(&command, &gather(&previous, l).map(to_f64));
            scatter(&mut now.u, l, &u.map(lit));
        }
    }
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
    use crate::lanes::Exact;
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
                .solve_input_at(&Heading::new(x[2]), &v)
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
                math: Exact,
                isa,
            };
            let mut clipped = 0;
            let together = dispatch::<f64, Exact, _>(run, lanes).expect("lanes run");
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
