//! No code. Every neurotrack build with `std` depends on this crate, so every build resolves the
//! same features of the dependencies listed in its `Cargo.toml` and shares their compiled copies
//! (see the comment there).
#![no_std]
