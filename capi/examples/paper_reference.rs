//! The Rust run the C example (`examples/c/paper.c`) is checked against: the paper's nominal
//! scenario through the scenario layer, its steady-state error printed as the C program does.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = omnismc::scenario::Scenario::default()
        .validate()?
        .run(false)?;
    if let Some(e) = out.error {
        return Err(e.into());
    }
    println!(
        "steady-state error: {:.17e} m",
        out.metrics.steady_state_error
    );
    Ok(())
}
