//! A cost harness for one controller update, for instruction counters and profilers:
//! `cargo run --release --example update_cost N [controller] [f32|f64]` runs `N` updates of
//! `controller` (`asmc_rbf` — the paper's, the default —, `asmc_rbf_normalized` or `smc`) in
//! the given scalar type (default `f32`, as firmware runs it).
//!
//! The inputs cycle through 64 samples of the paper's circle with small tracking errors,
//! prepared before the loop; `black_box` keeps the compiler from hoisting anything out of it.
//! The instructions of one update are the difference of two runs divided by the difference of
//! their `N` (this cancels the set-up), e.g. with valgrind:
//!
//! ```text
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/update_cost 1000
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/update_cost 11000
//! ```
//!
//! (`collected` of the second minus the first, over 10 000). docs/firmware.md
//! lists the counts.

use std::hint::black_box;

use omnismc::{
    lit, AsmcRbf, AsmcRbfSettings, Circle, Controller, ModelCompensation, Reference, RobotParams,
    Scalar, SlidingSurface, Smc, State, Trajectory,
};

/// `n` updates of `controller` over the prepared inputs; returns a checksum of the outputs.
#[inline(never)]
fn run<T: Scalar, C: Controller<T>>(
    mut controller: C,
    inputs: &[(State<T>, Reference<T>)],
    n: u64,
) -> T {
    let period: T = lit(1e-4);
    let mut sum = T::zero();
    for k in 0..n {
        let (state, reference) = &inputs[(k % inputs.len() as u64) as usize];
        let out = controller.sample(T::zero(), black_box(state), black_box(reference), period);
        sum += black_box(out.u).x;
    }
    sum
}

fn inputs<T: Scalar>() -> Vec<(State<T>, Reference<T>)> {
    let circle = Circle::<T>::paper();
    (0..64)
        .map(|i| {
            let t: T = lit(f64::from(i) * 0.0157);
            let r = circle.sample(t);
            let e: T = lit(1e-4 * (f64::from(i % 7) - 3.0));
            let p = r.position;
            let v = r.velocity;
            let state = State::from([p.x + e, p.y - e, p.z + e, v.x - e, v.y + e, v.z]);
            (state, r)
        })
        .collect()
}

fn go<T: Scalar>(kind: &str, n: u64) -> Result<f64, String> {
    let data = inputs::<T>();
    let model = RobotParams::<T>::table1();
    let sum = match kind {
        "asmc_rbf" => run(AsmcRbf::<T>::paper().map_err(|e| e.to_string())?, &data, n),
        "asmc_rbf_normalized" => {
            let scales = AsmcRbfSettings::operating_ranges(&Circle::<T>::paper(), lit(5.0));
            let c = AsmcRbf::new(
                model,
                SlidingSurface::paper(),
                AsmcRbfSettings::normalized(scales),
            )
            .map_err(|e| e.to_string())?;
            run(c, &data, n)
        }
        "smc" => run(Smc::<T>::paper(ModelCompensation::Nominal), &data, n),
        other => {
            return Err(format!(
                "unknown controller {other:?}: asmc_rbf, asmc_rbf_normalized or smc"
            ))
        }
    };
    Ok(omnismc::to_f64(sum))
}

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let n: u64 = args
        .next()
        .ok_or("usage: update_cost N [asmc_rbf|asmc_rbf_normalized|smc] [f32|f64]")?
        .parse()
        .map_err(|e| format!("N: {e}"))?;
    let kind = args.next().unwrap_or_else(|| "asmc_rbf".into());
    let scalar = args.next().unwrap_or_else(|| "f32".into());
    let sum = match scalar.as_str() {
        "f32" => go::<f32>(&kind, n)?,
        "f64" => go::<f64>(&kind, n)?,
        other => return Err(format!("unknown scalar {other:?}: f32 or f64")),
    };
    println!("{n} {kind} updates in {scalar}: checksum {sum:.6e}");
    Ok(())
}
