//! A user controller in `run` and `compare`: the same loop as a built-in (a user law that is
//! c30's law gives c30's metrics bit for bit), its label in every output, its report, and the
//! refusals (labels, a failed reset, a non-finite command).

use neurotrack::{
    compare_all, CompareEntry, ControllerId, ControllerKind, RunStatus, Scenario, UserController,
};
use neurotrack_core::controllers::{Context, Maghenem, StatelessLaw};
use neurotrack_core::reference::RefSample;
use neurotrack_core::{Input, Pose};

/// c30 (eq. (30)) through the user interface: the core's law on the context it is given.
struct C30Again;

impl UserController for C30Again {
    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> Input {
        Maghenem::paper().law(&Context::new(t, pose, *r))
    }
    fn report(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "law": "eq. (30)" }))
    }
}

fn paper(duration: f64) -> Scenario {
    let mut s = Scenario::preset("paper").unwrap();
    s.duration = duration;
    s
}

#[test]
fn a_user_law_that_is_c30_gives_c30s_metrics_bit_for_bit() {
    let scn = paper(15.0);
    let mine = neurotrack::run_user(&scn, "c30-again", C30Again, Default::default()).unwrap();
    let builtin = neurotrack::run(&scn, ControllerKind::C30, Default::default()).unwrap();
    assert_eq!(mine.controller, ControllerId::User("c30-again".into()));
    assert_eq!(mine.status, builtin.status);
    assert_eq!(mine.metrics, builtin.metrics);
    assert_eq!(mine.series.len(), builtin.series.len());
    let json = serde_json::to_value(&mine).unwrap();
    assert_eq!(json["controller"], "c30-again");
    assert_eq!(json["report"]["law"], "eq. (30)");
}

#[test]
fn compare_writes_the_user_label_beside_the_built_ins() {
    let scn = paper(3.0);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let runs = compare_all(
        &scn,
        vec![
            CompareEntry::Builtin(ControllerKind::C30),
            CompareEntry::User("c30-again".into(), Box::new(C30Again)),
        ],
        &out,
        false,
        None,
    )
    .unwrap();
    assert_eq!(runs[0].metrics, runs[1].metrics);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert!(json["runs"]["c30-again"].is_object() && json["runs"]["c30"].is_object());
    let md = std::fs::read_to_string(out.join("metrics.md")).unwrap();
    assert!(md.contains("c30-again"), "{md}");
    // A repeated name, a built-in's name as a label and a bad label are refused before any run.
    for (entries, what) in [
        (
            vec![
                CompareEntry::User("x".into(), Box::new(C30Again) as Box<dyn UserController>),
                CompareEntry::User("x".into(), Box::new(C30Again)),
            ],
            "named twice",
        ),
        (
            vec![CompareEntry::User("c30".into(), Box::new(C30Again))],
            "built-in",
        ),
        (
            vec![CompareEntry::User("my law".into(), Box::new(C30Again))],
            "label",
        ),
    ] {
        let e = compare_all(&scn, entries, &dir.path().join("bad"), false, None).unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
        assert!(!dir.path().join("bad").exists());
    }
}

struct Refuses;
impl UserController for Refuses {
    fn reset(&mut self, scn: &Scenario) -> Result<(), neurotrack::BoxError> {
        Err(format!("no gains for scenario {}", scn.name).into())
    }
    fn update(&mut self, _: f64, _: Pose, _: &RefSample) -> Input {
        unreachable!()
    }
}

struct NonFinite;
impl UserController for NonFinite {
    fn update(&mut self, t: f64, _: Pose, r: &RefSample) -> Input {
        Input {
            v: if t > 1.0 { f64::NAN } else { r.v_d },
            omega: r.omega_d,
        }
    }
}

#[test]
fn a_failed_reset_is_an_error_and_a_non_finite_command_stops_the_run() {
    let scn = paper(3.0);
    let e = neurotrack::run_user(&scn, "refuses", Refuses, Default::default()).unwrap_err();
    assert!(
        matches!(e, neurotrack::Error::UserController { .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("no gains for scenario paper"), "{e}");
    let r = neurotrack::run_user(&scn, "nan", NonFinite, Default::default()).unwrap();
    assert_eq!(r.status, RunStatus::Diverged);
    assert!((r.simulated_s - 1.001).abs() < 1e-9, "{}", r.simulated_s);
}

#[test]
fn a_sweep_runs_user_controllers_and_its_shards_merge() {
    use neurotrack::sweep::{merge, run_sweep, write_outputs, SweepOptions, SweepSpec, SweepUser};
    let spec = SweepSpec::from_toml_str(
        "name = \"u\"\nbase = \"paper\"\ncontrollers = [\"c30\"]\nduration = 2.0\n[monte_carlo]\nsamples = 5\nseed = 3\n[monte_carlo.params]\n\"initial_pose.x\" = { uniform = [0.95, 1.05] }\n",
        std::path::Path::new("."),
    )
    .unwrap();
    let users = [
        SweepUser {
            label: "c30-again".into(),
            factory: Box::new(|_: &Scenario| Box::new(C30Again) as Box<dyn UserController>),
        },
        SweepUser {
            label: "refuses".into(),
            factory: Box::new(|_: &Scenario| Box::new(Refuses) as Box<dyn UserController>),
        },
    ];
    let opts = |shard| SweepOptions {
        jobs: Some(2),
        shard,
        users: &users,
        ..Default::default()
    };
    let all = run_sweep(&spec, &opts(None)).unwrap();
    assert_eq!(all.rows.len(), 15);
    for s in 0..5 {
        let row = |c: &str| {
            all.rows
                .iter()
                .find(|r| r.sample == s && r.controller.as_str() == c)
                .unwrap()
        };
        // The user law that is eq. (30): the c30 rows' metrics, bit for bit.
        assert_eq!(row("c30-again").metrics, row("c30").metrics);
        assert_eq!(row("refuses").status, RunStatus::Invalid);
        assert!(row("refuses")
            .message
            .as_deref()
            .unwrap()
            .contains("no gains"));
    }
    let dir = tempfile::tempdir().unwrap();
    write_outputs(&dir.path().join("all"), &all).unwrap();
    let shards: Vec<_> = (0..2)
        .map(|i| {
            let d = dir.path().join(format!("s{i}"));
            write_outputs(&d, &run_sweep(&spec, &opts(Some((i, 2)))).unwrap()).unwrap();
            d
        })
        .collect();
    merge(&shards, &dir.path().join("m")).unwrap();
    for f in ["runs.csv", "summary.json", "summary.md"] {
        let read = |d: &str| std::fs::read_to_string(dir.path().join(d).join(f)).unwrap();
        assert!(read("all") == read("m"), "{f} differs");
    }
    let meta = std::fs::read_to_string(dir.path().join("m/sweep.json")).unwrap();
    assert!(meta.contains("\"c30-again\""), "{meta}");
}
