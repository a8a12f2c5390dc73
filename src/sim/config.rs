//! The timing and actuator limits of a closed-loop run.

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{lit, to_f64, Scalar};

/// Timing of a run: integration step, duration, control period, divergence bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<T> {
    pub(super) dt: T,
    pub(super) steps: u64,
    pub(super) control_every: u64,
    pub(super) state_bound: T,
    pub(super) max_input: Option<T>,
    pub(super) max_rate: Option<T>,
    /// Steps from a control sample until its output takes effect (the computation delay).
    pub(super) delay_steps: u64,
    /// Input quantisation step (PWM resolution), input units.
    pub(super) input_quantum: Option<T>,
}

impl<T: Scalar> SimConfig<T> {
    /// `dt` s (> 0), `t_end` s (≥ dt; rounded to whole steps), `control_period` s (a whole
    /// multiple of `dt`). The divergence bound defaults to 1e6 on every state component.
    pub fn new(dt: T, t_end: T, control_period: T) -> Result<Self, Error> {
        check("dt", dt, Expected::Positive)?;
        check("t_end", t_end, Expected::Positive)?;
        check("control_period", control_period, Expected::Positive)?;
        let tol = T::default_epsilon().sqrt();
        let steps = (t_end / dt).round();
        if steps < T::one() {
            return Err(Error::InvalidParameter {
                field: "t_end",
                value: to_f64(t_end),
                expected: Expected::AtLeastOneStep,
            });
        }
        if to_f64(steps) > 1e15 {
            // Named: the one of the two farther from the paper's (1e-4 s, 5 s), in ratio.
            let far = |v: T, usual: f64| {
                nalgebra::ComplexField::abs(nalgebra::ComplexField::ln(to_f64(v) / usual))
            };
            let (field, value) = if far(t_end, 5.0) > far(dt, 1e-4) {
                ("t_end", t_end)
            } else {
                ("dt", dt)
            };
            return Err(Error::InvalidParameter {
                field,
                value: to_f64(value),
                expected: Expected::NotTooManySteps,
            });
        }
        let ratio = control_period / dt;
        let every = ratio.round();
        if every < T::one() || (ratio - every).abs() > tol * every || to_f64(every) > 1e15 {
            return Err(Error::InvalidParameter {
                field: "control_period",
                value: to_f64(control_period),
                expected: Expected::MultipleOfStep,
            });
        }
        Ok(Self {
            dt,
            steps: to_f64(steps) as u64,
            control_every: to_f64(every) as u64,
            state_bound: lit(1e6),
            max_input: None,
            max_rate: None,
            delay_steps: 0,
            input_quantum: None,
        })
    }

    /// The same timing with actuator limits in the loop: each wheel input is clipped to
    /// `|uᵢ| ≤ max_input` and may change by at most `max_rate · period` per control sample
    /// (`max_rate` in input units per second; the actuators start from 0). `None`: unlimited.
    pub fn with_actuator_limits(
        mut self,
        max_input: Option<T>,
        max_rate: Option<T>,
    ) -> Result<Self, Error> {
        if let Some(u) = max_input {
            check("input_limit", u, Expected::Positive)?;
        }
        if let Some(r) = max_rate {
            check("rate_limit", r, Expected::Positive)?;
        }
        self.max_input = max_input;
        self.max_rate = max_rate;
        Ok(self)
    }

    /// What the actuators deliver when `command` follows `previous` one control period later
    /// ([`super::Actuators`], which the loop builds once).
    #[inline]
    pub fn actuate(&self, command: &Vector3<T>, previous: &Vector3<T>) -> Vector3<T> {
        super::Actuators::of(self).actuate(command, previous)
    }

    /// Whether [`SimConfig::actuate`] changes anything (limits or quantisation are set).
    #[inline]
    pub fn shapes_input(&self) -> bool {
        self.max_input.is_some() || self.max_rate.is_some() || self.input_quantum.is_some()
    }

    /// The same timing with a computation delay: each control sample's output takes effect
    /// `delay` s after the sample (≥ 0, a whole multiple of `dt`, at most the control period:
    /// a controller slower than its period overruns). Until then the previous output holds.
    pub fn with_compute_delay(mut self, delay: T) -> Result<Self, Error> {
        let refuse = || Error::InvalidParameter {
            field: "compute_delay",
            value: to_f64(delay),
            expected: Expected::DelayWithinPeriod,
        };
        check("compute_delay", delay, Expected::NonNegative)?;
        let ratio = delay / self.dt;
        let steps = ratio.round();
        let tol = T::default_epsilon().sqrt();
        if (ratio - steps).abs() > tol * steps.max(T::one())
            || to_f64(steps) > self.control_every as f64
        {
            return Err(refuse());
        }
        self.delay_steps = to_f64(steps) as u64;
        Ok(self)
    }

    /// The same timing with the delivered inputs quantised to whole multiples of `quantum`
    /// (> 0, input units; a PWM of `N` steps over `±input_limit` has `quantum = input_limit /
    /// N`), after the limits.
    pub fn with_input_quantum(mut self, quantum: T) -> Result<Self, Error> {
        self.input_quantum = Some(check("pwm_resolution", quantum, Expected::Positive)?);
        Ok(self)
    }

    /// The computation delay, s.
    pub fn compute_delay(&self) -> T {
        self.time(self.delay_steps)
    }

    /// The computation delay in integration steps.
    pub fn delay_steps(&self) -> u64 {
        self.delay_steps
    }

    /// Wheel input limit, if any.
    pub fn max_input(&self) -> Option<T> {
        self.max_input
    }
    /// Wheel input rate limit (per second), if any.
    pub fn max_rate(&self) -> Option<T> {
        self.max_rate
    }

    /// The same timing with a divergence bound: a run stops with [`Error::Diverged`] once any
    /// state component's magnitude exceeds `bound` (> 0 and at most
    /// [`MAX_MEASUREMENT`](crate::controller::MAX_MEASUREMENT) = 1e6, beyond which the
    /// controllers refuse a measurement as a glitch; SI units) or is not finite.
    pub fn with_state_bound(mut self, bound: T) -> Result<Self, Error> {
        self.state_bound = check("state_bound", bound, Expected::Positive)?;
        if bound > lit(crate::controller::MAX_MEASUREMENT) {
            return Err(Error::InvalidParameter {
                field: "state_bound",
                value: to_f64(bound),
                expected: Expected::PlausibleBound,
            });
        }
        Ok(self)
    }

    /// Integration step, s.
    pub fn dt(&self) -> T {
        self.dt
    }
    /// Number of integration steps (the run records `steps + 1` instants).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Integration steps per control sample.
    pub fn control_every(&self) -> u64 {
        self.control_every
    }
    /// Control period, s.
    pub fn control_period(&self) -> T {
        self.dt * lit::<T>(self.control_every as f64)
    }
    /// Final time, s.
    pub fn t_end(&self) -> T {
        self.time(self.steps)
    }
    /// Divergence bound on each state component.
    pub fn state_bound(&self) -> T {
        self.state_bound
    }
    /// [`Error::Diverged`] when a component of the state `x` at step `step` is not finite or
    /// exceeds the divergence bound.
    #[inline]
    pub fn check_state(&self, step: u64, x: &crate::plant::State<T>) -> Result<(), Error> {
        let bound = self.state_bound;
        match x.iter().position(|v| !(v.is_finite() && v.abs() <= bound)) {
            None => Ok(()),
            Some(component) => Err(Error::Diverged {
                step,
                time: to_f64(self.time(step)),
                state: <[T; 6]>::from(*x).map(to_f64),
                component,
                bound: to_f64(bound),
            }),
        }
    }

    /// Time of step `k`, s (computed as `k·dt`, not accumulated).
    #[inline]
    pub fn time(&self, k: u64) -> T {
        self.dt * lit::<T>(k as f64)
    }
}
