//! The lanes' instruction set, chosen by measurement: at first use in a process each path this
//! CPU has runs a short lane kernel and the fastest is kept (per [`Precision`]), unless
//! `OMNISMC_LANES_ISA` or the caller names one. Every path gives the same bits (tested), so the
//! choice moves speed only. It runs lanes, so it sits above them (and the instruction-set type
//! below, in [`super::isa`]).
//!
//! Why measure rather than take the widest: on some hosts AVX-512 loses to AVX2 (frequency
//! licences; gathers that cost ~27 cycles, before the kernels were rid of them), and a guest
//! cannot see the host's microcode, so no table of CPU models would decide it right
//! (docs/benchmarks.md, "SIMD lanes").

use std::sync::OnceLock;
use std::time::{Duration, Instant};
use std::vec::Vec;

use super::isa::{env_isa, Isa, IsaError};
use super::lanes::in_lanes;
use super::precision::Precision;
use super::record::RunControl;
use super::run::ValidScenario;
use super::Scenario;
use crate::lanes::LANES;

/// Where a [`LanesPath`]'s instruction set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsaSource {
    /// Named by the caller.
    Caller,
    /// Named by [`ISA_ENV`](crate::scenario::ISA_ENV).
    Env,
    /// The fastest of this CPU's in the calibration ([`calibration`]).
    Measured,
}

/// The instruction set a batch's lanes run with, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LanesPath {
    /// The instruction set.
    pub isa: Isa,
    /// Why this one.
    pub source: IsaSource,
}

/// The lanes' instruction set for `precision`: `asked` if given (it must run on this CPU), else
/// [`ISA_ENV`](crate::scenario::ISA_ENV)'s, else the calibration's fastest. The environment is read at every call; the
/// calibration runs once a process and precision.
pub fn lanes_path(precision: Precision, asked: Option<Isa>) -> Result<LanesPath, IsaError> {
    if let Some(isa) = asked {
        if !isa.is_available() {
            return Err(IsaError::Unavailable {
                isa,
                from_env: false,
            });
        }
        return Ok(LanesPath {
            isa,
            source: IsaSource::Caller,
        });
    }
    if let Some(isa) = env_isa()? {
        return Ok(LanesPath {
            isa,
            source: IsaSource::Env,
        });
    }
    Ok(LanesPath {
        isa: calibration(precision).fastest,
        source: IsaSource::Measured,
    })
}

/// What the calibration measured for one precision.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The instruction set with the least time a lane-step.
    pub fastest: Isa,
    /// Each available instruction set's best time of a lane-step (one run's step), ns.
    pub ns_per_lane_step: Vec<(Isa, f64)>,
}

/// Steps of a calibration round (the paper's nominal ASMC-RBF scenario in 8 lanes).
const ROUND_STEPS: u32 = 250;
/// Rounds per instruction set, interleaved; the best of each is kept (the first is a warm-up).
const ROUNDS: usize = 11;

/// The calibration for `precision` (run at the first call in the process, a few milliseconds
/// per instruction set; cached). [`Precision::OneByOne`] runs no lanes and
/// [`Precision::Fast`]'s lanes are [`Precision::Exact`]'s: theirs is its calibration.
pub fn calibration(precision: Precision) -> &'static Calibration {
    static CACHE: [OnceLock<Calibration>; 2] = [OnceLock::new(), OnceLock::new()];
    let slot = match precision {
        Precision::Exact | Precision::Fast | Precision::OneByOne => 0,
        Precision::F32 => 1,
    };
    #[allow(clippy::indexing_slicing)] // slot < 2
    CACHE[slot].get_or_init(|| calibrate(precision))
}

/// Times every available instruction set on the same lane group, interleaved rounds, best of
/// each; on a tie or a failure, the widest.
fn calibrate(precision: Precision) -> Calibration {
    let available = Isa::available();
    let group = calibration_group();
    let refs: Vec<&ValidScenario> = group.iter().collect();
    let mut best = std::vec![Duration::MAX; available.len()];
    for round in 0..ROUNDS {
        for (isa, best) in available.iter().zip(best.iter_mut()) {
            let started = Instant::now();
            let ran = run_with(&refs, precision, *isa);
            let took = started.elapsed();
            if ran && round > 0 {
                *best = (*best).min(took);
            }
        }
    }
    let per_lane_step =
        |d: &Duration| d.as_secs_f64() * 1e9 / f64::from(ROUND_STEPS) / LANES as f64;
    let ns_per_lane_step: Vec<(Isa, f64)> = available
        .iter()
        .zip(best.iter())
        .filter(|(_, d)| **d < Duration::MAX)
        .map(|(isa, d)| (*isa, per_lane_step(d)))
        .collect();
    let fastest = ns_per_lane_step
        .iter()
        .fold(None, |b: Option<(Isa, f64)>, &(isa, ns)| match b {
            Some((_, b_ns)) if b_ns <= ns => b,
            _ => Some((isa, ns)),
        })
        .map_or(Isa::Baseline, |(isa, _)| isa);
    Calibration {
        fastest,
        ns_per_lane_step,
    }
}

/// The calibration's lane group: the paper's nominal ASMC-RBF scenario, [`ROUND_STEPS`] steps,
/// in every lane (metrics only).
fn calibration_group() -> Vec<ValidScenario> {
    let Ok(paper) = Scenario::paper("nominal", "asmc_rbf") else {
        return Vec::new();
    };
    let s = paper.scenario();
    let short = Scenario {
        t_end: s.dt * f64::from(ROUND_STEPS),
        ..s.clone()
    };
    let Ok(v) = short.validate() else {
        return Vec::new();
    };
    std::vec![v; LANES]
}

/// `group` in lanes of `precision` on `isa`; whether it ran in lanes.
fn run_with(group: &[&ValidScenario], precision: Precision, isa: Isa) -> bool {
    let control = RunControl::default();
    let out = match precision {
        Precision::Exact | Precision::Fast | Precision::OneByOne => {
            in_lanes::<f64>(group, false, &control, isa)
        }
        Precision::F32 => in_lanes::<f32>(group, false, &control, isa),
    };
    out.is_some_and(|o| o.iter().all(Result::is_ok))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ParameterError;

    #[test]
    fn the_calibration_picks_the_fastest_instruction_set_this_cpu_runs() {
        for precision in [Precision::Exact, Precision::Fast, Precision::F32] {
            let c = calibration(precision);
            let timed: Vec<Isa> = c.ns_per_lane_step.iter().map(|(i, _)| *i).collect();
            assert_eq!(timed, Isa::available(), "{precision:?}: every path timed");
            assert!(c
                .ns_per_lane_step
                .iter()
                .all(|(_, ns)| ns.is_finite() && *ns > 0.0));
            let best = c
                .ns_per_lane_step
                .iter()
                .map(|(_, ns)| *ns)
                .fold(f64::MAX, f64::min);
            let fastest = c.ns_per_lane_step.iter().find(|(i, _)| *i == c.fastest);
            assert_eq!(fastest.map(|(_, ns)| *ns), Some(best), "{precision:?}");
            // Cached: the same calibration at the next call.
            assert!(core::ptr::eq(c, calibration(precision)));
        }
    }

    #[test]
    fn the_caller_wins_and_is_checked() {
        for isa in Isa::available() {
            let path = lanes_path(Precision::Exact, Some(isa)).expect("runs here");
            assert_eq!(
                path,
                LanesPath {
                    isa,
                    source: IsaSource::Caller
                }
            );
        }
        for isa in Isa::ALL.into_iter().filter(|i| !i.is_available()) {
            let e = lanes_path(Precision::Exact, Some(isa)).expect_err("not here");
            let p = ParameterError::from(e);
            assert_eq!(p.field, "lanes_isa");
            assert!(p.expected.contains("baseline"), "{}", p.expected);
        }
    }
}
