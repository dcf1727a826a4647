//! Closed-loop walks of the shipped controller: pushes (a tiny one recovered, an absurd
//! one a reported fall), the energy windows against the ledger, the objective's terms,
//! determinism, and bad options.

use metab_reflex::{
    model_for, report, score, walk, Push, ReflexController, SpeedGoal, WalkOptions, Weights,
};

const SHIPPED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/reflex-1.2.json");

fn shipped() -> ReflexController {
    ReflexController::from_path(SHIPPED).unwrap()
}

fn run(c: &ReflexController, duration_s: f64, pushes: Vec<Push>) -> metab_reflex::WalkOutcome {
    let model = model_for(c).unwrap();
    walk(
        &model,
        c,
        &WalkOptions {
            duration_s,
            pushes,
            ..WalkOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn a_tiny_push_is_recovered_and_an_absurd_one_is_a_reported_fall() {
    let c = shipped();
    let tiny = Push {
        t_s: 4.0,
        impulse_ns: 1.0,
    };
    let o = run(&c, 15.0, vec![tiny]);
    assert!(o.fell.is_none(), "{:?}", o.fell);
    let r = report(&o, &[tiny]).unwrap();
    assert_eq!(r.pushes[0].recovered, Some(true));

    let absurd = Push {
        t_s: 4.0,
        impulse_ns: 500.0,
    };
    let t = std::time::Instant::now();
    let o = run(&c, 15.0, vec![absurd]);
    let fall = o.fell.as_ref().expect("500 N·s on the trunk is a fall");
    assert!(fall.t_s >= 4.0 && fall.t_s < 5.0, "{fall:?}");
    assert!(t.elapsed().as_secs() < 60, "no hang");
    let r = report(&o, &[absurd]).unwrap();
    assert_eq!(r.pushes[0].recovered, Some(false));
    assert!(r.fell_at_s.is_some_and(f64::is_finite));
    // a fall is scored, not raised: the unsimulated rest counts against it
    let terms = score(
        &o,
        &SpeedGoal::Target {
            speed: 1.2,
            band: 0.05,
        },
        &Weights::default(),
    );
    assert!(terms.fall > 60.0 && terms.total.is_finite(), "{terms:?}");
}

#[test]
fn windows_are_ledger_differences_and_the_terms_sum_to_the_total() {
    let c = shipped();
    let o = run(&c, 6.0, vec![]);
    // marks are in time order and energy only grows (metabolic energy is never negative)
    for w in o.marks.windows(2) {
        assert!(w[1].t_s > w[0].t_s);
        assert!(w[1].energy_j >= w[0].energy_j);
    }
    let end = o.end();
    assert!((end.t_s - o.duration_s).abs() < 1e-9);
    let settled = o.settled().unwrap();
    let from = o.marks.iter().find(|m| m.t_s >= o.settle_s).unwrap();
    let e = end.energy_j - from.energy_j;
    assert!(
        (settled.metabolic_rate_w_per_kg * o.body_mass_kg * settled.duration_s - e).abs() < 1e-9
    );
    assert!(
        (settled.speed_m_per_s * settled.duration_s - (end.com_x_m - from.com_x_m)).abs() < 1e-12
    );
    let t = score(&o, &SpeedGoal::Minimum { speed: 1.0 }, &Weights::default());
    let sum = t.fall + t.speed + t.cost_of_transport + t.grf + t.joint_limit;
    assert!((t.total - sum).abs() < 1e-12);
    // every strike is a mark
    for s in &o.heel_strikes {
        assert!(o.marks.iter().any(|m| m.t_s == s.t_s));
    }
}

#[test]
fn the_same_controller_walks_the_same_bits() {
    let c = shipped();
    let a = run(
        &c,
        3.0,
        vec![Push {
            t_s: 1.0,
            impulse_ns: -5.0,
        }],
    );
    let b = run(
        &c,
        3.0,
        vec![Push {
            t_s: 1.0,
            impulse_ns: -5.0,
        }],
    );
    assert_eq!(a.final_state, b.final_state);
    assert_eq!(a.marks, b.marks);
}

#[test]
fn bad_options_and_pushes_are_refused_by_name() {
    for (text, field) in [
        ("4.2", "push"),
        ("x:1", "push"),
        ("1:nan", "push"),
        ("-1:5", "push"),
    ] {
        let e = text.parse::<Push>().unwrap_err().to_string();
        assert!(e.starts_with(field), "{text}: {e}");
    }
    let c = shipped();
    let model = model_for(&c).unwrap();
    let bad = WalkOptions {
        duration_s: f64::NAN,
        ..WalkOptions::default()
    };
    let e = walk(&model, &c, &bad).unwrap_err().to_string();
    assert!(e.starts_with("duration_s"), "{e}");
}
