//! Seeded measurement noise.

use nalgebra::Vector3;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{check, Error, Expected};
use crate::plant::{pose, state_of, velocity, State};
use crate::real::{lit, to_f64, Scalar};
use crate::sim::Sensor;

/// Band-limited white noise on the measured pose `[x, y, φ]`, as Simulink's block of that name:
/// a zero-mean Gaussian of variance `power / sample_time`, drawn afresh every `sample_time`
/// seconds and held in between. Velocities are measured clean.
///
/// The stream is Xoshiro256++ seeded with `seed`: the same seed gives the same noise on every
/// platform and thread count.
#[derive(Clone, Debug)]
pub struct PoseNoise<T> {
    std_dev: T,
    sample_time: T,
    seed: u64,
    rng: Xoshiro256PlusPlus,
    held: Vector3<T>,
    interval: Option<u64>,
}

impl<T: Scalar> PoseNoise<T> {
    /// `power` (≥ 0, the PSD height: m²·s for position), `sample_time` s (> 0), `seed`.
    pub fn new(power: T, sample_time: T, seed: u64) -> Result<Self, Error> {
        check("power", power, Expected::NonNegative)?;
        check("sample_time", sample_time, Expected::Positive)?;
        let std_dev = (power / sample_time).sqrt();
        // A deviation past ±MAX_MEASUREMENT (or not finite) makes nearly every sample a glitch
        // the controllers refuse: the output held for the whole run (a hostile pass's 1e14).
        if !std_dev.is_finite() || std_dev > crate::lit(crate::MAX_MEASUREMENT / 10.0) {
            // Named: the one of the two farther from Figure 10's (0.001 W, 0.1 s), in ratio.
            let far = |v: T, usual: f64| {
                nalgebra::ComplexField::abs(nalgebra::ComplexField::ln(to_f64(v) / usual))
            };
            let (field, value) = if far(power, 1e-3) > far(sample_time, 0.1) {
                ("power", power)
            } else {
                ("sample_time", sample_time)
            };
            return Err(Error::InvalidParameter {
                field,
                value: to_f64(value),
                expected: Expected::FiniteNoise,
            });
        }
        Ok(Self {
            std_dev,
            sample_time,
            seed,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            held: Vector3::zeros(),
            interval: None,
        })
    }

    /// Standard deviation of each pose component, m (rad for φ).
    pub fn std_dev(&self) -> T {
        self.std_dev
    }

    /// Back to the start of the stream.
    pub fn reset(&mut self) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        self.held = Vector3::zeros();
        self.interval = None;
    }
}

impl<T: Scalar> PoseNoise<T> {
    /// The offset on the pose `[x, y, φ]` held at time `t` (s): drawn afresh when `t` enters a
    /// new hold interval.
    #[inline]
    pub(crate) fn held_at(&mut self, t: T) -> Vector3<T> {
        // Index of the hold interval containing t (with a little slack for rounding of k·dt).
        let k = (t / self.sample_time + lit(1e-9)).floor();
        let k = to_f64(k).max(0.0) as u64;
        if self.interval != Some(k) {
            self.interval = Some(k);
            let (rng, sd) = (&mut self.rng, self.std_dev);
            self.held = Vector3::from_fn(|_, _| {
                let z: f64 = StandardNormal.sample(rng);
                lit::<T>(z) * sd
            });
        }
        self.held
    }
}

impl<T: Scalar> Sensor<T> for PoseNoise<T> {
    fn measure(&mut self, t: T, state: &State<T>) -> State<T> {
        let held = self.held_at(t);
        state_of(&(pose(state) + held), &velocity(state))
    }
}
