//! A scenario advanced one control period at a time by the caller (a reinforcement-learning
//! environment, a co-simulation): the true plant with its disturbance, the sensor (noise and
//! software in the loop), the computation delay and the actuator limits and quantisation as in
//! a run, the input from outside.
//!
//! What it observes is [`Stepper::observation`]: the measured errors and velocity, a lost sample
//! (a measurement that is not finite, as `sensor_dropout` gives) holding the last one.

use nalgebra::Vector3;

use super::sil::ScenarioSensor;
use super::{controller::AnyController, ParameterError, ValidScenario};
use crate::controller::Controller;
use crate::error::Error;
use crate::plant::State;
use crate::sim::{Dynamics, Sensor};
use crate::trajectory::{Reference, Trajectory};

/// See the module documentation. Its time is `k · control_period`.
#[derive(Clone, Debug)]
pub struct Stepper {
    valid: ValidScenario,
    x: State<f64>,
    measured: State<f64>,
    sample: u64,
    u: Vector3<f64>,
    /// A command still waiting for its computation delay, and the step it takes effect.
    pending: Option<(u64, Vector3<f64>)>,
    sensor: ScenarioSensor,
    controller: AnyController,
    /// The latest finite observation (zeros before any) and whether this sample's was lost.
    observation: [f64; OBSERVATION],
    lost: bool,
}

/// Values of an observation: `[e, ė, β̇]` (see [`Stepper::observation`]).
pub const OBSERVATION: usize = 9;

impl Stepper {
    /// At the scenario's start, its sensor seeded by its `seed`.
    pub fn new(valid: &ValidScenario) -> Self {
        let mut s = Self {
            valid: valid.clone(),
            x: State::from(valid.start_state()),
            measured: State::from(valid.start_state()),
            sample: 0,
            u: Vector3::zeros(),
            pending: None,
            sensor: valid.sensor.clone(),
            controller: valid.controller(),
            observation: [0.0; OBSERVATION],
            lost: false,
        };
        s.observe_and_measure();
        s
    }

    /// Back to the start; `seed` (if any) re-seeds the sensor's random streams (noise, lost
    /// samples).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), ParameterError> {
        let v = &self.valid;
        self.sensor = match seed {
            None => v.sensor.clone(),
            Some(seed) => ScenarioSensor::of(&v.scenario, seed, v.plant.initial, v.model_plant)?,
        };
        self.x = State::from(v.start_state());
        self.sample = 0;
        self.u = Vector3::zeros();
        self.pending = None;
        self.controller = v.controller();
        self.observation = [0.0; OBSERVATION];
        self.observe_and_measure();
        Ok(())
    }

    fn observe_and_measure(&mut self) {
        let t = self.time();
        self.sensor.observe(t, &self.x);
        self.measured = self.sensor.measure(t, &self.x);
        let m = self.measured;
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
        self.x
    }

    /// What the sensor measured now.
    pub fn measured(&self) -> State<f64> {
        self.measured
    }

    /// The reference now.
    pub fn reference(&self) -> Reference<f64> {
        self.valid.reference.sample(self.time())
    }

    /// The input in force (after the actuator limits).
    pub fn input(&self) -> Vector3<f64> {
        self.u
    }

    /// The scenario's own controller's command for this sample, from the measurement (its
    /// adaptation advances: call it once per sample, or not at all).
    pub fn builtin(&mut self) -> Vector3<f64> {
        let period = self.valid.config.control_period();
        let (t, m, r) = (self.time(), self.measured, self.reference());
        self.controller.update(t, &m, &r, period).u
    }

    /// Applies `u` through the actuator limits and quantisation, after the computation delay
    /// (the previous input holding until then), for one control period; then measures. Stops
    /// with [`Error::Diverged`] as a run does.
    pub fn step(&mut self, u: &Vector3<f64>) -> Result<(), Error> {
        let config = self.valid.config;
        let first = self.sample * config.control_every();
        // The command of the previous sample (a delay of a whole period) and this one's.
        let mut queue = [
            self.pending.take(),
            Some((first + config.delay_steps(), *u)),
        ];
        for k in first..first + config.control_every() {
            for slot in queue.iter_mut() {
                if let Some((at, command)) = *slot {
                    if at == k {
                        *slot = None;
                        self.u = if config.shapes_input() {
                            config.actuate(&command, &self.u)
                        } else {
                            command
                        };
                    }
                }
            }
            let t = config.time(k);
            if k > first {
                self.sensor.observe(t, &self.x);
            }
            self.x = self.valid.plant.rk4_step(t, &self.x, &self.u, config.dt());
            if let Some(component) = self
                .x
                .iter()
                .position(|v| !(v.is_finite() && v.abs() <= config.state_bound()))
            {
                return Err(Error::Diverged {
                    step: k + 1,
                    time: config.time(k + 1),
                    state: self.x.into(),
                    component,
                    bound: config.state_bound(),
                });
            }
        }
        let [old, new] = queue;
        self.pending = new.or(old);
        self.sample += 1;
        self.observe_and_measure();
        Ok(())
    }
}
