//! The C API's version, as macros in `include/omnismc.h` (`OMNISMC_VERSION_MAJOR` ...): a C
//! program checks at compile time which API it builds against (`#if OMNISMC_VERSION_MINOR >= 2`).
//! cbindgen writes a constant's literal, so the numbers are spelled out here; the build fails
//! when they differ from capi/Cargo.toml's `version`. The string `OMNISMC_VERSION` ("0.1.0") is
//! made of them in the header (capi/cbindgen.toml's `after_includes`).

/// The major version (semantic versioning: before 1.0, a new minor version may break the API).
pub const OMNISMC_VERSION_MAJOR: u32 = 0;
/// The minor version.
pub const OMNISMC_VERSION_MINOR: u32 = 1;
/// The patch version.
pub const OMNISMC_VERSION_PATCH: u32 = 0;

/// `text` read as a decimal number (a version component of the crate's manifest).
const fn decimal(text: &str) -> u32 {
    let bytes = text.as_bytes();
    let mut value = 0;
    let mut i = 0;
    while i < bytes.len() {
        assert!(bytes[i].is_ascii_digit(), "a version component is digits");
        value = value * 10 + (bytes[i] - b'0') as u32;
        i += 1;
    }
    value
}

const _: () = assert!(
    OMNISMC_VERSION_MAJOR == decimal(env!("CARGO_PKG_VERSION_MAJOR"))
        && OMNISMC_VERSION_MINOR == decimal(env!("CARGO_PKG_VERSION_MINOR"))
        && OMNISMC_VERSION_PATCH == decimal(env!("CARGO_PKG_VERSION_PATCH")),
    "capi/src/version.rs differs from capi/Cargo.toml's version: update its constants"
);
