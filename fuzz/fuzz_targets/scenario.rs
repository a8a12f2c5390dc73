//! Arbitrary timing and settings into the scenario runner: it validates or runs, never panics.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use omnismc::scenario::{ControllerSpec, NoiseSpec, Scenario};
use omnismc::SimConfig;

#[derive(Arbitrary, Debug)]
struct Input {
    dt: f64,
    t_end: f64,
    control_period: f64,
    bound: f64,
    initial: [f64; 6],
    noise: (f64, f64, u64),
    record_every: u64,
    controller: u8,
    eta: [f64; 3],
}

fuzz_target!(|inp: Input| {
    let _ = SimConfig::new(inp.dt, inp.t_end, inp.control_period);
    let preset = ControllerSpec::PRESETS[usize::from(inp.controller) % ControllerSpec::PRESETS.len()];
    let mut s = Scenario {
        controller: ControllerSpec::preset(preset).unwrap(),
        ..Scenario::default()
    };
    s.dt = inp.dt;
    s.t_end = inp.t_end;
    s.control_period = inp.control_period;
    s.state_bound = inp.bound;
    s.initial_state = Some(inp.initial);
    s.noise = Some(NoiseSpec {
        power: inp.noise.0,
        sample_time: inp.noise.1,
    });
    s.seed = inp.noise.2;
    s.record_every = inp.record_every;
    s.surface.eta = inp.eta.into();
    if let Ok(valid) = s.validate() {
        // Keep each case short: the runner's cost is linear in the steps.
        if valid.config().steps() <= 2_000 {
            let _ = valid.run(true);
            let _ = valid.run(false);
        }
    }
});
