//! The shipped controllers walk as their provenance says, to the bit: 60 s without a fall
//! (only the feet on the ground), with the steps, speed, cost and step time recorded when
//! they were shipped (`scripts/ship-reflex`).

use metab_reflex::{model_for, report, walk, ReflexController, WalkOptions};
use serde_json::Value;

fn check(name: &str) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");
    let c = ReflexController::from_path(format!("{dir}/{name}.json")).unwrap();
    let prov: Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{dir}/{name}.provenance.json")).unwrap(),
    )
    .unwrap();
    let v = &prov["validation"];
    let duration = v["duration_s"].as_f64().unwrap();
    let model = model_for(&c).unwrap();
    let o = walk(
        &model,
        &c,
        &WalkOptions {
            duration_s: duration,
            ..WalkOptions::default()
        },
    )
    .unwrap();
    assert!(o.fell.is_none(), "{name}: {:?}", o.fell);
    let r = report(&o, &[]).unwrap();
    assert_eq!(
        r.steps as u64,
        v["steps"].as_u64().unwrap(),
        "{name}: steps"
    );
    for (key, got) in [
        ("mean_speed_m_per_s", r.mean_speed_m_per_s),
        (
            "cost_of_transport_j_per_kg_m",
            r.cost_of_transport_j_per_kg_m,
        ),
        ("metabolic_rate_w_per_kg", r.metabolic_rate_w_per_kg),
        ("step_time_s", r.step_time_s),
    ] {
        let want = v[key].as_f64().unwrap();
        assert_eq!(
            got.map(f64::to_bits),
            Some(want.to_bits()),
            "{name}: {key} {got:?} vs {want}"
        );
    }
}

#[test]
fn reflex_1_2_walks_60_s_as_shipped() {
    check("reflex-1.2");
}

#[test]
fn reflex_free_walks_60_s_as_shipped() {
    check("reflex-free");
}
