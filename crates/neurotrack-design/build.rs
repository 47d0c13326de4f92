//! Link the system OpenBLAS (Debian `libopenblas-dev`), which provides the
//! BLAS/LAPACK routines that Clarabel's `sdp` feature needs through the
//! `blas-src`/`lapack-src` shims. (The `sdp-openblas` feature would try to
//! download and build OpenBLAS, which fails offline.)
fn main() {
    println!("cargo:rustc-link-lib=dylib=openblas");
}
