#![allow(clippy::needless_range_loop)]
//! Physics tests of the gait model on MuJoCo: model structure, muscle directions, energy
//! and momentum balance, timestep convergence, symmetry, calibration target.

use std::sync::Arc;

use metab_gait::calibration::{format_table, operating_ranges, FISO_TARGET};
use metab_gait::names::{muscle_name, MUSCLE_GROUPS, NQ, N_MUSCLES};
use metab_gait::physics::PhysicsModel;
use metab_gait::{
    mirror, simulate, GaitModel, GaitOptions, GaitSim, SimOptions, StepParams, DEFAULT_MODEL_PATH,
};

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/walk-example.json"
);

fn model() -> GaitModel {
    GaitModel::load_default().expect("model loads")
}

/// gait2d reference moment arms d (hip, knee, ankle) per group, gait2d-parameters.json.
const D: [[f64; 3]; 8] = [
    [0.05, 0.0, 0.0],
    [-0.062, 0.0, 0.0],
    [-0.072, -0.034, 0.0],
    [0.034, 0.05, 0.0],
    [0.0, 0.042, 0.0],
    [0.0, -0.02, -0.053],
    [0.0, 0.0, -0.053],
    [0.0, 0.0, 0.037],
];

#[test]
fn segment_inertias_and_masses_are_the_reference_values() {
    let m = model();
    let inertia = m.physics().inertia();
    let want_i = [3.177718213, 0.1521750619, 0.06236534463, 0.01836744174];
    let want_m = [50.85, 7.5, 3.4875, 1.0875];
    for (b, k) in [(0, 0), (1, 1), (2, 2), (3, 3), (4, 1), (5, 2), (6, 3)] {
        assert!(
            (inertia.iy[b] - want_i[k]).abs() < 1e-6,
            "body {b}: {}",
            inertia.iy[b]
        );
        assert!((inertia.mass[b] - want_m[k]).abs() < 1e-12);
    }
    assert!((m.body_mass_kg() - 75.0).abs() < 1e-9);
}

#[test]
fn muscle_force_produces_the_anatomical_moment() {
    // The MJCF alone: a positive ctrl (muscle force) gives qfrc_actuator = d·F, and the
    // tendon shortens when the joint moves in the muscle's direction (d = −∂L/∂q).
    let model = Arc::new(mujoco22::Model::from_xml_file(DEFAULT_MODEL_PATH).unwrap());
    let mut d = mujoco22::Data::new(&model).unwrap();
    for i in 0..N_MUSCLES {
        let want = D[i % 8];
        let leg = if i < 8 { 3 } else { 6 };
        let a = model.actuator_id(&muscle_name(i)).unwrap();
        d.ctrl_mut().fill(0.0);
        d.ctrl_mut()[a] = 1000.0;
        d.forward().unwrap();
        let qfrc = d.qfrc_actuator().to_vec();
        for j in 0..NQ {
            let expect = if (leg..leg + 3).contains(&j) {
                want[j - leg] * 1000.0
            } else {
                0.0
            };
            assert!(
                (qfrc[j] - expect).abs() < 1e-9,
                "{} dof {j}: {} vs {expect}",
                muscle_name(i),
                qfrc[j]
            );
        }
    }
    // and through the gait layer: the identified coefficients give the same moment arms
    let m = model_gait();
    for i in 0..N_MUSCLES {
        let leg = if i < 8 { 3 } else { 6 };
        for k in 0..3 {
            assert!((m.moment_arm(i, leg + k) - D[i % 8][k]).abs() < 1e-9);
        }
    }
    fn model_gait() -> GaitModel {
        GaitModel::load_default().unwrap()
    }
}

#[test]
fn path_offsets_are_the_reference_l0() {
    let m = model();
    let l0 = [0.248, 0.271, 0.383, 0.474, 0.271, 0.487, 0.284, 0.381];
    for i in 0..N_MUSCLES {
        assert!(
            (m.lmtu(i, &[0.0; NQ]) - l0[i % 8]).abs() < 1e-12,
            "{}",
            muscle_name(i)
        );
    }
}

/// A relative error of a first-order integrator, `err_at(dt)`, is at most `at_1ms` at
/// 1 ms and `at_2ms` at 2 ms, and shrinks from 2 to 1 to 0.5 ms.
fn assert_first_order(err_at: &dyn Fn(f64) -> f64, at_1ms: f64, at_2ms: f64) {
    let (e05, e1, e2) = (err_at(0.5e-3), err_at(1e-3), err_at(2e-3));
    assert!(e1 <= at_1ms, "1 ms: {e1}");
    assert!(e2 <= at_2ms, "2 ms: {e2}");
    assert!(
        e05 < e1 && e1 < e2,
        "error must shrink with dt: {e05} {e1} {e2}"
    );
}

fn example() -> StepParams {
    StepParams::from_path(EXAMPLE).unwrap()
}

/// The example excitations on the shipped model with `options`, at timestep `dt`.
fn run_example(dt: f64, options: GaitOptions, sim: &SimOptions) -> metab_gait::Outcome {
    let set = GaitModel::shipped_muscles().unwrap();
    let m = GaitModel::load_with_timestep(DEFAULT_MODEL_PATH, &set, options, dt).unwrap();
    simulate(&m, &example(), sim).unwrap()
}

/// The example excitations for 0.4 s (two heel strikes) at timestep `dt`.
fn example_run(dt: f64) -> metab_gait::Outcome {
    let opts = SimOptions {
        duration_s: Some(0.4),
        ..Default::default()
    };
    run_example(dt, GaitOptions::default(), &opts)
}

/// The work turned over in a run, J: Σ over the muscles of |`muscle_work`| plus |contact
/// work| and |passive work| (the scale of the energy balances' integration error).
fn turnover(
    o: &metab_gait::Outcome,
    muscle_work: impl Fn(&metab_gait::MuscleLedger) -> f64,
) -> f64 {
    o.ledger
        .muscles
        .iter()
        .map(|l| muscle_work(l).abs())
        .sum::<f64>()
        + o.contact_work_j.abs()
        + o.passive_work_j.abs()
}

#[test]
fn mechanical_energy_balance() {
    // Work of muscles (Σ F·(−ΔLMTU)), contact and passive moments = Δ(kinetic + gravity).
    // Semi-implicit Euler conserves this only to O(h), so the error is stated relative to
    // the work turned over (Σ|W|) over 0.4 s with two heel strikes: ≤ 1.5 % at dt = 1 ms,
    // ≤ 3 % at dt = 2 ms, and it must shrink with dt (first order).
    let err_at = |dt: f64| {
        let o = example_run(dt);
        let de = o.mechanical_energy_j[1] - o.mechanical_energy_j[0];
        let w = o.muscle_work_j + o.contact_work_j + o.passive_work_j;
        let turnover = turnover(&o, |l| l.mtu_work_j);
        let err = (de - w).abs();
        println!("dt {dt}: dE = {de:.3} J, work = {w:.3} J, |error| = {err:.3} J ({:.2} % of turnover {turnover:.1} J)", 100.0 * err / turnover);
        err / turnover
    };
    assert_first_order(&err_at, 0.015, 0.03);
}

#[test]
fn elastic_energy_closes_the_balance_of_ce_work() {
    // The CE's own work (Σ −FCE·VCE·h) and the contact work change kinetic +
    // gravitational + elastic (joint limits + tendons) energy, up to the joint-limit
    // damping (0.01 N·m·s/rad, negligible): the elastic store is what the musculotendon
    // and passive works differ by. Both integrators are first order, so the error is
    // stated on the work turned over and must shrink with dt; and the elastic store must
    // change over the run (it is not a constant).
    let err_at = |dt: f64| {
        let o = example_run(dt);
        let de = o.mechanical_energy_j[1] - o.mechanical_energy_j[0];
        let de_elastic = o.elastic_energy_j[1] - o.elastic_energy_j[0];
        let ce: f64 = o.ledger.muscles.iter().map(|l| l.ce_work_j).sum();
        let turnover = turnover(&o, |l| l.ce_work_j);
        let err = (de + de_elastic - (ce + o.contact_work_j)).abs();
        println!(
            "dt {dt}: dE = {de:.3} J, dE_elastic = {de_elastic:.3} J, CE work {ce:.3} J, contact {:.3} J: |error| {err:.3} J ({:.2} % of {turnover:.1} J)",
            o.contact_work_j,
            100.0 * err / turnover
        );
        assert!(de_elastic.abs() > 0.1, "{de_elastic}");
        err / turnover
    };
    assert_first_order(&err_at, 0.03, 0.05);
}

/// The example excitations for `duration` s at timestep `dt` with the given contact
/// damping and friction.
fn example_run_with_ground(dt: f64, duration: f64, cc: f64, mu: f64) -> metab_gait::Outcome {
    let mut o = GaitOptions::default();
    o.contact.cc = cc;
    o.contact.mu = mu;
    let opts = SimOptions {
        duration_s: Some(duration),
        stop_on_fall: false,
        ..Default::default()
    };
    run_example(dt, o, &opts)
}

#[test]
fn contact_work_is_the_ground_springs_release_plus_losses() {
    /// The lossless run: 0.1 s, in which the feet (sliding freely at μ = 0) are driven
    /// 18 J into the ground spring.
    const LOSSLESS_S: f64 = 0.1;
    // The contact work is what the ground's spring gives back (−ΔU, U = Σ kc·d⁴/4 + ...)
    // plus the work of its damping and friction, which can only take energy. So on the
    // example (two heel strikes in 0.4 s) W_contact + ΔU ≤ 0 at every timestep, and with
    // damping and friction off (cc = 0, μ = 0) the ground is a spring: W_contact = −ΔU up
    // to the first-order integration error, stated on the ground energy turned over and
    // shrinking with dt.
    for dt in [0.5e-3, 1e-3, 2e-3] {
        let o = example_run_with_ground(dt, 0.4, 0.85, 1.0);
        let du = o.ground_energy_j[1] - o.ground_energy_j[0];
        println!(
            "dt {dt}: contact work {:.3} J, ΔU_ground {du:.3} J, losses {:.3} J",
            o.contact_work_j,
            o.contact_work_j + du
        );
        assert!(o.contact_work_j + du < 0.0, "dt {dt}");
    }
    let err_at = |dt: f64| {
        let o = example_run_with_ground(dt, LOSSLESS_S, 0.0, 0.0);
        let du = o.ground_energy_j[1] - o.ground_energy_j[0];
        let turnover = o.ground_energy_j[0].max(o.ground_energy_j[1]).max(1.0);
        let err = (o.contact_work_j + du).abs();
        println!(
            "lossless ground, dt {dt}: contact work {:.4} J, ΔU {du:.4} J (U {:.3} → {:.3} J): |error| {err:.4} J",
            o.contact_work_j, o.ground_energy_j[0], o.ground_energy_j[1]
        );
        assert!(du > 10.0, "the store must fill: {du}");
        err / turnover
    };
    assert_first_order(&err_at, 0.05, 0.08);
}

#[test]
fn momentum_balance_with_contact_and_gravity_only() {
    // Muscles and passive moments are internal: ∫ΣF_contact dt − M·g·T·ẑ = Δ(M·v_com).
    let m = model();
    let p = example();
    let patterns = p.patterns().unwrap();
    let init = metab_gait::initial::initial_state(&m, &p.initial, &patterns, p.stim_floor).unwrap();
    let mut sim = GaitSim::new(&m, &init).unwrap();
    let h = m.timestep();
    let mass = m.body_mass_kg();
    let com_vel = |s: &GaitSim| -> [f64; 2] {
        // v_com from positions over a tiny step is not available; use the mass-weighted
        // Jacobian: the root slides move everything, so use momentum = M[0..2]·q̇
        let fr = s.body_frames();
        let inertia = s.model().physics().inertia();
        let mm = metab_gait::planar::mass_matrix(&fr, inertia);
        let v = s.state().qvel;
        [
            (0..NQ).map(|j| mm[j] * v[j]).sum::<f64>() / mass,
            (0..NQ).map(|j| mm[NQ + j] * v[j]).sum::<f64>() / mass,
        ]
    };
    let v0 = com_vel(&sim);
    let mut impulse = [0.0; 2];
    let mut stim = [0.0; N_MUSCLES];
    let n = 300;
    for k in 0..n {
        metab_gait::params::stim_at(
            &patterns,
            p.step_duration_s,
            p.stim_floor,
            k as f64 * h,
            &mut stim,
        );
        sim.step(&stim).unwrap();
        for f in sim.last_step().contact_force_n {
            impulse[0] += f[0] * h;
            impulse[1] += f[1] * h;
        }
    }
    let v1 = com_vel(&sim);
    let g = 9.81;
    let dpx = mass * (v1[0] - v0[0]);
    let dpz = mass * (v1[1] - v0[1]);
    let grav = mass * g * n as f64 * h;
    println!("impulse {impulse:?}, Δp [{dpx:.4}, {dpz:.4}], gravity {grav:.4}");
    // Semi-implicit Euler conserves momentum to O(h) (M(q) changes within a step): the
    // bound is 0.1 % of the impulses involved.
    let scale = impulse[0].abs() + impulse[1].abs() + grav;
    assert!(
        (impulse[0] - dpx).abs() < 1e-3 * scale,
        "x: {} vs {dpx}",
        impulse[0]
    );
    assert!(
        (impulse[1] - grav - dpz).abs() < 1e-3 * scale,
        "z: {} vs {dpz}",
        impulse[1] - grav
    );
}

#[test]
fn timestep_convergence_dt_vs_quarter() {
    // Same excitations at dt = 1 ms (the MJCF's) and dt/4: trajectory and ledger agree to
    // the stated bounds (printed for the report).
    let a = example_run(1e-3);
    let b = example_run(0.25e-3);
    let c = example_run(2e-3);
    let dq = |x: &metab_gait::Outcome, y: &metab_gait::Outcome| {
        (0..NQ)
            .map(|j| (x.final_state.qpos[j] - y.final_state.qpos[j]).abs())
            .fold(0.0, f64::max)
    };
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    println!(
        "final qpos max |diff|: 1 ms vs 0.25 ms {:.2e}, 2 ms vs 0.25 ms {:.2e}; metabolic energy {:.3} / {:.3} / {:.3} J (rel 1ms {:.2e}, 2ms {:.2e}); distance {:.4} / {:.4} / {:.4} m",
        dq(&a, &b), dq(&c, &b), c.metabolic_energy_j, a.metabolic_energy_j, b.metabolic_energy_j,
        rel(a.metabolic_energy_j, b.metabolic_energy_j), rel(c.metabolic_energy_j, b.metabolic_energy_j),
        c.distance_m, a.distance_m, b.distance_m
    );
    assert!(
        dq(&a, &b) < 0.05,
        "1 ms trajectory differs by {}",
        dq(&a, &b)
    );
    assert!(rel(a.metabolic_energy_j, b.metabolic_energy_j) < 0.02);
    assert!((a.distance_m - b.distance_m).abs() < 0.01);
}

#[test]
fn mirror_is_an_involution_and_swaps_sides() {
    let m = model();
    let o = simulate(
        &m,
        &example(),
        &SimOptions {
            duration_s: Some(0.05),
            ..Default::default()
        },
    )
    .unwrap();
    let s = o.final_state;
    let mm = mirror(&s);
    assert_eq!(mirror(&mm), s);
    assert_eq!(mm.qpos[3], s.qpos[6]);
    assert_eq!(mm.qvel[8], s.qvel[5]);
    assert_eq!(mm.act[0], s.act[8]);
    assert_eq!(mm.lce[15], s.lce[7]);
}

#[test]
fn symmetric_start_and_excitation_stay_symmetric() {
    // Both legs in the same pose, same excitations: left and right stay equal.
    let m = model();
    let mut p = example();
    for g in MUSCLE_GROUPS {
        let r = p.excitations[&format!("{g}_r")];
        p.excitations.insert(format!("{g}_l"), r);
    }
    let mut q = [0.0; NQ];
    q[1] = 0.94;
    p.initial.qpos = Some(q);
    p.initial.qvel = Some([0.0; NQ]);
    let o = simulate(
        &m,
        &p,
        &SimOptions {
            duration_s: Some(0.2),
            stop_on_fall: false,
            ..Default::default()
        },
    )
    .unwrap();
    let s = o.final_state;
    for k in 0..3 {
        assert!(
            (s.qpos[3 + k] - s.qpos[6 + k]).abs() < 1e-9,
            "{k}: {} vs {}",
            s.qpos[3 + k],
            s.qpos[6 + k]
        );
    }
    for i in 0..8 {
        assert!((s.act[i] - s.act[i + 8]).abs() < 1e-12);
    }
}

#[test]
fn simulation_is_deterministic_and_ledger_sums() {
    let m = model();
    let p = example();
    let o1 = simulate(
        &m,
        &p,
        &SimOptions {
            duration_s: Some(0.2),
            ..Default::default()
        },
    )
    .unwrap();
    let o2 = simulate(
        &m,
        &p,
        &SimOptions {
            duration_s: Some(0.2),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(o1, o2);
    // components sum to the totals; whole body = muscles + 1.2 W/kg·non-muscle mass·t
    let muscles: f64 = o1.muscles.iter().map(|r| r.energy.total_j).sum();
    assert!((o1.metabolic_energy_j - muscles - o1.non_muscle_energy_j).abs() < 1e-9);
    let nm = 1.2 * (75.0 - m.total_muscle_mass_kg()) * o1.duration_s;
    assert!((o1.non_muscle_energy_j - nm).abs() < 1e-6 * nm);
    for r in &o1.muscles {
        let e = r.energy;
        let parts = e.activation_heat_j + e.maintenance_heat_j + e.sl_heat_j + e.ce_work_j;
        // the resting floor can only add heat
        assert!(
            e.total_j >= parts - 1e-9,
            "{}: {} < {}",
            r.name,
            e.total_j,
            parts
        );
    }
    assert!(
        (o1.metabolic_rate_w_per_kg - o1.metabolic_energy_j / (75.0 * o1.duration_s)).abs() < 1e-12
    );
}

#[test]
fn calibration_target_every_muscle_reaches_fiso_half() {
    let m = model();
    let rows = operating_ranges(&m).unwrap();
    println!("{}", format_table(&rows));
    for r in &rows {
        assert!(
            r.fiso_max_slack >= FISO_TARGET && r.fiso_max_isometric >= FISO_TARGET,
            "{} reaches FISO {:.2} (slack) / {:.2} (isometric)",
            r.muscle,
            r.fiso_max_slack,
            r.fiso_max_isometric
        );
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    assert!(matches!(
        GaitModel::load(
            "/nonexistent/model.xml",
            &GaitModel::shipped_muscles().unwrap(),
            GaitOptions::default()
        ),
        Err(metab_gait::GaitError::Model { .. })
    ));
    let m = model();
    let mut p = example();
    p.excitations.get_mut("soleus_r").unwrap().amplitudes[0] = 2.0;
    assert!(simulate(&m, &p, &SimOptions::default()).is_err());
    assert!(simulate(
        &m,
        &example(),
        &SimOptions {
            duration_s: Some(-1.0),
            ..Default::default()
        }
    )
    .is_err());
}

#[test]
fn muscle_paths_in_rust_match_mujoco_tendons_and_actuators() {
    // The gait layer steps gait2d.xml compiled without its tendons and actuators and
    // applies the muscle paths itself; stepping the MJCF as written (muscle forces as
    // actuator controls, lengths from MuJoCo's tendons) gives the same walk.
    use metab_gait::mj::MjPhysics;
    let rust = model();
    assert!(rust.physics().paths_in_rust());
    let compiled = Arc::new(mujoco22::Model::from_xml_file(DEFAULT_MODEL_PATH).unwrap());
    let physics = MjPhysics::from_model(compiled, "gait2d.xml as written".into()).unwrap();
    assert!(!physics.paths_in_rust());
    let mjcf = GaitModel::new(
        physics,
        &GaitModel::shipped_muscles().unwrap(),
        GaitOptions::default(),
    )
    .unwrap();
    let opts = SimOptions {
        duration_s: Some(0.3),
        ..Default::default()
    };
    let a = simulate(&rust, &example(), &opts).unwrap();
    let b = simulate(&mjcf, &example(), &opts).unwrap();
    let dq = (0..NQ)
        .map(|j| (a.final_state.qpos[j] - b.final_state.qpos[j]).abs())
        .fold(0.0, f64::max);
    let de = (a.metabolic_energy_j - b.metabolic_energy_j).abs() / b.metabolic_energy_j;
    println!("Rust paths vs MuJoCo tendons over 0.3 s: max |Δq| {dq:.1e}, metabolic energy {de:.1e} relative");
    assert!(dq < 1e-9, "{dq}");
    assert!(de < 1e-9, "{de}");
    assert_eq!(a.steps, b.steps);
}

/// Each contact kind needs its own model: the explicit law on the MuJoCo-contact model
/// would count the ground twice, and MuJoCo contacts need the heel/toe geoms.
#[test]
fn contact_kind_must_match_the_model() {
    use metab_gait::{ContactKind, MJCONTACT_MODEL_PATH};
    let muscles = GaitModel::shipped_muscles().unwrap();
    let explicit = GaitOptions::default();
    let mujoco = GaitOptions {
        contact_kind: ContactKind::Mujoco,
        ..GaitOptions::default()
    };
    let Err(err) = GaitModel::load(MJCONTACT_MODEL_PATH, &muscles, explicit) else {
        panic!("explicit law on the MuJoCo-contact model must be refused");
    };
    let err = err.to_string();
    assert!(err.contains("count the ground twice"), "{err}");
    let Err(err) = GaitModel::load(DEFAULT_MODEL_PATH, &muscles, mujoco) else {
        panic!("MuJoCo contacts without contact geoms must be refused");
    };
    let err = err.to_string();
    assert!(err.contains("no MuJoCo heel/toe contact geoms"), "{err}");
    let auto =
        GaitModel::load_matching_contact(MJCONTACT_MODEL_PATH, &muscles, explicit, None).unwrap();
    assert_eq!(auto.options().contact_kind, ContactKind::Mujoco);
    let auto =
        GaitModel::load_matching_contact(DEFAULT_MODEL_PATH, &muscles, mujoco, None).unwrap();
    assert_eq!(auto.options().contact_kind, ContactKind::Explicit);
}
