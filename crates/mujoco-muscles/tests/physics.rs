//! The adapter against MuJoCo's own muscle: fibre length, velocity, FISO and FCE from
//! mjData reproduce MuJoCo's actuator force; energy bookkeeping; the velocity basis.

mod common;

use common::{arm, arm_with_motor, models_dir, mujoco_fl, mujoco_fv};
use metab_energy::{EnergyModel, MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA};
use metab_mujoco_muscles::muscle::force_length_2_2_2;
use metab_mujoco_muscles::{EnergyMeter, MuscleFile, MuscleSet, VmaxBasis};
use mujoco22::Data;

fn arm_file() -> MuscleFile {
    MuscleFile::from_path(models_dir().join("arm-muscles.toml")).unwrap()
}

#[test]
fn fiso_fmax_act_is_mujocos_actuator_force_at_zero_velocity() {
    let model = arm();
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    let mut data = Data::new(&model).unwrap();
    let mut samples = Vec::new();
    let mut compared = 0;
    for i in 0..25 {
        let q_sh = (-45.0 + 155.0 * i as f64 / 24.0).to_radians();
        let q_el = (140.0 * ((i * 7) % 25) as f64 / 24.0).to_radians();
        data.qpos_mut().copy_from_slice(&[q_sh, q_el]);
        data.qvel_mut().fill(0.0);
        for (k, a) in data.act_mut().iter_mut().enumerate() {
            *a = 0.1 + 0.8 * ((i + 3 * k) % 10) as f64 / 9.0;
        }
        data.forward().unwrap();
        set.evaluate(&data, &mut samples).unwrap();
        for (m, s) in set.muscles().iter().zip(&samples) {
            let force = data.actuator_force()[m.id];
            let passive = m.passive_force(data.actuator_length()[m.id]);
            let act = data.act()[m.act_index];
            assert_eq!(s.state.vce, 0.0);
            assert_eq!(s.state.act, act);
            // Our FISO·FMAX·a is MuJoCo's active force.
            let active = s.state.fiso * m.f0 * act;
            assert!(
                (active - (passive - force)).abs() <= 1e-9 * (1.0 + force.abs()),
                "{}: FISO·F0·a = {active}, MuJoCo active force {}",
                m.name,
                passive - force
            );
            assert!((s.state.fce - active).abs() <= 1e-9 * (1.0 + active));
            // L0 and L as MuJoCo maps them: FISO is the documented curve at L.
            let l = s.state.lce / s.state.lce_opt;
            let fl = mujoco_fl(l, 0.5, 1.6);
            assert!((s.state.fiso - fl).abs() < 1e-12, "{}: {l}", m.name);
            assert!(
                (0.5..=1.6).contains(&l),
                "{}: L = {l} outside lmin..lmax",
                m.name
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 25 * 6);
}

#[test]
fn vce_and_vmax_give_mujocos_force_velocity_curve() {
    let model = arm();
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    let mut data = Data::new(&model).unwrap();
    let mut samples = Vec::new();
    let mut zero_force_seen = false;
    for (i, &(w_sh, w_el)) in [(-8.0, 3.0), (4.0, -12.0), (20.0, 20.0), (-30.0, -1.0)]
        .iter()
        .enumerate()
    {
        data.qpos_mut()
            .copy_from_slice(&[0.4 + 0.1 * i as f64, 1.0]);
        data.qvel_mut().copy_from_slice(&[w_sh, w_el]);
        data.act_mut().fill(0.7);
        data.forward().unwrap();
        set.evaluate(&data, &mut samples).unwrap();
        for (m, s) in set.muscles().iter().zip(&samples) {
            assert_eq!(s.state.vce, data.actuator_velocity()[m.id]);
            // V = VCE / (L0·vmax): MuJoCo's force is −F0·FL·FV(V)·a + passive.
            let v = s.state.vce / (s.state.lce_opt * m.vmax);
            let expect = -m.f0 * s.state.fiso * mujoco_fv(v, 1.2) * 0.7
                + m.passive_force(data.actuator_length()[m.id]);
            let force = data.actuator_force()[m.id];
            assert!(
                (force - expect).abs() <= 1e-9 * (1.0 + force.abs()),
                "{}: V {v}: {force} vs {expect}",
                m.name
            );
            if v <= -1.0 {
                zero_force_seen = true;
                assert!(
                    s.state.fce.abs() < 1e-9,
                    "beyond vmax the active force is 0"
                );
            }
        }
    }
    assert!(zero_force_seen, "a case shortens faster than vmax·L0");
}

#[test]
fn masses_follow_the_file_and_umb03s_formula() {
    let model = arm();
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    let by = |n: &str| set.muscles().iter().find(|m| m.name == n).unwrap();
    let m = by("elbow_flexor");
    assert_eq!(m.mass_kg, 0.12);
    let m = by("biarticular_flexor");
    let expect = m.f0 / 0.3e6 * MUSCLE_DENSITY_KG_PER_M3 * m.l0;
    assert!((m.mass_kg - expect).abs() < 1e-12);
    let m = by("shoulder_flexor");
    let expect = m.f0 / SPECIFIC_TENSION_PA * MUSCLE_DENSITY_KG_PER_M3 * m.l0;
    assert!((m.mass_kg - expect).abs() < 1e-12);
    assert_eq!(m.f0, 800.0);
    // F0 = scale / acc0 for the muscles with force < 0 (the default).
    let m = by("biarticular_extensor");
    let id = m.id;
    assert!((m.f0 - 200.0 / model.actuator_acc0(id).unwrap()).abs() < 1e-9);
    // L0 = lengthrange width / range width (0.75 to 1.05).
    for m in set.muscles() {
        let [lo, hi] = model.actuator_lengthrange(m.id).unwrap();
        assert!((m.l0 - (hi - lo) / 0.3).abs() < 1e-12, "{}", m.name);
    }
}

#[test]
fn the_meter_integrates_rates_with_the_activation_mujoco_used() {
    let model = arm();
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    let mut meter = EnergyMeter::new(set);
    let mut data = Data::new(&model).unwrap();
    let dt = model.timestep();
    let mut by_hand = vec![0.0; 6];
    for step in 0..300 {
        let t = data.time();
        for (k, c) in data.ctrl_mut().iter_mut().enumerate() {
            *c = (0.5 + 0.5 * (6.0 * t + k as f64).sin()).clamp(0.0, 1.0);
        }
        let act_before = data.act().to_vec();
        let ctrl = data.ctrl().to_vec();
        let watts = meter.step(&mut data).unwrap();
        let samples = meter.samples();
        let sum: f64 = samples.iter().map(|s| s.power_w).sum();
        assert_eq!(watts, sum);
        for (k, (m, s)) in meter.set().muscles().iter().zip(samples).enumerate() {
            assert_eq!(s.state.act, act_before[m.act_index], "step {step}");
            assert_eq!(s.state.stim, ctrl[m.id]);
            let r = s.rates;
            assert_eq!(
                r.total,
                r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate
            );
            assert_eq!(s.power_w, r.total * m.mass_kg);
            by_hand[k] += s.power_w * dt;
        }
    }
    let summary = meter.summary();
    assert_eq!(summary.steps, 300);
    assert!((summary.duration_s - 300.0 * dt).abs() < 1e-12);
    for (m, e) in summary.muscles.iter().zip(&by_hand) {
        assert!((m.total_j - e).abs() < 1e-9 * (1.0 + e.abs()), "{}", m.name);
        let parts = m.activation_j + m.maintenance_j + m.sl_j + m.work_j;
        assert!((parts - m.total_j).abs() < 1e-9 * (1.0 + m.total_j.abs()));
        assert_eq!(m.clamped_steps, 0, "the arm stays within lmin..lmax");
    }
    let total: f64 = by_hand.iter().sum();
    assert!((summary.total_j - total).abs() < 1e-9 * total);
    assert!((summary.mean_power_w - total / summary.duration_s).abs() < 1e-9 * total);
}

#[test]
fn the_vmax_basis_scales_shortening_heat_by_12_over_vmax_and_nothing_else() {
    let model = arm();
    let mut file = arm_file();
    file.energy.aerobic_factor = 1.0;
    let muscle_basis = MuscleSet::new(&model, &file).unwrap();
    file.adapter.vmax_basis = VmaxBasis::Umb03;
    let umb03_basis = MuscleSet::new(&model, &file).unwrap();
    assert!(muscle_basis.muscles().iter().all(|m| m.vmax_ft == 1.5));
    assert!(umb03_basis.muscles().iter().all(|m| m.vmax_ft == 12.0));
    let mut data = Data::new(&model).unwrap();
    data.qpos_mut().copy_from_slice(&[0.3, 0.8]);
    // Slow enough that no muscle passes ṼMAX_ST = vmax/2.5 = 0.6 L0/s (the ST cap).
    data.qvel_mut().copy_from_slice(&[1.5, -1.0]);
    data.act_mut().fill(0.9);
    data.ctrl_mut().fill(1.0);
    data.forward().unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    muscle_basis.evaluate(&data, &mut a).unwrap();
    umb03_basis.evaluate(&data, &mut b).unwrap();
    for (m, (x, y)) in muscle_basis.muscles().iter().zip(a.iter().zip(&b)) {
        let v = x.state.vce / x.state.lce_opt;
        assert!(v.abs() < 0.6 && v != 0.0, "{}: {v}", m.name);
        assert!(
            (x.rates.sl_heat / y.rates.sl_heat - 8.0).abs() < 1e-9,
            "{}: {} vs {}",
            m.name,
            x.rates.sl_heat,
            y.rates.sl_heat
        );
        assert_eq!(x.rates.activation_heat, y.rates.activation_heat);
        assert_eq!(x.rates.maintenance_heat, y.rates.maintenance_heat);
        assert_eq!(x.rates.work_rate, y.rates.work_rate);
    }
    // BHARGAVA04 does not depend on the basis.
    file.energy.model = EnergyModel::BHARGAVA04;
    let b_umb03 = MuscleSet::new(&model, &file).unwrap();
    file.adapter.vmax_basis = VmaxBasis::MuscleModel;
    let b_muscle = MuscleSet::new(&model, &file).unwrap();
    b_umb03.evaluate(&data, &mut a).unwrap();
    b_muscle.evaluate(&data, &mut b).unwrap();
    assert_eq!(a, b);
}

/// BHARGAVA04's α takes MuJoCo's passive force with the active one (OpenSim's convention):
/// each sample's FPE is MuJoCo's passive force, and over poses where it acts the
/// shortening heat is that of FCE + FPE, not of FCE alone.
#[test]
fn bhargava04_alpha_takes_mujocos_passive_force() {
    let model = arm();
    let mut file = arm_file();
    file.energy.model = EnergyModel::BHARGAVA04;
    let set = MuscleSet::new(&model, &file).unwrap();
    let mut data = Data::new(&model).unwrap();
    let mut samples = Vec::new();
    let mut with_passive = 0;
    for i in 0..25 {
        let q_sh = (-45.0 + 155.0 * i as f64 / 24.0).to_radians();
        let q_el = (140.0 * ((i * 7) % 25) as f64 / 24.0).to_radians();
        data.qpos_mut().copy_from_slice(&[q_sh, q_el]);
        data.qvel_mut()
            .copy_from_slice(&[if i % 2 == 0 { 3.0 } else { -3.0 }, -2.0]);
        data.act_mut().fill(0.6);
        data.forward().unwrap();
        set.evaluate(&data, &mut samples).unwrap();
        for (m, s) in set.muscles().iter().zip(&samples) {
            let passive = -m.passive_force(data.actuator_length()[m.id]);
            assert!(
                (s.state.fpe - passive).abs() <= 1e-12 * (1.0 + passive),
                "{}: FPE {} vs MuJoCo's {passive}",
                m.name,
                s.state.fpe
            );
            let e = m.mapping().energy();
            assert_eq!(s.rates, e.rates(&s.state));
            let active_only = e.rates(&metab_energy::MuscleState {
                fpe: 0.0,
                ..s.state
            });
            if s.state.fpe > 1.0 && s.state.vce < -1e-3 {
                // α = 0.25·(FCE + FPE): the difference is 0.25·FPE·|VCE| per kg.
                let mass = s.power_w / s.rates.total;
                let extra = 0.25 * s.state.fpe * -s.state.vce / mass;
                assert!(
                    (s.rates.sl_heat - active_only.sl_heat - extra).abs() <= 1e-9 * extra,
                    "{}: {} - {} vs {extra}",
                    m.name,
                    s.rates.sl_heat,
                    active_only.sl_heat
                );
                with_passive += 1;
            }
            assert_eq!(s.rates.work_rate, active_only.work_rate);
        }
    }
    assert!(
        with_passive >= 5,
        "{with_passive} shortening samples under passive force"
    );
}

#[test]
fn other_actuators_are_left_out_and_activations_indexed_past_them() {
    let model = arm_with_motor();
    assert_eq!((model.nu(), model.na()), (7, 6));
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    assert_eq!(set.other_actuators(), ["wrist_motor"]);
    assert_eq!(set.muscles().len(), 6);
    for (k, m) in set.muscles().iter().enumerate() {
        assert_eq!((m.id, m.act_index), (k + 1, k));
    }
    let mut data = Data::new(&model).unwrap();
    for (k, a) in data.act_mut().iter_mut().enumerate() {
        *a = 0.1 * (k + 1) as f64;
    }
    data.forward().unwrap();
    let mut s = Vec::new();
    set.evaluate(&data, &mut s).unwrap();
    for (k, x) in s.iter().enumerate() {
        assert_eq!(x.state.act, 0.1 * (k + 1) as f64);
    }
}

#[test]
fn every_model_runs_the_arm_and_differs_where_it_should() {
    let model = arm();
    let mut totals = Vec::new();
    for m in [
        EnergyModel::Umb03,
        EnergyModel::Umb10,
        EnergyModel::Uchida16,
        EnergyModel::BHARGAVA04,
    ] {
        let mut file = arm_file();
        file.energy.model = m;
        let mut meter = EnergyMeter::new(MuscleSet::new(&model, &file).unwrap());
        let mut data = Data::new(&model).unwrap();
        for _ in 0..500 {
            let t = data.time();
            for (k, c) in data.ctrl_mut().iter_mut().enumerate() {
                let s = (2.0 * std::f64::consts::PI * t).sin();
                *c = 0.05 + 0.6 * if k % 2 == 0 { s } else { -s }.max(0.0);
            }
            meter.step(&mut data).unwrap();
            if m == EnergyModel::Uchida16 {
                assert!(meter.samples().iter().all(|s| s.rates.total >= -1e-9));
            }
        }
        let s = meter.summary();
        assert_eq!(s.model, m.name());
        totals.push(s.total_j);
    }
    assert!(
        totals.iter().all(|t| t.is_finite() && *t > 0.0),
        "{totals:?}"
    );
    // UMB10's lengthening heat is 13 times smaller than UMB03's: less energy.
    assert!(totals[1] < totals[0], "{totals:?}");
}

#[test]
fn the_curves_are_mujocos_own_including_its_negative_branch() {
    let model = arm();
    let set = MuscleSet::new(&model, &arm_file()).unwrap();
    for m in set.muscles() {
        let [lo, hi] = model.actuator_lengthrange(m.id).unwrap();
        for k in 0..=400 {
            // From well below lmin to beyond lmax (L from about 0 to 2).
            let len = lo - 2.5 * (hi - lo) + 7.0 * (hi - lo) * k as f64 / 400.0;
            let fl_mujoco = -m.mujoco_gain(len, 0.0) / m.f0;
            let fl = m.force_length(len);
            assert!(
                (fl - fl_mujoco).abs() < 1e-12,
                "{} len {len}: {fl} vs {fl_mujoco}",
                m.name
            );
            let l = m.normalised_length(len);
            assert!((force_length_2_2_2(l, 0.5, 1.6) - fl_mujoco).abs() < 1e-12);
            let p = m.passive_force(len);
            let p_mujoco = m.mujoco_bias(len);
            assert!(
                (p - p_mujoco).abs() < 1e-9 * (1.0 + p.abs()),
                "{}: {p} vs {p_mujoco}",
                m.name
            );
        }
        // MuJoCo 2.2.2's curve is negative below lmin = 0.5.
        let below = m.actuator_length_at(0.3);
        assert!(m.force_length(below) < 0.0);
    }
}

#[test]
fn below_lmin_mujoco_pushes_and_the_adapter_clamps_and_counts_it() {
    let xml = r#"
<mujoco>
  <size njmax="10" nconmax="2" nstack="2000"/>
  <option timestep="0.002" gravity="0 0 0"/>
  <worldbody><body>
    <joint name="slide" type="slide" axis="1 0 0" range="-0.05 0.05" limited="true"/>
    <geom type="sphere" size="0.02" mass="0.5"/>
  </body></worldbody>
  <actuator><muscle name="pull" joint="slide" force="200" lengthrange="-0.05 0.05"/></actuator>
</mujoco>"#;
    let model = std::sync::Arc::new(mujoco22::Model::from_xml_str(xml).unwrap());
    let set = MuscleSet::new(&model, &MuscleFile::defaults()).unwrap();
    let mut data = Data::new(&model).unwrap();
    // Far outside the joint range: L = 0.75 + (−0.2 + 0.05)/(0.1/0.3) = 0.3 < lmin.
    data.qpos_mut()[0] = -0.2;
    data.act_mut()[0] = 0.5;
    data.forward().unwrap();
    assert!(data.actuator_force()[0] > 0.0, "MuJoCo 2.2.2 pushes here");
    let mut s = Vec::new();
    set.evaluate(&data, &mut s).unwrap();
    assert!((s[0].state.lce / s[0].state.lce_opt - 0.3).abs() < 1e-12);
    assert_eq!((s[0].state.fiso, s[0].state.fce), (0.0, 0.0));
    assert!(s[0].clamped);
    s[0].state.validate().unwrap();
    let mut meter = EnergyMeter::new(set);
    meter.step(&mut data).unwrap();
    assert_eq!(meter.summary().muscles[0].clamped_steps, 1);
}
