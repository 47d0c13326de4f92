//! Links two more copies of the lane kernel, compiled for x86-64-v3 (AVX2, FMA), into
//! neurotrack, for the sweep to choose at run time on a CPU that has x86-64-v3
//! (`sweep::LaneKernel`): one with libm lane by lane (`exact`, every lane the scalar run bit for
//! bit, the default) and one with `wide`'s vectorised exp/sin/cos (`vector`, `--lane-math vector`).
//!
//! `wide` picks its instructions by `cfg(target_feature)` at compile time, so a kernel that uses
//! AVX2 from a binary that runs on any x86-64 has to be a separate compilation. For each copy this
//! script:
//! 1. builds `crates/neurotrack-lanes-v3` as a static library with `cargo rustc --release
//!    --crate-type staticlib` and its features (`neurotrack-core/std` or
//!    `neurotrack-core/lanes-wide-math`), with `-C target-cpu=x86-64-v3`, into
//!    `<target dir>/lanes-v3` (the same compiler as this build: `$RUSTC`; shared by every profile
//!    of the target dir, so it is compiled once);
//! 2. links its objects into one (`ld -r`), renames its two entry points after the copy
//!    (`neurotrack_lanes_v3_exact_run`, ...) and makes every other symbol local
//!    (`objcopy`), so its copies of std, nalgebra and wide cannot clash with this build's or the
//!    other copy's;
//!
//! then archives both (`ar`), tells rustc to link the archive and sets `cfg(neurotrack_lanes_v3)`.
//!
//! Only for x86_64 Linux targets (ld, objcopy, ar are binutils, there with gcc). Set
//! `NEUROTRACK_LANES_V3=off` to skip it: the sweep then runs this build's own kernel only.

use std::env;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The entry points of `crates/neurotrack-lanes-v3`.
const ENTRY_POINTS: [&str; 2] = ["neurotrack_lanes_v3_layout", "neurotrack_lanes_v3_run"];

/// The copies: their name and the feature of neurotrack-core that selects their math.
const COPIES: [(&str, &str); 2] = [
    ("exact", "neurotrack-core/std"),
    ("vector", "neurotrack-core/lanes-wide-math"),
];

fn main() {
    println!("cargo::rustc-check-cfg=cfg(neurotrack_lanes_v3)");
    println!("cargo::rerun-if-env-changed=NEUROTRACK_LANES_V3");
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let crates = manifest.parent().expect("crates/").to_path_buf();
    for dir in [
        "neurotrack-core/src",
        "neurotrack-core/Cargo.toml",
        "neurotrack-lanes-v3",
    ] {
        println!("cargo::rerun-if-changed={}", crates.join(dir).display());
    }
    let workspace = crates.parent().expect("the workspace").to_path_buf();
    println!(
        "cargo::rerun-if-changed={}",
        workspace.join("Cargo.lock").display()
    );
    let target = env::var("TARGET").expect("set by cargo");
    if target != "x86_64-unknown-linux-gnu"
        || env::var("NEUROTRACK_LANES_V3").is_ok_and(|v| v == "off")
    {
        return;
    }
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo"));
    let mut objects = Vec::new();
    for (name, feature) in COPIES {
        // Built one after the other: both end in the same file, so each is linked before the next.
        let archive = build_staticlib(&workspace, &out, &target, feature);
        let object = out.join(format!("neurotrack_lanes_v3_{name}.o"));
        let mut ld = Command::new("ld");
        ld.arg("-r");
        for sym in ENTRY_POINTS {
            ld.args(["-u", sym]);
        }
        run(ld.arg("-o").arg(&object).arg(&archive));
        let mut rename = Command::new("objcopy");
        for sym in ENTRY_POINTS {
            let new = sym.replacen("_v3_", &format!("_v3_{name}_"), 1);
            rename.arg(format!("--redefine-sym={sym}={new}"));
        }
        // The copy's personality pointer is a COMDAT group named like this build's, which the
        // linker would merge with it (and then discard the copy's): renamed, it stays the copy's.
        rename.arg(format!(
            "--redefine-sym=DW.ref.rust_eh_personality=DW.ref.neurotrack_lanes_v3_{name}_eh_personality"
        ));
        // The embedded LLVM bitcode is not needed, and binutils' LLVM plugin may fail to read it.
        run(rename
            .args(["-R", ".llvmbc", "-R", ".llvmcmd"])
            .arg(&object));
        let mut localize = Command::new("objcopy");
        for sym in ENTRY_POINTS {
            let new = sym.replacen("_v3_", &format!("_v3_{name}_"), 1);
            localize.arg(format!("--keep-global-symbol={new}"));
        }
        run(localize.arg(&object));
        objects.push(object);
    }
    let lib = out.join("libneurotrack_lanes_v3.a");
    let _ = std::fs::remove_file(&lib);
    run(Command::new("ar").arg("crs").arg(&lib).args(&objects));
    println!("cargo::rustc-link-search=native={}", out.display());
    println!("cargo::rustc-link-lib=static=neurotrack_lanes_v3");
    println!("cargo::rustc-cfg=neurotrack_lanes_v3");
}

/// Build the kernel's static library with `feature`; its path.
fn build_staticlib(workspace: &Path, out: &Path, target: &str, feature: &str) -> PathBuf {
    let target_dir = target_dir(out).join("lanes-v3");
    let cargo = env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let mut cmd = Command::new(cargo);
    // The outer build's settings are not the kernel's: no wrapper (clippy), no flags of its own.
    for (k, _) in env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("CARGO_") && !matches!(&*k, "CARGO_HOME" | "CARGO_MAKEFLAGS")
            || matches!(
                &*k,
                "RUSTC_WRAPPER" | "RUSTC_WORKSPACE_WRAPPER" | "RUSTFLAGS"
            )
        {
            cmd.env_remove(&*k);
        }
    }
    cmd.env(
        "CARGO_ENCODED_RUSTFLAGS",
        "-Ctarget-cpu=x86-64-v3\u{1f}-Cembed-bitcode=no",
    )
    .arg("rustc")
    .arg("--manifest-path")
    .arg(workspace.join("Cargo.toml"))
    .args([
        "-p",
        "neurotrack-lanes-v3",
        "--lib",
        "--release",
        "--locked",
        "--crate-type",
        "staticlib",
        "--features",
        feature,
        "--target",
        target,
    ])
    .arg("--target-dir")
    .arg(&target_dir);
    run(&mut cmd);
    target_dir
        .join(target)
        .join("release")
        .join("libneurotrack_lanes_v3.a")
}

/// The cargo target directory this build writes to (the nearest ancestor of `OUT_DIR` holding
/// cargo's `CACHEDIR.TAG`), else `OUT_DIR` itself.
fn target_dir(out: &Path) -> PathBuf {
    out.ancestors()
        .find(|d| d.join("CACHEDIR.TAG").is_file())
        .unwrap_or(out)
        .to_path_buf()
}

/// Run `cmd`, failing the build with its command line if it fails.
fn run(cmd: &mut Command) {
    let status = cmd
        .status()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        status.success(),
        "{cmd:?} failed ({status}); set NEUROTRACK_LANES_V3=off to build without the x86-64-v3 lane kernel"
    );
}
