//! References from data: waypoints with a minimum-jerk time law, and sampled arrays through a
//! natural cubic spline. Both need the heap (`std`).

use std::vec::Vec;

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::trajectory::{Reference, Trajectory};

/// Index of the segment `[t_k, t_{k+1}]` holding `t` (clamped to the ends).
fn segment(times: &[f64], t: f64) -> usize {
    let n = times.len();
    if n < 2 {
        return 0;
    }
    match times.binary_search_by(|v| v.total_cmp(&t)) {
        Ok(k) => k.min(n - 2),
        Err(k) => k.saturating_sub(1).min(n - 2),
    }
}

/// Checks a time series: `times` strictly increasing (at least 2, named `times_field`), one
/// finite pose per time (named `poses_field`).
fn check_series(
    times: &[f64],
    times_field: &'static str,
    poses: &[Vector3<f64>],
    poses_field: &'static str,
) -> Result<(), Error> {
    check_times(times, times_field)?;
    if poses.len() != times.len() {
        return Err(Error::InvalidParameter {
            field: poses_field,
            value: poses.len() as f64,
            expected: Expected::OnePerTime,
        });
    }
    for v in poses.iter().flat_map(|p| p.iter()) {
        check(poses_field, *v, Expected::Finite)?;
    }
    Ok(())
}

fn check_times(times: &[f64], field: &'static str) -> Result<(), Error> {
    if times.len() < 2 {
        return Err(Error::InvalidParameter {
            field,
            value: times.len() as f64,
            expected: Expected::AtLeastTwoPoints,
        });
    }
    for w in times.windows(2) {
        if let [a, b] = w {
            check(field, *a, Expected::Finite)?;
            check(field, *b, Expected::Finite)?;
            if b <= a {
                return Err(Error::InvalidParameter {
                    field,
                    value: *b,
                    expected: Expected::Increasing,
                });
            }
            // The time laws divide by the span squared (and the spline by its cube).
            let h = b - a;
            if !(1.0 / (h * h * h)).is_finite() {
                return Err(Error::InvalidParameter {
                    field,
                    value: *b,
                    expected: Expected::ResolvableTimes,
                });
            }
        }
    }
    Ok(())
}

/// Waypoints `[x, y, φ]` reached at given times, at rest at each, with the minimum-jerk time
/// law between consecutive ones: `p(s) = p_k + (p_{k+1} − p_k)(10s³ − 15s⁴ + 6s⁵)`,
/// `s = (t − t_k)/(t_{k+1} − t_k)`. Velocity and acceleration are continuous and zero at every
/// waypoint; before the first time and after the last the reference holds still.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints {
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
}

impl Waypoints {
    /// `times` strictly increasing (s), one pose per time.
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Result<Self, Error> {
        check_series(&times, "times", &points, "points")?;
        Ok(Self { times, points })
    }

    /// The times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// The poses.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }
}

/// The largest magnitude of each component, over every sample: `[position, velocity,
/// acceleration]` (NaN where a value is not finite).
pub type Peaks = [Vector3<f64>; 3];

fn peak_update(peaks: &mut Peaks, r: &Reference<f64>) {
    for (p, v) in peaks
        .iter_mut()
        .zip([r.position, r.velocity, r.acceleration])
    {
        *p = p.zip_map(&v, |p, v| {
            if p.is_nan() || !v.is_finite() {
                f64::NAN
            } else {
                p.max(v.abs())
            }
        });
    }
}

impl Waypoints {
    /// The peaks of the reference (`[position, velocity, acceleration]`, each component's largest
    /// magnitude), from every segment's ends, middle and the points
    /// of its largest acceleration (s = 1/2 ∓ √3/6), in one pass.
    pub fn peaks(&self) -> Peaks {
        let mut peaks = [Vector3::zeros(); 3];
        let s_acc = 3f64.sqrt() / 6.0;
        for (k, w) in self.times.windows(2).enumerate() {
            if let [t0, t1] = w {
                for s in [0.0, 0.5 - s_acc, 0.5, 0.5 + s_acc, 1.0] {
                    peak_update(&mut peaks, &self.segment_at(k, t0 + s * (t1 - t0)));
                }
            }
        }
        peaks
    }

    fn segment_at(&self, k: usize, t: f64) -> Reference<f64> {
        let (Some(t0), Some(t1), Some(p0), Some(p1)) = (
            self.times.get(k),
            self.times.get(k + 1),
            self.points.get(k),
            self.points.get(k + 1),
        ) else {
            return Reference::at_rest(Vector3::zeros());
        };
        let span = t1 - t0;
        let s = ((t - t0) / span).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let shape = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let rate = 30.0 * s2 * (1.0 - s) * (1.0 - s) / span;
        let accel = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (span * span);
        let d = p1 - p0;
        Reference {
            position: p0 + d * shape,
            velocity: d * rate,
            acceleration: d * accel,
        }
    }
}

impl Trajectory<f64> for Waypoints {
    fn sample(&self, t: f64) -> Reference<f64> {
        self.segment_at(segment(&self.times, t), t)
    }
}

/// A natural cubic spline through samples `β_k` at times `t_k`, per axis; velocity and
/// acceleration are the spline's derivatives (continuous). Outside `[t_0, t_N]` the reference
/// holds the end pose at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledReference {
    times: Vec<f64>,
    values: Vec<Vector3<f64>>,
    /// Second derivatives at the knots.
    curvature: Vec<Vector3<f64>>,
}

impl SampledReference {
    /// `times` strictly increasing (s, at least 2), one pose `[x, y, φ]` per time.
    pub fn new(times: Vec<f64>, values: Vec<Vector3<f64>>) -> Result<Self, Error> {
        check_series(&times, "times", &values, "values")?;
        let curvature = natural_curvatures(&times, &values);
        Ok(Self {
            times,
            values,
            curvature,
        })
    }

    /// The sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// The sampled poses.
    pub fn values(&self) -> &[Vector3<f64>] {
        &self.values
    }
}

/// Second derivatives of the natural cubic spline (zero at both ends), by the Thomas algorithm
/// on the tridiagonal system, for the three axes at once.
fn natural_curvatures(t: &[f64], y: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = t.len();
    let mut m = std::vec![Vector3::zeros(); n];
    if n < 3 {
        return m;
    }
    // Interior equations i = 1..n-1:
    // h_{i-1} m_{i-1} + 2(h_{i-1} + h_i) m_i + h_i m_{i+1} = 6((y_{i+1}-y_i)/h_i - (y_i-y_{i-1})/h_{i-1}).
    let h: Vec<f64> = t
        .windows(2)
        .map(|w| w.get(1).copied().unwrap_or(0.0) - w.first().copied().unwrap_or(0.0))
        .collect();
    let mut c_prime = std::vec![0.0; n];
    let mut d_prime = std::vec![Vector3::zeros(); n];
    for i in 1..n - 1 {
        let (Some(&h0), Some(&h1), Some(y0), Some(y1), Some(y2)) =
            (h.get(i - 1), h.get(i), y.get(i - 1), y.get(i), y.get(i + 1))
        else {
            continue;
        };
        let rhs = ((y2 - y1) / h1 - (y1 - y0) / h0) * 6.0;
        let (cp_prev, dp_prev) = (
            c_prime.get(i - 1).copied().unwrap_or(0.0),
            d_prime.get(i - 1).copied().unwrap_or_else(Vector3::zeros),
        );
        let denom = 2.0 * (h0 + h1) - h0 * cp_prev;
        if let (Some(c), Some(d)) = (c_prime.get_mut(i), d_prime.get_mut(i)) {
            *c = h1 / denom;
            *d = (rhs - dp_prev * h0) / denom;
        }
    }
    for i in (1..n - 1).rev() {
        let next = m.get(i + 1).copied().unwrap_or_else(Vector3::zeros);
        let (c, d) = (
            c_prime.get(i).copied().unwrap_or(0.0),
            d_prime.get(i).copied().unwrap_or_else(Vector3::zeros),
        );
        if let Some(mi) = m.get_mut(i) {
            *mi = d - next * c;
        }
    }
    m
}

impl SampledReference {
    /// The peaks of the reference (`[position, velocity, acceleration]`, each component's largest
    /// magnitude), from every segment's ends and middle, in one pass (no search).
    pub fn peaks(&self) -> Peaks {
        let mut peaks = [Vector3::zeros(); 3];
        for (k, w) in self.times.windows(2).enumerate() {
            if let [t0, t1] = w {
                for s in [0.0, 0.5, 1.0] {
                    peak_update(&mut peaks, &self.segment_at(k, t0 + s * (t1 - t0)));
                }
            }
        }
        peaks
    }

    /// The spline of segment `k` at `t`.
    fn segment_at(&self, k: usize, t: f64) -> Reference<f64> {
        let (Some(t0), Some(t1), Some(y0), Some(y1), Some(m0), Some(m1)) = (
            self.times.get(k),
            self.times.get(k + 1),
            self.values.get(k),
            self.values.get(k + 1),
            self.curvature.get(k),
            self.curvature.get(k + 1),
        ) else {
            return Reference::at_rest(Vector3::zeros());
        };
        let h = t1 - t0;
        let (a, b) = ((t1 - t) / h, (t - t0) / h);
        let position =
            y0 * a + y1 * b + (m0 * (a * a * a - a) + m1 * (b * b * b - b)) * (h * h / 6.0);
        let velocity =
            (y1 - y0) / h + (m1 * (3.0 * b * b - 1.0) - m0 * (3.0 * a * a - 1.0)) * (h / 6.0);
        let acceleration = m0 * a + m1 * b;
        Reference {
            position,
            velocity,
            acceleration,
        }
    }
}

impl Trajectory<f64> for SampledReference {
    fn sample(&self, t: f64) -> Reference<f64> {
        let (Some(&first), Some(&last)) = (self.times.first(), self.times.last()) else {
            return Reference::at_rest(Vector3::zeros());
        };
        if t <= first || t >= last {
            let end = if t <= first {
                self.values.first()
            } else {
                self.values.last()
            };
            return Reference::at_rest(end.copied().unwrap_or_else(Vector3::zeros));
        }
        self.segment_at(segment(&self.times, t), t)
    }
}
