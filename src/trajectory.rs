//! Reference trajectories: `β_d(t)` with its first two derivatives.

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{lit, Scalar};

/// One sample of a reference: `β_d`, `β̇_d`, `β̈_d` for `[x, y, φ]` (m, m, rad and their rates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<T> {
    /// `β_d = [x_d, y_d, φ_d]`, m, m, rad.
    pub position: Vector3<T>,
    /// `β̇_d`, m/s, m/s, rad/s.
    pub velocity: Vector3<T>,
    /// `β̈_d`, m/s², m/s², rad/s².
    pub acceleration: Vector3<T>,
}

impl<T: Scalar> Reference<T> {
    /// A reference that holds still at `position`.
    pub fn at_rest(position: Vector3<T>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        }
    }
}

/// Something that gives a [`Reference`] at any time `t` (s).
pub trait Trajectory<T: Scalar> {
    /// The reference at time `t`, s.
    fn sample(&self, t: T) -> Reference<T>;
}

impl<T: Scalar, R: Trajectory<T> + ?Sized> Trajectory<T> for &R {
    fn sample(&self, t: T) -> Reference<T> {
        (**self).sample(t)
    }
}

/// The paper's reference (31), generalised: a circle of `radius` about the origin traversed
/// `frequency` times per second counter-clockwise, starting at `(radius, 0)`, while the heading
/// turns at the constant `yaw_rate` from zero:
/// `x_d = R cos 2πft`, `y_d = R sin 2πft`, `φ_d = ω_φ t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle<T> {
    radius: T,
    frequency: T,
    yaw_rate: T,
}

impl<T: Scalar> Circle<T> {
    /// `radius` m (> 0), `frequency` Hz (≥ 0), `yaw_rate` rad/s (finite).
    pub fn new(radius: T, frequency: T, yaw_rate: T) -> Result<Self, Error> {
        Ok(Self {
            radius: check("radius", radius, Expected::Positive)?,
            frequency: check("frequency", frequency, Expected::NonNegative)?,
            yaw_rate: check("yaw_rate", yaw_rate, Expected::Finite)?,
        })
    }

    /// Eq (31): R = 0.3 m, f = 1 Hz, φ̇_d = −0.2π rad/s.
    pub fn paper() -> Self {
        Self {
            radius: lit(0.3),
            frequency: T::one(),
            yaw_rate: lit(-0.2 * core::f64::consts::PI),
        }
    }

    /// Radius, m.
    pub fn radius(&self) -> T {
        self.radius
    }
    /// Laps per second, Hz.
    pub fn frequency(&self) -> T {
        self.frequency
    }
    /// Heading rate, rad/s.
    pub fn yaw_rate(&self) -> T {
        self.yaw_rate
    }
}

impl<T: Scalar> Circle<T> {
    /// The reference at lap angle `phase = 2πf·t` (rad, any range) and heading `heading =
    /// ω_φ·t` (rad): what [`Trajectory::sample`] computes from `t`, for firmware that keeps
    /// both angles in [`PhaseAccumulator`](crate::PhaseAccumulator)s (wrapped, exact at any
    /// run length) instead of a float time that loses precision as it grows.
    #[inline]
    pub fn sample_at(&self, phase: T, heading: T) -> Reference<T> {
        let w = T::two_pi() * self.frequency;
        let (s, c) = phase.sin_cos();
        let r = self.radius;
        Reference {
            position: Vector3::new(r * c, r * s, heading),
            velocity: Vector3::new(-r * w * s, r * w * c, self.yaw_rate),
            acceleration: Vector3::new(-r * w * w * c, -r * w * w * s, T::zero()),
        }
    }
}

impl<T: Scalar> Trajectory<T> for Circle<T> {
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        let w = T::two_pi() * self.frequency;
        self.sample_at(w * t, self.yaw_rate * t)
    }
}

/// A straight line at constant velocity: `β_d(t) = start + velocity · t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line<T> {
    start: Vector3<T>,
    velocity: Vector3<T>,
}

impl<T: Scalar> Line<T> {
    /// From pose `start` `[x, y, φ]` (m, m, rad) at `velocity` `[ẋ, ẏ, φ̇]` (m/s, m/s, rad/s).
    pub fn new(start: Vector3<T>, velocity: Vector3<T>) -> Result<Self, Error> {
        for v in start.iter() {
            check("start", *v, Expected::Finite)?;
        }
        for v in velocity.iter() {
            check("velocity", *v, Expected::Finite)?;
        }
        Ok(Self { start, velocity })
    }

    /// Start pose `[x, y, φ]`.
    pub fn start(&self) -> Vector3<T> {
        self.start
    }
    /// Velocity `[ẋ, ẏ, φ̇]`.
    pub fn velocity(&self) -> Vector3<T> {
        self.velocity
    }
}

impl<T: Scalar> Trajectory<T> for Line<T> {
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        Reference {
            position: self.start + self.velocity * t,
            velocity: self.velocity,
            acceleration: Vector3::zeros(),
        }
    }
}

/// A figure-eight (a 1:2 Lissajous curve) through the origin:
/// `x_d = A sin ωt`, `y_d = (B/2) sin 2ωt`, `φ_d = ω_φ t`, with `ω = 2π f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureEight<T> {
    width: T,
    height: T,
    frequency: T,
    yaw_rate: T,
}

impl<T: Scalar> FigureEight<T> {
    /// Half-width `A` (m, > 0), height `B` (m, > 0: y spans ±B/2), laps per second `f` (Hz,
    /// ≥ 0), heading rate (rad/s).
    pub fn new(width: T, height: T, frequency: T, yaw_rate: T) -> Result<Self, Error> {
        Ok(Self {
            width: check("width", width, Expected::Positive)?,
            height: check("height", height, Expected::Positive)?,
            frequency: check("frequency", frequency, Expected::NonNegative)?,
            yaw_rate: check("yaw_rate", yaw_rate, Expected::Finite)?,
        })
    }

    /// Half-width `A`, m.
    pub fn width(&self) -> T {
        self.width
    }
    /// Height `B`, m.
    pub fn height(&self) -> T {
        self.height
    }
    /// Laps per second, Hz.
    pub fn frequency(&self) -> T {
        self.frequency
    }
    /// Heading rate, rad/s.
    pub fn yaw_rate(&self) -> T {
        self.yaw_rate
    }
}

impl<T: Scalar> Trajectory<T> for FigureEight<T> {
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        let w = T::two_pi() * self.frequency;
        let two: T = lit(2.0);
        let (s1, c1) = (w * t).sin_cos();
        let (s2, c2) = (two * w * t).sin_cos();
        let (a, b) = (self.width, self.height * lit(0.5));
        Reference {
            position: Vector3::new(a * s1, b * s2, self.yaw_rate * t),
            velocity: Vector3::new(a * w * c1, b * two * w * c2, self.yaw_rate),
            acceleration: Vector3::new(-a * w * w * s1, -b * lit::<T>(4.0) * w * w * s2, T::zero()),
        }
    }
}
