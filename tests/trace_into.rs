//! A run written into the caller's buffers (`ValidScenario::run_into`) is the run that
//! allocates its own trace, bit for bit: short traces (written directly) and long ones (pages
//! touched ahead on a helper thread), runs that diverge mid-way, buffers reused from run to run;
//! it allocates nothing for a short trace, and refuses a buffer too short by its field.

use omnismc::scenario::{
    ControllerSpec, DisturbanceSpec, Outcome, Recorded, RunControl, Scenario, SinusoidSpec,
    ValidScenario, TRACE_FIELDS,
};
use omnismc::{Error, Expected};

fn scenario(controller: &str, t_end: f64, record_every: u64) -> ValidScenario {
    Scenario {
        t_end,
        record_every,
        controller: ControllerSpec::preset(controller).unwrap(),
        ..Scenario::default()
    }
    .validate()
    .unwrap()
}

/// Buffers with room for `s`'s trace, filled with NaN (what was there before must not show).
fn buffers(s: &ValidScenario) -> Vec<Vec<f64>> {
    let rows = s.trace_rows(true) as usize;
    TRACE_FIELDS
        .iter()
        .map(|(_, m)| vec![f64::NAN; rows * m.unwrap_or(s.adaptation_len())])
        .collect()
}

fn run_into(s: &ValidScenario, bufs: &mut [Vec<f64>]) -> Result<Recorded, Error> {
    let mut it = bufs.iter_mut();
    let slices: [&mut [f64]; 9] = core::array::from_fn(|_| it.next().unwrap().as_mut_slice());
    s.run_into(slices, &RunControl::default())
}

/// The recorded run equals `outcome` bit for bit: metrics, error, rows and every value.
fn assert_same(what: &str, outcome: &Outcome, recorded: &Recorded, bufs: &[Vec<f64>]) {
    assert_eq!(recorded.rows, outcome.trace.len(), "{what}: rows");
    assert_eq!(recorded.error, outcome.error, "{what}: error");
    let m = |x: &omnismc::Metrics| serde_json::to_string(x).unwrap();
    assert_eq!(m(&recorded.metrics), m(&outcome.metrics), "{what}: metrics");
    let width = bufs[8].len() / bufs[0].len();
    for (((name, values), buf), column) in TRACE_FIELDS
        .iter()
        .zip(bufs)
        .zip(outcome.trace.clone().into_columns())
    {
        let m = values.unwrap_or(width);
        let written = &buf[..recorded.rows * m];
        assert!(
            written
                .iter()
                .zip(&column)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{what}: {name} differs"
        );
        assert_eq!(written.len(), column.len(), "{what}: {name} length");
    }
}

#[test]
fn a_run_written_into_buffers_is_the_run_bit_for_bit() {
    for controller in ["smc", "asmc_rbf"] {
        // 0.2 s of every step: under 1 MB, written directly; 2 s: 6 MB, through the helper
        // thread; 2 s of every 7th step: the decimation's last row.
        for (t_end, every) in [(0.2, 1), (2.0, 1), (2.0, 7)] {
            let s = scenario(controller, t_end, every);
            let mut bufs = buffers(&s);
            let recorded = run_into(&s, &mut bufs).unwrap();
            let what = format!("{controller}, {t_end} s, every {every}");
            assert_same(&what, &s.run(true).unwrap(), &recorded, &bufs);
            // The same buffers again (now holding the last run): the same run.
            let again = run_into(&s, &mut bufs).unwrap();
            assert_same(
                &format!("{what}, reused"),
                &s.run(true).unwrap(),
                &again,
                &bufs,
            );
        }
    }
}

#[test]
fn a_run_that_diverges_writes_its_rows_up_to_the_stop() {
    // A disturbance far beyond the actuators: the run diverges within the first second.
    let mut sc = Scenario {
        t_end: 3.0,
        record_every: 1,
        ..Scenario::default()
    };
    sc.input_limit = Some(500.0);
    sc.disturbance = Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
        offset: [0.0, 5e7, 0.0],
        ..Default::default()
    }));
    let s = sc.validate().unwrap();
    let mut bufs = buffers(&s);
    let recorded = run_into(&s, &mut bufs).unwrap();
    assert!(matches!(recorded.error, Some(Error::Diverged { .. })));
    assert!(
        recorded.rows > 100 && recorded.rows < 30_001,
        "{}",
        recorded.rows
    );
    assert_same("diverging", &s.run(true).unwrap(), &recorded, &bufs);
}

#[test]
fn a_short_trace_into_buffers_allocates_nothing() {
    let s = scenario("asmc_rbf", 0.2, 1);
    let mut bufs = buffers(&s);
    let mut rows = 0;
    let info = allocation_counter::measure(|| rows = run_into(&s, &mut bufs).unwrap().rows);
    assert_eq!(rows, 2_001);
    assert_eq!(info.count_total, 0, "{} allocations", info.count_total);
}

#[test]
fn a_buffer_without_room_for_every_row_is_refused_by_its_field() {
    let s = scenario("asmc_rbf", 0.2, 1);
    let mut bufs = buffers(&s);
    bufs[4].pop(); // "error"
    match run_into(&s, &mut bufs) {
        Err(Error::InvalidParameter {
            field: "error",
            value,
            expected: Expected::TraceRoom,
        }) => assert_eq!(value as usize, 3 * 2_002 - 1),
        other => panic!("{other:?}"),
    }
    // Untouched: the refusal comes before the run.
    assert!(bufs[0].iter().all(|x| x.is_nan()));
}
