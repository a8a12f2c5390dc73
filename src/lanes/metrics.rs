//! The metrics in lanes: [`MetricsRecorder::record`]'s arithmetic, lane by lane, in `f64`
//! (as a run of any precision records them).

use nalgebra::Vector3;

use super::{DiagnosticsLanes, Lane, StateLanes, Vector3Lanes};
use crate::angle::wrap_angle;
use crate::metrics::MetricsRecorder;
use crate::real::{to_f64, Scalar};
use crate::trajectory::Reference;

/// [`MetricsRecorder`]s of `L` runs that share their settings, time step and reference.
#[derive(Clone, Copy, Debug)]
pub struct MetricsLanes<const L: usize> {
    base: MetricsRecorder,
    n: Lane<u64, L>,
    n_ss: Lane<u64, L>,
    t_last: Lane<f64, L>,
    outside_band: Lane<bool, L>,
    settling_time: Lane<f64, L>,
    ss_err: Lane<f64, L>,
    ss_yaw: Lane<f64, L>,
    peak_err: Lane<f64, L>,
    amplitude: Lane<f64, L>,
    iae: Vector3Lanes<f64, L>,
    ise: Vector3Lanes<f64, L>,
    itae: Vector3Lanes<f64, L>,
    ise_ss: Vector3Lanes<f64, L>,
    s_max: Vector3Lanes<f64, L>,
    s_sq: Vector3Lanes<f64, L>,
    energy: Lane<f64, L>,
    max_u: Lane<f64, L>,
    variation: Lane<f64, L>,
    last_u: Vector3Lanes<f64, L>,
    has_last_u: Lane<bool, L>,
}

impl<const L: usize> MetricsLanes<L> {
    /// Every lane starts as `base` (a recorder that has recorded nothing).
    pub fn new(base: MetricsRecorder) -> Self {
        let z = [0.0; L];
        Self {
            base,
            n: [0; L],
            n_ss: [0; L],
            t_last: z,
            outside_band: [false; L],
            settling_time: z,
            ss_err: z,
            ss_yaw: z,
            peak_err: z,
            amplitude: z,
            iae: [z; 3],
            ise: [z; 3],
            itae: [z; 3],
            ise_ss: [z; 3],
            s_max: [z; 3],
            s_sq: [z; 3],
            energy: z,
            max_u: z,
            variation: z,
            last_u: [z; 3],
            has_last_u: [false; L],
        }
    }

    /// Records the step at time `t` of the lanes where `live`: true states `x`, reference `r`,
    /// the diagnostics in force `d`, whether the controller was sampled.
    #[inline(always)]
    pub fn record<T: Scalar>(
        &mut self,
        live: &Lane<bool, L>,
        t: f64,
        x: &StateLanes<T, L>,
        r: &Reference<f64>,
        d: &DiagnosticsLanes<T, L>,
        control_sample: bool,
    ) {
        // While every lane is live (nearly always), the selects below fold away.
        if live.iter().fold(true, |all, l| all & *l) {
            self.record_where(&[true; L], t, x, r, d, control_sample);
        } else {
            self.record_where(live, t, x, r, d, control_sample);
        }
    }

    #[inline(always)]
    fn record_where<T: Scalar>(
        &mut self,
        live: &Lane<bool, L>,
        t: f64,
        x: &StateLanes<T, L>,
        r: &Reference<f64>,
        d: &DiagnosticsLanes<T, L>,
        control_sample: bool,
    ) {
        let dt = self.base.dt;
        let band = self.base.settings.settling_band;
        let steady = t >= self.base.settings.steady_state_from;
        let rp = &r.position;
        // Each update below is the scalar recorder's, lane by lane, kept where `live`: written
        // as selects, so that the loops vectorise.
        let pick = |live: bool, new: f64, old: f64| if live { new } else { old };
        let mut e: Vector3Lanes<f64, L> = [[0.0; L]; 3];
        for c in 0..3 {
            for l in 0..L {
                e[c][l] = to_f64(x[c][l]) - rp[c];
            }
        }
        let pi = core::f64::consts::PI;
        if e[2].iter().any(|a| *a <= -pi || *a > pi || !a.is_finite()) {
            for v in e[2].iter_mut() {
                *v = wrap_angle(*v);
            }
        }
        let amplitude = rp.x.abs();
        for l in 0..L {
            let live = live[l];
            let pos_err = e[0][l].abs().max(e[1][l].abs());
            self.n[l] += u64::from(live);
            self.t_last[l] = pick(live, t, self.t_last[l]);
            // outside ← |e| > band; settled at t when it comes back inside.
            let outside = pos_err > band;
            let settles = live && !outside && self.outside_band[l];
            self.settling_time[l] = pick(settles, t, self.settling_time[l]);
            self.outside_band[l] = if live { outside } else { self.outside_band[l] };
            self.peak_err[l] = pick(live, self.peak_err[l].max(pos_err), self.peak_err[l]);
            let a = self.amplitude[l].max(amplitude).max(rp.y.abs());
            self.amplitude[l] = pick(live, a, self.amplitude[l]);
            if steady {
                self.n_ss[l] += u64::from(live);
                self.ss_err[l] = pick(live, self.ss_err[l].max(pos_err), self.ss_err[l]);
                let yaw = self.ss_yaw[l].max(e[2][l].abs());
                self.ss_yaw[l] = pick(live, yaw, self.ss_yaw[l]);
            }
        }
        for c in 0..3 {
            for l in 0..L {
                let live = live[l];
                let abs = e[c][l].abs();
                let sq = e[c][l] * e[c][l];
                self.iae[c][l] = pick(live, self.iae[c][l] + abs * dt, self.iae[c][l]);
                self.ise[c][l] = pick(live, self.ise[c][l] + sq * dt, self.ise[c][l]);
                let itae = self.itae[c][l] + abs * (t * dt);
                self.itae[c][l] = pick(live, itae, self.itae[c][l]);
                if steady {
                    let s = to_f64(d.sliding[c][l]);
                    let ise_ss = self.ise_ss[c][l] + sq * dt;
                    self.ise_ss[c][l] = pick(live, ise_ss, self.ise_ss[c][l]);
                    self.s_max[c][l] = pick(live, self.s_max[c][l].max(s.abs()), self.s_max[c][l]);
                    self.s_sq[c][l] = pick(live, self.s_sq[c][l] + s * s, self.s_sq[c][l]);
                }
            }
        }
        let u = &d.u;
        for l in 0..L {
            let live = live[l];
            let (u0, u1, u2) = (to_f64(u[0][l]), to_f64(u[1][l]), to_f64(u[2][l]));
            let energy = self.energy[l] + (u0 * u0 + u1 * u1 + u2 * u2) * dt;
            self.energy[l] = pick(live, energy, self.energy[l]);
            let peak = self.max_u[l].max(u0.abs().max(u1.abs()).max(u2.abs()));
            self.max_u[l] = pick(live, peak, self.max_u[l]);
            if control_sample {
                let p = &self.last_u;
                let step = (u0 - p[0][l]).abs() + (u1 - p[1][l]).abs() + (u2 - p[2][l]).abs();
                let counts = live && self.has_last_u[l];
                self.variation[l] = pick(counts, self.variation[l] + step, self.variation[l]);
                self.last_u[0][l] = pick(live, u0, p[0][l]);
                self.last_u[1][l] = pick(live, u1, self.last_u[1][l]);
                self.last_u[2][l] = pick(live, u2, self.last_u[2][l]);
                self.has_last_u[l] = self.has_last_u[l] || live;
            }
        }
    }

    /// Lane `l` as the recorder of a single run.
    pub fn lane(&self, l: usize) -> MetricsRecorder {
        let v = |a: &Vector3Lanes<f64, L>| Vector3::new(a[0][l], a[1][l], a[2][l]);
        MetricsRecorder {
            n: self.n[l],
            n_ss: self.n_ss[l],
            t_last: self.t_last[l],
            outside_band: self.outside_band[l],
            settling_time: self.settling_time[l],
            ss_err: self.ss_err[l],
            ss_yaw: self.ss_yaw[l],
            peak_err: self.peak_err[l],
            amplitude: self.amplitude[l],
            iae: v(&self.iae),
            ise: v(&self.ise),
            itae: v(&self.itae),
            ise_ss: v(&self.ise_ss),
            s_max: v(&self.s_max),
            s_sq: v(&self.s_sq),
            energy: self.energy[l],
            max_u: self.max_u[l],
            variation: self.variation[l],
            last_u: self.has_last_u[l].then(|| v(&self.last_u)),
            ..self.base
        }
    }
}
