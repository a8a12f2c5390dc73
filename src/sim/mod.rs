//! The closed loop: plant integrated by RK4, controller sampled and held (zero-order hold),
//! samples pushed to a caller-supplied recorder. Nothing in the step loop allocates.

use nalgebra::Vector3;

use crate::controller::{Controller, Diagnostics};
use crate::error::Error;
use crate::integrate::rk4_step;
use crate::plant::{Heading, Plant, State};
use crate::real::{zeros, Real, Scalar};
use crate::trajectory::{Reference, Trajectory};

mod config;
mod step;

pub use config::SimConfig;
pub use step::{reference_in, retime, Actuators, LoopState, Runs};

/// Continuous-time dynamics `ẋ = f(t, x, u)` of the 6-state plant, for one run or for
/// several side by side (`T` a [`Real`]); time is shared by the runs (`S`, s: by default
/// `T::Scalar`; the scenario layer's lanes of `f32` keep time in `f64`).
pub trait Dynamics<T: Real, S: Scalar = <T as Real>::Scalar> {
    /// The state derivative at time `t` (s) with input `u` held.
    fn derivative(&self, t: S, state: &State<T>, u: &Vector3<T>) -> State<T>;

    /// One RK4 step of length `h` from `(t, state)` with `u` held, `heading` the heading of
    /// `state` with its sine and cosine ([`Heading::of`] `state`: computed once a sample for the
    /// controller and the plant). The default is [`rk4_step`] on [`Dynamics::derivative`]
    /// (the heading unused); a dynamics may provide a faster equivalent.
    #[inline]
    fn rk4_step(
        &self,
        t: S,
        state: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: S,
    ) -> State<T> {
        let _ = heading;
        rk4_step(|tt, xx| self.derivative(tt, xx, u), t, state, h)
    }
}

impl<T: Real> Dynamics<T> for Plant<T> {
    #[inline]
    fn derivative(&self, _t: T::Scalar, state: &State<T>, u: &Vector3<T>) -> State<T> {
        Plant::derivative(self, state, u, &zeros())
    }

    #[inline]
    fn rk4_step(
        &self,
        t: T::Scalar,
        state: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: T::Scalar,
    ) -> State<T> {
        Plant::rk4_step(self, t, state, heading, u, h, |_, _| zeros())
    }
}

impl<T: Real, S: Scalar, P: Dynamics<T, S> + ?Sized> Dynamics<T, S> for &P {
    #[inline]
    fn derivative(&self, t: S, state: &State<T>, u: &Vector3<T>) -> State<T> {
        (**self).derivative(t, state, u)
    }

    #[inline]
    fn rk4_step(
        &self,
        t: S,
        state: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: S,
    ) -> State<T> {
        (**self).rk4_step(t, state, heading, u, h)
    }
}

/// An additive disturbance `d(t, x) = [D_fx, D_fy, D_fφ]` on the accelerations (m/s², rad/s²).
pub trait Disturbance<T: Real> {
    /// The disturbance at time `t` and state `state`.
    fn at(&self, t: T::Scalar, state: &State<T>) -> Vector3<T>;
}

impl<T: Real, F: Fn(T::Scalar, &State<T>) -> Vector3<T>> Disturbance<T> for F {
    #[inline]
    fn at(&self, t: T::Scalar, state: &State<T>) -> Vector3<T> {
        self(t, state)
    }
}

/// A plant with an additive disturbance: `β̈ = A β̇ + B u + d(t, x)`.
#[derive(Clone, Copy, Debug)]
pub struct Disturbed<P, D> {
    /// The undisturbed plant.
    pub plant: P,
    /// The disturbance.
    pub disturbance: D,
}

impl<T: Real, D: Disturbance<T>> Dynamics<T> for Disturbed<Plant<T>, D> {
    #[inline]
    fn derivative(&self, t: T::Scalar, state: &State<T>, u: &Vector3<T>) -> State<T> {
        self.plant
            .derivative(state, u, &self.disturbance.at(t, state))
    }

    #[inline]
    fn rk4_step(
        &self,
        t: T::Scalar,
        state: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: T::Scalar,
    ) -> State<T> {
        self.plant.rk4_step(t, state, heading, u, h, |tt, xx| {
            self.disturbance.at(tt, xx)
        })
    }
}

/// What the controller sees of the state (of one run or of several side by side, `T`; time
/// `S`, s, by default `T::Scalar`).
pub trait Sensor<T: Real, S: Scalar = <T as Real>::Scalar> {
    /// The measurement of `state` at time `t` (at control samples).
    fn measure(&mut self, t: S, state: &State<T>) -> State<T>;

    /// Sees the true `state` at every integration step, before any sample at that step (for
    /// sensors that integrate, e.g. wheel encoders). Default: nothing.
    #[inline]
    fn observe(&mut self, _t: S, _state: &State<T>) {}
}

/// A sensor that reports the true state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PerfectSensor;

impl<T: Real, S: Scalar> Sensor<T, S> for PerfectSensor {
    #[inline]
    fn measure(&mut self, _t: S, state: &State<T>) -> State<T> {
        *state
    }
}

/// One instant of the closed loop, lent to the recorder (a view: nothing is copied per step;
/// copy out what you keep).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<'a, T: Real> {
    /// Integration step index, 0 = the initial state.
    pub step: u64,
    /// Time, s.
    pub t: T,
    /// True plant state.
    pub state: &'a State<T>,
    /// What the controller saw at its latest sample (the sensor's output; the true state with
    /// a perfect sensor).
    pub measured: &'a State<T>,
    /// Reference at `t`.
    pub reference: &'a Reference<T>,
    /// The controller output in force over `[t, t + dt)` (computed at the latest sample, from
    /// the measured state).
    pub diagnostics: &'a Diagnostics<T>,
    /// The controller's adaptation state after its latest sample ([`Controller::adaptation`]).
    pub adaptation: &'a [T],
    /// Whether the controller was sampled at this step.
    pub control_sample: bool,
}

impl<T: Real> Sample<'_, T> {
    /// The true tracking error `β − β_d` (not the measured one), m, m, rad; the heading's
    /// modulo 2π, in (−π, π], as the controllers take it.
    #[inline]
    pub fn error(&self) -> Vector3<T> {
        let mut e = self.state.fixed_rows::<3>(0) - self.reference.position;
        e.z = crate::angle::wrap_angle(e.z);
        e
    }
}

/// Receives every integration step's [`Sample`] (of one run, or of several side by side).
pub trait Recorder<T: Real> {
    /// Called once per step, from step 0 (the initial state) to the last.
    fn record(&mut self, sample: &Sample<'_, T>);

    /// Asked every [`Recorder::check_interval`] steps: `true` stops the run with
    /// [`Error::Interrupted`] (e.g. a stop flag set by Ctrl-C). The default never stops.
    #[inline]
    fn should_stop(&mut self) -> bool {
        false
    }

    /// Steps between two [`Recorder::should_stop`] questions (≥ 1; read once per run).
    #[inline]
    fn check_interval(&self) -> u64 {
        CHECK_EVERY
    }
}

/// The default steps between two [`Recorder::should_stop`] questions: few enough that a stop
/// is answered at once for a person, many enough that asking costs nothing against the steps
/// (their time on a paper run: docs/benchmarks.md, "One closed loop").
pub const CHECK_EVERY: u64 = 4096;

impl<T: Real, F: FnMut(&Sample<'_, T>)> Recorder<T> for F {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, T>) {
        self(sample)
    }
}

/// A recorder that keeps nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Discard;

impl<T: Real> Recorder<T> for Discard {
    #[inline]
    fn record(&mut self, _sample: &Sample<'_, T>) {}
}

/// Passes every `every`-th step (and the last) to `inner`: steps 0, `every`, 2 `every`, … and
/// `last`. The steps arrive in order from 0 (as a [`Recorder`]'s do): a countdown decides,
/// not a division per step, and step 0 starts it again (the same decimation can record
/// another run).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decimate<R> {
    every: u64,
    last: u64,
    /// Steps to go before the next kept one (0: the next step is kept).
    to_next: u64,
    /// Where kept samples go.
    pub inner: R,
}

impl<R> Decimate<R> {
    /// Keeps steps whose index is a multiple of `every` (≥ 1; 0 is taken as 1) and the final
    /// step, `last`.
    pub fn new(every: u64, last: u64, inner: R) -> Self {
        Self {
            every: every.max(1),
            last,
            to_next: 0,
            inner,
        }
    }

    /// Keep steps whose index is a multiple of this (≥ 1).
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Index of the final step, always kept.
    pub fn last(&self) -> u64 {
        self.last
    }

    /// Whether `step`, the next in order, is kept (counted: ask once per step). For a caller
    /// that makes a sample only for the steps kept, then gives it to [`Decimate::inner`].
    #[inline]
    pub fn keeps(&mut self, step: u64) -> bool {
        if step == 0 {
            self.to_next = 0;
        }
        let kept = self.to_next == 0 || step == self.last;
        self.to_next = match self.to_next {
            0 => self.every - 1,
            n => n - 1,
        };
        kept
    }
}

impl<T: Real, R: Recorder<T>> Recorder<T> for Decimate<R> {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, T>) {
        if self.keeps(sample.step) {
            self.inner.record(sample);
        }
    }
}

/// Sends every sample to both recorders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tee<A, B>(pub A, pub B);

impl<T: Real, A: Recorder<T>, B: Recorder<T>> Recorder<T> for Tee<A, B> {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, T>) {
        self.0.record(sample);
        self.1.record(sample);
    }

    #[inline]
    fn should_stop(&mut self) -> bool {
        self.0.should_stop() || self.1.should_stop()
    }

    #[inline]
    fn check_interval(&self) -> u64 {
        self.0.check_interval().min(self.1.check_interval())
    }
}

/// The pieces of a closed loop: plant, controller, reference, sensor.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop<P, C, R, S = PerfectSensor> {
    /// The true plant.
    pub plant: P,
    /// The controller.
    pub controller: C,
    /// The reference trajectory.
    pub reference: R,
    /// What the controller sees.
    pub sensor: S,
}

impl<P, C, R> ClosedLoop<P, C, R, PerfectSensor> {
    /// A loop with perfect measurements.
    pub fn new(plant: P, controller: C, reference: R) -> Self {
        Self {
            plant,
            controller,
            reference,
            sensor: PerfectSensor,
        }
    }
}

impl<P, C, R, S> ClosedLoop<P, C, R, S> {
    /// The same loop with another sensor.
    pub fn with_sensor<S2>(self, sensor: S2) -> ClosedLoop<P, C, R, S2> {
        ClosedLoop {
            plant: self.plant,
            controller: self.controller,
            reference: self.reference,
            sensor,
        }
    }

    /// Runs from `initial` for `config.steps()` steps, recording every step (0 to last) into
    /// `recorder`; returns the final state. The controller is sampled at steps that are
    /// multiples of `config.control_every()`; its command takes effect after the computation
    /// delay ([`SimConfig::with_compute_delay`], none by default), passed through the actuator
    /// limits and quantisation ([`SimConfig::actuate`]; the recorded diagnostics are those in
    /// force, with the delivered input) and held across the RK4 stages.
    ///
    /// Stops with [`Error::Diverged`] when a state is not finite or leaves the bound; the
    /// recorder then holds everything up to the last good step.
    #[inline(always)]
    pub fn run<T, K>(
        &mut self,
        initial: &State<T>,
        config: &SimConfig<T>,
        recorder: &mut K,
    ) -> Result<State<T>, Error>
    where
        T: Scalar,
        P: Dynamics<T>,
        C: Controller<T>,
        R: Trajectory<T>,
        S: Sensor<T>,
        K: Recorder<T>,
    {
        config.check_state(0, initial)?;
        let mut runs = step::One {
            recorder,
            config,
            end: None,
        };
        let x = self.drive(initial, config, &mut runs);
        runs.end.map_or(Ok(x), Err)
    }
}
