//! Batches: many scenarios run on a thread pool, compatible ones stepped together in lanes
//! ([`super::lanes`]), each result as its run alone would give it, in input order.

use std::vec::Vec;

use super::calibration::lanes_path;
use super::isa::{Isa, IsaError};
use super::lanes::in_lanes;
use super::precision::{LaneSettings, Precision};
use super::record::RunControl;
use super::run::{Outcome, ValidScenario};
#[cfg(feature = "parallel")]
use super::trace::MAX_TRACE_ROWS;
use super::{AnyController, DriftSpec, Input, ParameterError, Scenario};
use crate::error::Error;
#[cfg(feature = "parallel")]
use crate::error::Expected;
use crate::lanes::LANES;

/// The instruction set `items` (from [`plan`]) run their lanes with under `settings`: none is
/// chosen (and nothing measured) when no item forms lanes.
fn isa_for(settings: &LaneSettings, items: &[Vec<usize>]) -> Result<Isa, IsaError> {
    let lone = settings.precision != Precision::F32 && items.iter().all(|i| i.len() < 2);
    if settings.precision == Precision::OneByOne || lone {
        return Ok(settings.isa.unwrap_or(Isa::Baseline));
    }
    lanes_path(settings.precision, settings.isa).map(|p| p.isa)
}

/// What must be equal for two scenarios to share lanes: everything but the true plant (its
/// drift's target among it), the start, the noise seed, the disturbance and the recording.
fn lane_key(s: &Scenario) -> Scenario {
    let d = Scenario::default();
    Scenario {
        name: d.name,
        plant_params: d.plant_params,
        drift: s.drift.map(|drift| DriftSpec {
            target: d.plant_params,
            ..drift
        }),
        initial_state: None,
        seed: 0,
        disturbance: None,
        record_every: 1,
        ..s.clone()
    }
}

impl ValidScenario {
    /// Why this scenario cannot run in [`Precision::F32`] (`None`: it can). Only the `f32`
    /// lanes run `f32`, so a scenario they cannot take is refused rather than run in `f64`. A
    /// controller the cast refuses is named with the setting and the value it rounds to (a
    /// terminal power of 0.99999999 is 1 in `f32`, out of its interval).
    pub fn f32_refusal(&self) -> Option<std::string::String> {
        let controller = match self.controller {
            AnyController::Smc(c) => c.cast::<f32>().err(),
            AnyController::AsmcRbf(c) => c.cast::<f32>().err(),
            AnyController::SlidingMode(c) => c.cast::<f32>().err(),
        };
        if let Some(e) = controller {
            return Some(std::format!(
                "its controller in f32 is refused, a setting rounded to f32: {e}"
            ));
        }
        let plants = self.plant.plants();
        let plants_fit = plants.iter().all(|p| p.params().cast::<f32>().is_ok());
        if !plants_fit || !self.sensor.fits::<f32>() {
            return Some("its plant or sensor holds a value beyond f32's range".into());
        }
        None
    }
}

/// Refuses a batch that `precision` cannot run as asked, before any work: with
/// [`Precision::F32`], a scenario that cannot run in `f32` ([`ValidScenario::f32_refusal`]),
/// at `precision`, naming the scenario (`scenarios[i]`) and why.
pub fn check_precision(
    scenarios: &[ValidScenario],
    precision: Precision,
) -> Result<(), ParameterError> {
    if precision != Precision::F32 {
        return Ok(());
    }
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(why) = s.f32_refusal() {
            return Err(ParameterError::new(
                "precision",
                Input::Str("f32".into()),
                std::format!("\"exact\" or \"one_by_one\" for a batch with scenarios[{i}]: {why}"),
            ));
        }
    }
    Ok(())
}

/// Work items of a batch: groups of at most [`LANES`] compatible scenarios (indices into the
/// batch), and the scenarios that run alone. Deterministic: a scenario's group depends only on
/// the batch. With [`Precision::F32`] a group of one runs in lanes too (one lane filled): an
/// `f32` run is the same whether it is grouped or not.
pub(super) fn plan(scenarios: &[ValidScenario], precision: Precision) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Scenario, Vec<usize>)> = Vec::new();
    let mut items = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        if precision == Precision::OneByOne {
            items.push(std::vec![i]);
            continue;
        }
        let key = lane_key(&s.scenario);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => groups.push((key, std::vec![i])),
        }
    }
    for (_, members) in groups {
        items.extend(members.chunks(LANES).map(<[usize]>::to_vec));
    }
    items
}

/// Runs `scenarios` on the calling thread, compatible ones together in lanes with
/// `precision`'s maths (see
#[cfg_attr(feature = "parallel", doc = "[`run_batch`](super::run_batch),")]
#[cfg_attr(not(feature = "parallel"), doc = "`run_batch` (feature `parallel`),")]
/// which spreads the same work over a thread pool); results in input order. Refused, before any
/// work, when the instruction set asked for (by `settings` or `OMNISMC_LANES_ISA`) does not run
/// here (at `lanes_isa` or `OMNISMC_LANES_ISA`), or when the precision cannot run a scenario
/// ([`check_precision`]).
pub fn run_lanes(
    scenarios: &[ValidScenario],
    trace: bool,
    control: &RunControl,
    settings: impl Into<LaneSettings>,
) -> Result<Vec<Result<Outcome, Error>>, ParameterError> {
    let settings = settings.into();
    check_precision(scenarios, settings.precision)?;
    let items = plan(scenarios, settings.precision);
    let isa = isa_for(&settings, &items)?;
    let done = items
        .iter()
        .flat_map(|item| run_item(scenarios, item, trace, control, settings.precision, isa))
        .collect();
    Ok(in_order(scenarios.len(), done))
}

/// The results of the work items in input order (every index of `0..n` is in one item).
pub(super) fn in_order(
    n: usize,
    done: Vec<(usize, Result<Outcome, Error>)>,
) -> Vec<Result<Outcome, Error>> {
    let mut out: Vec<Option<Result<Outcome, Error>>> = std::vec![None; n];
    for (i, r) in done {
        if let Some(slot) = out.get_mut(i) {
            *slot = Some(r);
        }
    }
    out.into_iter()
        .map(|r| r.unwrap_or(Err(Error::Interrupted { step: 0, time: 0.0 })))
        .collect()
}

/// Runs one work item of [`plan`]: alone, or in lanes with `precision`'s maths compiled for
/// `isa` (with [`Precision::F32`] always in lanes: [`check_precision`] refused what they cannot
/// run, so that only a recorder that cannot be made, whose error the run then gives, goes alone).
pub(super) fn run_item(
    scenarios: &[ValidScenario],
    item: &[usize],
    trace: bool,
    control: &RunControl,
    precision: Precision,
    isa: Isa,
) -> Vec<(usize, Result<Outcome, Error>)> {
    let members: Vec<&ValidScenario> = item.iter().filter_map(|&i| scenarios.get(i)).collect();
    let one_by_one = |group: &[&ValidScenario]| -> Vec<Result<Outcome, Error>> {
        group.iter().map(|s| s.run_with(trace, control)).collect()
    };
    let outcomes = match (members.as_slice(), precision) {
        (group, Precision::F32) => in_lanes::<f32>(group, trace, control, isa),
        ([_], _) | (_, Precision::OneByOne) => Some(one_by_one(&members)),
        (group, Precision::Exact | Precision::Fast) => in_lanes::<f64>(group, trace, control, isa),
    }
    .unwrap_or_else(|| one_by_one(&members));
    item.iter().copied().zip(outcomes).collect()
}

/// Why a batch did not start.
#[cfg(feature = "parallel")]
#[derive(Debug)]
pub enum BatchError {
    /// The traces together would exceed [`MAX_TRACE_ROWS`] (`record_every`,
    /// [`Expected::TraceFits`]).
    Refused(Error),
    /// The thread pool could not be built.
    ThreadPool(rayon::ThreadPoolBuildError),
    /// The instruction set asked for (by the caller or `OMNISMC_LANES_ISA`) does not run here.
    Isa(IsaError),
    /// The precision cannot run a scenario of the batch ([`check_precision`]).
    Precision(ParameterError),
}

/// Runs every scenario on a rayon pool of `threads` threads (`None`: one per core), results in
/// input order, stopped and counted by `control`. Compatible scenarios (equal but for the true
/// plant, start, seed, disturbance, metrics and recording) are stepped together in lanes
/// ([`Precision`]); with [`Precision::Exact`] (the default) every result is bit-identical to
/// running the scenario alone, whatever the thread count. The traces together may have at most
/// [`MAX_TRACE_ROWS`] rows.
#[cfg(feature = "parallel")]
pub fn run_batch(
    scenarios: &[ValidScenario],
    threads: Option<usize>,
    trace: bool,
    control: &RunControl,
    settings: impl Into<LaneSettings>,
) -> Result<Vec<Result<Outcome, Error>>, BatchError> {
    use rayon::prelude::*;
    let settings = settings.into();
    let rows = scenarios
        .iter()
        .map(|s| s.trace_rows(trace))
        .fold(0u64, u64::saturating_add);
    if rows > MAX_TRACE_ROWS {
        return Err(BatchError::Refused(Error::InvalidParameter {
            field: "record_every",
            value: rows as f64,
            expected: Expected::TraceFits,
        }));
    }
    check_precision(scenarios, settings.precision).map_err(BatchError::Precision)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(BatchError::ThreadPool)?;
    let items = plan(scenarios, settings.precision);
    // Chosen (and measured, the first time) here, before the pool's threads start.
    let isa = isa_for(&settings, &items).map_err(BatchError::Isa)?;
    let precision = settings.precision;
    let done = pool.install(|| {
        items
            .par_iter()
            .flat_map_iter(|item| run_item(scenarios, item, trace, control, precision, isa))
            .collect()
    });
    Ok(in_order(scenarios.len(), done))
}
