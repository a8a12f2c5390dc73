//! `omnismc::segments`: the open-loop segment simulation of identification equals RK4 steps
//! taken one by one with the input held (bit for bit), and refuses each invalid argument by
//! name before any work.

use nalgebra::Vector3;
use omnismc::scenario::{Input, RunControl};
use omnismc::segments::{Segments, Table, MAX_SEGMENT_ROWS};
use omnismc::{Error, Plant, RobotParams, State};

/// A log of `n` samples at uneven times (about 10 ms apart) with varying inputs, V.
fn log(n: usize) -> (Vec<f64>, Vec<f64>) {
    let times = (0..n)
        .map(|i| 0.01 * i as f64 + 1e-3 * (i as f64 * 0.7).sin())
        .collect();
    let inputs = (0..n)
        .flat_map(|i| {
            let t = i as f64 * 0.05;
            [3.0 * t.sin(), -2.0 * (1.3 * t).cos(), 1.5 * (0.4 * t).sin()]
        })
        .collect();
    (times, inputs)
}

fn segments<'a>(
    starts: &'a [f64],
    inputs: &'a [f64],
    times: &'a [f64],
    first: &'a [i64],
    lengths: &'a [i64],
    substeps: i64,
) -> Segments<'a> {
    Segments {
        starts: Table {
            values: starts,
            shape: [starts.len() / 6, 6],
        },
        inputs: Table {
            values: inputs,
            shape: [inputs.len() / 3, 3],
        },
        times,
        first,
        lengths,
        substeps,
    }
}

/// The states of one segment by `Plant::rk4_step` in a loop: the other code path.
fn by_steps(
    plant: &Plant<f64>,
    start: &[f64],
    inputs: &[f64],
    times: &[f64],
    first: usize,
    length: usize,
    substeps: usize,
) -> Vec<f64> {
    let mut x = State::from_column_slice(start);
    let mut out = x.as_slice().to_vec();
    for i in first..first + length - 1 {
        let u = Vector3::new(inputs[3 * i], inputs[3 * i + 1], inputs[3 * i + 2]);
        let h = (times[i + 1] - times[i]) / substeps as f64;
        for k in 0..substeps {
            x = plant.rk4_step(
                times[i] + h * k as f64,
                &x,
                &omnismc::Heading::of(&x),
                &u,
                h,
                |_, _| Vector3::zeros(),
            );
        }
        out.extend_from_slice(x.as_slice());
    }
    out
}

#[test]
fn equals_rk4_steps_one_by_one_bit_for_bit() {
    let plant = Plant::new(RobotParams::<f64>::table1().scaled(1.2, 0.8, 1.1).unwrap());
    let (times, inputs) = log(200);
    let first = [0i64, 17, 120, 199, 5];
    let lengths = [200i64, 40, 80, 1, 2];
    let starts: Vec<f64> = (0..first.len())
        .flat_map(|j| {
            let a = j as f64;
            [0.3 - 0.1 * a, 0.05 * a, 0.2 * a, 0.1, -0.2 * a, 0.5]
        })
        .collect();
    for substeps in [1i64, 3, 10] {
        let checked = segments(&starts, &inputs, &times, &first, &lengths, substeps)
            .check()
            .unwrap();
        assert_eq!(checked.rows(), lengths.iter().sum::<i64>() as usize);
        assert_eq!(checked.work(), checked.rows() as u64 * substeps as u64);
        let mut out = vec![f64::NAN; 6 * checked.rows()];
        let control = RunControl::default();
        checked.simulate_into(&plant, &mut out, &control).unwrap();
        assert_eq!(control.steps_done(), checked.work());
        let mut expected = Vec::new();
        for (j, (&f, &l)) in first.iter().zip(&lengths).enumerate() {
            let start = &starts[6 * j..6 * j + 6];
            let s = substeps as usize;
            expected.extend(by_steps(
                &plant, start, &inputs, &times, f as usize, l as usize, s,
            ));
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&out), bits(&expected), "substeps = {substeps}");
        // The inputs move the robot: the comparison is not of two idle runs.
        assert!(out.iter().all(|v| v.is_finite()));
        assert_ne!(out[6..12], out[..6]);
    }
}

#[test]
fn a_buffer_of_another_length_is_refused_as_out() {
    let plant = Plant::new(RobotParams::<f64>::table1());
    let (times, inputs) = log(10);
    let starts = [0.0; 6];
    let checked = segments(&starts, &inputs, &times, &[2], &[5], 2)
        .check()
        .unwrap();
    for len in [0, 29, 31] {
        let mut out = vec![0.0; len];
        let e = checked.simulate_into(&plant, &mut out, &RunControl::default());
        assert!(
            matches!(e, Err(Error::InvalidParameter { field: "out", value, .. }) if value == len as f64),
            "{e:?}"
        );
    }
}

#[test]
fn a_stop_request_ends_it_within_64_segments() {
    let plant = Plant::new(RobotParams::<f64>::table1());
    let (times, inputs) = log(50);
    let count = 200;
    let starts = vec![0.0; 6 * count];
    let (first, lengths) = (vec![3i64; count], vec![20i64; count]);
    let checked = segments(&starts, &inputs, &times, &first, &lengths, 1)
        .check()
        .unwrap();
    let control = RunControl::default();
    control.stop();
    let mut out = vec![0.0; 6 * checked.rows()];
    match checked.simulate_into(&plant, &mut out, &control) {
        Err(Error::Interrupted { step, time }) => {
            assert_eq!(
                step,
                64 * 20,
                "stopped at the first check, after 64 segments"
            );
            assert_eq!(time, times[3]);
        }
        other => panic!("not interrupted: {other:?}"),
    }
}

/// The field and message of the refusal of `s`.
fn refusal(s: Segments<'_>) -> (String, String) {
    let e = s.check().expect_err("refused");
    (e.field.clone(), e.to_string())
}

#[test]
fn each_invalid_argument_is_refused_by_name() {
    let (times, inputs) = log(10);
    let starts = [0.0; 12];
    let ok = segments(&starts, &inputs, &times, &[0, 4], &[10, 6], 1);
    assert!(ok.check().is_ok());
    let mut bad_times = times.clone();
    bad_times[4] = bad_times[3];
    let mut nan_inputs = inputs.clone();
    nan_inputs[7] = f64::NAN;
    let mut inf_starts = starts;
    inf_starts[10] = f64::INFINITY;
    let cases: Vec<(Segments<'_>, &str, &str)> = vec![
        (
            Segments { times: &[], inputs: Table { values: &[], shape: [0, 3] }, ..ok },
            "times",
            "invalid times = an empty array: expected an array of N >= 1 times, s",
        ),
        (
            Segments { times: &bad_times, ..ok },
            "times[4]",
            "expected a time after times[3] = ",
        ),
        (
            Segments { inputs: Table { values: &nan_inputs, shape: [10, 3] }, ..ok },
            "inputs[2][1]",
            "invalid inputs[2][1] = nan: expected a finite number",
        ),
        (
            Segments { inputs: Table { values: &inputs[..27], shape: [9, 3] }, ..ok },
            "inputs",
            "invalid inputs = an array of shape [9, 3]: expected an array of shape (10, 3): one input per time",
        ),
        (
            Segments { starts: Table { values: &inf_starts, shape: [2, 6] }, ..ok },
            "starts[1][4]",
            "expected a finite number",
        ),
        (
            Segments { starts: Table { values: &starts, shape: [3, 4] }, ..ok },
            "starts",
            "expected an array of shape (S, 6): one start state per segment",
        ),
        (
            Segments { first: &[0], ..ok },
            "first",
            "invalid first = an array of shape (1,): expected an integer array of shape (2,): one per segment",
        ),
        (
            Segments { first: &[0, 10], ..ok },
            "first[1]",
            "invalid first[1] = 10: expected a sample index in [0, 10)",
        ),
        (
            Segments { lengths: &[10, 7], ..ok },
            "lengths[1]",
            "invalid lengths[1] = 7: expected a whole number in [1, 6] (the segment must end within the 10 samples)",
        ),
        (
            Segments { lengths: &[0, 1], ..ok },
            "lengths[0]",
            "invalid lengths[0] = 0",
        ),
        (
            Segments { substeps: 0, ..ok },
            "substeps",
            "invalid substeps = 0: expected a whole number in [1, 10000]",
        ),
        (
            Segments { substeps: 10_001, ..ok },
            "substeps",
            "invalid substeps = 10001",
        ),
    ];
    for (s, field, message) in cases {
        let (f, m) = refusal(s);
        assert_eq!(f, field);
        assert!(m.contains(message), "{m:?} lacks {message:?}");
    }
}

#[test]
fn more_states_than_the_answer_holds_are_refused_before_any_work() {
    let (times, inputs) = log(10);
    let count = MAX_SEGMENT_ROWS / 10 + 1;
    let starts = vec![0.0; 6 * count];
    let (first, lengths) = (vec![0i64; count], vec![10i64; count]);
    let e = segments(&starts, &inputs, &times, &first, &lengths, 1)
        .check()
        .unwrap_err();
    assert_eq!(e.field, "lengths");
    assert_eq!(e.value, Some(Input::Int(10 * count as i128)));
}

#[test]
fn the_simulation_allocates_nothing() {
    let plant = Plant::new(RobotParams::<f64>::table1());
    let (times, inputs) = log(100);
    let starts = [0.1; 18];
    let (first, lengths) = ([0i64, 30, 60], [100i64, 50, 40]);
    let checked = segments(&starts, &inputs, &times, &first, &lengths, 3)
        .check()
        .unwrap();
    let mut out = vec![0.0; 6 * checked.rows()];
    let control = RunControl::default();
    let info = allocation_counter::measure(|| {
        checked.simulate_into(&plant, &mut out, &control).unwrap();
    });
    assert_eq!(info.count_total, 0, "{} allocations", info.count_total);
    // The counter sees an allocation in the same closure (the measurement is live).
    let info = allocation_counter::measure(|| drop(std::hint::black_box(vec![0u8; 64])));
    assert!(info.count_total >= 1);
}
