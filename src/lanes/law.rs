//! The sliding-mode law in lanes, shared by the controllers: the errors, the control law,
//! the NaN guard and the diagnostics, each lane's arithmetic that of [`SlidingSurface`] and
//! [`Diagnostics`].

use nalgebra::Vector3;

use super::{Lane, StateLanes, Vector3Lanes};
use crate::angle::wrap_angle;
use crate::controller::{Diagnostics, SlidingSurface, Status};
use crate::plant::Plant;
use crate::real::Scalar;
use crate::trajectory::Reference;

/// What the controllers computed at one sample, lane by lane (see [`Diagnostics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiagnosticsLanes<T, const L: usize> {
    /// Wheel inputs.
    pub u: Vector3Lanes<T, L>,
    /// Tracking error `e` (heading modulo 2π).
    pub error: Vector3Lanes<T, L>,
    /// `ė`.
    pub error_rate: Vector3Lanes<T, L>,
    /// Sliding variable `S`.
    pub sliding: Vector3Lanes<T, L>,
    /// Model estimate `[f1, f2, f3]`.
    pub estimate: Vector3Lanes<T, L>,
    /// Whether the lane's sample was refused and its last output held.
    pub held: Lane<bool, L>,
}

impl<T: Scalar, const L: usize> DiagnosticsLanes<T, L> {
    /// Every lane at `d`.
    pub fn splat(d: &Diagnostics<T>) -> Self {
        let v = |x: &Vector3<T>| [[x.x; L], [x.y; L], [x.z; L]];
        Self {
            u: v(&d.u),
            error: v(&d.error),
            error_rate: v(&d.error_rate),
            sliding: v(&d.sliding),
            estimate: v(&d.estimate),
            held: [d.status == Status::HeldLast; L],
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Diagnostics<T> {
        let g = |v: &Vector3Lanes<T, L>| Vector3::new(v[0][l], v[1][l], v[2][l]);
        Diagnostics {
            u: g(&self.u),
            error: g(&self.error),
            error_rate: g(&self.error_rate),
            sliding: g(&self.sliding),
            estimate: g(&self.estimate),
            status: if self.held[l] {
                Status::HeldLast
            } else {
                Status::Ok
            },
        }
    }

    /// Lane `l` set to `d`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, d: &Diagnostics<T>) {
        for c in 0..3 {
            self.u[c][l] = d.u[c];
            self.error[c][l] = d.error[c];
            self.error_rate[c][l] = d.error_rate[c];
            self.sliding[c][l] = d.sliding[c];
            self.estimate[c][l] = d.estimate[c];
        }
        self.held[l] = d.status == Status::HeldLast;
    }

    /// Lane by lane: `if pick[l] { other } else { self }`.
    #[inline(always)]
    pub(super) fn select(&mut self, pick: &Lane<bool, L>, other: &Self) {
        for (a, b) in [
            (&mut self.u, &other.u),
            (&mut self.error, &other.error),
            (&mut self.error_rate, &other.error_rate),
            (&mut self.sliding, &other.sliding),
            (&mut self.estimate, &other.estimate),
        ] {
            for (ac, bc) in a.iter_mut().zip(b.iter()) {
                for ((a, b), p) in ac.iter_mut().zip(bc.iter()).zip(pick.iter()) {
                    *a = if *p { *b } else { *a };
                }
            }
        }
        for ((h, o), p) in self.held.iter_mut().zip(other.held.iter()).zip(pick.iter()) {
            *h = if *p { *o } else { *h };
        }
    }
}

/// `(e, ė, S)` lane by lane ([`SlidingSurface::errors`]).
pub(super) type ErrorsLanes<T, const L: usize> =
    (Vector3Lanes<T, L>, Vector3Lanes<T, L>, Vector3Lanes<T, L>);

#[inline(always)]
pub(super) fn errors<T: Scalar, const L: usize>(
    surface: &SlidingSurface<T>,
    m: &StateLanes<T, L>,
    r: &Reference<T>,
) -> ErrorsLanes<T, L> {
    let mut e: Vector3Lanes<T, L> = each!(3, c => each!(L, l => m[c][l] - r.position[c]));
    // wrap_angle returns an angle in (−π, π] as it is: only a lane outside needs it.
    let pi = T::pi();
    if e[2].iter().any(|a| *a <= -pi || *a > pi || !a.is_finite()) {
        for v in e[2].iter_mut() {
            *v = wrap_angle(*v);
        }
    }
    let de: Vector3Lanes<T, L> = each!(3, c => each!(L, l => m[3 + c][l] - r.velocity[c]));
    let s = each!(3, c => each!(L, l => de[c][l] + surface.lambda[c] * e[c][l]));
    (e, de, s)
}

/// The control law of [`SlidingSurface::control`] with `estimate` per lane; `B(φ)⁻¹` of the
/// controller's `model` with `(sin φ, cos φ)` of the measured headings.
#[inline(always)]
pub(super) fn control<T: Scalar, const L: usize>(
    surface: &SlidingSurface<T>,
    model: &Plant<T>,
    (sin, cos): &(Lane<T, L>, Lane<T, L>),
    m: &StateLanes<T, L>,
    r: &Reference<T>,
    (e, de, s): &ErrorsLanes<T, L>,
    estimate: &Vector3Lanes<T, L>,
) -> DiagnosticsLanes<T, L> {
    let (vx, vy, w) = (&m[3], &m[4], &m[5]);
    let ahv: Vector3Lanes<T, L> = [
        each!(L, l => estimate[0][l] * vx[l] - estimate[1][l] * w[l] * vy[l]),
        each!(L, l => estimate[1][l] * w[l] * vx[l] + estimate[0][l] * vy[l]),
        each!(L, l => estimate[2][l] * w[l]),
    ];
    let sw = surface.switching;
    let v: Vector3Lanes<T, L> = each!(3, c => each!(L, l => r.acceleration[c]
        - surface.lambda[c] * de[c][l]
        - ahv[c][l]
        - surface.eta[c] * sw.apply(s[c][l])));
    // Plant::solve_input: B_b⁻¹ (R_z(φ)ᵀ v), the product in nalgebra's order.
    let body: Vector3Lanes<T, L> = [
        each!(L, l => cos[l] * v[0][l] + sin[l] * v[1][l]),
        each!(L, l => -sin[l] * v[0][l] + cos[l] * v[1][l]),
        v[2],
    ];
    let b = &model.b_body_inverse;
    let u = each!(3, i => each!(L, l => b[(i, 0)] * body[0][l]
        + b[(i, 1)] * body[1][l]
        + b[(i, 2)] * body[2][l]));
    DiagnosticsLanes {
        u,
        error: *e,
        error_rate: *de,
        sliding: *s,
        estimate: *estimate,
        held: [false; L],
    }
}

/// Whether each lane's measurement is usable ([`Diagnostics::usable`]: every value within
/// ±`MAX_MEASUREMENT`; the shared reference and period too).
#[inline(always)]
pub(super) fn usable<T: Scalar, const L: usize>(
    m: &StateLanes<T, L>,
    r: &Reference<T>,
    period: T,
) -> Lane<bool, L> {
    let shared = Diagnostics::usable(&crate::plant::State::zeros(), r, period);
    let limit: T = crate::lit(crate::controller::MAX_MEASUREMENT);
    let mut ok = [shared; L];
    for row in m.iter() {
        for (o, v) in ok.iter_mut().zip(row.iter()) {
            *o = *o && v.abs() <= limit;
        }
    }
    ok
}

/// Adds `Σ (v − v)` of each lane over `rows` to `probe`: it stays 0 where every value is
/// finite, NaN elsewhere (see [`Diagnostics::is_finite`]).
#[inline(always)]
#[allow(clippy::eq_op)] // `v − v` is the test itself: NaN exactly when `v` is not finite
fn probe<T: Scalar, const N: usize, const L: usize>(
    probe: &mut Lane<T, L>,
    rows: &[Lane<T, L>; N],
) {
    for row in rows.iter() {
        for l in 0..L {
            probe[l] += row[l] - row[l];
        }
    }
}

impl<T: Scalar, const L: usize> DiagnosticsLanes<T, L> {
    /// Lane by lane, [`Diagnostics::is_finite`] of diagnostics computed from usable inputs:
    /// the output, the sliding variable and the estimate finite (the errors `e`, `ė` are then
    /// finite too: `S = ė + Λ e` is not when either is not).
    #[inline(always)]
    pub(super) fn finite(&self) -> Lane<bool, L> {
        let mut p = [T::zero(); L];
        for rows in [&self.u, &self.sliding, &self.estimate] {
            probe(&mut p, rows);
        }
        p.map(|p| p == T::zero())
    }
}
