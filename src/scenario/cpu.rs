//! The step loop compiled for this CPU: the scenario layer's runs go through [`run_for_cpu`].

use crate::controller::Controller;
use crate::error::Error;
use crate::plant::State;
use crate::sim::{ClosedLoop, Dynamics, Recorder, Sensor, SimConfig};
use crate::trajectory::Trajectory;

/// [`ClosedLoop::run`] compiled for AVX2 when this CPU has it (x86-64-v3, chosen at run time
/// by `pulp`), else for the baseline: the step loop and what it inlines get the three-operand
/// (VEX) forms, which save register copies, and the RBF distances get vector registers twice
/// as wide: fewer instructions and less time a step. Not AVX-512, which the lanes use: this loop
/// measured slower in it than in AVX2 (the figures of both choices: docs/benchmarks.md, "One
/// closed loop"). The results are the same bit for bit on every path:
/// each operation is the same IEEE one (Rust never fuses a product and a sum into an FMA), the
/// crate's own `exp` and `sin_cos` ([`crate::exp`], [`crate::trig`]) are plain arithmetic, and
/// libm, where it is still called (the reference's `sin_cos`), is called as before.
pub(super) fn run_for_cpu<'a, P, C, R, S, K>(
    closed: ClosedLoop<P, C, R, S>,
    start: &'a State<f64>,
    config: &'a SimConfig<f64>,
    rec: &'a mut K,
) -> Result<State<f64>, Error>
where
    Run<'a, P, C, R, S, K>: pulp::WithSimd<Output = Result<State<f64>, Error>>,
{
    let run = Run {
        closed,
        start,
        config,
        rec,
    };
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    if let Some(avx2) = pulp::x86::V3::try_new() {
        return pulp::Simd::vectorize(avx2, run);
    }
    pulp::Simd::vectorize(pulp::Scalar::new(), run)
}

/// One run of [`run_for_cpu`], as `pulp` takes it: its `with_simd`, inlined into the function
/// `pulp` compiles for the instruction set, is the step loop.
pub(super) struct Run<'a, P, C, R, S, K> {
    closed: ClosedLoop<P, C, R, S>,
    start: &'a State<f64>,
    config: &'a SimConfig<f64>,
    rec: &'a mut K,
}

impl<P, C, R, S, K> pulp::WithSimd for Run<'_, P, C, R, S, K>
where
    P: Dynamics<f64>,
    C: Controller<f64>,
    R: Trajectory<f64>,
    S: Sensor<f64>,
    K: Recorder<f64>,
{
    type Output = Result<State<f64>, Error>;
    #[inline(always)]
    fn with_simd<Simd: pulp::Simd>(mut self, _: Simd) -> Self::Output {
        self.closed.run(self.start, self.config, self.rec)
    }
}

#[cfg(test)]
mod tests {
    use std::vec::Vec;

    use super::run_for_cpu;
    use crate::scenario::ValidScenario;
    use crate::scenario::{AnyController, AsmcRbfSpec, ControllerSpec, NoiseSpec, Scenario};
    use crate::sim::{ClosedLoop, PerfectSensor, Sample};
    use crate::AsmcRbfSettings;
    use crate::Switching;

    /// Every recorded value of a step, as bits.
    fn bits(s: &Sample<'_, f64>, out: &mut Vec<u64>) {
        let d = s.diagnostics;
        let values = s.state.iter().chain(s.measured.iter()).chain(d.u.iter());
        let values = values.chain(d.sliding.iter()).chain(d.estimate.iter());
        out.extend(values.chain(s.adaptation).map(|v| v.to_bits()));
    }

    /// `v`'s run through [`run_for_cpu`] and through [`ClosedLoop::run`] as every other caller
    /// compiles it: every step's values as bits, and the final states.
    fn both(v: &ValidScenario) -> [(Vec<u64>, Option<[u64; 6]>); 2] {
        macro_rules! parts {
            ($c:expr) => {
                ClosedLoop {
                    plant: crate::scenario::plant::LoopPlant::alone(&v.plant),
                    controller: $c,
                    reference: &v.reference,
                    sensor: PerfectSensor,
                }
            };
        }
        let (mut fast, mut plain) = (Vec::new(), Vec::new());
        let mut a = |s: &Sample<'_, f64>| bits(s, &mut fast);
        let mut b = |s: &Sample<'_, f64>| bits(s, &mut plain);
        let (x, c) = (&v.start, &v.config);
        let sensor = &v.sensor;
        let sil = sensor.encoders.is_some() || sensor.heading_wrap || sensor.dropout.is_some();
        assert!(!sil, "not a case of this test");
        let (ra, rb) = match (sensor.noise.clone(), v.controller) {
            (None, AnyController::AsmcRbf(k)) => (
                run_for_cpu(parts!(k), x, c, &mut a),
                parts!(k).run(x, c, &mut b),
            ),
            (None, AnyController::Smc(k)) => (
                run_for_cpu(parts!(k), x, c, &mut a),
                parts!(k).run(x, c, &mut b),
            ),
            (Some(n), AnyController::AsmcRbf(k)) => (
                run_for_cpu(parts!(k).with_sensor(n.clone()), x, c, &mut a),
                parts!(k).with_sensor(n).run(x, c, &mut b),
            ),
            other => panic!("not a case of this test: {other:?}"),
        };
        let end = |r: Result<crate::State<f64>, _>| r.ok().map(|x| x.map(f64::to_bits).into());
        [(fast, end(ra)), (plain, end(rb))]
    }

    /// The loop compiled for this CPU (AVX2 where it has it) gives the baseline loop's run bit
    /// for bit: the paper's ASMC-RBF; every adaptation option with an input limit that binds,
    /// tanh switching and noise; SMC under a disturbance; a drifting plant.
    #[test]
    fn the_loop_for_this_cpu_is_the_baseline_loop_bit_for_bit() {
        let paper = |s: &str, c: &str| Scenario::paper(s, c).expect("a preset").scenario;
        let mut options = Scenario {
            controller: ControllerSpec::AsmcRbf(AsmcRbfSpec {
                settings: AsmcRbfSettings {
                    adaptation_band: Some(0.05),
                    e_modification: 2.0,
                    leakage: 0.5,
                    weight_bound: Some(3.0),
                    estimate_range: Some(2.0),
                    ..AsmcRbfSettings::paper()
                },
                ..AsmcRbfSpec::default()
            }),
            input_limit: Some(60.0),
            noise: Some(NoiseSpec {
                power: 1e-9,
                sample_time: 0.01,
            }),
            ..paper("nominal", "asmc_rbf")
        };
        options.surface.switching = Switching::Tanh(0.02);
        let cases = [
            paper("nominal", "asmc_rbf"),
            options,
            paper("disturbance", "smc"),
            paper("varying", "asmc_rbf_normalized"),
        ];
        for s in cases {
            let v = Scenario { t_end: 0.5, ..s }.validate().expect("valid");
            let [(fast, end_fast), (plain, end_plain)] = both(&v);
            assert!(
                fast.len() > 5000 * 21,
                "{}: {} values",
                v.scenario.name,
                fast.len()
            );
            assert!(
                fast == plain && end_fast == end_plain,
                "{}",
                v.scenario.name
            );
        }
    }
}
