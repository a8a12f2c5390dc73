//! Tracking metrics, accumulated online from every step of a run (a [`Recorder`]).

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use nalgebra::{SimdBool, SimdValue};

use crate::real::{zeros, Real, Scalar};
use crate::sim::{Recorder, Sample};
use crate::vec3::{add, mul_each, scale, select, sub};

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

/// Accumulates [`Metrics`] from every step of a run, or of runs side by side: `V` is `f64` for
/// one run (of either precision: the figures accumulate in `f64`), [`crate::F64x8`] for lanes,
/// which record the same way run by run, a run only while it is live.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsRecorder<V: Real = f64> {
    pub(crate) settings: MetricsSettings,
    /// Integration step, s.
    pub(crate) dt: f64,
    /// Steps recorded (a count, exact in `f64` to 2⁵³).
    pub(crate) n: V,
    /// Steps recorded in the steady state.
    pub(crate) n_ss: V,
    /// Time of the latest step, s.
    pub(crate) t_last: V,
    pub(crate) outside_band: V::Mask,
    pub(crate) settling_time: V,
    pub(crate) ss_err: V,
    pub(crate) ss_yaw: V,
    pub(crate) peak_err: V,
    pub(crate) amplitude: V,
    pub(crate) iae: Vector3<V>,
    pub(crate) ise: Vector3<V>,
    pub(crate) itae: Vector3<V>,
    pub(crate) ise_ss: Vector3<V>,
    pub(crate) s_max: Vector3<V>,
    pub(crate) s_sq: Vector3<V>,
    pub(crate) energy: V,
    pub(crate) max_u: V,
    pub(crate) variation: V,
    /// The input at the latest control sample, where `has_last_u`.
    pub(crate) last_u: Vector3<V>,
    pub(crate) has_last_u: V::Mask,
}

impl<V: Real<Scalar = f64>> MetricsRecorder<V> {
    /// A recorder for a run with integration step `dt` (s).
    pub fn new(settings: MetricsSettings, dt: f64) -> Result<Self, Error> {
        settings.validate()?;
        check("dt", dt, Expected::Positive)?;
        let (zero, no) = (V::zero(), V::Mask::splat(false));
        Ok(Self {
            settings,
            dt,
            n: zero,
            n_ss: zero,
            t_last: zero,
            outside_band: no,
            settling_time: zero,
            ss_err: zero,
            ss_yaw: zero,
            peak_err: zero,
            amplitude: zero,
            iae: zeros(),
            ise: zeros(),
            itae: zeros(),
            ise_ss: zeros(),
            s_max: zeros(),
            s_sq: zeros(),
            energy: zero,
            max_u: zero,
            variation: zero,
            last_u: zeros(),
            has_last_u: no,
        })
    }

    /// Records `sample` for the runs where `live` (the others keep what they had).
    #[inline(always)]
    pub fn record_where<T: Real<Wide = V>>(&mut self, sample: &Sample<'_, T>, live: V::Mask) {
        // While every run is live (nearly always; a single run always), the selects fold away.
        if live.all() {
            self.record_live(sample, V::Mask::splat(true));
        } else {
            self.record_live(sample, live);
        }
    }

    #[inline(always)]
    fn record_live<T: Real<Wide = V>>(&mut self, sample: &Sample<'_, T>, live: V::Mask) {
        let keep = |new: V, old: V| new.select(live, old);
        // Vectors entry by entry (`crate::vec3`), not through a closure: nalgebra's operators,
        // `zip_map` and a closure called several times stayed out of line over lanes.
        let dt = V::splat(self.dt);
        let t = sample.t.widen();
        let e = sample.error().map(Real::widen);
        let s = sample.diagnostics.sliding.map(Real::widen);
        let u = sample.diagnostics.u.map(Real::widen);
        let pos_err = e.x.simd_abs().max_num(e.y.simd_abs());
        self.n = keep(self.n + V::one(), self.n);
        self.t_last = keep(t, self.t_last);
        // Outside the band now; settled at t when it comes back inside.
        let outside = pos_err.simd_gt(V::splat(self.settings.settling_band));
        let settles = live & !outside & self.outside_band;
        self.settling_time = t.select(settles, self.settling_time);
        self.outside_band = (live & outside) | (!live & self.outside_band);
        self.peak_err = keep(self.peak_err.max_num(pos_err), self.peak_err);
        let r = &sample.reference.position;
        let amplitude = self
            .amplitude
            .max_num(r.x.widen().simd_abs())
            .max_num(r.y.widen().simd_abs());
        self.amplitude = keep(amplitude, self.amplitude);
        let abs = e.map(|e| e.simd_abs());
        let sq = mul_each(&e, &e);
        self.iae = select(&add(&self.iae, &scale(&abs, dt)), live, &self.iae);
        self.ise = select(&add(&self.ise, &scale(&sq, dt)), live, &self.ise);
        self.itae = select(&add(&self.itae, &scale(&abs, t * dt)), live, &self.itae);
        let steady = live & t.simd_ge(V::splat(self.settings.steady_state_from));
        if steady.any() {
            let keep = |new: V, old: V| new.select(steady, old);
            self.n_ss = keep(self.n_ss + V::one(), self.n_ss);
            self.ss_err = keep(self.ss_err.max_num(pos_err), self.ss_err);
            self.ss_yaw = keep(self.ss_yaw.max_num(abs.z), self.ss_yaw);
            self.ise_ss = select(&add(&self.ise_ss, &scale(&sq, dt)), steady, &self.ise_ss);
            let m = &self.s_max;
            let s_max = Vector3::new(
                m.x.max_num(s.x.simd_abs()),
                m.y.max_num(s.y.simd_abs()),
                m.z.max_num(s.z.simd_abs()),
            );
            self.s_max = select(&s_max, steady, &self.s_max);
            self.s_sq = select(&add(&self.s_sq, &mul_each(&s, &s)), steady, &self.s_sq);
        }
        let energy = self.energy + (u.x * u.x + u.y * u.y + u.z * u.z) * dt;
        self.energy = keep(energy, self.energy);
        let peak =
            u.x.simd_abs()
                .max_num(u.y.simd_abs())
                .max_num(u.z.simd_abs());
        self.max_u = keep(self.max_u.max_num(peak), self.max_u);
        if sample.control_sample {
            let d = sub(&u, &self.last_u);
            let step = d.x.simd_abs() + d.y.simd_abs() + d.z.simd_abs();
            let counts = live & self.has_last_u;
            self.variation = (self.variation + step).select(counts, self.variation);
            self.last_u = select(&u, live, &self.last_u);
            self.has_last_u = self.has_last_u | live;
        }
    }

    /// Run `l` of the runs side by side, as the recorder of that run alone.
    pub fn lane(&self, l: usize) -> MetricsRecorder {
        MetricsRecorder {
            settings: self.settings,
            dt: self.dt,
            n: self.n.extract(l),
            n_ss: self.n_ss.extract(l),
            t_last: self.t_last.extract(l),
            outside_band: self.outside_band.extract(l),
            settling_time: self.settling_time.extract(l),
            ss_err: self.ss_err.extract(l),
            ss_yaw: self.ss_yaw.extract(l),
            peak_err: self.peak_err.extract(l),
            amplitude: self.amplitude.extract(l),
            iae: self.iae.extract(l),
            ise: self.ise.extract(l),
            itae: self.itae.extract(l),
            ise_ss: self.ise_ss.extract(l),
            s_max: self.s_max.extract(l),
            s_sq: self.s_sq.extract(l),
            energy: self.energy.extract(l),
            max_u: self.max_u.extract(l),
            variation: self.variation.extract(l),
            last_u: self.last_u.extract(l),
            has_last_u: self.has_last_u.extract(l),
        }
    }
}

impl MetricsRecorder {
    /// The figures so far. A figure over a window with no samples (the steady state of a
    /// run shorter than `steady_state_from`, or a run with no step) is NaN, never 0.
    pub fn metrics(&self) -> Metrics {
        let n = self.n.max(1.0);
        let n_ss = self.n_ss.max(1.0);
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
            samples: self.n as u64,
        };
        let nan3 = [f64::NAN; 3];
        if self.n_ss == 0.0 {
            m.steady_state_error = f64::NAN;
            m.steady_state_yaw_error = f64::NAN;
            m.steady_state_rmse = nan3;
            m.sliding_max = nan3;
            m.sliding_rms = nan3;
        }
        if self.n == 0.0 {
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
        self.record_where(sample, true);
    }
}
