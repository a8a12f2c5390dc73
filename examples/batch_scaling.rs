//! Batch speeds, paired rounds on this machine (`cargo run --release --example batch_scaling
//! [rounds]`): `run_batch` of 16 and 64 compatible paper scenarios (2 s, metrics only, plants
//! 0–30 % heavier) on 2 threads against 1; the firmware-realism batch of 16 (encoders, lost
//! samples, wrapped yaw, PWM with an input limit, computation delay, rate limit, a drift) in
//! lanes against one by one on one thread; and a full trace of the paper run against metrics
//! only. Medians of the per-round ratios, with their range.
use std::time::Instant;

use omnismc::scenario::{run_batch, DriftSpec, Precision, RunControl, Scenario, ValidScenario};
use omnismc::RobotParams;

#[path = "support/realism.rs"]
mod realism;

/// `n` paper scenarios (normalised ASMC-RBF, 2 s), plants 0–30 % heavier; with `firmware`, every
/// firmware option.
fn batch(n: usize, firmware: bool) -> Vec<ValidScenario> {
    let base = Scenario::paper("nominal", "asmc_rbf_normalized")
        .unwrap()
        .scenario()
        .clone();
    (0..n)
        .map(|i| {
            let heavier = 1.0 + 0.3 * i as f64 / n.max(2) as f64;
            let p = RobotParams::<f64>::table1();
            let mut s = Scenario {
                t_end: 2.0,
                plant_params: p.scaled(heavier, 1.0, heavier).unwrap(),
                seed: i as u64,
                ..base.clone()
            };
            if firmware {
                let drift = DriftSpec {
                    target: p.scaled(1.2 * heavier, 1.1, 1.2 * heavier).unwrap(),
                    start: 0.5,
                    duration: 1.0,
                };
                s = realism::firmware_realism(s, drift);
            }
            s.validate().unwrap()
        })
        .collect()
}

fn seconds(f: &mut dyn FnMut()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// Median and range of `a / b` over `rounds` interleaved rounds (a warm-up first).
fn ratio(rounds: usize, a: &mut dyn FnMut(), b: &mut dyn FnMut()) -> (f64, f64, f64) {
    a();
    b();
    let mut r: Vec<f64> = (0..rounds).map(|_| seconds(a) / seconds(b)).collect();
    r.sort_by(f64::total_cmp);
    (r[r.len() / 2], r[0], r[r.len() - 1])
}

fn main() {
    let rounds: usize = std::env::args().nth(1).map_or(7, |a| a.parse().unwrap());
    let control = RunControl::default();
    let go = |s: &[ValidScenario], threads, precision| {
        let out = run_batch(s, Some(threads), false, &control, precision).unwrap();
        assert!(out.iter().all(|o| o.as_ref().unwrap().error.is_none()));
    };
    for n in [16, 64] {
        let s = batch(n, false);
        let (m, lo, hi) = ratio(rounds, &mut || go(&s, 1, Precision::Exact), &mut || {
            go(&s, 2, Precision::Exact)
        });
        println!("{n} paper scenarios, 2 threads against 1: {m:.2}x ({lo:.2}-{hi:.2})");
    }
    let s = batch(16, true);
    let (m, lo, hi) = ratio(rounds, &mut || go(&s, 1, Precision::OneByOne), &mut || {
        go(&s, 1, Precision::Exact)
    });
    println!("16 firmware-realism scenarios, lanes against one by one, 1 thread: {m:.2}x ({lo:.2}-{hi:.2})");
    let paper = Scenario {
        record_every: 1,
        ..Scenario::paper("nominal", "asmc_rbf")
            .unwrap()
            .scenario()
            .clone()
    }
    .validate()
    .unwrap();
    let (m, lo, hi) = ratio(rounds, &mut || drop(paper.run(true).unwrap()), &mut || {
        drop(paper.run(false).unwrap())
    });
    println!("paper run, full trace against metrics only: {m:.2}x ({lo:.2}-{hi:.2})");
}
