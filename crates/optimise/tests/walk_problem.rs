//! The walking problem: parametrisation round trips, every box point is a valid step,
//! costs are tiered and finite (never a panic), fall costs fall with survival time,
//! periodicity is zero for a mirrored state, evaluation is deterministic across threads.

use std::sync::Arc;

use argmin::core::Problem;
use metab_gait::names::NQ;
use metab_gait::{mirror, GaitModel, GaitState};
use metab_optimise::problem::{periodicity, Tier, C_ERR, C_FALL, N_PARAMS};
use metab_optimise::{WalkProblem, WalkSettings};

fn problem() -> WalkProblem {
    let model = Arc::new(GaitModel::load_default().expect("model loads"));
    WalkProblem::new(model, WalkSettings::default()).expect("problem")
}

/// Deterministic pseudo-random unit vectors, with a share of exact 0/1 corners.
fn random_points(k: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..k)
        .map(|_| {
            (0..N_PARAMS)
                .map(|_| {
                    let r = next();
                    if r < 0.05 {
                        0.0
                    } else if r > 0.95 {
                        1.0
                    } else {
                        next()
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn every_box_point_decodes_to_a_valid_ordered_step() {
    let p = problem();
    for u in random_points(200, 7) {
        let sp = p.decode(&u).expect("decodes");
        sp.validate().expect("valid step parameters");
        let [lo, hi] = p.settings().step_duration_range_s;
        assert!(sp.step_duration_s >= lo && sp.step_duration_s <= hi);
        for e in sp.excitations.values() {
            assert!(e.times_s.windows(2).all(|w| w[0] <= w[1]));
            assert!(e.times_s[3] <= sp.step_duration_s + 1e-12);
        }
    }
    assert!(p.decode(&vec![0.5; N_PARAMS - 1]).is_err());
    let mut bad = vec![0.5; N_PARAMS];
    bad[3] = 1.5;
    assert!(p.decode(&bad).is_err());
}

#[test]
fn encode_inverts_decode() {
    let p = problem();
    let mut pts = random_points(50, 11);
    pts.push(p.emg_start(0.55, 0.05, 0.35).unwrap());
    for u in pts {
        let sp = p.decode(&u).unwrap();
        let back = p.encode(&sp).unwrap();
        let again = p.decode(&back).unwrap();
        // The decoded step is the same (encode may choose another u where a block is empty).
        assert!((sp.step_duration_s - again.step_duration_s).abs() < 1e-12);
        for (name, e) in &sp.excitations {
            let f = &again.excitations[name];
            for k in 0..4 {
                assert!((e.times_s[k] - f.times_s[k]).abs() < 1e-12, "{name} t{k}");
            }
            assert_eq!(e.amplitudes, f.amplitudes);
        }
        let (a, b) = (sp.initial.qvel.unwrap(), again.initial.qvel.unwrap());
        for j in 0..NQ {
            assert!((a[j] - b[j]).abs() < 1e-12);
        }
    }
}

#[test]
fn costs_are_tiered_finite_and_never_panic() {
    let p = problem();
    let mut tiers = [0usize; 3];
    for u in random_points(40, 3) {
        let e = p.evaluate(&u);
        assert!(e.cost.is_finite(), "cost {:?}", e);
        match e.tier {
            Tier::Clean => {
                tiers[0] += 1;
                assert!(e.cost < C_FALL);
            }
            Tier::Fell => {
                tiers[1] += 1;
                assert!((C_FALL..C_ERR).contains(&e.cost));
            }
            Tier::SimError => {
                tiers[2] += 1;
                assert!(e.cost >= C_ERR);
            }
        }
    }
    // Random excitation patterns fall: the fall tier must be populated.
    assert!(tiers[1] > 0, "tiers {tiers:?}");
    // The EMG start walks one clean step.
    let start = p.evaluate(&p.emg_start(0.55, 0.05, 0.35).unwrap());
    assert_eq!(start.tier, Tier::Clean, "{start:?}");
}

#[test]
fn falling_later_or_further_costs_less() {
    let p = problem();
    let u = p.emg_start(0.55, 0.05, 0.35).unwrap();
    let sp = p.decode(&u).unwrap();
    let o = p.simulate(&sp, false).unwrap();
    let mut early = o.clone();
    early.fell_at_s = Some(0.1);
    let mut late = o.clone();
    late.fell_at_s = Some(0.4);
    let ce = p.score(&sp, &early).unwrap();
    let cl = p.score(&sp, &late).unwrap();
    assert_eq!((ce.tier, cl.tier), (Tier::Fell, Tier::Fell));
    assert!(cl.cost < ce.cost, "late {} vs early {}", cl.cost, ce.cost);
    let mut short = late.clone();
    short.distance_m *= 0.5;
    assert!(p.score(&sp, &short).unwrap().cost > cl.cost);
    let clean = p.score(&sp, &o).unwrap();
    assert!(clean.cost < cl.cost);
}

#[test]
fn periodicity_is_zero_for_the_mirrored_state_and_grows_with_error() {
    let s = GaitState {
        time: 0.0,
        qpos: [0.0, 0.95, 0.02, 0.3, -0.1, 0.0, -0.2, -0.2, 0.1],
        qvel: [1.2, 0.0, 0.1, -0.1, -2.0, -1.0, -0.3, -1.9, -1.4],
        act: [0.01; 16],
        lce: [0.1; 16],
    };
    let mut last = mirror(&s);
    last.qpos[0] += 0.6; // forward position does not count
    let p0 = periodicity(&s, &last);
    assert_eq!(p0.scaled_ms, 0.0);
    assert_eq!(p0.angle_rms_deg, 0.0);
    last.qpos[4] += 0.05; // one angle off by one scale: P = 1/17
    let p1 = periodicity(&s, &last);
    assert!((p1.scaled_ms - 1.0 / 17.0).abs() < 1e-12);
}

#[test]
fn evaluation_is_deterministic_across_thread_counts() {
    let p = problem();
    let pts = random_points(6, 5);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut wrapped = Problem::new(p.clone());
        pool.install(|| wrapped.bulk_cost(&pts)).unwrap()
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

/// A clean step of the EMG start, simulated once (for the scoring tests below).
fn emg_outcome(p: &WalkProblem) -> (metab_gait::StepParams, metab_gait::Outcome) {
    let params = p.decode(&p.emg_start(0.55, 0.05, 0.35).unwrap()).unwrap();
    let o = p.simulate(&params, false).unwrap();
    (params, o)
}

#[test]
fn late_heel_strike_early_touchdown_foot_slip_and_grf_are_charged_beyond_their_grace() {
    let p = problem();
    let s = WalkSettings::default();
    let (params, mut o) = emg_outcome(&p);
    // only the clean tier has terms: make the outcome clean whatever the EMG start did
    o.fell_at_s = None;
    o.non_foot_contact = None;
    let t = params.step_duration_s;
    let term = |o: &metab_gait::Outcome, k: usize| p.score(&params, o).unwrap().terms.unwrap()[k];
    o.foot_slip_m = 0.0;
    // a left foot that never leaves the ground is a whole step early
    o.foot_events = metab_gait::FootEvents {
        heel_strike_s: Some(0.0),
        liftoff_s: None,
        touchdown_s: None,
    };
    let never = ((t - s.touchdown_grace_s) / s.touchdown_scale_s).powi(2);
    assert!((term(&o, 4) - never).abs() < 1e-9 * never);
    // touchdown inside the grace costs nothing; 30 ms early costs ((30 − 10)/10)² = 4
    o.foot_events = metab_gait::FootEvents {
        heel_strike_s: Some(0.004),
        liftoff_s: Some(0.1),
        touchdown_s: Some(t - 0.005),
    };
    assert_eq!(term(&o, 4), 0.0);
    o.foot_events.touchdown_s = Some(t - 0.03);
    assert!((term(&o, 4) - 4.0).abs() < 1e-9);
    o.foot_events.touchdown_s = None;
    assert_eq!(term(&o, 4), 0.0);
    // a right heel strike 40 ms in is 30 ms late: 9; one that never comes is T late
    o.foot_events.heel_strike_s = Some(0.04);
    assert!((term(&o, 4) - 9.0).abs() < 1e-9);
    o.foot_events.heel_strike_s = None;
    assert!((term(&o, 4) - never).abs() < 1e-9 * never);
    o.foot_events.heel_strike_s = Some(0.0);
    // slip: 5 cm against a 2 cm grace and a 1 cm scale costs 9
    assert_eq!(term(&o, 5), 0.0);
    o.foot_slip_m = 0.05;
    assert!((term(&o, 5) - 9.0).abs() < 1e-9);
    // GRF: 0.02 BW·s above the limit over the step is a mean excess of 0.02/T BW
    o.grf_excess_bw_s = 0.0;
    assert_eq!(term(&o, 6), 0.0);
    o.grf_excess_bw_s = 0.02;
    let want = s.weights.grf * 0.02 / t;
    assert!((term(&o, 6) - want).abs() < 1e-9 * want);
    let e = p.score(&params, &o).unwrap();
    let sum: f64 = e.terms.unwrap().iter().sum();
    assert!((e.cost - C_FALL * (1.0 - (-sum / C_FALL).exp())).abs() < 1e-9);
}

#[test]
fn winter_tracking_error_is_zero_on_winter_and_grows_with_an_offset() {
    use metab_gait::winter::WinterGait;
    use metab_optimise::problem::tracking_error_ms;
    let p = problem();
    let (params, mut o) = emg_outcome(&p);
    let w = WinterGait::shipped().unwrap();
    let t = params.step_duration_s;
    let mut tr = metab_gait::Trajectory::default();
    for k in 0..50 {
        let time = t * k as f64 / 50.0;
        let pct = 50.0 * time / t;
        let mut q = [0.0; NQ];
        q[3..6].copy_from_slice(&w.right_leg(pct));
        q[6..9].copy_from_slice(&w.left_leg(pct));
        tr.time.push(time);
        tr.qpos.push(q);
    }
    o.trajectory = Some(tr.clone());
    assert!(tracking_error_ms(&w, &o, t).unwrap() < 1e-24);
    let off = 5f64.to_radians();
    for q in &mut tr.qpos {
        for v in &mut q[3..9] {
            *v += off;
        }
    }
    o.trajectory = Some(tr);
    let ms = tracking_error_ms(&w, &o, t).unwrap();
    assert!((ms - off * off).abs() < 1e-12, "{ms}");
    o.trajectory = None;
    assert!(tracking_error_ms(&w, &o, t).is_none());
}

#[test]
fn the_tracking_objective_replaces_the_cot_term() {
    let model = Arc::new(GaitModel::load_default().expect("model loads"));
    let cot = WalkProblem::new(model.clone(), WalkSettings::default()).unwrap();
    let track = WalkProblem::new(
        model,
        WalkSettings {
            objective: metab_optimise::Objective::TrackWinter,
            ..WalkSettings::default()
        },
    )
    .unwrap();
    let u = cot.emg_start(0.55, 0.05, 0.35).unwrap();
    let (a, b) = (cot.evaluate(&u), track.evaluate(&u));
    assert_eq!(a.tier, b.tier);
    if let (Some(ta), Some(tb)) = (a.terms, b.terms) {
        assert_eq!(ta[0], tb[0]);
        assert_ne!(ta[2], tb[2]);
    }
    // the recorded trajectory the tracking term needs does not change the physics
    assert_eq!(
        a.summary.unwrap().metabolic_rate_w_per_kg,
        b.summary.unwrap().metabolic_rate_w_per_kg
    );
}
