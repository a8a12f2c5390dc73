//! Puts the board's memory.x where cortex-m-rt's link.x finds it, and the controller's
//! settings (`omnismc export rust` of a scenario: `OMNISMC_SETTINGS=path.rs`, default the
//! paper's nominal ASMC-RBF, `settings/paper_nominal.rs`) into the build, with the kind they
//! hold (`OMNISMC_KIND`, when given, must agree). `OMNISMC_PRESET=NAME` builds a preset of the
//! sliding-mode family instead (kind 3, `sliding_mode`): `SlidingModeSettings::NAME()` on the
//! Table 1 robot.
use std::{env, fs, path::PathBuf};

/// The sliding-mode family's presets (`SlidingModeSettings::presets`' names).
const PRESETS: [&str; 9] = [
    "super_twisting",
    "integral_smc",
    "terminal_smc",
    "nonsingular_terminal_smc",
    "fast_terminal_smc",
    "exponential_reaching_smc",
    "power_rate_smc",
    "eso_smc",
    "adaptive_gain_smc",
];

/// The settings module of a family preset, and its kind byte (3).
fn preset_settings(name: &str) -> (String, u8) {
    if !PRESETS.contains(&name) {
        panic!(
            "OMNISMC_PRESET={name} is no preset of the sliding-mode family: one of {}",
            PRESETS.join(", ")
        );
    }
    let text = format!(
        "// The sliding-mode family's `{name}` preset on the Table 1 robot (OMNISMC_PRESET).\n\
         use omnismc::{{Error, RobotParams, Scalar, SlidingMode, SlidingModeSettings}};\n\
         /// The preset's name.\n\
         pub const PRESET: &str = \"{name}\";\n\
         /// The controller in `T`, in its initial state.\n\
         pub fn controller<T: Scalar>() -> Result<SlidingMode<T>, Error> {{\n    \
         SlidingMode::new(RobotParams::table1(), SlidingModeSettings::{name}())\n}}\n"
    );
    (text, 3)
}

/// The protocol's kind byte of a settings file: 0 SMC, 1 ASMC-RBF (input scales all 1), 2 the
/// normalised ASMC-RBF (any other input scale), 3 the sliding-mode family (as
/// `OMNISMC_PRESET`'s).
fn kind_of(text: &str) -> u8 {
    if text.contains("Result<Smc<T>, Error>") {
        return 0;
    }
    if text.contains("Result<SlidingMode<T>, Error>") {
        return 3;
    }
    let scales = text
        .split_once("pub const INPUT_SCALE")
        .and_then(|(_, rest)| rest.split_once("= ["))
        .and_then(|(_, rest)| rest.split_once("];"))
        .map(|(rows, _)| rows)
        .unwrap_or("");
    let raw = scales
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter(|s| !s.is_empty())
        .all(|s| s.parse::<f64>() == Ok(1.0));
    if raw {
        1
    } else {
        2
    }
}

fn main() {
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let target = env::var("TARGET").unwrap_or_default();
    let board = if target.starts_with("thumbv6m") {
        "mps2-an385"
    } else {
        "mps2-an386"
    };
    fs::copy(format!("memory/{board}.x"), out.join("memory.x")).expect("memory/<board>.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory");

    println!("cargo:rerun-if-env-changed=OMNISMC_SETTINGS");
    println!("cargo:rerun-if-env-changed=OMNISMC_KIND");
    println!("cargo:rerun-if-env-changed=OMNISMC_PRESET");
    let (text, kind, path) = if let Ok(name) = env::var("OMNISMC_PRESET") {
        let (text, kind) = preset_settings(&name);
        (text, kind, format!("OMNISMC_PRESET={name}"))
    } else {
        let path =
            env::var("OMNISMC_SETTINGS").unwrap_or_else(|_| "settings/paper_nominal.rs".into());
        println!("cargo:rerun-if-changed={path}");
        let text = fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!("OMNISMC_SETTINGS={path}: {e} (write it with `omnismc export rust SCENARIO.toml --out FILE`)")
        });
        let kind = kind_of(&text);
        (text, kind, path)
    };
    let names = ["smc", "asmc_rbf", "asmc_rbf_normalized", "sliding_mode"];
    if let Ok(want) = env::var("OMNISMC_KIND") {
        if want != names[kind as usize] {
            panic!(
                "OMNISMC_KIND={want}, but {path} holds the {} controller",
                names[kind as usize]
            );
        }
    }
    // include! takes no inner attributes: the file's `#![allow]` goes on the module instead.
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with("#!["))
        .map(|l| format!("{l}\n"))
        .collect();
    fs::write(out.join("settings.rs"), body).expect("OUT_DIR is writable");
    fs::write(
        out.join("kind.rs"),
        format!(
            "/// The protocol's controller kind ({}).\npub const KIND: u8 = {kind};\n",
            names[kind as usize]
        ),
    )
    .expect("OUT_DIR is writable");
}
