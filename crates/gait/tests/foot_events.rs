//! Foot events of a simulation: the slip of loaded heel/toe points and the swing foot's
//! toe-off and touchdown (`Outcome::foot_slip_m`, `Outcome::foot_events`): small for a
//! standing body, large for a known skating step.

use metab_gait::names::NQ;
use metab_gait::{simulate, GaitModel, InitialState, SimOptions, StepParams};

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/walk-example.json"
);

/// The example excitations from a standing pose (hip at the height that puts the feet on
/// the ground) moving forward as a whole at `vx`, for 60 ms.
fn standing(vx: f64) -> metab_gait::Outcome {
    let m = GaitModel::load_default().unwrap();
    let mut p = StepParams::from_path(EXAMPLE).unwrap();
    let mut q = [0.0; NQ];
    q[1] = 0.9538 - 0.018; // feet sunk into the ground spring: about body weight
    let mut v = [0.0; NQ];
    v[0] = vx;
    p.initial = InitialState {
        qpos: Some(q),
        qvel: Some(v),
        ..InitialState::default()
    };
    let opts = SimOptions {
        duration_s: Some(0.2),
        ..SimOptions::default()
    };
    simulate(&m, &p, &opts).unwrap()
}

#[test]
fn feet_that_stand_do_not_slip() {
    let still = standing(0.0);
    // the regularised friction (vs = 0.01 m/s) creeps under a static horizontal load:
    // measured 2.4 mm over the four points in 0.2 s
    assert!(
        still.foot_slip_m < 0.005,
        "standing slip {} m",
        still.foot_slip_m
    );
    // moving forward at 1 m/s the body vaults over its feet: they stop within millimetres
    let moving = standing(1.0);
    assert!(moving.foot_slip_m < 0.005, "slip {} m", moving.foot_slip_m);
    // standing on both feet: the right foot bears weight from the first step, the left
    // never leaves the ground
    assert!(still.foot_events.heel_strike_s.is_some_and(|t| t <= 0.004));
    assert_eq!(still.foot_events.liftoff_s, None);
    assert_eq!(still.foot_events.touchdown_s, None);
}

#[test]
fn a_step_that_lands_its_foot_events_early_and_skates_is_detected() {
    let m = GaitModel::load_default().unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/skating-step.json");
    let p = StepParams::from_path(path).unwrap();
    let o = simulate(&m, &p, &SimOptions::default()).unwrap();
    assert!(o.clean());
    // measured when it was found: 0.22 m of slip; the left foot bears no weight at the
    // start (no double support), so it has no toe-off before its touchdown
    assert!(o.foot_slip_m > 0.15, "slip {} m", o.foot_slip_m);
    assert_eq!(o.foot_events.liftoff_s, None);
}
