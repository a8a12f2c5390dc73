//! The one closed-loop step, written once over [`Real`] (one run, or eight lanes): the control
//! countdown, the sensor, the controller's sample, the delayed command, the actuators, RK4 with
//! the true plant and the divergence check. [`ClosedLoop::run`], the scenario layer's lanes and
//! its [`Stepper`](crate::scenario::Stepper) all take this step; only what is truly per run (which
//! runs still go, each run's recorder and how it ended: [`Runs`]) is theirs.
//!
//! Time and the settings are the loop's clock, a [`Scalar`] `S` (the [`SimConfig`]'s); the
//! values are `T` (for lanes of `f32`, time stays `f64`).

use nalgebra::{SimdBool, Vector3};

use super::{ClosedLoop, Dynamics, Recorder, Sample, Sensor, SimConfig};
use crate::controller::{within, Controller, Diagnostics};
use crate::error::Error;
use crate::plant::{pose, Heading, State};
use crate::real::{lit, round, to_f64, Real, Scalar};
use crate::trajectory::{Reference, Trajectory};

/// What the actuators do to a command, in the loop's values: the rate limit (per control
/// sample), the magnitude limit, then the quantisation (a PWM's step), each optional.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators<T> {
    /// `|uᵢ| ≤` this, input units.
    max_input: Option<T>,
    /// Change per control sample at most this (the rate limit times the period), input units.
    max_step: Option<T>,
    /// Delivered inputs are whole multiples of this, input units.
    quantum: Option<T>,
}

impl<T: Real> Actuators<T> {
    /// The actuators of `config` (its limits converted to `T`, rounded for `f32`).
    pub fn of<S: Scalar>(config: &SimConfig<S>) -> Self {
        let to = |v: S| lit::<T>(to_f64(v));
        Self {
            max_input: config.max_input.map(to),
            max_step: config.max_rate.map(|r| to(r * config.control_period())),
            quantum: config.input_quantum.map(to),
        }
    }

    /// Whether [`Actuators::actuate`] changes anything.
    #[inline(always)]
    pub fn shapes(&self) -> bool {
        self.max_input.is_some() || self.max_step.is_some() || self.quantum.is_some()
    }

    /// What the actuators deliver when `command` follows `previous` one control period later
    /// (a NaN passes through: [`Real::clamp_to`]).
    #[inline(always)]
    pub fn actuate(&self, command: &Vector3<T>, previous: &Vector3<T>) -> Vector3<T> {
        let mut u = *command;
        // Component loops rather than nalgebra's `map` / `zip_map`, which LLVM left out of the
        // step loop, compiled without its instruction set.
        if let Some(step) = self.max_step {
            for (c, p) in u.iter_mut().zip(previous.iter()) {
                *c = c.clamp_to(*p - step, *p + step);
            }
        }
        if let Some(max) = self.max_input {
            for c in u.iter_mut() {
                *c = c.clamp_to(-max, max);
            }
        }
        if let Some(q) = self.quantum {
            for c in u.iter_mut() {
                *c = round(*c / q) * q;
            }
        }
        u
    }
}

/// The runs a loop steps (one, or one per lane): which still go, and how each ended. A run that
/// ended is parked at rest (it computes on, unrecorded, and stays finite).
pub trait Runs<T: Real> {
    /// Which runs still go.
    fn live(&self) -> T::Mask;
    /// The live runs not `fine` diverged at step `step`, in state `state`.
    fn diverged(&mut self, step: u64, state: &State<T>, fine: T::Mask);
    /// Every live run was stopped at step `step`, time `time` (s).
    fn interrupted(&mut self, step: u64, time: f64);
}

/// The state of a closed loop between two steps: the plant's, the sensor's last measurement,
/// the output in force and one waiting for its computation delay, the control countdown.
#[derive(Clone, Copy, Debug)]
pub struct LoopState<T: Real> {
    /// The true plant state.
    pub x: State<T>,
    /// What the controller saw at its latest sample.
    pub measured: State<T>,
    /// The output in force (its input as delivered).
    pub diagnostics: Diagnostics<T>,
    /// An output waiting for its computation delay, and the step it takes effect.
    pending: Option<(u64, Diagnostics<T>)>,
    /// Steps until the next control sample.
    to_control: u64,
    /// Whether this step is a control sample.
    control_sample: bool,
    /// The measured heading's sine and cosine, when it is the true heading bit for bit (the
    /// plant's step then takes them).
    heading: Option<Heading<T>>,
}

impl<T: Real> LoopState<T> {
    /// At `initial`, before step 0 (a control sample), nothing in force.
    pub fn new(initial: &State<T>) -> Self {
        Self {
            x: *initial,
            measured: *initial,
            diagnostics: Diagnostics::default(),
            pending: None,
            to_control: 0,
            control_sample: false,
            heading: None,
        }
    }

    /// Whether the step under way is a control sample.
    #[inline(always)]
    pub fn control_sample(&self) -> bool {
        self.control_sample
    }

    /// The first part of a step at time `t`: the control countdown (`every` steps a sample),
    /// the sensor's look at the true state and, at a control sample, its measurement.
    #[inline(always)]
    pub fn sense<S: Scalar, Se: Sensor<T, S>>(&mut self, sensor: &mut Se, every: u64, t: S) {
        self.control_sample = self.to_control == 0;
        self.to_control = match self.to_control {
            0 => every.saturating_sub(1),
            n => n - 1,
        };
        sensor.observe(t, &self.x);
        if self.control_sample {
            self.measured = sensor.measure(t, &self.x);
        }
    }

    /// The second part of step `k`: an output due now delivered; at a control sample the
    /// controller's output from the measurement (at time `t`, the `reference` then, the sample
    /// `period`), delivered at once or `delay` steps later through the `actuators`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn act<C: Controller<T>>(
        &mut self,
        controller: &mut C,
        k: u64,
        t: T::Scalar,
        reference: &Reference<T>,
        period: T::Scalar,
        delay: u64,
        actuators: &Actuators<T>,
    ) {
        if let Some((at, next)) = self.pending {
            if at == k {
                self.pending = None;
                self.deliver(next, actuators);
            }
        }
        if !self.control_sample {
            return;
        }
        let h = Heading::new(pose(&self.measured).z);
        let next = controller.update(t, &self.measured, &h, reference, period);
        // The plant's heading is the same number (bit for bit: ±0 told apart) in every run.
        if pose(&self.measured).z.same(pose(&self.x).z).all() {
            self.heading = Some(h);
        }
        if delay == 0 {
            self.deliver(next, actuators);
        } else {
            self.pending = Some((k.saturating_add(delay), next));
        }
    }

    /// `next` in force, its input as the actuators deliver it after the one in force.
    #[inline(always)]
    fn deliver(&mut self, mut next: Diagnostics<T>, actuators: &Actuators<T>) {
        if actuators.shapes() {
            next.u = actuators.actuate(&next.u, &self.diagnostics.u);
        }
        self.diagnostics = next;
    }

    /// The step's sample for the recorder (step `k`, time `t`, the `reference` then, the
    /// controller's `adaptation`).
    #[inline(always)]
    pub fn sample<'a>(
        &'a self,
        k: u64,
        t: T,
        reference: &'a Reference<T>,
        adaptation: &'a [T],
    ) -> Sample<'a, T> {
        Sample {
            step: k,
            t,
            state: &self.x,
            measured: &self.measured,
            reference,
            diagnostics: &self.diagnostics,
            adaptation,
            control_sample: self.control_sample,
        }
    }

    /// The last part of a step: one RK4 step of `dt` from time `t` with the input in force held;
    /// which runs are within `bound` (finite, every component's magnitude at most it).
    #[inline(always)]
    pub fn advance<S: Scalar, P: Dynamics<T, S>>(
        &mut self,
        plant: &P,
        t: S,
        dt: S,
        bound: T,
    ) -> T::Mask {
        // One call, the heading chosen before it: a call in each arm inlined the plant's RK4
        // twice into the step loop, which pushed other code out of line.
        let heading = match self.heading.take() {
            Some(h) => h,
            None => Heading::of(&self.x),
        };
        self.x = plant.rk4_step(t, &self.x, &heading, &self.diagnostics.u, dt);
        within(self.x.as_slice(), bound)
    }

    /// Runs that are not `live` set to rest at the origin.
    #[inline(always)]
    pub fn park(&mut self, live: T::Mask) {
        self.x = self.x.map(|v| v.select(live, T::zero()));
    }
}

/// `t` of the clock `S` in the values' scalar `U` (exact when they are the same type).
#[inline(always)]
pub fn retime<S: Scalar, U: Scalar>(t: S) -> U {
    nalgebra::convert(to_f64(t))
}

/// A reference of the clock's type in the loop's values.
#[inline(always)]
pub fn reference_in<S: Scalar, T: Real>(r: &Reference<S>) -> Reference<T> {
    let to = |v: &Vector3<S>| v.map(|x| lit::<T>(to_f64(x)));
    Reference {
        position: to(&r.position),
        velocity: to(&r.velocity),
        acceleration: to(&r.acceleration),
    }
}

impl<P, C, R, Se> ClosedLoop<P, C, R, Se> {
    /// The loop from `initial` for `config.steps()` steps: every step [`LoopState`]'s, each
    /// recorded into `runs`, which say which runs still go. Returns the last state.
    #[inline(always)]
    pub(crate) fn drive<S, T, K>(
        &mut self,
        initial: &State<T>,
        config: &SimConfig<S>,
        runs: &mut K,
    ) -> State<T>
    where
        S: Scalar,
        T: Real,
        P: Dynamics<T, S>,
        C: Controller<T>,
        R: Trajectory<S>,
        Se: Sensor<T, S>,
        K: Recorder<T> + Runs<T>,
    {
        let mut state = LoopState::new(initial);
        let actuators = Actuators::of(config);
        let period = retime::<S, T::Scalar>(config.control_period());
        let bound = lit::<T>(to_f64(config.state_bound()));
        let check_every = runs.check_interval().max(1);
        let mut to_check = check_every;
        let (every, delay, steps) = (config.control_every, config.delay_steps, config.steps);
        for k in 0..=steps {
            let t = config.time(k);
            let tt = retime::<S, T::Scalar>(t);
            let reference = reference_in(&self.reference.sample(t));
            state.sense(&mut self.sensor, every, t);
            let controller = &mut self.controller;
            state.act(controller, k, tt, &reference, period, delay, &actuators);
            runs.record(&state.sample(k, T::splat(tt), &reference, controller.adaptation()));
            if k == steps {
                break;
            }
            to_check -= 1;
            if to_check == 0 {
                to_check = check_every;
                if runs.should_stop() {
                    runs.interrupted(k, to_f64(t));
                    break;
                }
            }
            let fine = state.advance(&self.plant, t, config.dt, bound);
            if !fine.all() {
                // A copy: the loop's state lent to a function not inlined would keep it in
                // memory, not registers, at every step (measured: +25 % a lane-step).
                let x = state.x;
                runs.diverged(k.saturating_add(1), &x, fine);
                let live = runs.live();
                if live.none() {
                    break;
                }
                state.park(live);
            }
        }
        state.x
    }
}

/// One run's [`Runs`]: its recorder, and its end with the error that ended it.
pub(crate) struct One<'a, S, K> {
    pub(crate) recorder: &'a mut K,
    pub(crate) config: &'a SimConfig<S>,
    pub(crate) end: Option<Error>,
}

impl<S: Scalar, K: Recorder<S>> Recorder<S> for One<'_, S, K> {
    #[inline(always)]
    fn record(&mut self, sample: &Sample<'_, S>) {
        self.recorder.record(sample);
    }

    #[inline(always)]
    fn should_stop(&mut self) -> bool {
        self.recorder.should_stop()
    }

    #[inline(always)]
    fn check_interval(&self) -> u64 {
        self.recorder.check_interval()
    }
}

impl<S: Scalar, K> Runs<S> for One<'_, S, K> {
    #[inline(always)]
    fn live(&self) -> bool {
        self.end.is_none()
    }

    fn diverged(&mut self, step: u64, state: &State<S>, _fine: bool) {
        self.end = self.config.check_state(step, state).err();
    }

    fn interrupted(&mut self, step: u64, time: f64) {
        self.end = Some(Error::Interrupted { step, time });
    }
}
