//! A long paper run for profilers: `cargo run --release --example profile_run`.
use omnismc::scenario::{ControllerKind, Scenario};

fn main() -> Result<(), omnismc::Error> {
    let sc = Scenario {
        t_end: 50.0,
        ..Scenario::nominal(ControllerKind::AsmcRbf)
    };
    let out = sc.run_with(false)?;
    println!(
        "steady-state error {:.3e} m",
        out.metrics.steady_state_error
    );
    Ok(())
}
