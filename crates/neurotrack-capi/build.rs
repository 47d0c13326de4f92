//! The shared library's soname is `libneurotrack.so.0` (the name scripts/capi.sh installs it
//! under), so that a program linked with `-lneurotrack` finds it at run time by that name.
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libneurotrack.so.0");
    }
}
