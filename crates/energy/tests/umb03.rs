//! Physics of the UMB03 energy model, checked against the spec's equations and numbers.

use metab_energy::heat::{alpha_l, alpha_s_ft, alpha_s_st, h_am_max};
use metab_energy::{
    muscle_mass_kg, rates, EnergyError, EnergyOptions, EnergyParams, HeatFloor, MuscleMass,
    MuscleState, SlowTwitchCap, WholeBody,
};

const LOPT: f64 = 0.08;

fn muscle(ft: f64) -> EnergyParams {
    EnergyParams::new(ft, MuscleMass::Kg(0.5)).unwrap()
}

fn state(stim: f64, act: f64, lrel: f64, v_rel: f64, fce: f64, fiso: f64) -> MuscleState {
    MuscleState {
        stim,
        act,
        lce: lrel * LOPT,
        lce_opt: LOPT,
        vce: v_rel * LOPT,
        fce,
        fiso,
        fpe: 0.0,
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn components_sum_to_total_over_a_grid() {
    for floor in [
        HeatFloor::TotalHeatAfterS,
        HeatFloor::ActivationMaintenanceBeforeS,
        HeatFloor::None,
    ] {
        let opts = EnergyOptions {
            heat_floor: floor,
            ..Default::default()
        };
        for ft in [0.0, 20.0, 65.0, 100.0] {
            for &stim in &[0.0, 0.02, 0.3, 1.0] {
                for &act in &[0.0, 0.01, 0.5, 1.0] {
                    for &v in &[-15.0, -5.0, -0.1, 0.0, 0.1, 4.0] {
                        for &l in &[0.6, 1.0, 1.3] {
                            let r = rates(&muscle(ft), &opts, &state(stim, act, l, v, 300.0, 0.7));
                            let sum =
                                r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate;
                            assert_eq!(r.total, sum);
                            assert!(r.heat() >= 0.0 && r.total.is_finite());
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn constants_match_the_spec() {
    assert!(close(h_am_max(20.0), 50.6, 1e-12));
    assert!(close(h_am_max(100.0), 153.0, 1e-12));
    let o = EnergyOptions::default();
    assert!(close(o.vmax_st(), 4.8, 1e-12));
    assert!(close(alpha_s_st(o.vmax_st()), 100.0 / 4.8, 1e-12));
    assert!(close(alpha_s_ft(o.vmax_ft), 12.75, 1e-12));
    assert!(close(
        alpha_l(alpha_s_st(o.vmax_st())),
        4.0 * 100.0 / 4.8,
        1e-12
    ));
}

#[test]
fn isometric_full_activation_heat_is_h_am_times_s() {
    for (ft, s) in [(20.0, 1.0), (65.0, 1.0), (20.0, 1.5), (50.0, 1.5)] {
        let o = EnergyOptions::default().with_aerobic_factor(s);
        let r = rates(&muscle(ft), &o, &state(1.0, 1.0, 1.0, 0.0, 1000.0, 1.0));
        assert!(close(r.heat(), h_am_max(ft) * s, 1e-12));
        assert!(close(
            r.activation_heat / r.maintenance_heat,
            0.4 / 0.6,
            1e-12
        ));
        assert_eq!(r.sl_heat, 0.0);
        assert_eq!(r.work_rate, 0.0);
    }
}

/// The spec's discriminating case: soleus, full activation, shortening at ṼMAX = 12.
#[test]
fn slow_twitch_cap_readings_are_told_apart() {
    let soleus = muscle(20.0);
    let st = state(1.0, 1.0, 1.0, -12.0, 0.0, 1.0);
    let heat = |cap| {
        let o = EnergyOptions {
            slow_twitch_cap: cap,
            ..EnergyOptions::anaerobic()
        };
        rates(&soleus, &o, &st).heat()
    };
    assert!(close(heat(SlowTwitchCap::BeforeWeighting), 161.2, 1e-12));
    assert!(close(
        heat(SlowTwitchCap::AfterWeighting),
        50.6 + 100.0 + 30.6,
        1e-12
    ));
    assert!(close(heat(SlowTwitchCap::None), 50.6 + 200.0 + 30.6, 1e-12));
    // Below ṼMAX_ST all three agree.
    let slow = state(1.0, 1.0, 1.0, -3.0, 0.0, 1.0);
    let o = |cap| EnergyOptions {
        slow_twitch_cap: cap,
        ..EnergyOptions::anaerobic()
    };
    let a = rates(&soleus, &o(SlowTwitchCap::BeforeWeighting), &slow).heat();
    let b = rates(&soleus, &o(SlowTwitchCap::None), &slow).heat();
    assert_eq!(a, b);
}

#[test]
fn shortening_and_lengthening_heat_follow_eqs_11_and_13() {
    let o = EnergyOptions::anaerobic();
    let rf = muscle(65.0);
    // Shortening at 2 LCEOPT/s, ACT = STIM = 0.5: A = 0.5, A_S = 0.25.
    let r = rates(&rf, &o, &state(0.5, 0.5, 1.0, -2.0, 0.0, 1.0));
    let expect = (0.35 * (100.0 / 4.8) * 2.0 + 0.65 * 12.75 * 2.0) * 0.25;
    assert!(close(r.sl_heat, expect, 1e-12));
    // Lengthening at 2 LCEOPT/s: scaled by A (not A²).
    let r = rates(&rf, &o, &state(0.5, 0.5, 1.0, 2.0, 0.0, 1.0));
    assert!(close(r.sl_heat, 4.0 * (100.0 / 4.8) * 2.0 * 0.5, 1e-12));
    // Continuous at Ṽ = 0 from both sides.
    let o = EnergyOptions::default();
    let m = |v| rates(&rf, &o, &state(0.8, 0.8, 1.0, v, 0.0, 1.0)).sl_heat;
    assert!(m(-1e-9).abs() < 1e-6 && m(1e-9).abs() < 1e-6 && m(0.0) == 0.0);
}

#[test]
fn activation_scaling_uses_stim_rising_and_mean_falling() {
    let o = EnergyOptions::anaerobic();
    let p = muscle(50.0);
    let h = h_am_max(50.0);
    // STIM > ACT: A = STIM.
    let r = rates(&p, &o, &state(0.8, 0.2, 1.0, 0.0, 0.0, 1.0));
    assert!(close(r.heat(), h * 0.8f64.powf(0.6), 1e-12));
    // STIM <= ACT: A = (STIM + ACT)/2.
    let r = rates(&p, &o, &state(0.2, 0.8, 1.0, 0.0, 0.0, 1.0));
    assert!(close(r.heat(), h * 0.5f64.powf(0.6), 1e-12));
    // Higher than linear at low activation (A^0.6 > A).
    let low = rates(&p, &o, &state(0.1, 0.1, 1.0, 0.0, 0.0, 1.0)).heat();
    assert!(low > 0.1 * h);
}

#[test]
fn fiso_scales_maintenance_and_sl_heat_only_beyond_optimum() {
    let o = EnergyOptions::anaerobic();
    let p = muscle(50.0);
    let short = rates(&p, &o, &state(1.0, 1.0, 0.8, -2.0, 0.0, 0.3));
    let opt = rates(&p, &o, &state(1.0, 1.0, 1.0, -2.0, 0.0, 0.3));
    assert_eq!(short, opt, "FISO must be ignored at LCE <= LCEOPT");
    let long = rates(&p, &o, &state(1.0, 1.0, 1.2, -2.0, 0.0, 0.3));
    assert!(close(long.activation_heat, opt.activation_heat, 1e-12));
    assert!(close(
        long.maintenance_heat,
        0.3 * opt.maintenance_heat,
        1e-12
    ));
    assert!(close(long.sl_heat, 0.3 * opt.sl_heat, 1e-12));
}

#[test]
fn aerobic_factor_scales_heat_not_work() {
    let p = muscle(35.0);
    let st = state(0.7, 0.6, 1.1, -1.5, 400.0, 0.9);
    let r1 = rates(&p, &EnergyOptions::anaerobic(), &st);
    let r15 = rates(&p, &EnergyOptions::aerobic(), &st);
    assert!(close(r15.heat(), 1.5 * r1.heat(), 1e-12));
    assert_eq!(r15.work_rate, r1.work_rate);
}

#[test]
fn work_rate_is_positive_shortening_negative_lengthening() {
    let p = EnergyParams::new(50.0, MuscleMass::Kg(2.0)).unwrap();
    let o = EnergyOptions::default();
    let r = rates(&p, &o, &state(1.0, 1.0, 1.0, -1.0, 1000.0, 1.0));
    assert!(close(r.work_rate, 1000.0 * LOPT / 2.0, 1e-12));
    let r = rates(&p, &o, &state(1.0, 1.0, 1.0, 1.0, 1000.0, 1.0));
    assert!(close(r.work_rate, -1000.0 * LOPT / 2.0, 1e-12));
    // A forced fast stretch at full activation: net energy negative (spec, Fig. 2).
    let r = rates(
        &p,
        &EnergyOptions::anaerobic(),
        &state(1.0, 1.0, 1.0, 3.0, 1500.0 * 25.0, 1.0),
    );
    assert!(r.total < 0.0);
}

#[test]
fn heat_floor_readings() {
    let p = muscle(50.0);
    let rest = state(0.0, 0.0, 1.0, 0.0, 0.0, 1.0);
    let with = |floor| {
        let o = EnergyOptions {
            heat_floor: floor,
            ..EnergyOptions::aerobic()
        };
        rates(&p, &o, &rest)
    };
    let total_after = with(HeatFloor::TotalHeatAfterS);
    assert!(close(total_after.heat(), 1.0, 1e-12));
    assert!(close(total_after.activation_heat, 0.4, 1e-12));
    let before = with(HeatFloor::ActivationMaintenanceBeforeS);
    assert!(close(before.heat(), 1.5, 1e-12));
    assert_eq!(with(HeatFloor::None).heat(), 0.0);
    // Above the floor, the readings agree.
    let active = state(0.5, 0.5, 1.0, -1.0, 0.0, 1.0);
    let o = |floor| EnergyOptions {
        heat_floor: floor,
        ..EnergyOptions::aerobic()
    };
    let a = rates(&p, &o(HeatFloor::TotalHeatAfterS), &active);
    let b = rates(&p, &o(HeatFloor::None), &active);
    assert_eq!(a, b);
    // The floor keeps the total heat at exactly the floor when it binds with some SL heat.
    let creep = state(0.0, 0.0005, 1.0, -0.5, 0.0, 1.0);
    let r = rates(&p, &o(HeatFloor::TotalHeatAfterS), &creep);
    assert!(close(r.heat(), 1.0, 1e-12) && r.sl_heat > 0.0);
}

#[test]
fn mass_from_fmax_follows_eqs_5_and_6() {
    let m = MuscleMass::from_fmax(3000.0, 0.055).resolve().unwrap();
    assert!(close(m, 3000.0 / 0.25e6 * 1059.7 * 0.055, 1e-12));
    assert_eq!(m, muscle_mass_kg(3000.0, 0.055, 0.25e6, 1059.7));
    let p = EnergyParams::new(20.0, MuscleMass::from_fmax(3000.0, 0.055)).unwrap();
    assert_eq!(p.mass_kg(), m);
}

#[test]
fn invalid_parameters_are_typed_errors() {
    let bad_ft = EnergyParams::new(101.0, MuscleMass::Kg(1.0)).unwrap_err();
    assert!(matches!(
        bad_ft,
        EnergyError::OutOfRange {
            field: "ft_percent",
            ..
        }
    ));
    let neg_ft = EnergyParams::new(-1.0, MuscleMass::Kg(1.0)).unwrap_err();
    assert!(matches!(
        neg_ft,
        EnergyError::OutOfRange {
            field: "ft_percent",
            ..
        }
    ));
    let nan = EnergyParams::new(f64::NAN, MuscleMass::Kg(1.0)).unwrap_err();
    assert!(matches!(
        nan,
        EnergyError::NotFinite {
            field: "ft_percent",
            ..
        }
    ));
    let m0 = EnergyParams::new(50.0, MuscleMass::Kg(0.0)).unwrap_err();
    assert!(matches!(
        m0,
        EnergyError::OutOfRange {
            field: "mass_kg",
            ..
        }
    ));
    let inf = EnergyParams::new(50.0, MuscleMass::from_fmax(f64::INFINITY, 0.1)).unwrap_err();
    assert!(matches!(
        inf,
        EnergyError::NotFinite {
            field: "fmax_n",
            ..
        }
    ));
    assert!(EnergyOptions {
        aerobic_factor: f64::NAN,
        ..Default::default()
    }
    .validate()
    .is_err());
    let st = MuscleState {
        stim: 1.2,
        ..state(0.5, 0.5, 1.0, 0.0, 0.0, 1.0)
    };
    assert!(matches!(
        st.validate(),
        Err(EnergyError::OutOfRange { field: "stim", .. })
    ));
    let msg = bad_ft.to_string();
    assert!(msg.contains("ft_percent") && msg.contains("101"), "{msg}");
}

#[test]
fn serde_validates_parameters() {
    let ok: EnergyParams = serde_json::from_str(r#"{"ft_percent": 20, "mass_kg": 0.3}"#).unwrap();
    assert_eq!(ok.ft_percent(), 20.0);
    let back: EnergyParams = serde_json::from_str(&serde_json::to_string(&ok).unwrap()).unwrap();
    assert_eq!(back, ok);
    let err = serde_json::from_str::<EnergyParams>(r#"{"ft_percent": 150, "mass_kg": 0.3}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("ft_percent"), "{err}");
    let opts: EnergyOptions = serde_json::from_str(
        r#"{"aerobic_factor": 1.0, "heat_floor": "activation_maintenance_before_s"}"#,
    )
    .unwrap();
    assert_eq!(opts.heat_floor, HeatFloor::ActivationMaintenanceBeforeS);
    assert_eq!(opts.vmax_ft, 12.0);
}

#[test]
fn whole_body_sum_and_cost_of_transport() {
    let body = WholeBody::default();
    // 16 muscles of 0.5 kg at 20 W/kg: 160 W + 1.2·(75 − 8).
    let w = body.rate_w(16.0 * 0.5 * 20.0, 8.0);
    assert!(close(w, 160.0 + 1.2 * 67.0, 1e-12));
    assert!(close(
        body.cost_of_transport(w * 10.0, 12.0),
        w * 10.0 / (75.0 * 12.0),
        1e-12
    ));
    assert_eq!(body.cost_of_transport(1.0, 0.0), f64::INFINITY);
    assert!(body.validate(80.0).is_err());
    assert!(body.validate(20.0).is_ok());
}

#[test]
fn heat_rises_with_shortening_speed_and_fast_twitch_fraction() {
    let o = EnergyOptions::anaerobic();
    let mut prev = 0.0;
    for i in 0..=24 {
        let v = -0.5 * i as f64;
        let h = rates(&muscle(50.0), &o, &state(1.0, 1.0, 1.0, v, 0.0, 1.0)).heat();
        assert!(h >= prev);
        prev = h;
    }
    let st = state(1.0, 1.0, 1.0, -3.0, 0.0, 1.0);
    let h20 = rates(&muscle(20.0), &o, &st).heat();
    let h65 = rates(&muscle(65.0), &o, &st).heat();
    assert!(h65 > h20);
}

#[test]
fn compiled_model_equals_one_off_rates_and_validates_options() {
    use metab_energy::MuscleEnergy;
    let p = muscle(45.0);
    let o = EnergyOptions::default();
    let m = MuscleEnergy::new(&p, &o).unwrap();
    for &v in &[-6.0, -0.5, 0.0, 0.7] {
        let st = state(0.4, 0.6, 1.15, v, 250.0, 0.8);
        assert_eq!(m.rates(&st), rates(&p, &o, &st));
    }
    assert_eq!(m.mass_kg(), 0.5);
    let bad = EnergyOptions { vmax_ft: -1.0, ..o };
    assert!(matches!(
        MuscleEnergy::new(&p, &bad),
        Err(EnergyError::OutOfRange {
            field: "vmax_ft",
            ..
        })
    ));
}
