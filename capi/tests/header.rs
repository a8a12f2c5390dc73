//! `include/omnismc.h` is what cbindgen generates from this crate: CI fails when it is stale.
//! `OMNISMC_BLESS=1 cargo test -p omnismc-capi --test header` rewrites it.

use std::path::Path;
use std::process::Command;

#[test]
fn header_is_current() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let bindings = cbindgen::generate(dir).expect("cbindgen parses the crate");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let path = Path::new(dir).join("../include/omnismc.h");
    if std::env::var_os("OMNISMC_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "include/omnismc.h is stale: run `OMNISMC_BLESS=1 cargo test -p omnismc-capi --test header`"
    );
}

/// `#define NAME VALUE` of the checked-in header, its value as written.
fn macro_value<'a>(header: &'a str, name: &str) -> Option<&'a str> {
    header.lines().find_map(|line| {
        let rest = line.strip_prefix("#define ")?.strip_prefix(name)?;
        rest.starts_with(' ').then(|| rest.trim())
    })
}

#[test]
fn the_header_s_version_macros_are_the_crate_s_version() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let header = std::fs::read_to_string(Path::new(dir).join("../include/omnismc.h"))
        .expect("read the header");
    for (name, value) in [
        ("OMNISMC_VERSION_MAJOR", env!("CARGO_PKG_VERSION_MAJOR")),
        ("OMNISMC_VERSION_MINOR", env!("CARGO_PKG_VERSION_MINOR")),
        ("OMNISMC_VERSION_PATCH", env!("CARGO_PKG_VERSION_PATCH")),
    ] {
        assert_eq!(
            macro_value(&header, name),
            Some(value),
            "{name} in include/omnismc.h"
        );
    }
    assert_eq!(
        c_version(),
        env!("CARGO_PKG_VERSION"),
        "OMNISMC_VERSION as a C compiler reads it"
    );
    // The C API is versioned with the core crate it wraps (the workspace's root manifest).
    let core =
        std::fs::read_to_string(Path::new(dir).join("../Cargo.toml")).expect("read Cargo.toml");
    let core_version = core
        .lines()
        .find_map(|l| l.strip_prefix("version = "))
        .expect("a version line");
    assert_eq!(
        core_version.trim_matches('"'),
        env!("CARGO_PKG_VERSION"),
        "omnismc and omnismc-capi versions"
    );
}

/// `OMNISMC_VERSION` as a C program prints it (the header compiled by `cc`).
fn c_version() -> String {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("header-version");
    std::fs::create_dir_all(&dir).expect("a folder for the C program");
    let source = dir.join("version.c");
    let program = dir.join("version");
    std::fs::write(
        &source,
        "#include <stdio.h>\n#include \"omnismc.h\"\nint main(void) { fputs(OMNISMC_VERSION, stdout); return 0; }\n",
    )
    .expect("write the C program");
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("../include");
    let cc = std::env::var("CC").unwrap_or_else(|_| String::from("cc"));
    let built = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Werror", "-pedantic", "-I"])
        .arg(&include)
        .arg(&source)
        .arg("-o")
        .arg(&program)
        .status()
        .unwrap_or_else(|e| panic!("{cc} (a C compiler; CC names another): {e}"));
    assert!(
        built.success(),
        "{cc} compiles a program printing OMNISMC_VERSION"
    );
    let out = Command::new(&program).output().expect("run the C program");
    String::from_utf8(out.stdout).expect("the version is text")
}
