//! A long paper run for profilers: `cargo run --release --example profile_run [t_end] [trace]`
//! (default 50 s, metrics only; `trace` keeps every step). Instructions per step are the
//! difference of two horizons under `valgrind --tool=callgrind`.
use omnismc::scenario::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let t_end = args.next().map_or(Ok(50.0), |a| a.parse())?;
    let trace = args.next().is_some_and(|a| a == "trace");
    let sc = Scenario {
        t_end,
        record_every: 1,
        ..Scenario::default()
    }
    .validate()?;
    let out = sc.run(trace)?;
    println!(
        "steady-state error {:.3e} m, {} trace rows",
        out.metrics.steady_state_error,
        out.trace.len()
    );
    Ok(())
}
