//! Tracking metrics, accumulated online from every step of a run (a [`Recorder`]).

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{to_f64, Scalar};
use crate::sim::{Recorder, Sample};

/// Where the metrics start counting "steady state" and what "settled" means.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "std",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct MetricsSettings {
    /// Steady state starts here, s (issue default: 2 s of a 5 s run).
    pub steady_state_from: f64,
    /// Settling band on the position error `max(|e_x|, |e_y|)`, m (default 6 mm: 2 % of the
    /// paper's 0.3 m radius).
    pub settling_band: f64,
}

impl Default for MetricsSettings {
    fn default() -> Self {
        Self {
            steady_state_from: 2.0,
            settling_band: 6e-3,
        }
    }
}

impl MetricsSettings {
    /// Checks both settings.
    pub fn validate(&self) -> Result<(), Error> {
        check(
            "steady_state_from",
            self.steady_state_from,
            Expected::NonNegative,
        )?;
        check("settling_band", self.settling_band, Expected::Positive)?;
        Ok(())
    }
}

/// Performance figures of one run. Errors are the true `e = β − β_d` (not the measured one);
/// integrals are rectangle sums over every integration step of length `dt`.
/// Per-axis arrays are `[x, y, φ]` in m, m, rad.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct Metrics {
    /// The first time after which `max(|e_x|, |e_y|)` stays inside the settling band, s
    /// (0 when it never leaves it, `+∞` when it is outside at the end).
    pub settling_time: f64,
    /// `max |e_x|, |e_y|` over `t ≥ steady_state_from`, m (the paper's "steady-state error").
    pub steady_state_error: f64,
    /// `max |e_φ|` over `t ≥ steady_state_from`, rad.
    pub steady_state_yaw_error: f64,
    /// Peak position error over the whole run relative to the reference amplitude
    /// `max |x_d|, |y_d|`, in % (the paper does not define its "overshoot" for a tracking task).
    pub overshoot_percent: f64,
    /// Integral of absolute error `∫ |eᵢ| dt`, per axis.
    pub iae: [f64; 3],
    /// Integral of squared error `∫ eᵢ² dt`, per axis.
    pub ise: [f64; 3],
    /// Integral of time-weighted absolute error `∫ t |eᵢ| dt`, per axis.
    pub itae: [f64; 3],
    /// Root-mean-square error over all steps, per axis.
    pub rmse: [f64; 3],
    /// Root-mean-square error over `t ≥ steady_state_from`, per axis.
    pub steady_state_rmse: [f64; 3],
    /// `max |Sᵢ|` over `t ≥ steady_state_from`, per axis (m/s, m/s, rad/s).
    pub sliding_max: [f64; 3],
    /// RMS of `Sᵢ` over `t ≥ steady_state_from`, per axis.
    pub sliding_rms: [f64; 3],
    /// Control energy `∫ uᵀu dt` (input units² · s).
    pub control_energy: f64,
    /// `max |uᵢ|` over the run.
    pub max_control: f64,
    /// Chattering index: total variation of the input per second,
    /// `Σₖ ‖u_k − u_{k−1}‖₁ / t_end` over control samples (input units / s).
    pub chattering: f64,
    /// Duration covered, s.
    pub duration: f64,
    /// Steps recorded (including the initial state).
    pub samples: u64,
}

/// Accumulates [`Metrics`] from every step of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsRecorder {
    pub(crate) settings: MetricsSettings,
    pub(crate) dt: f64,
    pub(crate) n: u64,
    pub(crate) n_ss: u64,
    pub(crate) t_last: f64,
    pub(crate) outside_band: bool,
    pub(crate) settling_time: f64,
    pub(crate) ss_err: f64,
    pub(crate) ss_yaw: f64,
    pub(crate) peak_err: f64,
    pub(crate) amplitude: f64,
    pub(crate) iae: Vector3<f64>,
    pub(crate) ise: Vector3<f64>,
    pub(crate) itae: Vector3<f64>,
    pub(crate) ise_ss: Vector3<f64>,
    pub(crate) s_max: Vector3<f64>,
    pub(crate) s_sq: Vector3<f64>,
    pub(crate) energy: f64,
    pub(crate) max_u: f64,
    pub(crate) variation: f64,
    pub(crate) last_u: Option<Vector3<f64>>,
}

impl MetricsRecorder {
    /// A recorder for a run with integration step `dt` (s).
    pub fn new(settings: MetricsSettings, dt: f64) -> Result<Self, Error> {
        settings.validate()?;
        check("dt", dt, Expected::Positive)?;
        Ok(Self {
            settings,
            dt,
            n: 0,
            n_ss: 0,
            t_last: 0.0,
            outside_band: false,
            settling_time: 0.0,
            ss_err: 0.0,
            ss_yaw: 0.0,
            peak_err: 0.0,
            amplitude: 0.0,
            iae: Vector3::zeros(),
            ise: Vector3::zeros(),
            itae: Vector3::zeros(),
            ise_ss: Vector3::zeros(),
            s_max: Vector3::zeros(),
            s_sq: Vector3::zeros(),
            energy: 0.0,
            max_u: 0.0,
            variation: 0.0,
            last_u: None,
        })
    }

    /// The figures so far. A figure over a window with no samples (the steady state of a
    /// run shorter than `steady_state_from`, or a run with no step) is NaN, never 0.
    pub fn metrics(&self) -> Metrics {
        let n = self.n.max(1) as f64;
        let n_ss = self.n_ss.max(1) as f64;
        let duration = self.t_last;
        let mut m = Metrics {
            settling_time: if self.outside_band {
                f64::INFINITY
            } else {
                self.settling_time
            },
            steady_state_error: self.ss_err,
            steady_state_yaw_error: self.ss_yaw,
            overshoot_percent: if self.amplitude > 0.0 {
                100.0 * self.peak_err / self.amplitude
            } else {
                0.0
            },
            iae: self.iae.into(),
            ise: self.ise.into(),
            itae: self.itae.into(),
            rmse: self.ise.map(|v| libm_sqrt(v / (self.dt * n))).into(),
            steady_state_rmse: self.ise_ss.map(|v| libm_sqrt(v / (self.dt * n_ss))).into(),
            sliding_max: self.s_max.into(),
            sliding_rms: self.s_sq.map(|v| libm_sqrt(v / n_ss)).into(),
            control_energy: self.energy,
            max_control: self.max_u,
            chattering: if duration > 0.0 {
                self.variation / duration
            } else {
                0.0
            },
            duration,
            samples: self.n,
        };
        let nan3 = [f64::NAN; 3];
        if self.n_ss == 0 {
            m.steady_state_error = f64::NAN;
            m.steady_state_yaw_error = f64::NAN;
            m.steady_state_rmse = nan3;
            m.sliding_max = nan3;
            m.sliding_rms = nan3;
        }
        if self.n == 0 {
            m.settling_time = f64::NAN;
            m.overshoot_percent = f64::NAN;
            m.iae = nan3;
            m.ise = nan3;
            m.itae = nan3;
            m.rmse = nan3;
            m.control_energy = f64::NAN;
            m.max_control = f64::NAN;
            m.chattering = f64::NAN;
        }
        m
    }
}

/// `sqrt` on `f64` in both std and no_std builds.
fn libm_sqrt(x: f64) -> f64 {
    nalgebra::ComplexField::sqrt(x)
}

impl<T: Scalar> Recorder<T> for MetricsRecorder {
    #[inline(always)]
    fn record(&mut self, sample: &Sample<'_, T>) {
        let t = to_f64(sample.t);
        let e = sample.error().map(to_f64);
        let s = sample.diagnostics.sliding.map(to_f64);
        let u = sample.diagnostics.u.map(to_f64);
        let pos_err = e.x.abs().max(e.y.abs());
        self.n = self.n.saturating_add(1);
        self.t_last = t;
        if pos_err > self.settings.settling_band {
            self.outside_band = true;
        } else if self.outside_band {
            self.outside_band = false;
            self.settling_time = t;
        }
        self.peak_err = self.peak_err.max(pos_err);
        let r = &sample.reference.position;
        self.amplitude = self.amplitude.max(to_f64(r.x).abs()).max(to_f64(r.y).abs());
        let abs = e.abs();
        let sq = e.component_mul(&e);
        self.iae += abs * self.dt;
        self.ise += sq * self.dt;
        self.itae += abs * (t * self.dt);
        if t >= self.settings.steady_state_from {
            self.n_ss = self.n_ss.saturating_add(1);
            self.ss_err = self.ss_err.max(pos_err);
            self.ss_yaw = self.ss_yaw.max(abs.z);
            self.ise_ss += sq * self.dt;
            self.s_max = self.s_max.sup(&s.abs());
            self.s_sq += s.component_mul(&s);
        }
        self.energy += u.norm_squared() * self.dt;
        self.max_u = self.max_u.max(u.amax());
        if sample.control_sample {
            if let Some(prev) = self.last_u {
                self.variation += (u - prev).abs().sum();
            }
            self.last_u = Some(u);
        }
    }
}
