//! Throughput of a batch in lanes against one-by-one runs.
use omnismc::scenario::{run_lanes, Precision, RobotSpec, RunControl, Scenario, ValidScenario};
use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(64);
    let preset = std::env::args().nth(2).unwrap_or_else(|| "asmc_rbf".into());
    let t_end: f64 = std::env::var("T_END")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1.0);
    let scenarios: Vec<ValidScenario> = (0..n)
        .map(|i| {
            let f = 1.0 + 0.3 * ((i as f64 * 0.618).fract() - 0.5);
            Scenario {
                t_end,
                seed: i as u64,
                plant_params: RobotSpec {
                    mass: 9.4 * f,
                    ..Default::default()
                },
                controller: omnismc::scenario::ControllerSpec::preset(&preset).unwrap(),
                ..Scenario::default()
            }
            .validate()
            .unwrap()
        })
        .collect();
    let steps = (t_end / 1e-4) as f64 * n as f64;
    let only = std::env::args().nth(3);
    for p in [
        Precision::Scalar,
        Precision::Exact,
        Precision::Fast,
        Precision::F32,
    ] {
        if only
            .as_deref()
            .is_some_and(|o| Precision::from_name(o) != Some(p))
        {
            continue;
        }
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t0 = Instant::now();
            let out = run_lanes(&scenarios, false, &RunControl::default(), p);
            best = best.min(t0.elapsed().as_secs_f64());
            assert_eq!(out.len(), n);
        }
        println!("{p:?}: {:.1} ns/step", best / steps * 1e9);
    }
}
