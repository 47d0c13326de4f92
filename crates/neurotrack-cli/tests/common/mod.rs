//! Helpers shared by the binary's integration tests (`mod common;` in each test file).

use std::process::{Command, Output};

/// Run the `neurotrack` binary built for these tests with `args`, capturing its output.
pub fn neurotrack(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_neurotrack"))
        .args(args)
        .output()
        .expect("run the binary")
}

/// Bytes of stdout or stderr as text (lossy).
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}
