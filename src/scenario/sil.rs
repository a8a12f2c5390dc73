//! Software-in-the-loop realism: what firmware sees and does that an ideal loop does not —
//! quantised wheel encoders read through an observer, a yaw wrapped to ±π, lost samples (the
//! computation delay and PWM quantisation act on the output, in [`SimConfig`](crate::SimConfig)).

use nalgebra::Vector3;
use rand_xoshiro::rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Input, ParameterError, Scenario};
use crate::angle::wrap_angle;
use crate::encoder::{encoder_count, EncoderObserver};
use crate::error::{check, Error, Expected};
use crate::lanes::{gather, scatter, LANES};
use crate::noise::PoseNoise;
use crate::plant::{Plant, State};
use crate::real::{to_f64, Real};
use crate::sim::{Sensor, SimConfig};

/// The encoder observer's bandwidth when `encoder_bandwidth` is not set, rad/s.
pub const DEFAULT_ENCODER_BANDWIDTH: f64 = 1000.0;

/// What the controller of a scenario sees: the true state, the state with pose noise, or the
/// software-in-the-loop sensor. Built in one place ([`ScenarioSensor::of`]) for runs and the
/// [`Stepper`](super::Stepper) alike.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per run, copied at its start: no box, no heap
pub(super) enum ScenarioSensor {
    /// The true state.
    Perfect,
    /// Pose noise only.
    Noise(PoseNoise<f64>),
    /// Any software-in-the-loop field (with the noise, if any).
    Sil(SilSensor),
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
        Ok(
            match (SilSensor::of(s, seed, truth, model, noise.as_ref())?, noise) {
                (Some(sil), _) => Self::Sil(sil),
                (None, Some(noise)) => Self::Noise(noise),
                (None, None) => Self::Perfect,
            },
        )
    }
}

impl ScenarioSensor {
    /// Whether it looks at the state between samples (encoders).
    fn observes(&self) -> bool {
        matches!(self, Self::Sil(s) if s.encoders.is_some())
    }
}

/// The sensors of the runs one loop steps (one run, or one per lane): each run's own
/// [`ScenarioSensor`], in `f64` on its run's state (gathered from the lanes; a lane of `f32`
/// widened, its measurement rounded back). Lanes past the runs measure the truth.
#[derive(Clone, Debug)]
pub(super) struct LoopSensor {
    /// Lane by lane (on the stack: a run alone allocates nothing); the first `n` are the runs'.
    runs: [ScenarioSensor; LANES],
    n: usize,
    perfect: bool,
    observes: bool,
}

impl LoopSensor {
    /// The sensors of `runs` (at most [`LANES`]), in lane order.
    pub(super) fn of(runs: &[&ScenarioSensor]) -> Self {
        let runs_ = runs.get(..runs.len().min(LANES)).unwrap_or_default();
        Self {
            perfect: runs_.iter().all(|s| matches!(s, ScenarioSensor::Perfect)),
            observes: runs_.iter().any(|s| s.observes()),
            runs: core::array::from_fn(|l| {
                runs_
                    .get(l)
                    .map_or(ScenarioSensor::Perfect, |s| (*s).clone())
            }),
            n: runs_.len(),
        }
    }
}

impl<T: Real> Sensor<T, f64> for LoopSensor {
    #[inline(always)]
    fn observe(&mut self, t: f64, state: &State<T>) {
        if self.observes {
            for (l, s) in self.runs.iter_mut().take(self.n).enumerate() {
                s.observe(t, &gather(state, l).map(to_f64));
            }
        }
    }

    #[inline(always)]
    fn measure(&mut self, t: f64, state: &State<T>) -> State<T> {
        if self.perfect {
            return *state;
        }
        let mut m = *state;
        for (l, s) in self.runs.iter_mut().take(self.n).enumerate() {
            let seen = s.measure(t, &gather(state, l).map(to_f64));
            scatter(&mut m, l, &seen.map(nalgebra::convert));
        }
        m
    }
}

impl Sensor<f64> for ScenarioSensor {
    #[inline]
    fn observe(&mut self, t: f64, state: &State<f64>) {
        if let Self::Sil(s) = self {
            s.observe(t, state);
        }
    }

    #[inline]
    fn measure(&mut self, t: f64, state: &State<f64>) -> State<f64> {
        match self {
            Self::Perfect => *state,
            Self::Noise(n) => n.measure(t, state),
            Self::Sil(s) => s.measure(t, state),
        }
    }
}

/// The scenario's sensor when any software-in-the-loop field is set: pose noise, then the
/// velocities from the encoders, the yaw wrapped, and the whole sample lost with the dropout
/// probability.
#[derive(Clone, Debug)]
pub(super) struct SilSensor {
    noise: Option<PoseNoise<f64>>,
    encoders: Option<Encoders>,
    heading_wrap: bool,
    /// Probability of a lost sample and its stream.
    dropout: Option<(f64, Xoshiro256PlusPlus)>,
}

/// Three wheel encoders on the true plant, read by the controller's observer.
#[derive(Clone, Copy, Debug)]
struct Encoders {
    /// The true plant's geometry (at t = 0) turns the wheels.
    truth: Plant<f64>,
    /// The controller's model turns estimated wheel speeds into a world velocity.
    model: Plant<f64>,
    counts_per_rev: u32,
    observer: EncoderObserver<f64>,
    /// True wheel angles from 0 at t = 0, rad (trapezoidal rule at every integration step).
    angle: Vector3<f64>,
    /// Time and wheel speeds at the previous step.
    last: Option<(f64, Vector3<f64>)>,
}

impl SilSensor {
    /// The sensor of scenario `s`, or `None` when it sets no software-in-the-loop field (its
    /// runs then use the pose noise alone, as before these fields existed).
    fn of(
        s: &Scenario,
        seed: u64,
        truth: Plant<f64>,
        model: Plant<f64>,
        noise: Option<&PoseNoise<f64>>,
    ) -> Result<Option<Self>, ParameterError> {
        let top = |e| ParameterError::at("", e);
        if s.encoder_bandwidth.is_some() && s.encoder_resolution.is_none() {
            return Err(top(Error::InvalidParameter {
                field: "encoder_bandwidth",
                value: s.encoder_bandwidth.unwrap_or(f64::NAN),
                expected: Expected::Needs("encoder_resolution"),
            }));
        }
        let whole = |field: &str, n: u32| {
            ParameterError::new(
                field,
                Input::Int(n.into()),
                super::words::integer_range(field).unwrap_or("a whole number"),
            )
        };
        let encoders = match s.encoder_resolution {
            None => None,
            Some(0) => return Err(whole("encoder_resolution", 0)),
            Some(n) => Some(Encoders {
                truth,
                model,
                counts_per_rev: n,
                observer: EncoderObserver::new(
                    n,
                    s.control_period,
                    s.encoder_bandwidth.unwrap_or(DEFAULT_ENCODER_BANDWIDTH),
                )
                .map_err(top)?,
                angle: Vector3::zeros(),
                last: None,
            }),
        };
        let dropout = match s.sensor_dropout {
            None => None,
            Some(p) => {
                check("sensor_dropout", p, Expected::NonNegative).map_err(top)?;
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
                Some((p, rng))
            }
        };
        if encoders.is_none() && dropout.is_none() && !s.heading_wrap {
            return Ok(None);
        }
        Ok(Some(Self {
            noise: noise.cloned(),
            encoders,
            heading_wrap: s.heading_wrap,
            dropout,
        }))
    }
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

impl Sensor<f64> for SilSensor {
    #[inline]
    fn observe(&mut self, t: f64, state: &State<f64>) {
        if let Some(e) = &mut self.encoders {
            let w = e.truth.wheel_speeds(state);
            if let Some((t0, w0)) = e.last {
                e.angle += (w0 + w) * (0.5 * (t - t0));
            }
            e.last = Some((t, w));
        }
    }

    fn measure(&mut self, t: f64, state: &State<f64>) -> State<f64> {
        let mut m = match &mut self.noise {
            Some(n) => n.measure(t, state),
            None => *state,
        };
        if let Some(e) = &mut self.encoders {
            let n = e.counts_per_rev;
            let counts = [e.angle.x, e.angle.y, e.angle.z].map(|a| encoder_count(a, n));
            let w = e.observer.update(counts);
            let v = e.model.velocity_from_wheel_speeds(m.z, &w);
            m.fixed_rows_mut::<3>(3).copy_from(&v);
        }
        if self.heading_wrap {
            m.z = wrap_angle(m.z);
        }
        if let Some((p, rng)) = &mut self.dropout {
            // Uniform in [0, 1) from the top 53 bits; drawn every sample, lost or not.
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
            if u < *p {
                m = State::repeat(f64::NAN);
            }
        }
        m
    }
}
