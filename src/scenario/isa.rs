//! The lanes' instruction set, chosen by measurement: at first use in a process each path this
//! CPU has runs a short lane kernel and the fastest is kept (per [`Precision`]), unless
//! `OMNISMC_LANES_ISA` or the caller names one. Every path gives the same bits (tested), so the
//! choice moves speed only.
//!
//! Why measure rather than take the widest: on some hosts AVX-512 loses to AVX2 (frequency
//! licences; gathers that cost ~27 cycles, before the kernels were rid of them), and a guest
//! cannot see the host's microcode, so no table of CPU models would decide it right
//! (docs/benchmarks.md, "SIMD lanes").

use std::string::String;
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use std::vec::Vec;

use super::batch::Precision;
use super::error::ParameterError;
use super::input::Input;
use super::lanes::in_lanes;
use super::record::RunControl;
use super::run::ValidScenario;
use super::Scenario;
use crate::lanes::{Exact, Fast, LANES};

/// The environment variable that names the lanes' instruction set for the whole process
/// (one of [`Isa::NAMES`], or `auto`: measure).
pub const ISA_ENV: &str = "OMNISMC_LANES_ISA";

/// An instruction set the lane kernels are compiled for (each is compiled into every x86-64
/// build; the CPU decides at run time which can run).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// AVX-512 (x86-64-v4): 8 `f64` a register.
    Avx512,
    /// AVX2 with FMA available (x86-64-v3; the kernels use no FMA): 4 `f64` a register.
    Avx2,
    /// The target's baseline (SSE2 on x86-64): every CPU.
    Baseline,
}

impl Isa {
    /// Every instruction set, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Baseline];
    /// Their names, as [`ISA_ENV`] and the Python API spell them.
    pub const NAMES: [&'static str; 3] = ["avx512", "avx2", "baseline"];

    /// Its name (one of [`Isa::NAMES`]).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Baseline => "baseline",
        }
    }

    /// From its name; `v4`, `v3` and `scalar` are read too.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name.trim().to_ascii_lowercase().as_str() {
            "avx512" | "v4" => Isa::Avx512,
            "avx2" | "v3" => Isa::Avx2,
            "baseline" | "scalar" => Isa::Baseline,
            _ => return None,
        })
    }

    /// Whether this CPU runs it.
    pub fn is_available(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Avx512 | Isa::Avx2 => false,
            Isa::Baseline => true,
        }
    }

    /// The instruction sets this CPU runs, widest first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.is_available()).collect()
    }
}

impl core::fmt::Display for Isa {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why an instruction set asked for cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IsaError {
    /// [`ISA_ENV`] holds a name that is not one of [`Isa::NAMES`] or `auto`.
    UnknownEnv(String),
    /// The instruction set named (by [`ISA_ENV`] when `from_env`) does not run on this CPU.
    Unavailable {
        /// The one asked for.
        isa: Isa,
        /// Named by [`ISA_ENV`] (else by the caller).
        from_env: bool,
    },
}

impl core::fmt::Display for IsaError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let available = || {
            let names: Vec<&str> = Isa::available().into_iter().map(Isa::name).collect();
            names.join(", ")
        };
        match self {
            IsaError::UnknownEnv(v) => write!(
                f,
                "invalid {ISA_ENV} = {v:?}: expected one of {:?} or \"auto\"",
                Isa::NAMES
            ),
            IsaError::Unavailable { isa, from_env } => write!(
                f,
                "the lanes' instruction set {:?} (named by {}) does not run on this CPU, which \
                 runs: {}",
                isa.name(),
                if *from_env { ISA_ENV } else { "the caller" },
                available()
            ),
        }
    }
}

impl std::error::Error for IsaError {}

impl From<IsaError> for ParameterError {
    /// At `OMNISMC_LANES_ISA` or `lanes_isa` (the Python keyword), with the names that would do.
    fn from(e: IsaError) -> Self {
        let runs = || {
            let names: Vec<&str> = Isa::available().into_iter().map(Isa::name).collect();
            std::format!("one of {names:?} (what this CPU runs) or \"auto\"")
        };
        match e {
            IsaError::UnknownEnv(v) => ParameterError::new(
                ISA_ENV,
                Input::Str(v),
                std::format!("one of {:?} or \"auto\"", Isa::NAMES),
            ),
            IsaError::Unavailable { isa, from_env } => ParameterError::new(
                if from_env { ISA_ENV } else { "lanes_isa" },
                Input::Str(isa.name().into()),
                runs(),
            ),
        }
    }
}

/// Where a [`LanesPath`]'s instruction set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsaSource {
    /// Named by the caller.
    Caller,
    /// Named by [`ISA_ENV`].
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

/// What [`ISA_ENV`] asks for: `None` when unset, empty or `auto`.
pub fn env_isa() -> Result<Option<Isa>, IsaError> {
    let Some(value) = std::env::var_os(ISA_ENV) else {
        return Ok(None);
    };
    let value = value.to_string_lossy();
    if value.trim().is_empty() || value.trim().eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    let isa = Isa::from_name(&value).ok_or_else(|| IsaError::UnknownEnv(value.into_owned()))?;
    if !isa.is_available() {
        return Err(IsaError::Unavailable {
            isa,
            from_env: true,
        });
    }
    Ok(Some(isa))
}

/// The lanes' instruction set for `precision`: `asked` if given (it must run on this CPU), else
/// [`ISA_ENV`]'s, else the calibration's fastest. The environment is read at every call; the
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
/// per instruction set; cached). [`Precision::OneByOne`] runs no lanes: its calibration is
/// [`Precision::Exact`]'s.
pub fn calibration(precision: Precision) -> &'static Calibration {
    static CACHE: [OnceLock<Calibration>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let slot = match precision {
        Precision::Exact | Precision::OneByOne => 0,
        Precision::Fast => 1,
        Precision::F32 => 2,
    };
    #[allow(clippy::indexing_slicing)] // slot < 3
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
        Precision::Exact | Precision::OneByOne => {
            in_lanes::<f64, _>(group, false, &control, Exact, isa)
        }
        Precision::Fast => in_lanes::<f64, _>(group, false, &control, Fast, isa),
        Precision::F32 => in_lanes::<f32, _>(group, false, &control, Fast, isa),
    };
    out.is_some_and(|o| o.iter().all(Result::is_ok))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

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

    #[test]
    fn names_read_back_and_errors_name_their_source() {
        for isa in Isa::ALL {
            assert_eq!(Isa::from_name(isa.name()), Some(isa));
            assert_eq!(
                Isa::from_name(&std::format!(" {} ", isa.name().to_uppercase())),
                Some(isa)
            );
        }
        assert_eq!(Isa::from_name("v4"), Some(Isa::Avx512));
        assert_eq!(Isa::from_name("sse9"), None);
        let e = IsaError::UnknownEnv("sse9".into());
        assert!(e.to_string().contains(ISA_ENV) && e.to_string().contains("sse9"));
        let p = ParameterError::from(e);
        assert_eq!(p.field, ISA_ENV);
        assert!(p.expected.contains("avx512") && p.expected.contains("auto"));
        assert!(Isa::Baseline.is_available());
    }
}
