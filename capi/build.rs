//! The shared library's SONAME on ELF targets (`libomnismc.so.<major>`, the name
//! capi/install.sh installs it under), so that programs linked against it find it by that name.
fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let version = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_else(|_| String::from("0"));
    if matches!(
        os.as_str(),
        "linux" | "android" | "freebsd" | "netbsd" | "openbsd"
    ) {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libomnismc.so.{version}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
