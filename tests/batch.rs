//! The rayon batch gives the serial results, bit for bit, whatever the thread count.
#![cfg(feature = "parallel")]

use omnismc::scenario::{
    run_batch, ControllerSpec, NoiseSpec, Outcome, Precision, RunControl, Scenario, ValidScenario,
};
use omnismc::MetricsSettings;

#[test]
fn batch_results_are_independent_of_threads() {
    let scenarios: Vec<ValidScenario> = (0..8)
        .map(|seed| {
            let preset = if seed % 2 == 0 {
                "asmc_rbf"
            } else {
                "asmc_rbf_normalized"
            };
            Scenario {
                t_end: 0.3,
                seed,
                noise: Some(NoiseSpec {
                    power: 1e-4,
                    sample_time: 0.1,
                }),
                controller: ControllerSpec::preset(preset).unwrap(),
                // A steady-state window inside the run: its metrics are numbers, not NaN.
                metrics: MetricsSettings {
                    steady_state_from: 0.1,
                    ..Default::default()
                },
                ..Scenario::default()
            }
            .validate()
            .unwrap()
        })
        .collect();
    let serial: Vec<_> = scenarios.iter().map(|s| s.run(true).unwrap()).collect();
    for threads in [Some(1), Some(2), Some(3), None] {
        let batch = run_batch(
            &scenarios,
            threads,
            true,
            &RunControl::default(),
            Precision::Exact,
        )
        .unwrap();
        for (a, b) in serial.iter().zip(batch) {
            // The same run, whether in lanes or alone.
            let b = Outcome {
                lanes: None,
                ..b.unwrap()
            };
            assert_eq!(a, &b, "threads = {threads:?}");
        }
    }
    assert_ne!(serial[0].trace.state, serial[2].trace.state, "seeds differ");
}
