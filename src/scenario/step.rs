//! A scenario advanced one control period at a time by the caller (a reinforcement-learning
//! environment, a co-simulation): the true plant with its disturbance, the sensor (noise and
//! software in the loop), the computation delay and the actuator limits and quantisation as in
//! a run, the input from outside.
//!
//! What it observes is [`Stepper::observation`]: the measured errors and velocity, a lost sample
//! (a measurement that is not finite, as `sensor_dropout` gives) holding the last one.

use nalgebra::{SimdBool, Vector3};

use super::plant::LoopPlant;
use super::sensing::LoopSensor;
use super::sil::ScenarioSensor;
use super::{controller::AnyController, ParameterError, ValidScenario};
use crate::controller::{Controller, Diagnostics};
use crate::error::Error;
use crate::plant::{Heading, State};
use crate::sim::{Actuators, LoopState};
use crate::trajectory::{Reference, Trajectory};

/// See the module documentation. Its time is `k · control_period`. Each control period is
/// the one closed-loop step ([`LoopState`]'s, as [`ValidScenario::run`]'s) driven by the command
/// from outside.
#[derive(Clone, Debug)]
pub struct Stepper {
    valid: ValidScenario,
    state: LoopState<f64>,
    plant: LoopPlant<f64>,
    sensor: LoopSensor<f64>,
    actuators: Actuators<f64>,
    sample: u64,
    controller: AnyController,
    /// The latest finite observation (zeros before any) and whether this sample's was lost.
    observation: [f64; OBSERVATION],
    lost: bool,
}

/// Values of an observation: `[e, ė, β̇]` (see [`Stepper::observation`]).
pub const OBSERVATION: usize = 9;

/// The command from outside, as the loop's controller: its output at a sample.
struct Command(Vector3<f64>);

impl Controller<f64> for Command {
    fn update(
        &mut self,
        _: f64,
        _: &State<f64>,
        _: &Heading<f64>,
        _: &Reference<f64>,
        _: f64,
    ) -> Diagnostics<f64> {
        Diagnostics {
            u: self.0,
            ..Diagnostics::default()
        }
    }

    fn reset(&mut self) {}
}

impl Stepper {
    /// At the scenario's start, its sensor seeded by its `seed`.
    pub fn new(valid: &ValidScenario) -> Self {
        let sensor = valid.sensor.clone();
        Self::start(valid.clone(), sensor)
    }

    /// At the start of `valid` with `sensor`.
    fn start(valid: ValidScenario, sensor: ScenarioSensor) -> Self {
        let mut s = Self {
            state: LoopState::new(&valid.start),
            plant: LoopPlant::alone(&valid.plant),
            sensor: LoopSensor::alone(&sensor),
            actuators: Actuators::of(&valid.config),
            sample: 0,
            controller: valid.controller(),
            observation: [0.0; OBSERVATION],
            lost: false,
            valid,
        };
        s.sense();
        s
    }

    /// Back to the start; `seed` (if any) re-seeds the sensor's random streams (noise, lost
    /// samples).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), ParameterError> {
        let v = &self.valid;
        let sensor = match seed {
            None => v.sensor.clone(),
            Some(seed) => ScenarioSensor::of(&v.scenario, seed, v.plant.initial, v.model_plant)?,
        };
        *self = Self::start(self.valid.clone(), sensor);
        Ok(())
    }

    /// The first part of the step at this sample (a control sample): the sensor's look and its
    /// measurement, and the observation from it.
    fn sense(&mut self) {
        let t = self.time();
        let every = self.valid.config.control_every();
        self.state.sense(&mut self.sensor, every, t);
        let m = self.state.measured;
        let r = self.reference();
        let (pose, rate) = (m.fixed_rows::<3>(0), m.fixed_rows::<3>(3));
        let mut e = pose - r.position;
        // The heading error modulo 2π, as the controllers take it (a wrapped yaw works).
        e.z = crate::wrap_angle(e.z);
        let de = rate - r.velocity;
        let mut next = [0.0; OBSERVATION];
        for (slot, v) in next
            .iter_mut()
            .zip(e.iter().chain(de.iter()).chain(rate.iter()))
        {
            *slot = *v;
        }
        self.lost = !next.iter().all(|v| v.is_finite());
        if !self.lost {
            self.observation = next;
        }
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &ValidScenario {
        &self.valid
    }

    /// What the controller observes now, from the measurement: `[e, ė, β̇]`, the pose error
    /// `β − β_d` (m, m, rad; the heading's modulo 2π), its rate (m/s, m/s, rad/s) and the
    /// velocity (m/s, m/s, rad/s). A lost sample (a measurement not finite: `sensor_dropout`)
    /// holds the last observation ([`Stepper::lost`] says so), zeros when it is the first
    /// sample; so every value is always finite.
    pub fn observation(&self) -> [f64; OBSERVATION] {
        self.observation
    }

    /// Whether this sample's measurement was lost (its observation held).
    pub fn lost(&self) -> bool {
        self.lost
    }

    /// The reference at time `t`, s.
    pub fn reference_at(&self, t: f64) -> Reference<f64> {
        self.valid.reference.sample(t)
    }

    /// The time now, s.
    pub fn time(&self) -> f64 {
        self.valid
            .config
            .time(self.sample * self.valid.config.control_every())
    }

    /// Whether the run's end is reached.
    pub fn done(&self) -> bool {
        self.sample * self.valid.config.control_every() >= self.valid.config.steps()
    }

    /// The true state now.
    pub fn state(&self) -> State<f64> {
        self.state.x
    }

    /// What the sensor measured now.
    pub fn measured(&self) -> State<f64> {
        self.state.measured
    }

    /// The reference now.
    pub fn reference(&self) -> Reference<f64> {
        self.valid.reference.sample(self.time())
    }

    /// The true pose error `β − β_d` now (not the measured one), m, m, rad; the heading's
    /// modulo 2π, in (−π, π], as a run's trace and metrics and the controllers take it.
    pub fn error(&self) -> Vector3<f64> {
        let mut e = self.state().fixed_rows::<3>(0) - self.reference().position;
        e.z = crate::angle::wrap_angle(e.z);
        e
    }

    /// The input in force (after the actuator limits).
    pub fn input(&self) -> Vector3<f64> {
        self.state.diagnostics.u
    }

    /// The scenario's own controller's command for this sample, from the measurement (its
    /// adaptation advances: call it once per sample, or not at all).
    pub fn builtin(&mut self) -> Vector3<f64> {
        let period = self.valid.config.control_period();
        let (t, m, r) = (self.time(), self.state.measured, self.reference());
        self.controller.sample(t, &m, &r, period).u
    }

    /// Applies `u` through the actuator limits and quantisation, after the computation delay
    /// (the previous input holding until then), for one control period; then measures. Stops
    /// with [`Error::Diverged`] as a run does.
    pub fn step(&mut self, u: &Vector3<f64>) -> Result<(), Error> {
        let config = self.valid.config;
        let (every, delay) = (config.control_every(), config.delay_steps());
        let first = self.sample * every;
        let (period, bound) = (config.control_period(), config.state_bound());
        let reference = self.reference();
        let mut command = Command(*u);
        for k in first..first + every {
            let t = config.time(k);
            if k > first {
                self.state.sense(&mut self.sensor, every, t);
            }
            let a = &self.actuators;
            self.state
                .act(&mut command, k, t, &reference, period, delay, a);
            if !self.state.advance(&self.plant, t, config.dt(), bound).all() {
                return config.check_state(k + 1, &self.state.x);
            }
        }
        self.sample += 1;
        self.sense();
        Ok(())
    }
}
