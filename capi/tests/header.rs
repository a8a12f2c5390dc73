//! `include/omnismc.h` is what cbindgen generates from this crate: CI fails when it is stale.
//! `OMNISMC_BLESS=1 cargo test -p omnismc-capi --test header` rewrites it.

use std::path::Path;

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
