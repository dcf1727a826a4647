//! The knee-ergometer experiment (UMB03 "Single Joint Motion"): geometry, consistency
//! with the walking model, energy bookkeeping, mechanics, errors, and the paper's targets.
//!
//! Targets missed after honest work are `#[ignore]`d with the measured number and cause in
//! the reason (`cargo test -p metab-reproduce --test knee -- --ignored` shows them fail).

use std::f64::consts::PI;
use std::sync::Arc;

use metab_muscle::see::see_energy;
use metab_reproduce::knee::fourbar::{protocol_knee_deg, FourBarDesign};
use metab_reproduce::knee::{
    self, search, ExcitationFile, KneeError, KneeExcitation, KneeModel, KneeProtocol, KneeRun,
    RunSpec, HAMSTRINGS, RECTUS_FEMORIS, VASTI,
};

fn model() -> KneeModel {
    KneeModel::load_default().expect("shipped knee model loads")
}

fn shipped() -> KneeExcitation {
    ExcitationFile::shipped()
        .expect("shipped excitation loads")
        .excitation
}

fn recorded(model: &KneeModel, e: &KneeExcitation) -> KneeRun {
    let mut spec = KneeProtocol::default().run_spec(model);
    spec.record = true;
    knee::simulate(model, e, &spec).expect("simulation runs")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

// ---- geometry ----

#[test]
fn mjcf_linkage_is_the_documented_design_and_spans_80_to_170_degrees() {
    let m = model();
    let fb = m.fourbar();
    let design = FourBarDesign::default().fourbar(fb.knee);
    for (a, b) in [
        (fb.crank_axis[0], design.crank_axis[0]),
        (fb.crank_axis[1], design.crank_axis[1]),
        (fb.crank_radius_m, design.crank_radius_m),
        (fb.rod_length_m, design.rod_length_m),
        (fb.shank_radius_m, design.shank_radius_m),
    ] {
        assert!((a - b).abs() < 1e-9, "MJCF {a} vs design {b}");
    }
    assert!(fb.is_crank_rocker());
    let (lo, hi) = fb.knee_range(36_000).unwrap();
    assert!(
        (protocol_knee_deg(lo) - 80.0).abs() < 1e-3,
        "{}",
        protocol_knee_deg(lo)
    );
    assert!(
        (protocol_knee_deg(hi) - 170.0).abs() < 1e-3,
        "{}",
        protocol_knee_deg(hi)
    );
    let (flex, ext) = fb.dead_points().unwrap();
    assert!(((ext - flex).rem_euclid(2.0 * PI) - PI).abs() < 1e-6);
}

#[test]
fn simulated_knee_stays_on_the_linkage_between_80_and_170_degrees() {
    let m = model();
    let run = recorded(&m, &shipped());
    assert_eq!(run.cycles.len(), 3);
    for c in &run.cycles[1..] {
        let (lo, hi) = (protocol_knee_deg(c.knee_min), protocol_knee_deg(c.knee_max));
        assert!(
            (lo - 80.0).abs() < 0.05 && (hi - 170.0).abs() < 0.05,
            "{lo} {hi}"
        );
        assert!(
            c.constraint_max_m < 1e-4,
            "rod end {} m off",
            c.constraint_max_m
        );
    }
    // MuJoCo's knee angle is the loop closure of the crank angle it reached
    let fb = m.fourbar();
    for r in run.trace.as_ref().unwrap().iter().step_by(7) {
        let q = fb.solve(r.qpos[1]).unwrap().knee;
        assert!(
            (q - r.qpos[0]).abs() < 2e-3,
            "knee {} vs closure {q}",
            r.qpos[0]
        );
    }
}

#[test]
fn muscle_paths_and_segments_match_the_walking_model_at_hip_90_degrees() {
    let gait = Arc::new(
        mujoco22::Model::from_xml_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/gait2d.xml"
        ))
        .unwrap(),
    );
    let m = model();
    let k = m.mj();
    let mut dg = mujoco22::Data::new(&gait).unwrap();
    let mut dk = mujoco22::Data::new(k).unwrap();
    let hip = gait
        .joint_qpos_index(gait.joint_id("hip_r").unwrap())
        .unwrap();
    let knee_g = gait
        .joint_qpos_index(gait.joint_id("knee_r").unwrap())
        .unwrap();
    let knee_k = k.joint_qpos_index(k.joint_id("knee").unwrap()).unwrap();
    assert!((m.hip_angle() - PI / 2.0).abs() < 1e-9);
    for deg in [80.0, 100.0, 125.0, 150.0, 170.0] {
        let q = (deg - 180.0_f64).to_radians();
        dg.qpos_mut()[hip] = m.hip_angle();
        dg.qpos_mut()[knee_g] = q;
        dg.forward().unwrap();
        dk.qpos_mut()[knee_k] = q;
        dk.forward().unwrap();
        for mu in m.muscles() {
            let name = format!("{}_r", mu.name);
            let tg = gait.tendon_id(&name).unwrap();
            let lg = gait.numeric(&format!("lmtu0_{name}")).unwrap()[0] + dg.ten_length()[tg];
            let lk = mu.lmtu0_m + dk.ten_length()[mu.tendon];
            assert!((lg - lk).abs() < 1e-9, "{name} at {deg} deg: {lg} vs {lk}");
        }
    }
    for (g, b) in [
        ("shank_r", "shank"),
        ("foot_r", "foot"),
        ("thigh_r", "thigh"),
    ] {
        let mg = gait.body_mass()[gait.body_id(g).unwrap()];
        let mk = k.body_mass()[k.body_id(b).unwrap()];
        assert_eq!(mg, mk, "{b} mass");
    }
}

// ---- bookkeeping ----

#[test]
fn energy_ledger_is_the_integral_of_the_rates() {
    let m = model();
    let run = recorded(&m, &shipped());
    let trace = run.trace.as_ref().unwrap();
    let h = m.timestep();
    for i in [VASTI, RECTUS_FEMORIS, HAMSTRINGS] {
        let mass = m.muscles()[i].params.mass_kg();
        let books = run.cycles.iter().chain(std::iter::once(&run.tail));
        let (mut an, mut ae, mut w, mut mtu) = (0.0, 0.0, 0.0, 0.0);
        for c in books {
            let mc = &c.muscles[i];
            an += mc.anaerobic.total_j;
            ae += mc.aerobic.total_j;
            w += mc.ce_work_j;
            mtu += mc.mtu_work_j;
            // total = heat + work in every ledger, and the CE work is ∫ẇCE·m dt
            for e in [&mc.anaerobic, &mc.aerobic] {
                let sum = e.activation_heat_j + e.maintenance_heat_j + e.sl_heat_j + e.work_j;
                assert!((e.total_j - sum).abs() < 1e-9 * (1.0 + e.total_j.abs()));
                assert!((e.work_j - mc.ce_work_j).abs() < 1e-9 * (1.0 + mc.ce_work_j.abs()));
            }
        }
        let int = |s: usize| {
            trace
                .iter()
                .map(|r| r.rates[i][s].total * mass * h)
                .sum::<f64>()
        };
        assert!(
            rel(an, int(0)) < 1e-10,
            "{i}: ledger {an} vs ∫ rate {}",
            int(0)
        );
        assert!(rel(ae, int(1)) < 1e-10);
        // CE work = −Σ FCE·ΔLCE with the lengths the update produced
        let dl: f64 = trace
            .iter()
            .map(|r| -r.force_n[i] * (r.lce[i][1] - r.lce[i][0]))
            .sum();
        assert!((w - dl).abs() < 1e-9 * (1.0 + w.abs()), "{i}: {w} vs {dl}");
        let mtu_tr: f64 = trace.iter().map(|r| r.mtu_work_j[i]).sum();
        assert!((mtu - mtu_tr).abs() < 1e-9 * (1.0 + mtu.abs()));
    }
    let t: f64 = run.cycles.iter().map(|c| c.duration_s).sum::<f64>() + run.tail.duration_s;
    assert!((t - run.time_s).abs() < 1e-9);
    assert!((run.time_s - run.steps as f64 * h).abs() < 1e-9);
}

/// Per quadriceps muscle: (work on the skeleton − (CE work − energy stored in the SEE),
/// the muscle's positive work on the skeleton), J, over a recorded run of `m`.
fn mtu_work_residuals(m: &KneeModel) -> Vec<(f64, f64)> {
    let run = recorded(m, &shipped());
    let tr = run.trace.as_ref().unwrap();
    let n = tr.len() - 1; // whole steps 0..n, state at the start of step n
    m.muscles()
        .iter()
        .enumerate()
        .take(2)
        .map(|(i, mu)| {
            let p = &mu.params;
            let lmtu = |r: &knee::sim::StepRecord| mu.lmtu0_m + mu.knee_coef_m * r.qpos[0];
            let e_see = |r: &knee::sim::StepRecord| {
                see_energy(p.k_see(), p.lslack(), lmtu(r) - r.lce[i][0])
            };
            let ce: f64 = tr[..n].iter().map(|r| r.ce_work_j[i]).sum();
            let mtu: f64 = tr[..n].iter().map(|r| r.mtu_work_j[i]).sum();
            let d_see = e_see(&tr[n]) - e_see(&tr[0]);
            let positive: f64 = tr[..n].iter().map(|r| r.mtu_work_j[i].max(0.0)).sum();
            (mtu - (ce - d_see), positive)
        })
        .collect()
}

/// Work on the skeleton = CE work − energy stored in the SEE, up to the backward-Euler
/// force F⁺ over each step's SEE stretch (O(h)) and the predicted length ℓ + h·ℓ̇ the
/// muscle update uses against the integrated one (O(h²) per step): at the shipped 0.5 ms
/// the residual is below 1 % of the positive work (measured: vasti 0.11 %, rectus femoris
/// 0.62 %), and it is a discretisation error: halving the step halves it (first order).
#[test]
fn musculotendon_work_is_ce_work_less_the_energy_stored_in_the_tendon() {
    let m = model();
    let xml =
        knee::model::KNEE_ERGOMETER_XML.replace("timestep=\"0.0005\"", "timestep=\"0.00025\"");
    assert_ne!(xml, knee::model::KNEE_ERGOMETER_XML);
    let set = metab_muscle::umb03_eight().unwrap();
    let fine = KneeModel::from_xml_str(&xml, "dt/2", &set).unwrap();
    let (at_h, at_half) = (mtu_work_residuals(&m), mtu_work_residuals(&fine));
    for (i, mu) in m.muscles().iter().enumerate().take(2) {
        let ((r, positive), (r2, _)) = (at_h[i], at_half[i]);
        assert!(
            r.abs() < 1e-2 * positive && (r2 / r - 0.5).abs() < 0.1,
            "{}: residual {r:.4} J at dt, {r2:.4} J at dt/2 (positive work {positive:.2} J)",
            mu.name
        );
    }
}

#[test]
fn mechanical_energy_balance_closes_over_the_run() {
    let m = model();
    let run = recorded(&m, &shipped());
    let tr = run.trace.as_ref().unwrap();
    let n = tr.len() - 1;
    let work: f64 = tr[..n]
        .iter()
        .map(|r| r.mtu_work_j.iter().sum::<f64>() + r.brake_work_j + r.passive_work_j)
        .sum();
    let e = |r: &knee::sim::StepRecord| r.mech_energy_j + r.passive_potential_j;
    let de = e(&tr[n]) - e(&tr[0]);
    let positive: f64 = tr[..n]
        .iter()
        .map(|r| r.mtu_work_j.iter().map(|w| w.max(0.0)).sum::<f64>())
        .sum();
    // semi-implicit Euler and the soft rod constraint: a residual below 0.5 % of the
    // muscles' positive work
    assert!(
        (work - de).abs() < 5e-3 * positive,
        "works {work:.4} J vs dE {de:.4} J (positive muscle work {positive:.1} J)"
    );
    // the brake dissipates, the passive knee moment stores and returns (and damps a little)
    assert!(run.cycles.iter().all(|c| c.brake_work_j < 0.0));
}

/// S scales the heat rate h (W/kg) to S·h, but the resting floor F = 1 W/kg applies after
/// S: per instant max(1.5·h, F) against max(h, F). So over a cycle of duration T the
/// aerobic heat lies between the anaerobic heat and 1.5 times it, at most 0.5·F·m·T below
/// the latter (where a relaxed muscle sits at the floor under both), and the work is the
/// same (the motion does not depend on S).
#[test]
fn s_changes_the_energy_not_the_motion() {
    const FLOOR_W_PER_KG: f64 = 1.0;
    let m = model();
    let run = recorded(&m, &shipped());
    for c in &run.cycles {
        for i in [VASTI, RECTUS_FEMORIS] {
            let mc = &c.muscles[i];
            let heat = |e: &knee::sim::EnergyTotals| e.total_j - e.work_j;
            let (aerobic, anaerobic) = (heat(&mc.aerobic), heat(&mc.anaerobic));
            let floor_j = FLOOR_W_PER_KG * m.muscles()[i].params.mass_kg() * c.duration_s;
            let gap = 1.5 * anaerobic - aerobic;
            assert!(
                aerobic > anaerobic && gap >= -1e-9 * aerobic && gap <= 0.5 * floor_j,
                "heat S = 1.5 {aerobic} J vs S = 1.0 {anaerobic} J (floor {floor_j} J)"
            );
            assert_eq!(mc.aerobic.work_j, mc.anaerobic.work_j);
        }
    }
    // and a run is deterministic
    let again = recorded(&m, &shipped());
    assert_eq!(run.cycles, again.cycles);
}

#[test]
fn the_brake_dissipates_the_target_power_at_60_rpm() {
    let m = model();
    let p = KneeProtocol::default();
    let tau = p.brake_torque_nm(&m);
    assert!((tau * 2.0 * PI / m.quadriceps_mass_kg() - 30.7).abs() < 1e-12);
    let r = knee::run(&m, &p).unwrap();
    // constant torque: power scales with the rate
    assert!(
        rel(r.brake_power_w_per_kg, 30.7 * r.cycle_hz) < 2e-3,
        "{}",
        r.brake_power_w_per_kg
    );
}

#[test]
fn halving_the_timestep_changes_the_result_little() {
    let xml =
        knee::model::KNEE_ERGOMETER_XML.replace("timestep=\"0.0005\"", "timestep=\"0.00025\"");
    assert_ne!(xml, knee::model::KNEE_ERGOMETER_XML);
    let set = metab_muscle::umb03_eight().unwrap();
    let fine = KneeModel::from_xml_str(&xml, "dt/2", &set).unwrap();
    let p = KneeProtocol::default();
    let a = knee::run(&model(), &p).unwrap();
    let b = knee::run(&fine, &p).unwrap();
    eprintln!("dt: {a:?}\ndt/2: {b:?}");
    assert!(
        (a.cycle_hz - b.cycle_hz).abs() < 2e-3,
        "{} {}",
        a.cycle_hz,
        b.cycle_hz
    );
    for (x, y) in [
        (a.work_rate_w_per_kg, b.work_rate_w_per_kg),
        (a.rate_anaerobic_w_per_kg, b.rate_anaerobic_w_per_kg),
        (a.rate_aerobic_w_per_kg, b.rate_aerobic_w_per_kg),
    ] {
        assert!(rel(x, y) < 0.01, "dt {x} vs dt/2 {y}");
    }
}

// ---- search ----

#[test]
fn search_lowers_the_objective_from_a_perturbed_start() {
    let m = model();
    let p = KneeProtocol::default();
    let mut start = shipped();
    start.vasti.amplitude -= 0.08;
    start.vasti.offset = (start.vasti.offset + 0.03).rem_euclid(1.0);
    let spec = p.run_spec(&m);
    let before = {
        let run = knee::simulate(&m, &start, &spec).unwrap();
        search::objective(&knee::metrics(&m, &run.cycles[2]), 1.0, 30.7)
    };
    let s = search::SearchSpec {
        max_iters: 40,
        restarts: 0,
        ..Default::default()
    };
    let r = search::search(&m, &start, &spec, 3, 1.0, 30.7, &s).unwrap();
    assert!(r.cost < 0.5 * before, "objective {before} -> {}", r.cost);
    assert!(r.simulations > 40);
}

// ---- bad input ----

#[test]
fn bad_inputs_are_typed_errors() {
    let m = model();
    let spec = KneeProtocol::default().run_spec(&m);
    let mut e = shipped();
    e.vasti.amplitude = 1.5;
    assert!(matches!(
        knee::simulate(&m, &e, &spec),
        Err(KneeError::Protocol {
            field: "vasti.amplitude",
            ..
        })
    ));
    // no excitation: the flywheel runs down against the brake
    let mut idle = shipped();
    idle.vasti.amplitude = 0.0;
    idle.rectus_femoris.amplitude = 0.0;
    match knee::simulate(&m, &idle, &spec) {
        Err(KneeError::Stalled { completed, .. }) => assert!(completed > 1.0 && completed < 3.0),
        other => panic!("expected a stall, got {other:?}"),
    }
    let bad = RunSpec { cycles: 0, ..spec };
    assert!(matches!(
        knee::simulate(&m, &shipped(), &bad),
        Err(KneeError::Protocol { .. })
    ));
    let set = metab_muscle::umb03_eight().unwrap();
    let xml = knee::model::KNEE_ERGOMETER_XML;
    let (a, b) = (
        xml.find("<equality>").unwrap(),
        xml.find("</equality>").unwrap(),
    );
    let no_connect = format!("{}{}", &xml[..a], &xml[b + "</equality>".len()..]);
    match KneeModel::from_xml_str(&no_connect, "no connect", &set) {
        Err(KneeError::Model { what, .. }) => assert!(what.contains("connect"), "{what}"),
        other => panic!("expected a model error, got {other:?}"),
    }
    let no_site = knee::model::KNEE_ERGOMETER_XML.replace("name=\"rod_end\"", "name=\"other\"");
    assert!(matches!(
        KneeModel::from_xml_str(&no_site, "no site", &set),
        Err(KneeError::Model { .. })
    ));
    assert!(matches!(
        KneeModel::from_xml_str("<mujoco", "garbage", &set),
        Err(KneeError::Model { .. })
    ));
}

// ---- the paper's targets ----

fn result() -> knee::KneeResult {
    knee::run(&model(), &KneeProtocol::default()).unwrap()
}

/// The protocol's rate: 1 Hz, ± 0.01 Hz.
#[test]
fn target_cycle_rate_is_1_hz() {
    let r = result();
    assert!(
        (r.cycle_hz - 1.0).abs() <= knee::RATE_TOLERANCE_HZ,
        "{} Hz",
        r.cycle_hz
    );
}

/// The protocol's power: 30.7 W/kg of quadriceps (paper's model 30.6), ± 0.3 W/kg.
#[test]
fn target_work_rate_is_30_7_w_per_kg() {
    let r = result();
    assert!(
        (r.work_rate_w_per_kg - 30.7).abs() <= knee::POWER_TOLERANCE_W_PER_KG,
        "{} W/kg",
        r.work_rate_w_per_kg
    );
}

/// Paper: "very little negative muscle work (< 1 W/kg)".
#[test]
fn target_negative_work_is_below_1_w_per_kg() {
    let r = result();
    assert!(
        r.negative_work_w_per_kg < knee::NEGATIVE_WORK_BOUND_W_PER_KG,
        "{} W/kg",
        r.negative_work_w_per_kg
    );
}

/// Paper 61.5 W/kg with S = 1.0 (subjects 57.9–67.4): within 5 % of the paper or the band.
#[test]
fn target_anaerobic_quadriceps_rate() {
    let r = result();
    let band = knee::rate_band(knee::PAPER_RATE_ANAEROBIC, knee::HUMAN_RATE_ANAEROBIC);
    assert!(
        band.contains(r.rate_anaerobic_w_per_kg),
        "{} W/kg, target {band}",
        r.rate_anaerobic_w_per_kg
    );
}

/// Paper 77.0 W/kg with S = 1.5 (subjects 78.1–81.8): within 5 % of the paper or the band.
#[test]
fn target_aerobic_quadriceps_rate() {
    let r = result();
    let band = knee::rate_band(knee::PAPER_RATE_AEROBIC, knee::HUMAN_RATE_AEROBIC);
    assert!(
        band.contains(r.rate_aerobic_w_per_kg),
        "{} W/kg, target {band}",
        r.rate_aerobic_w_per_kg
    );
}

#[test]
fn the_report_section_has_the_five_targets() {
    let p = KneeProtocol::default();
    let s = knee::section(&result(), &p);
    assert_eq!(s.rows.iter().filter(|r| r.target.is_some()).count(), 5);
    assert!(s
        .rows
        .iter()
        .any(|r| r.quantity.contains("S = 1.5") && r.paper == "77.0 W/kg"));
}
