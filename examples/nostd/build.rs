//! The binary has no `std`, so nothing links the C runtime that calls `main` on a hosted
//! target: link it here (on a microcontroller the reset handler would call the loop instead).
fn main() {
    println!("cargo:rustc-link-lib=c");
}
