//! How a batch steps its runs: the lanes' precision and instruction set.

use super::isa::Isa;

/// How a batch steps its runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// Lanes with the single run's `exp` and `sin_cos` (the crate's own, [`crate::exp`] and
    /// [`crate::trig`], vectorised): every run bit-identical to [`ValidScenario::run`](crate::scenario::ValidScenario::run) (the
    /// default).
    #[default]
    Exact,
    /// Lanes with the vector `sin_cos` that was theirs alone: the single
    /// runs share it now, so that these lanes are [`Precision::Exact`]'s, bit for bit (the
    /// name is kept so that batches that ask for it keep working).
    Fast,
    /// Lanes in `f32` (plant, controller and integration; time, reference, noise and metrics
    /// in `f64`), every scenario of the batch (a group of one fills one lane; scenarios the
    /// lanes cannot run are refused: [`check_precision`](crate::scenario::check_precision)). How far its tracking figures are
    /// from `f64`'s is measured, not bounded by a percentage: docs/benchmarks.md ("f32
    /// accuracy", `benches/f32_accuracy.py`).
    F32,
    /// One run after another, no lanes (what a batch did before lanes; for comparison).
    OneByOne,
}

impl Precision {
    /// The names as the Python API spells them.
    pub const NAMES: [&'static str; 4] = ["exact", "fast", "f32", "one_by_one"];

    /// From its name.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "exact" => Self::Exact,
            "fast" => Self::Fast,
            "f32" => Self::F32,
            // "scalar": its name before 0.2, still read.
            "one_by_one" | "scalar" => Self::OneByOne,
            _ => return None,
        })
    }
}

/// How a batch steps its runs: the lanes' precision and instruction set. A [`Precision`] alone
/// converts into it (the instruction set then chosen by [`lanes_path`](crate::scenario::lanes_path): `OMNISMC_LANES_ISA`, else
/// the fastest measured on this CPU).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LaneSettings {
    /// The lanes' arithmetic.
    pub precision: Precision,
    /// The lanes' instruction set (`None`: [`lanes_path`](crate::scenario::lanes_path)'s choice). It moves speed only: every
    /// instruction set gives the same bits.
    pub isa: Option<Isa>,
}

impl From<Precision> for LaneSettings {
    fn from(precision: Precision) -> Self {
        Self {
            precision,
            isa: None,
        }
    }
}
