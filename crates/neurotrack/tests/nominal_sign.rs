//! A designed `K` written into a scenario without its sign (the trap of `u0 = -K e`, the working
//! reading's default, with a `K` designed for `u0 = +K e`): refused naming `nominal_sign`, as a
//! TOML file and as an edit; accepted with `nominal_sign = 1` or through `design::apply_k`.

use neurotrack::{design, run, ControllerKind, Error, RunOptions, RunStatus, Scenario};

fn designed_k() -> [[f64; 3]; 2] {
    let d = design::design(&Scenario::preset("paper").unwrap()).unwrap();
    let k = d.k.expect("the paper's design solves");
    [
        [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
        [k[(1, 0)], k[(1, 1)], k[(1, 2)]],
    ]
}

fn short(mut scn: Scenario) -> Scenario {
    scn.duration = 2.0;
    scn
}

#[test]
fn a_designed_k_without_its_sign_is_refused_naming_nominal_sign() {
    let k = designed_k();
    let mut scn = short(Scenario::preset("paper").unwrap());
    scn.controllers.dnn_ism.k = k;
    match run(&scn, ControllerKind::DnnIsm, RunOptions::default()) {
        Err(Error::Config { field, rule }) => {
            assert_eq!(field, "controllers.dnn_ism.nominal_sign");
            assert!(rule.contains("nominal_sign = 1"), "{rule}");
        }
        other => panic!("accepted: {:?}", other.map(|r| r.status)),
    }
    // The same as a TOML file.
    let text = format!(
        "base = \"paper\"\nduration = 2.0\n[controllers.dnn_ism]\nk = [{:?}, {:?}]\n",
        k[0], k[1]
    );
    let file = Scenario::from_toml_str(&text, "k.toml").unwrap();
    assert!(matches!(
        run(&file, ControllerKind::DnnIsm, RunOptions::default()),
        Err(Error::Config { field, .. }) if field == "controllers.dnn_ism.nominal_sign"
    ));
    // With the sign, or through apply_k, it runs (and tracks: the design's K is stabilising).
    scn.controllers.dnn_ism.nominal_sign = Some(1.0);
    let r = run(&scn, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
    assert_ne!(r.status, RunStatus::BarrierViolated, "{:?}", r.message);
    let mut applied = short(Scenario::preset("paper").unwrap());
    let d = design::design(&applied).unwrap();
    design::apply_k(&mut applied, &d.k.unwrap());
    run(&applied, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
    // The paper's own K keeps its default sign (u0 = -K e stabilises it), and an explicit sign is
    // taken as given even when it destabilises (the user chose it).
    run(
        &short(Scenario::preset("paper").unwrap()),
        ControllerKind::DnnIsm,
        RunOptions::default(),
    )
    .unwrap();
    let mut chosen = short(Scenario::preset("paper").unwrap());
    chosen.controllers.dnn_ism.k = k;
    chosen.controllers.dnn_ism.nominal_sign = Some(-1.0);
    run(&chosen, ControllerKind::DnnIsm, RunOptions::default()).unwrap();
}
