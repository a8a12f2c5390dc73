//! A long paper run for profilers: `cargo run --release --example profile_run [t_end] [mode]`
//! (default 50 s). `mode`: `metrics` (the default), `trace` (every step kept), or `exact`,
//! `fast`, `f32`: eight runs in one lane group with that precision, metrics only, on the
//! instruction set `OMNISMC_LANES_ISA` names (else the fastest measured); `realism`: those eight
//! in exact lanes with every firmware-realism option and a drift, `realism_alone`: one of them
//! alone.
//! Instructions per step are the difference of two horizons under
//! `valgrind --tool=callgrind` (per lane-step: divide the lanes' by 8).
use omnismc::scenario::{run_lanes, Precision, RunControl, Scenario};

#[path = "support/realism.rs"]
mod realism;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let t_end = args.next().map_or(Ok(50.0), |a| a.parse())?;
    let mode = args.next().unwrap_or_else(|| "metrics".into());
    let sc = Scenario {
        t_end,
        record_every: 1,
        ..Scenario::default()
    }
    .validate()?;
    if mode.starts_with("realism") {
        let p = omnismc::RobotParams::<f64>::table1();
        let drift = omnismc::scenario::DriftSpec {
            target: p.scaled(1.2, 1.1, 1.2)?,
            start: 0.0,
            duration: 1e3,
        };
        let s = Scenario {
            control_period: 1e-4,
            ..sc.scenario().clone()
        };
        let v = realism::firmware_realism(s, drift).validate()?;
        let n = if mode == "realism" {
            omnismc::lanes::LANES
        } else {
            1
        };
        let precision = if n == 1 {
            Precision::OneByOne
        } else {
            Precision::Exact
        };
        for out in run_lanes(&vec![v; n], false, &RunControl::default(), precision)? {
            println!(
                "steady-state error {:.3e} m",
                out?.metrics.steady_state_error
            );
        }
        return Ok(());
    }
    if let Some(precision) = Precision::from_name(&mode) {
        let batch = vec![sc; omnismc::lanes::LANES];
        for out in run_lanes(&batch, false, &RunControl::default(), precision)? {
            let out = out?;
            println!(
                "steady-state error {:.3e} m, {} steps{}",
                out.metrics.steady_state_error,
                out.metrics.samples,
                out.error
                    .map_or(String::new(), |e| format!(", stopped: {e}"))
            );
        }
        return Ok(());
    }
    let out = sc.run(mode == "trace")?;
    println!(
        "steady-state error {:.3e} m, {} trace rows",
        out.metrics.steady_state_error,
        out.trace.len()
    );
    Ok(())
}
