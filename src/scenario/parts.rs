//! The plain-data pieces of a scenario: drift, disturbance, noise (the robot's parameters are
//! the core's [`RobotParams`], serde data itself).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::ParameterError;
use crate::error::{check, Expected};
use crate::noise::PoseNoise;
use crate::params::RobotParams;

/// The true plant's parameters drifting from `plant_params` to `target`, linearly over
/// `[start, start + duration]`, then held.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftSpec {
    /// Parameters at the end of the drift.
    pub target: RobotParams<f64>,
    /// Drift start, s (≥ 0).
    pub start: f64,
    /// Drift duration, s (≥ 0; 0 is a step change).
    pub duration: f64,
}

impl DriftSpec {
    pub(crate) fn build(&self) -> Result<(RobotParams<f64>, f64, f64), ParameterError> {
        let at = |e| ParameterError::at("drift", e);
        Ok((
            self.target,
            check("start", self.start, Expected::NonNegative).map_err(at)?,
            check("duration", self.duration, Expected::NonNegative).map_err(at)?,
        ))
    }
}

/// An additive disturbance on the accelerations `β̈` (m/s², m/s², rad/s²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbanceSpec {
    /// A constant plus a sinusoid per axis.
    Sinusoid(SinusoidSpec),
}

/// Per axis `[x, y, φ]`: `dᵢ(t) = offsetᵢ + amplitudeᵢ · sin(2π frequencyᵢ t + phaseᵢ)`.
/// Missing fields are zero.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SinusoidSpec {
    /// Constant part, m/s², m/s², rad/s².
    pub offset: [f64; 3],
    /// Sinusoid amplitude, same units.
    pub amplitude: [f64; 3],
    /// Sinusoid frequency, Hz (≥ 0).
    pub frequency: [f64; 3],
    /// Sinusoid phase, rad.
    pub phase: [f64; 3],
}

impl DisturbanceSpec {
    /// The disturbance at time `t`, s.
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        match self {
            Self::Sinusoid(s) => Vector3::from_fn(|i, _| {
                let get = |a: &[f64; 3]| a.get(i).copied().unwrap_or(0.0);
                let amplitude = get(&s.amplitude);
                if amplitude == 0.0 {
                    // A constant (a Monte Carlo offset): no sine to evaluate.
                    return get(&s.offset);
                }
                get(&s.offset)
                    + amplitude
                        * (core::f64::consts::TAU * get(&s.frequency) * t + get(&s.phase)).sin()
            }),
        }
    }

    /// The disturbance's value when it does not vary in time (every amplitude 0): what
    /// [`DisturbanceSpec::at`] returns at any `t`.
    pub fn constant(&self) -> Option<Vector3<f64>> {
        let Self::Sinusoid(s) = self;
        s.amplitude
            .iter()
            .all(|a| *a == 0.0)
            .then(|| Vector3::from(s.offset))
    }

    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        let Self::Sinusoid(s) = self;
        let rows: [(&'static [&'static str; 3], &[f64; 3], Expected); 4] = [
            (
                &["offset[0]", "offset[1]", "offset[2]"],
                &s.offset,
                Expected::Finite,
            ),
            (
                &["amplitude[0]", "amplitude[1]", "amplitude[2]"],
                &s.amplitude,
                Expected::Finite,
            ),
            (
                &["frequency[0]", "frequency[1]", "frequency[2]"],
                &s.frequency,
                Expected::NonNegative,
            ),
            (
                &["phase[0]", "phase[1]", "phase[2]"],
                &s.phase,
                Expected::Finite,
            ),
        ];
        for (names, values, expected) in rows {
            for (name, v) in names.iter().zip(values) {
                check(name, *v, expected)
                    .map_err(|e| ParameterError::at("disturbance.sinusoid", e))?;
            }
        }
        Ok(())
    }
}

/// Band-limited white noise on the measured pose (see [`PoseNoise`]): a zero-mean Gaussian of
/// variance `power / sample_time`, drawn afresh every `sample_time` and held; velocities are
/// measured clean. Seeded by the scenario's `seed`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Noise power (PSD height), m²·s for position (≥ 0).
    pub power: f64,
    /// Hold time, s (> 0). Default 0.1 (Simulink's default sample time).
    #[serde(default = "default_sample_time")]
    pub sample_time: f64,
}

fn default_sample_time() -> f64 {
    0.1
}

impl NoiseSpec {
    pub(crate) fn build(&self, seed: u64) -> Result<PoseNoise<f64>, ParameterError> {
        PoseNoise::new(self.power, self.sample_time, seed)
            .map_err(|e| ParameterError::at("noise", e))
    }
}
