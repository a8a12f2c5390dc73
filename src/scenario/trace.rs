//! The trace: what a run records of each step, its fields and their widths ([`TRACE_FIELDS`]),
//! and its rows in memory. The bottom of the recording: it knows no run.

use std::vec::Vec;

use crate::error::Error;
use crate::sim::{Recorder, Sample};

/// The most rows a recorded trace may have (about 3 GB at 37 `f64` a row).
pub const MAX_TRACE_ROWS: u64 = 10_000_000;

/// A recorded run, row-major: row `k` of a field with `m` columns is `[k·m, (k+1)·m)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time, s (N).
    pub t: Vec<f64>,
    /// True state `[x, y, φ, ẋ, ẏ, φ̇]` (N × 6).
    pub state: Vec<f64>,
    /// Reference `β_d` (N × 3).
    pub reference: Vec<f64>,
    /// The pose the controller measured at its latest sample (N × 3; the true pose without
    /// noise).
    pub measured: Vec<f64>,
    /// True tracking error `β − β_d` (N × 3).
    pub error: Vec<f64>,
    /// Input in force (N × 3).
    pub control: Vec<f64>,
    /// Sliding variable at the latest control sample (N × 3).
    pub sliding: Vec<f64>,
    /// Model estimate `[f1, f2, f3]` (N × 3).
    pub estimate: Vec<f64>,
    /// The controller's adaptation state (N × its length; for ASMC-RBF the weights W, V, Z
    /// one after the other, 5 each; nothing for SMC).
    pub adaptation: Vec<f64>,
}

/// The trace's fields in order (that of [`Trace::into_columns`]), each with its values per row
/// (`None`: the controller's adaptation state, [`ValidScenario::adaptation_shape`]).
///
/// [`ValidScenario::adaptation_shape`]: super::ValidScenario::adaptation_shape
pub const TRACE_FIELDS: [(&str, Option<usize>); COLUMNS] = [
    ("t", Some(1)),
    ("state", Some(6)),
    ("reference", Some(3)),
    ("measured", Some(3)),
    ("error", Some(3)),
    ("control", Some(3)),
    ("sliding", Some(3)),
    ("estimate", Some(3)),
    ("adaptation", None),
];

/// The number of trace columns (fields).
pub(super) const COLUMNS: usize = 9;

impl Trace {
    /// Every field with its values per row (`width`: the adaptation state's), in the order of
    /// [`TRACE_FIELDS`].
    fn columns(&mut self, width: usize) -> [(&mut Vec<f64>, usize); COLUMNS] {
        let mut widths = TRACE_FIELDS.iter().map(|(_, m)| m.unwrap_or(width));
        [
            &mut self.t,
            &mut self.state,
            &mut self.reference,
            &mut self.measured,
            &mut self.error,
            &mut self.control,
            &mut self.sliding,
            &mut self.estimate,
            &mut self.adaptation,
        ]
        .map(|v| (v, widths.next().unwrap_or(width)))
    }

    /// The fields' values, in the order of [`TRACE_FIELDS`].
    pub fn into_columns(mut self) -> [Vec<f64>; COLUMNS] {
        self.columns(0).map(|(v, _)| core::mem::take(v))
    }

    /// Bytes of `n` rows with an adaptation state of `width` values.
    pub(super) fn bytes(n: u64, width: usize) -> u64 {
        n.saturating_mul(22u64.saturating_add(width as u64))
            .saturating_mul(8)
    }

    /// The error for `n` rows that cannot be allocated: their whole size.
    fn out_of_memory(n: usize, width: usize) -> Error {
        Error::OutOfMemory {
            bytes: Self::bytes(n as u64, width),
        }
    }

    /// Room for `n` rows, or [`Error::OutOfMemory`] with the whole size (never an abort).
    pub(super) fn try_with_capacity(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        for (v, m) in t.columns(width) {
            v.try_reserve_exact(n.saturating_mul(m))
                .map_err(|_| Self::out_of_memory(n, width))?;
        }
        Ok(t)
    }

    /// `n` rows of zeros whose pages the system maps only when first written (calloc: no page
    /// is touched here), or [`Error::OutOfMemory`].
    pub(super) fn try_zeroed(n: usize, width: usize) -> Result<Self, Error> {
        let mut t = Self::default();
        for (v, m) in t.columns(width) {
            *v = bytemuck::allocation::try_zeroed_vec::<f64>(n.saturating_mul(m))
                .map_err(|()| Self::out_of_memory(n, width))?;
        }
        Ok(t)
    }

    /// Every row, for writing in place.
    pub(super) fn rows_mut(&mut self, width: usize) -> Rows<'_> {
        Rows::new(self.columns(width).map(|(v, m)| (v.as_mut_slice(), m)))
    }

    /// Keeps the first `n` rows.
    pub(super) fn truncate(&mut self, n: usize, width: usize) {
        for (v, m) in self.columns(width) {
            v.truncate(n * m);
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub(super) fn push(&mut self, s: &Sample<'_, f64>) {
        let width = s.adaptation.len();
        row(s, |values| {
            for ((v, _), x) in self.columns(width).into_iter().zip(values) {
                match Width::of(x) {
                    Width::One(&[a]) => v.push(a),
                    Width::Three(x) => v.extend(*x),
                    Width::Six(x) => v.extend(*x),
                    Width::Any(x) => v.extend_from_slice(x),
                }
            }
        });
    }
}

/// A trace records the rows it is given (room reserved for them when the trace is made).
impl Recorder<f64> for Trace {
    #[inline]
    fn record(&mut self, sample: &Sample<'_, f64>) {
        self.push(sample);
    }
}

/// Calls `f` with the values of one trace row of `s`, column by column (in the order of
/// [`TRACE_FIELDS`]).
#[inline]
pub(super) fn row<R>(s: &Sample<'_, f64>, f: impl FnOnce([&[f64]; COLUMNS]) -> R) -> R {
    let d = &s.diagnostics;
    let e = s.error();
    f([
        core::slice::from_ref(&s.t),
        s.state.as_slice(),
        s.reference.position.as_slice(),
        s.measured.fixed_rows::<3>(0).as_slice(),
        e.as_slice(),
        d.u.as_slice(),
        d.sliding.as_slice(),
        d.estimate.as_slice(),
        s.adaptation,
    ])
}

/// A trace row's column values by their number: the common widths as arrays, so that their
/// copies are a few moves (a slice's copy is a `memcpy` call, dearer than the values).
pub(super) enum Width<'a> {
    One(&'a [f64; 1]),
    Three(&'a [f64; 3]),
    Six(&'a [f64; 6]),
    Any(&'a [f64]),
}

impl<'a> Width<'a> {
    #[inline(always)]
    pub(super) fn of(x: &'a [f64]) -> Self {
        if let Ok(a) = x.try_into() {
            Width::One(a)
        } else if let Ok(a) = x.try_into() {
            Width::Three(a)
        } else if let Ok(a) = x.try_into() {
            Width::Six(a)
        } else {
            Width::Any(x)
        }
    }

    /// Copies the values into `dst`, as long as they are.
    #[inline(always)]
    fn copy_to(&self, dst: &mut [f64]) {
        fn fixed<const N: usize>(dst: &mut [f64], src: &[f64; N]) {
            if let Ok(d) = <&mut [f64; N]>::try_from(dst) {
                *d = *src;
            }
        }
        match self {
            Width::One(x) => fixed(dst, x),
            Width::Three(x) => fixed(dst, x),
            Width::Six(x) => fixed(dst, x),
            Width::Any(x) => dst.copy_from_slice(x),
        }
    }
}

/// Rows of a trace in memory: every column's slice of them, with its values per row.
#[derive(Default)]
pub(super) struct Rows<'a>([(&'a mut [f64], usize); COLUMNS]);

impl<'a> Rows<'a> {
    /// The columns in the order of [`TRACE_FIELDS`], each `rows ×` its values per row long.
    pub(super) fn new(columns: [(&'a mut [f64], usize); COLUMNS]) -> Self {
        Self(columns)
    }

    /// Number of rows.
    fn len(&self) -> usize {
        self.0.first().map_or(0, |(t, m)| t.len() / (*m).max(1))
    }

    pub(super) fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(super) fn row_bytes(&self) -> usize {
        self.0.iter().map(|(_, m)| m * 8).sum()
    }

    pub(super) fn bytes(&self) -> usize {
        self.len().saturating_mul(self.row_bytes())
    }

    /// Writes `s` as row `r`; `false` when there is no row `r`.
    #[inline]
    pub(super) fn write(&mut self, r: usize, s: &Sample<'_, f64>) -> bool {
        if r >= self.len() {
            return false;
        }
        row(s, |values| {
            for ((dst, m), x) in self.0.iter_mut().zip(values) {
                if let Some(d) = dst.get_mut(r * *m..(r + 1) * *m) {
                    Width::of(x).copy_to(d);
                }
            }
        });
        true
    }

    /// The first `n` rows (all there are when fewer), split off the front.
    pub(super) fn split_front(&mut self, n: usize) -> Rows<'a> {
        let mut front = Rows::default();
        for ((f, fm), (rest, m)) in front.0.iter_mut().zip(self.0.iter_mut()) {
            let all = core::mem::take(rest);
            let (a, b) = all.split_at_mut(n.saturating_mul(*m).min(all.len()));
            (*f, *fm, *rest) = (a, *m, b);
        }
        front
    }

    /// Writes a zero in every page of the rows: the page faults happen here, on the thread
    /// that calls this.
    pub(super) fn touch(&mut self) {
        const PAGE: usize = 512; // f64 in a 4 KiB page
        for (v, _) in self.0.iter_mut() {
            for x in v.iter_mut().step_by(PAGE) {
                *x = 0.0;
            }
            if let Some(x) = v.last_mut() {
                *x = 0.0;
            }
        }
    }
}
