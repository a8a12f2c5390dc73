//! The plant in lanes: one true plant per lane, integrated by [`Plant::rk4_step`]'s arithmetic.

use super::{Lane, StateLanes, Vector3Lanes};
use crate::params::Coefficients;
use crate::plant::{Heading, Plant};
use crate::real::{lit, Scalar};

/// The true plants of the lanes: the coefficients of each lane's [`Plant`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantLanes<T, const L: usize> {
    a1: Lane<T, L>,
    a2: Lane<T, L>,
    a3: Lane<T, L>,
    b1: Lane<T, L>,
    b2: Lane<T, L>,
}

/// Headings lane by lane: `φ`, `sin φ`, `cos φ`.
#[derive(Clone, Copy)]
struct HeadingLanes<T, const L: usize> {
    phi: Lane<T, L>,
    sin: Lane<T, L>,
    cos: Lane<T, L>,
}

impl<T: Scalar, const L: usize> HeadingLanes<T, L> {
    /// [`Heading::offset`] of every lane by `delta`: the Taylor series of all lanes at once,
    /// and `sin_cos` for a lane whose offset is too large for it.
    #[inline(always)]
    fn offset(&self, delta: &Lane<T, L>) -> Self {
        let mut out = *self;
        for l in 0..L {
            let h = Heading {
                phi: self.phi[l],
                sin: self.sin[l],
                cos: self.cos[l],
            }
            .offset_small(delta[l]);
            out.phi[l] = h.phi;
            out.sin[l] = h.sin;
            out.cos[l] = h.cos;
        }
        if delta.iter().any(|d| d.abs() > lit(1e-3)) {
            for l in 0..L {
                if delta[l].abs() > lit(1e-3) {
                    let h = Heading::new(self.phi[l] + delta[l]);
                    (out.phi[l], out.sin[l], out.cos[l]) = (h.phi, h.sin, h.cos);
                }
            }
        }
        out
    }
}

impl<T: Scalar, const L: usize> PlantLanes<T, L> {
    /// Lane `l` integrates `plants[l]`.
    pub fn new(plants: &[Plant<T>; L]) -> Self {
        let c = |f: fn(&Coefficients<T>) -> T| each!(L, l => f(plants[l].coefficients()));
        Self {
            a1: c(|k| k.a1),
            a2: c(|k| k.a2),
            a3: c(|k| k.a3),
            b1: c(|k| k.b1),
            b2: c(|k| k.b2),
        }
    }

    /// The state derivative of [`Plant::acceleration_at`] for every lane: inputs `u`,
    /// disturbances `d`.
    #[inline(always)]
    fn stage(
        &self,
        heading: &HeadingLanes<T, L>,
        x: &StateLanes<T, L>,
        force: &(Lane<T, L>, Lane<T, L>),
        u: &Vector3Lanes<T, L>,
        d: &Vector3Lanes<T, L>,
    ) -> StateLanes<T, L> {
        let (fx, fy) = force;
        let (vx, vy, w) = (&x[3], &x[4], &x[5]);
        let (a1, a2, a3, b2) = (&self.a1, &self.a2, &self.a3, &self.b2);
        [
            *vx,
            *vy,
            *w,
            each!(L, l => {
                let (s, c) = (heading.sin[l], heading.cos[l]);
                a1[l] * vx[l] - a2[l] * w[l] * vy[l] + c * fx[l] - s * fy[l] + d[0][l]
            }),
            each!(L, l => {
                let (s, c) = (heading.sin[l], heading.cos[l]);
                a1[l] * vy[l] + a2[l] * w[l] * vx[l] + s * fx[l] + c * fy[l] + d[1][l]
            }),
            each!(L, l => a3[l] * w[l] + b2[l] * (u[0][l] + u[1][l] + u[2][l]) + d[2][l]),
        ]
    }

    /// One RK4 step of length `h` of every lane from `x` with `u` held; `sc` is
    /// `(sin φ, cos φ)` of `x`'s headings, `d` each lane's disturbance at `t`, `t + h/2` and
    /// `t + h`. The arithmetic of [`Plant::rk4_step`]: the stages' headings by
    /// [`Heading::offset`] from the first stage's.
    #[inline(always)]
    pub fn rk4_step(
        &self,
        x: &StateLanes<T, L>,
        (sin, cos): (Lane<T, L>, Lane<T, L>),
        u: &Vector3Lanes<T, L>,
        h: T,
        d: &[Vector3Lanes<T, L>; 3],
    ) -> StateLanes<T, L> {
        let half: T = lit(0.5);
        let hh = h * half;
        let two: T = lit(2.0);
        let s3 = lit::<T>(3.0).sqrt();
        // B_b u, the same in every stage: [−b1(u1 + u2 − 2u3), √3 b1 (u1 − u2)].
        let b1 = &self.b1;
        let force = (
            each!(L, l => -b1[l] * (u[0][l] + u[1][l] - two * u[2][l])),
            each!(L, l => s3 * b1[l] * (u[0][l] - u[1][l])),
        );
        let h1 = HeadingLanes {
            phi: x[2],
            sin,
            cos,
        };
        macro_rules! advance {
            ($k:expr, $by:expr) => {
                each!(6, c => each!(L, l => x[c][l] + $k[c][l] * $by))
            };
        }
        macro_rules! offset {
            ($k:expr, $by:expr) => {
                h1.offset(&each!(L, l => $k[2][l] * $by))
            };
        }
        let k1 = self.stage(&h1, x, &force, u, &d[0]);
        let x2: StateLanes<T, L> = advance!(k1, hh);
        let k2 = self.stage(&offset!(k1, hh), &x2, &force, u, &d[1]);
        let x3: StateLanes<T, L> = advance!(k2, hh);
        let k3 = self.stage(&offset!(k2, hh), &x3, &force, u, &d[1]);
        let x4: StateLanes<T, L> = advance!(k3, h);
        let k4 = self.stage(&offset!(k3, h), &x4, &force, u, &d[2]);
        let sixth = h * lit::<T>(1.0 / 6.0);
        each!(6, c => each!(L, l => x[c][l]
            + (k1[c][l] + (k2[c][l] + k3[c][l]) * two + k4[c][l]) * sixth))
    }
}
