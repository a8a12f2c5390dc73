//! Software-in-the-loop realism: what firmware sees and does that an ideal loop does not —
//! quantised wheel encoders read through an observer, a yaw wrapped to ±π, lost samples (the
//! computation delay and PWM quantisation act on the output, in [`SimConfig`](crate::SimConfig)).
//! Here each scenario's sensor is described and seeded; the loop runs it over `Real`
//! ([`LoopSensor`](super::sensing::LoopSensor)).

use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Input, ParameterError, Scenario};
use crate::encoder::EncoderObserver;
use crate::error::{check, Error, Expected};
use crate::noise::PoseNoise;
use crate::plant::Plant;
use crate::real::Scalar;
use crate::sim::SimConfig;

/// The encoder observer's bandwidth when `encoder_bandwidth` is not set, rad/s.
pub const DEFAULT_ENCODER_BANDWIDTH: f64 = 1000.0;

/// What the controller of a scenario sees: the true state, with pose noise if any, and the
/// software-in-the-loop fields if any (all off: the true state). Built in one place
/// ([`ScenarioSensor::of`]) for runs and the [`Stepper`](super::Stepper) alike, its random
/// streams seeded; the loop's [`LoopSensor`](super::sensing::LoopSensor) runs it: pose noise,
/// then the velocities from the encoders, the yaw wrapped, and the whole sample lost with the
/// dropout probability.
#[derive(Clone, Debug, Default)]
pub(super) struct ScenarioSensor {
    pub(super) noise: Option<PoseNoise<f64>>,
    pub(super) encoders: Option<Encoders>,
    pub(super) heading_wrap: bool,
    /// Probability of a lost sample and its stream.
    pub(super) dropout: Option<(f64, Xoshiro256PlusPlus)>,
}

/// Three wheel encoders on the true plant, read by the controller's observer.
#[derive(Clone, Copy, Debug)]
pub(super) struct Encoders {
    /// The true plant's geometry (at t = 0) turns the wheels.
    pub(super) truth: Plant<f64>,
    /// The controller's model turns estimated wheel speeds into a world velocity.
    pub(super) model: Plant<f64>,
    pub(super) counts_per_rev: u32,
    /// The observer's sample period (the control period) and bandwidth, s and rad/s.
    period: f64,
    bandwidth: f64,
    /// The observer, checked.
    pub(super) observer: EncoderObserver<f64>,
}

impl Encoders {
    /// The observer in the arithmetic `S` (`None`: a setting does not fit it).
    pub(super) fn observer_in<S: Scalar>(&self) -> Option<EncoderObserver<S>> {
        let (period, bandwidth) = (
            nalgebra::convert(self.period),
            nalgebra::convert(self.bandwidth),
        );
        EncoderObserver::new(self.counts_per_rev, period, bandwidth).ok()
    }
}

impl ScenarioSensor {
    /// The sensor of scenario `s` with its random streams seeded by `seed`: `truth` is the
    /// true plant at t = 0, `model` the controller's.
    pub(super) fn of(
        s: &Scenario,
        seed: u64,
        truth: Plant<f64>,
        model: Plant<f64>,
    ) -> Result<Self, ParameterError> {
        let noise = match &s.noise {
            None => None,
            Some(n) => Some(n.build(seed)?),
        };
        Ok(Self {
            noise,
            encoders: encoders(s, truth, model)?,
            heading_wrap: s.heading_wrap,
            dropout: dropout(s, seed)?,
        })
    }

    /// Whether it runs in the arithmetic `S` (the encoders' plants and observer fit it).
    pub(super) fn fits<S: Scalar>(&self) -> bool {
        self.encoders.is_none_or(|e| {
            e.observer_in::<S>().is_some()
                && e.truth.params().cast::<S>().is_ok()
                && e.model.params().cast::<S>().is_ok()
        })
    }
}

/// The encoders of scenario `s` (`None`: no `encoder_resolution`).
fn encoders(
    s: &Scenario,
    truth: Plant<f64>,
    model: Plant<f64>,
) -> Result<Option<Encoders>, ParameterError> {
    let top = |e| ParameterError::at("", e);
    if s.encoder_bandwidth.is_some() && s.encoder_resolution.is_none() {
        return Err(top(Error::InvalidParameter {
            field: "encoder_bandwidth",
            value: s.encoder_bandwidth.unwrap_or(f64::NAN),
            expected: Expected::Needs("encoder_resolution"),
        }));
    }
    let Some(n) = s.encoder_resolution else {
        return Ok(None);
    };
    if n == 0 {
        return Err(ParameterError::new(
            "encoder_resolution",
            Input::Int(0),
            super::words::integer_range("encoder_resolution").unwrap_or("a whole number"),
        ));
    }
    let bandwidth = s.encoder_bandwidth.unwrap_or(DEFAULT_ENCODER_BANDWIDTH);
    let observer = EncoderObserver::new(n, s.control_period, bandwidth).map_err(top)?;
    Ok(Some(Encoders {
        truth,
        model,
        counts_per_rev: n,
        period: s.control_period,
        bandwidth,
        observer,
    }))
}

/// The lost samples of scenario `s`: their probability and stream (`None`: no
/// `sensor_dropout`).
fn dropout(s: &Scenario, seed: u64) -> Result<Option<(f64, Xoshiro256PlusPlus)>, ParameterError> {
    let Some(p) = s.sensor_dropout else {
        return Ok(None);
    };
    check("sensor_dropout", p, Expected::NonNegative).map_err(|e| ParameterError::at("", e))?;
    if p >= 1.0 {
        return Err(ParameterError::new(
            "sensor_dropout",
            Input::Float(p),
            std::string::ToString::to_string(&Expected::Probability),
        ));
    }
    // A stream apart from the noise's (same seed, jumped by 2¹²⁸ draws).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    rng.jump();
    Ok(Some((p, rng)))
}

/// The timing of scenario `s` with its computation delay and PWM quantisation.
pub(super) fn with_output_effects(
    s: &Scenario,
    config: SimConfig<f64>,
) -> Result<SimConfig<f64>, ParameterError> {
    let top = |e| ParameterError::at("", e);
    let mut config = config;
    if let Some(d) = s.compute_delay {
        config = config.with_compute_delay(d).map_err(top)?;
    }
    if let Some(n) = s.pwm_resolution {
        if n == 0 {
            return Err(ParameterError::new(
                "pwm_resolution",
                Input::Int(0),
                super::words::integer_range("pwm_resolution").unwrap_or("a whole number"),
            ));
        }
        let Some(limit) = s.input_limit else {
            return Err(top(Error::InvalidParameter {
                field: "pwm_resolution",
                value: f64::from(n),
                expected: Expected::Needs("input_limit"),
            }));
        };
        config = config
            .with_input_quantum(limit / f64::from(n))
            .map_err(top)?;
    }
    Ok(config)
}
