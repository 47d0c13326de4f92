//! The plugin interface with a real C plugin (examples/c/plugin.c, compiled here with `cc`):
//! it runs as any controller (Kanayama's law in C gives the built-in kanayama's metrics to
//! round-off), a wrong ABI version, a missing symbol and a bad name are refused with the reason,
//! and a failing update stops the run and is counted. Skipped, saying so, without `cc`.

use neurotrack::plugin::Plugin;
use neurotrack::{ControllerKind, RunStatus, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `examples/c/plugin.c` (or `source`) built as a shared library with `defines`; None without
/// a C compiler.
fn build(dir: &Path, name: &str, source: Option<&str>, defines: &[&str]) -> Option<PathBuf> {
    let out = dir.join(format!("{name}.so"));
    let src = match source {
        Some(text) => {
            let p = dir.join(format!("{name}.c"));
            std::fs::write(&p, text).unwrap();
            p
        }
        None => repo().join("examples/c/plugin.c"),
    };
    let status = Command::new("cc")
        .args(["-std=c11", "-shared", "-fPIC", "-O1"])
        .arg(format!(
            "-I{}",
            repo().join("crates/neurotrack-capi/include").display()
        ))
        .args(defines)
        .arg(&src)
        .arg("-o")
        .arg(&out)
        .arg("-lm")
        .status();
    match status {
        Ok(s) if s.success() => Some(out),
        Ok(s) => panic!("cc failed: {s}"),
        Err(e) => {
            eprintln!("SKIPPED: no C compiler (`cc`: {e})");
            None
        }
    }
}

fn paper(duration: f64) -> Scenario {
    let mut s = Scenario::preset("paper").unwrap();
    s.duration = duration;
    s
}

#[test]
fn a_c_plugin_runs_as_a_controller_and_equals_its_law() {
    let dir = tempfile::tempdir().unwrap();
    let Some(so) = build(dir.path(), "kanayama", None, &[]) else {
        return;
    };
    let p = Plugin::load(&so).unwrap();
    assert_eq!(p.name(), "c-kanayama");
    let scn = paper(10.0);
    let mine = neurotrack::run_user(&scn, p.name(), p.controller(), Default::default()).unwrap();
    let builtin = neurotrack::run(&scn, ControllerKind::Kanayama, Default::default()).unwrap();
    assert_eq!(mine.status, RunStatus::Ok);
    let (a, b) = (mine.metrics.rms_e.unwrap(), builtin.metrics.rms_e.unwrap());
    // C's libm against the project's own math: round-off, amplified a little by the loop.
    assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    assert_eq!(mine.report.as_ref().unwrap()["failed_updates"], 0);
}

#[test]
fn a_wrong_abi_a_missing_symbol_and_a_bad_name_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let Some(wrong) = build(dir.path(), "wrong", None, &["-DWRONG_ABI"]) else {
        return;
    };
    let e = Plugin::load(&wrong).unwrap_err().to_string();
    assert!(
        e.contains("ABI version is 99") && e.contains("version 1"),
        "{e}"
    );
    let none = build(
        dir.path(),
        "none",
        Some("int not_a_plugin(void) { return 1; }\n"),
        &[],
    )
    .unwrap();
    let e = Plugin::load(&none).unwrap_err().to_string();
    assert!(e.contains("neurotrack_plugin_v1"), "{e}");
    let named_c30 = "#include \"neurotrack_plugin.h\"\n\
        static void *c(const char *t, size_t n) { (void)t; (void)n; return (void *)1; }\n\
        static int u(void *s, double t, const double *p, const double *r, double *o) { (void)s; (void)t; (void)p; (void)r; o[0] = o[1] = 0; return 0; }\n\
        static void d(void *s) { (void)s; }\n\
        static const nt_plugin_v1 P = {NT_PLUGIN_ABI_VERSION, \"c30\", c, u, d};\n\
        const nt_plugin_v1 *neurotrack_plugin_v1(void) { return &P; }\n";
    let c30 = build(dir.path(), "c30", Some(named_c30), &[]).unwrap();
    let e = Plugin::load(&c30).unwrap_err().to_string();
    assert!(e.contains("built-in controller"), "{e}");
    let e = Plugin::load(&dir.path().join("absent.so"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot be loaded"), "{e}");
}

#[test]
fn a_failing_update_stops_the_run_and_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let Some(so) = build(dir.path(), "fails", None, &["-DFAIL_AFTER=1.0"]) else {
        return;
    };
    let p = Plugin::load(&so).unwrap();
    let r =
        neurotrack::run_user(&paper(3.0), p.name(), p.controller(), Default::default()).unwrap();
    assert_eq!(r.status, RunStatus::Diverged);
    let report = r.report.unwrap();
    assert_eq!(
        (
            report["failed_updates"].as_u64(),
            report["last_code"].as_i64()
        ),
        (Some(1), Some(7))
    );
}
