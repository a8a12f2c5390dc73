//! Refusals that say what is wrong: a float where a whole number is expected is shown as the
//! float the user gave, and a gain that overflows the controller is named where it was given.

use omnismc::scenario::{ControllerSpec, Input, Scenario};

/// `record_every = 2.0` (from Python or TOML) is shown as `2.0`, not as the valid-looking `2`,
/// and the message says an integer is expected; the range stays the field's one range.
#[test]
fn a_float_for_a_whole_number_is_shown_as_given_and_called_a_float() {
    let from_rust = Scenario::default()
        .with(&Input::map([("record_every", Input::Float(2.0))]))
        .expect_err("record_every = 2.0");
    let from_toml = Scenario::from_toml("record_every = 2.0\n").expect_err("TOML 2.0");
    for e in [from_rust, from_toml] {
        let text = e.to_string();
        assert_eq!(e.field, "record_every", "{text}");
        assert_eq!(e.expected, "a whole number in [1, 2**63)", "{text}");
        assert!(text.contains("record_every = 2.0:"), "{text}");
        assert!(text.contains("an integer, not a float"), "{text}");
    }
    for (field, value, shown) in [
        ("seed", -3.0, "-3.0"),
        ("seed", 1.5, "1.5"),
        ("seed", 1e300, "1e+300"),
    ] {
        let e = Scenario::default()
            .with(&Input::map([(field, Input::Float(value))]))
            .expect_err(field);
        assert!(
            e.to_string().contains(&format!("{field} = {shown}:")),
            "{e}"
        );
    }
    // An integer out of range is still shown as the integer it is.
    let e = Scenario::default()
        .with(&Input::map([("record_every", Input::Int(0))]))
        .expect_err("record_every = 0");
    assert!(
        e.to_string().starts_with("invalid record_every = 0: "),
        "{e}"
    );
    assert!(!e.to_string().contains("float"), "{e}");
}

/// A sliding-surface gain whose products overflow is reported at `surface.…`, the field the
/// user gave, whichever controller uses it.
#[test]
fn an_overflowing_surface_gain_is_named_under_surface() {
    for controller in ControllerSpec::PRESETS {
        for (gain, index) in [("lambda", 0), ("lambda", 2), ("eta", 1)] {
            let mut values = [Input::Float(1.0), Input::Float(1.0), Input::Float(1.0)];
            values[index] = Input::Float(1e308);
            let patch = Input::map([
                ("controller", Input::from(controller)),
                (
                    "surface",
                    Input::map([(gain, Input::List(values.to_vec()))]),
                ),
            ]);
            let e = Scenario::default().with(&patch).expect_err(gain);
            assert_eq!(
                e.field,
                format!("surface.{gain}[{index}]"),
                "{controller}: {e}"
            );
        }
    }
}
