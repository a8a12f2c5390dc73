//! The rayon batch gives the serial results, bit for bit, whatever the thread count.
#![cfg(feature = "parallel")]

use omnismc::scenario::{run_batch, ControllerKind, Scenario};

#[test]
fn batch_results_are_independent_of_threads() {
    let scenarios: Vec<Scenario> = (0..8)
        .map(|seed| Scenario {
            t_end: 0.3,
            seed,
            noise_power: 1e-4,
            ..Scenario::nominal(if seed % 2 == 0 {
                ControllerKind::AsmcRbf
            } else {
                ControllerKind::AsmcRbfNormalized
            })
        })
        .collect();
    let serial: Vec<_> = scenarios.iter().map(|s| s.run().unwrap()).collect();
    for threads in [Some(1), Some(2), Some(3), None] {
        let batch = run_batch(&scenarios, threads, true).unwrap();
        for (a, b) in serial.iter().zip(batch) {
            assert_eq!(a, &b.unwrap(), "threads = {threads:?}");
        }
    }
    assert_ne!(serial[0].trace.state, serial[2].trace.state, "seeds differ");
}
