//! Physical parameters of the robot (Table 1 of the paper) and the coefficients derived from them.

use crate::error::{check, Error, Expected};
use crate::real::{lit, to_f64, Real, Scalar};

/// The range the input gains b1 and b2 (1/(kg·m) scaled by the drive: N per unit input per
/// kg) must lie in, and so their inverses; the other coefficients' magnitudes stay below its
/// upper end. Outside it the model-based control or the first integration step overflows.
pub const GAIN_RANGE: (f64, f64) = (1e-12, 1e12);

/// Physical parameters of the three-wheeled omnidirectional robot, SI units.
///
/// The default is Table 1 of the paper (the Watanabe et al. 1998 platform). Its body inertia,
/// 11.25 kg·m², is large against M·L² ≈ 0.30 kg·m² (a uniform disc of this mass and radius would
/// have ≈ 0.15); we keep the printed value, as the paper's results depend on it.
///
/// Construct with [`RobotParams::new`], which validates every field; the fields are read through
/// accessors so that a `RobotParams` is always valid.
///
/// With the `std` feature it is serde data, a scenario's `params` table: the fields by name, a
/// missing one Table 1's value, an unknown one refused, and the whole checked by
/// [`RobotParams::new`] as it is read (its error as serde's message).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct RobotParams<T> {
    mass: T,
    body_inertia: T,
    wheel_distance: T,
    drive_gain: T,
    wheel_friction: T,
    wheel_inertia: T,
    wheel_radius: T,
}

/// Coefficients of the plant, derived from [`RobotParams`] (see the crate's errata).
///
/// With `den = 3 I_w + 2 M r²` and `den_φ = 3 I_w L² + I_v r²`:
/// `a1 = −3c/den`, `a2 = 3 I_w/den` (world frame), `a2_body = 2 M r²/den = 1 − a2`,
/// `a3 = −3 c L²/den_φ`, `b1 = k r/den`, `b2 = k r L/den_φ` (the paper prints `3I_w + I_v r²`
/// for `den_φ` in `b2`: the `L²` is missing).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct Coefficients<T> {
    /// Translational damping, 1/s (negative).
    pub a1: T,
    /// World-frame Coriolis-like coupling of the wheel inertia, dimensionless.
    pub a2: T,
    /// Body-frame coupling `1 − a2`, dimensionless.
    pub a2_body: T,
    /// Rotational damping, 1/s (negative).
    pub a3: T,
    /// Translational input gain, m/s² per unit input.
    pub b1: T,
    /// Rotational input gain, rad/s² per unit input.
    pub b2: T,
}

impl<T: Scalar> RobotParams<T> {
    /// The same parameters in another precision (rounded to nearest; checked again).
    pub fn cast<U: Scalar>(&self) -> Result<RobotParams<U>, Error> {
        let c = |v: T| lit::<U>(to_f64(v));
        RobotParams::new(
            c(self.mass),
            c(self.body_inertia),
            c(self.wheel_distance),
            c(self.drive_gain),
            c(self.wheel_friction),
            c(self.wheel_inertia),
            c(self.wheel_radius),
        )
    }

    /// Validated parameters.
    ///
    /// * `mass` M, kg, > 0
    /// * `body_inertia` I_v, kg·m² about the centre, > 0
    /// * `wheel_distance` L, m from the centre to each wheel, > 0
    /// * `drive_gain` k, N·m per unit input (driving gain factor), > 0
    /// * `wheel_friction` c, N·m·s/rad (the paper's kg·m²/s) viscous friction per wheel, ≥ 0
    /// * `wheel_inertia` I_w, kg·m² about the wheel axle, ≥ 0 (a massless wheel is allowed)
    /// * `wheel_radius` r, m, > 0
    pub fn new(
        mass: T,
        body_inertia: T,
        wheel_distance: T,
        drive_gain: T,
        wheel_friction: T,
        wheel_inertia: T,
        wheel_radius: T,
    ) -> Result<Self, Error> {
        let params = Self {
            mass: check("mass", mass, Expected::Positive)?,
            body_inertia: check("body_inertia", body_inertia, Expected::Positive)?,
            wheel_distance: check("wheel_distance", wheel_distance, Expected::Positive)?,
            drive_gain: check("drive_gain", drive_gain, Expected::Positive)?,
            wheel_friction: check("wheel_friction", wheel_friction, Expected::NonNegative)?,
            wheel_inertia: check("wheel_inertia", wheel_inertia, Expected::NonNegative)?,
            wheel_radius: check("wheel_radius", wheel_radius, Expected::Positive)?,
        };
        // Each value may be valid while their combination under- or overflows (r = 1e-300
        // makes 2Mr² vanish): the derived coefficients must be usable too.
        let c = params.coefficients();
        // Each coefficient with the parameters it is formed from (M, I_v, L, k, c, I_w, r).
        const M: usize = 0;
        const IV: usize = 1;
        const L: usize = 2;
        const K: usize = 3;
        const C: usize = 4;
        const IW: usize = 5;
        const R: usize = 6;
        let coefficients: [(&str, T, bool, &[usize]); 8] = [
            ("a1", c.a1, false, &[C, IW, M, R]),
            ("a2", c.a2, false, &[IW, M, R]),
            ("a2_body", c.a2_body, false, &[M, R, IW]),
            ("a3", c.a3, false, &[C, L, IW, IV, R]),
            ("b1", c.b1, true, &[K, R, IW, M]),
            ("b2", c.b2, true, &[K, R, L, IW, IV]),
            // A controller inverts B: its gains' inverses must be finite too.
            ("1/b1", T::one() / c.b1, true, &[K, R, IW, M]),
            ("1/b2", T::one() / c.b2, true, &[K, R, L, IW, IV]),
        ];
        // The input gains (and so their inverses, which a controller applies) within
        // [1e-12, 1e12]: a mass of 1e300 kg leaves b1 finite and > 0, but the model-based
        // control 1/b1 · (...) overflows at the first step. Physical robots sit many decades
        // inside (Table 1: b1 ≈ 0.15, b2 ≈ 0.22).
        let (low, high) = (lit::<T>(GAIN_RANGE.0), lit::<T>(GAIN_RANGE.1));
        for (name, v, positive, inputs) in coefficients {
            // The others (the friction and inertia terms) within ±1e12 too: a friction of
            // 1e300 left a1 ≈ -1e302 finite, and the first step overflowed.
            let usable = if positive {
                v >= low && v <= high
            } else {
                v >= -high && v <= high
            };
            if !v.is_finite() || !usable {
                // Named: the parameter it is formed from that is farthest from Table 1's (in
                // ratio), the one a user most likely mistyped.
                let given = params.fields();
                let table1 = Self::table1().fields();
                let value = |fields: &[(&'static str, T); 7], i: usize| {
                    fields.get(i).map_or(f64::NAN, |(_, v)| to_f64(*v))
                };
                let far = |i: usize| {
                    let (g, t) = (value(&given, i), value(&table1, i));
                    if g == 0.0 {
                        f64::INFINITY
                    } else {
                        nalgebra::ComplexField::abs(nalgebra::ComplexField::ln(g / t))
                    }
                };
                let culprit = inputs
                    .iter()
                    .copied()
                    .max_by(|a, b| far(*a).total_cmp(&far(*b)))
                    .unwrap_or(M);
                return Err(Error::InvalidParameter {
                    field: given.get(culprit).map_or("", |(n, _)| n),
                    value: value(&given, culprit),
                    expected: Expected::FiniteCoefficient(name),
                });
            }
        }
        Ok(params)
    }

    /// Table 1 of the paper: M = 9.4 kg, I_v = 11.25 kg·m², L = 0.178 m, k = 0.448,
    /// c = 0.1889 kg·m²/s, I_w = 0.02108 kg·m², r = 0.0245 m.
    pub fn table1() -> Self {
        Self {
            mass: lit(9.4),
            body_inertia: lit(11.25),
            wheel_distance: lit(0.178),
            drive_gain: lit(0.448),
            wheel_friction: lit(0.1889),
            wheel_inertia: lit(0.02108),
            wheel_radius: lit(0.0245),
        }
    }

    /// The same robot with mass, wheel friction and body inertia multiplied by the given factors
    /// (a model-mismatch study); each factor must be > 0 (friction's may be 0), and is named
    /// by its parameter in an error.
    pub fn scaled(&self, mass: T, wheel_friction: T, body_inertia: T) -> Result<Self, Error> {
        // A factor whose product overflows is named with the factor given, not the product.
        let times = |field: &'static str, base: T, factor: T, expected| {
            let product = base * check(field, factor, expected)?;
            if product.is_finite() {
                Ok(product)
            } else {
                Err(Error::InvalidParameter {
                    field,
                    value: crate::real::to_f64(factor),
                    expected: Expected::NoOverflow,
                })
            }
        };
        Self::new(
            times("mass", self.mass, mass, Expected::Positive)?,
            times(
                "body_inertia",
                self.body_inertia,
                body_inertia,
                Expected::Positive,
            )?,
            self.wheel_distance,
            self.drive_gain,
            times(
                "wheel_friction",
                self.wheel_friction,
                wheel_friction,
                Expected::NonNegative,
            )?,
            self.wheel_inertia,
            self.wheel_radius,
        )
    }

    /// Every parameter with its name, in the order of [`RobotParams::new`].
    fn fields(&self) -> [(&'static str, T); 7] {
        [
            ("mass", self.mass),
            ("body_inertia", self.body_inertia),
            ("wheel_distance", self.wheel_distance),
            ("drive_gain", self.drive_gain),
            ("wheel_friction", self.wheel_friction),
            ("wheel_inertia", self.wheel_inertia),
            ("wheel_radius", self.wheel_radius),
        ]
    }
}

impl<T: Real> RobotParams<T> {
    /// The convex combination `(1 − s)·self + s·other`, `s` in [0, 1] (clamped; run by run for
    /// lanes): every field stays valid. Used for plant parameters that drift in time.
    #[inline(always)]
    pub fn lerp(&self, other: &Self, s: T) -> Self {
        let s = s.clamp_to(T::zero(), T::one());
        let mix = |a: T, b: T| a + (b - a) * s;
        Self {
            mass: mix(self.mass, other.mass),
            body_inertia: mix(self.body_inertia, other.body_inertia),
            wheel_distance: mix(self.wheel_distance, other.wheel_distance),
            drive_gain: mix(self.drive_gain, other.drive_gain),
            wheel_friction: mix(self.wheel_friction, other.wheel_friction),
            wheel_inertia: mix(self.wheel_inertia, other.wheel_inertia),
            wheel_radius: mix(self.wheel_radius, other.wheel_radius),
        }
    }

    /// Parameters as given, unchecked (e.g. gathered from validated ones, run by run).
    pub(crate) fn from_parts(
        mass: T,
        body_inertia: T,
        wheel_distance: T,
        drive_gain: T,
        wheel_friction: T,
        wheel_inertia: T,
        wheel_radius: T,
    ) -> Self {
        Self {
            mass,
            body_inertia,
            wheel_distance,
            drive_gain,
            wheel_friction,
            wheel_inertia,
            wheel_radius,
        }
    }

    /// Robot mass M, kg.
    pub fn mass(&self) -> T {
        self.mass
    }
    /// Body moment of inertia about the centre I_v, kg·m².
    pub fn body_inertia(&self) -> T {
        self.body_inertia
    }
    /// Centre-to-wheel distance L, m.
    pub fn wheel_distance(&self) -> T {
        self.wheel_distance
    }
    /// Driving gain k, N·m per unit input.
    pub fn drive_gain(&self) -> T {
        self.drive_gain
    }
    /// Viscous friction of one wheel c, N·m·s/rad.
    pub fn wheel_friction(&self) -> T {
        self.wheel_friction
    }
    /// Wheel moment of inertia I_w, kg·m².
    pub fn wheel_inertia(&self) -> T {
        self.wheel_inertia
    }
    /// Wheel radius r, m.
    pub fn wheel_radius(&self) -> T {
        self.wheel_radius
    }

    /// The plant coefficients a1, a2, a2', a3, b1, b2.
    #[inline(always)]
    pub fn coefficients(&self) -> Coefficients<T> {
        let three: T = lit(3.0);
        let two: T = lit(2.0);
        let (m, iv, l, k, c, iw, r) = (
            self.mass,
            self.body_inertia,
            self.wheel_distance,
            self.drive_gain,
            self.wheel_friction,
            self.wheel_inertia,
            self.wheel_radius,
        );
        let den = three * iw + two * m * r * r;
        let den_phi = three * iw * l * l + iv * r * r;
        Coefficients {
            a1: -three * c / den,
            a2: three * iw / den,
            a2_body: two * m * r * r / den,
            a3: -three * c * l * l / den_phi,
            b1: k * r / den,
            b2: k * r * l / den_phi,
        }
    }
}

impl<T: Scalar> Default for RobotParams<T> {
    fn default() -> Self {
        Self::table1()
    }
}

/// A `RobotParams` read as data and checked by [`RobotParams::new`].
#[cfg(feature = "std")]
mod data {
    use super::RobotParams;
    use crate::real::Scalar;

    /// The fields of a [`RobotParams`] as given, before they are checked; a missing one takes
    /// Table 1's value. Named in serde's messages as the type it is read for.
    #[derive(serde::Deserialize)]
    #[serde(
        expecting = "struct RobotParams",
        deny_unknown_fields,
        default,
        bound(deserialize = "T: Scalar + serde::Deserialize<'de>")
    )]
    struct Fields<T> {
        mass: T,
        body_inertia: T,
        wheel_distance: T,
        drive_gain: T,
        wheel_friction: T,
        wheel_inertia: T,
        wheel_radius: T,
    }

    impl<T: Scalar> Default for Fields<T> {
        fn default() -> Self {
            let p = RobotParams::<T>::table1();
            Self {
                mass: p.mass,
                body_inertia: p.body_inertia,
                wheel_distance: p.wheel_distance,
                drive_gain: p.drive_gain,
                wheel_friction: p.wheel_friction,
                wheel_inertia: p.wheel_inertia,
                wheel_radius: p.wheel_radius,
            }
        }
    }

    impl<'de, T: Scalar + serde::Deserialize<'de>> serde::Deserialize<'de> for RobotParams<T> {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            let f = Fields::<T>::deserialize(d)?;
            RobotParams::new(
                f.mass,
                f.body_inertia,
                f.wheel_distance,
                f.drive_gain,
                f.wheel_friction,
                f.wheel_inertia,
                f.wheel_radius,
            )
            .map_err(serde::de::Error::custom)
        }
    }
}
