//! A long paper run for profilers: `cargo run --release --example profile_run`.
use omnismc::scenario::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sc = Scenario {
        t_end: 50.0,
        ..Scenario::default()
    }
    .validate()?;
    let out = sc.run(false)?;
    println!(
        "steady-state error {:.3e} m",
        out.metrics.steady_state_error
    );
    Ok(())
}
