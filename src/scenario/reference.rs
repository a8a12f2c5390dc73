//! The reference of a scenario as data, and the trajectory it builds.

use std::vec::Vec;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::ParameterError;
use crate::spline::{SampledReference, Waypoints};
use crate::trajectory::{Circle, FigureEight, Line, Reference, Trajectory};

/// The reference trajectory `β_d(t) = [x_d, y_d, φ_d]` (m, m, rad). In a file:
/// `[reference.circle]`, `[reference.line]`, … with the variant's fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceSpec {
    /// The paper's circle (31), generalised.
    Circle(CircleSpec),
    /// A straight line at constant velocity.
    Line(LineSpec),
    /// A figure-eight (1:2 Lissajous curve).
    FigureEight(FigureEightSpec),
    /// Waypoints joined by a minimum-jerk time law, at rest at each.
    Waypoints(WaypointsSpec),
    /// User samples through a natural cubic spline.
    Samples(SamplesSpec),
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        Self::Circle(CircleSpec::default())
    }
}

/// `x_d = R cos 2πft`, `y_d = R sin 2πft`, `φ_d = ω_φ t`; missing fields take eq (31)'s values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CircleSpec {
    /// Radius R, m (> 0). Eq (31): 0.3.
    pub radius: f64,
    /// Laps per second f, Hz (≥ 0). Eq (31): 1.
    pub frequency: f64,
    /// Heading rate ω_φ, rad/s. Eq (31): −0.2π.
    pub yaw_rate: f64,
}

impl Default for CircleSpec {
    fn default() -> Self {
        let c = Circle::<f64>::paper();
        Self {
            radius: c.radius(),
            frequency: c.frequency(),
            yaw_rate: c.yaw_rate(),
        }
    }
}

/// `β_d(t) = start + velocity · t`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Pose at t = 0 `[x, y, φ]`, m, m, rad.
    pub start: [f64; 3],
    /// Velocity `[ẋ, ẏ, φ̇]`, m/s, m/s, rad/s.
    pub velocity: [f64; 3],
}

/// `x_d = A sin ωt`, `y_d = (B/2) sin 2ωt`, `φ_d = ω_φ t`, `ω = 2πf`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureEightSpec {
    /// Half-width A, m (> 0).
    pub width: f64,
    /// Height B, m (> 0): y spans ±B/2.
    pub height: f64,
    /// Laps per second f, Hz (≥ 0).
    pub frequency: f64,
    /// Heading rate ω_φ, rad/s.
    pub yaw_rate: f64,
}

/// Poses reached at given times, at rest at each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// Times, s, strictly increasing (at least 2).
    pub times: Vec<f64>,
    /// One pose `[x, y, φ]` per time.
    pub points: Vec<[f64; 3]>,
}

/// Sampled poses, interpolated by a natural cubic spline (its derivatives give velocity and
/// acceleration); the end poses are held outside the samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplesSpec {
    /// Sample times, s, strictly increasing (at least 2).
    pub times: Vec<f64>,
    /// One pose `[x, y, φ]` per time.
    pub values: Vec<[f64; 3]>,
}

/// A built reference, dispatched statically.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyReference {
    /// See [`Circle`].
    Circle(Circle<f64>),
    /// See [`Line`].
    Line(Line<f64>),
    /// See [`FigureEight`].
    FigureEight(FigureEight<f64>),
    /// See [`Waypoints`].
    Waypoints(Waypoints),
    /// See [`SampledReference`].
    Samples(SampledReference),
}

fn poses(v: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    v.iter().map(|p| Vector3::from(*p)).collect()
}

impl ReferenceSpec {
    /// The kind's name, as a file spells it (`"circle"`, `"samples"`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Circle(_) => "circle",
            Self::Line(_) => "line",
            Self::FigureEight(_) => "figure_eight",
            Self::Waypoints(_) => "waypoints",
            Self::Samples(_) => "samples",
        }
    }

    /// The trajectory; errors name the field as `reference.<kind>.<field>`.
    pub fn build(&self) -> Result<AnyReference, ParameterError> {
        let (kind, built) = match self {
            Self::Circle(c) => (
                "circle",
                Circle::new(c.radius, c.frequency, c.yaw_rate).map(AnyReference::Circle),
            ),
            Self::Line(l) => (
                "line",
                Line::new(l.start.into(), l.velocity.into()).map(AnyReference::Line),
            ),
            Self::FigureEight(f) => (
                "figure_eight",
                FigureEight::new(f.width, f.height, f.frequency, f.yaw_rate)
                    .map(AnyReference::FigureEight),
            ),
            Self::Waypoints(w) => (
                "waypoints",
                Waypoints::new(w.times.clone(), poses(&w.points)).map(AnyReference::Waypoints),
            ),
            Self::Samples(s) => (
                "samples",
                SampledReference::new(s.times.clone(), poses(&s.values)).map(AnyReference::Samples),
            ),
        };
        built.map_err(|e| ParameterError::at(&std::format!("reference.{kind}"), e))
    }
}

impl Trajectory<f64> for AnyReference {
    #[inline]
    fn sample(&self, t: f64) -> Reference<f64> {
        match self {
            Self::Circle(c) => c.sample(t),
            Self::Line(l) => l.sample(t),
            Self::FigureEight(f) => f.sample(t),
            Self::Waypoints(w) => w.sample(t),
            Self::Samples(s) => s.sample(t),
        }
    }
}
