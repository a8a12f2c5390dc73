//! A scenario advanced one control period at a time by the caller (a reinforcement-learning
//! environment, a co-simulation): the true plant with its disturbance, the sensor and the
//! actuator limits as in a run, the input from outside.

use nalgebra::Vector3;

use super::{controller::AnyController, ValidScenario};
use crate::controller::Controller;
use crate::error::Error;
use crate::noise::PoseNoise;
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
    sensor: Option<PoseNoise<f64>>,
    controller: AnyController,
}

impl Stepper {
    /// At the scenario's start, its sensor seeded by its `seed`.
    pub fn new(valid: &ValidScenario) -> Self {
        let mut s = Self {
            valid: valid.clone(),
            x: State::from(valid.start_state()),
            measured: State::from(valid.start_state()),
            sample: 0,
            u: Vector3::zeros(),
            sensor: valid.noise.clone(),
            controller: valid.controller(),
        };
        s.measure();
        s
    }

    /// Back to the start; `seed` (if any) re-seeds the sensor's noise.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), Error> {
        let mut sensor = self.valid.noise.clone();
        if let (Some(seed), Some(spec)) = (seed, &self.valid.scenario.noise) {
            sensor = Some(PoseNoise::new(spec.power, spec.sample_time, seed)?);
        }
        self.sensor = sensor;
        self.x = State::from(self.valid.start_state());
        self.sample = 0;
        self.u = Vector3::zeros();
        self.controller = self.valid.controller();
        self.measure();
        Ok(())
    }

    fn measure(&mut self) {
        let t = self.time();
        self.measured = match &mut self.sensor {
            Some(s) => s.measure(t, &self.x),
            None => self.x,
        };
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

    /// Applies `u` through the actuator limits and holds it for one control period; then
    /// measures. Stops with [`Error::Diverged`] as a run does.
    pub fn step(&mut self, u: &Vector3<f64>) -> Result<(), Error> {
        let config = self.valid.config;
        self.u = if config.max_input().is_some() || config.max_rate().is_some() {
            config.actuate(u, &self.u)
        } else {
            *u
        };
        let first = self.sample * config.control_every();
        for k in first..first + config.control_every() {
            let t = config.time(k);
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
        self.sample += 1;
        self.measure();
        Ok(())
    }
}
