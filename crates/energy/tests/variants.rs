//! The model variants (energy-variants.md): each against its definition, against UMB03
//! where they coincide, and the shared breakdown.

use metab_energy::bhargava04::{length_dependence, recruitment};
use metab_energy::heat::{alpha_s_st, h_am_max};
use metab_energy::uchida16::recruited_slow_fraction;
use metab_energy::{
    Bhargava04Shortening, EnergyError, EnergyModel, EnergyOptions, EnergyParams, HeatFloor,
    MuscleEnergy, MuscleMass, MuscleState, SlowTwitchCap, Smoothing,
};

const LOPT: f64 = 0.08;
const MASS: f64 = 0.5;
const FMAX: f64 = 2000.0;

const FORCE_DEPENDENT: EnergyModel = EnergyModel::Bhargava04 {
    shortening: Bhargava04Shortening::ForceDependent,
};

const MODELS: [EnergyModel; 5] = [
    EnergyModel::Umb03,
    EnergyModel::Umb10,
    EnergyModel::Uchida16,
    EnergyModel::BHARGAVA04,
    FORCE_DEPENDENT,
];

fn params(ft: f64) -> EnergyParams {
    EnergyParams::new(ft, MuscleMass::Kg(MASS))
        .unwrap()
        .with_fmax_n(FMAX)
        .unwrap()
}

fn model(ft: f64, opts: EnergyOptions) -> MuscleEnergy {
    MuscleEnergy::new(&params(ft), &opts).unwrap()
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

fn grid() -> Vec<MuscleState> {
    let mut out = Vec::new();
    for &stim in &[0.0, 0.01, 0.3, 0.7, 1.0] {
        for &act in &[0.0, 0.01, 0.5, 1.0] {
            for &l in &[0.4, 0.8, 1.0, 1.2, 1.6] {
                for &v in &[-15.0, -4.8, -1.0, 0.0, 0.5, 6.0] {
                    for &f in &[0.0, 300.0, 1800.0] {
                        let fiso = (1.0 - ((l - 1.0) / 0.5_f64).powi(2)).max(0.0);
                        out.push(state(stim, act, l, v, f, fiso));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn every_model_and_form_sums_its_terms_to_the_total() {
    for m in MODELS {
        for smoothing in [None, Some(Smoothing::new(50.0))] {
            for floor in [
                HeatFloor::TotalHeatAfterS,
                HeatFloor::ActivationMaintenanceBeforeS,
                HeatFloor::None,
            ] {
                let o = EnergyOptions {
                    model: m,
                    smoothing,
                    heat_floor: floor,
                    ..Default::default()
                };
                for ft in [0.0, 35.0, 100.0] {
                    let me = model(ft, o);
                    for st in grid() {
                        let r = me.rates(&st);
                        let sum = r.activation_heat + r.maintenance_heat + r.sl_heat + r.work_rate;
                        assert_eq!(r.total, sum, "{m:?} {st:?}");
                        assert!(r.total.is_finite(), "{m:?} {st:?}");
                        if floor != HeatFloor::None && smoothing.is_none() {
                            let floor_w = if floor == HeatFloor::TotalHeatAfterS {
                                r.heat()
                            } else {
                                r.activation_heat + r.maintenance_heat
                            };
                            assert!(floor_w >= 1.0 - 1e-12, "{m:?} {floor:?} {st:?} {r:?}");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn generic_exact_path_equals_the_dedicated_umb03_path() {
    for cap in [
        SlowTwitchCap::BeforeWeighting,
        SlowTwitchCap::AfterWeighting,
        SlowTwitchCap::None,
    ] {
        for floor in [
            HeatFloor::TotalHeatAfterS,
            HeatFloor::ActivationMaintenanceBeforeS,
            HeatFloor::None,
        ] {
            let o = EnergyOptions {
                slow_twitch_cap: cap,
                heat_floor: floor,
                aerobic_factor: 1.0,
                ..Default::default()
            };
            for ft in [0.0, 20.0, 65.0, 100.0] {
                let me = model(ft, o);
                for st in grid() {
                    let a = me.rates(&st);
                    let b = me.rates_generic_exact(&st);
                    for (x, y) in [
                        (a.activation_heat, b.activation_heat),
                        (a.maintenance_heat, b.maintenance_heat),
                        (a.sl_heat, b.sl_heat),
                        (a.work_rate, b.work_rate),
                        (a.total, b.total),
                    ] {
                        assert!(
                            close(x, y, 1e-13),
                            "{cap:?} {floor:?} {st:?}: {a:?} vs {b:?}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn umb10_differs_from_umb03_only_in_lengthening_heat_and_negative_work() {
    let o3 = EnergyOptions::anaerobic();
    let o10 = o3.with_model(EnergyModel::Umb10);
    for ft in [20.0, 50.0, 65.0] {
        let (m3, m10) = (model(ft, o3), model(ft, o10));
        // Shortening and isometric: identical.
        for &v in &[-12.0, -3.0, -0.2, 0.0] {
            let st = state(0.8, 0.6, 1.1, v, 900.0, 0.9);
            let (r3, r10) = (m3.rates(&st), m10.rates(&st));
            for (x, y) in [
                (r3.activation_heat, r10.activation_heat),
                (r3.maintenance_heat, r10.maintenance_heat),
                (r3.sl_heat, r10.sl_heat),
                (r3.work_rate, r10.work_rate),
            ] {
                assert!(close(x, y, 1e-14), "{r3:?} {r10:?}");
            }
        }
        // Lengthening at full activation (no floor): αL is 0.3·αS_ST instead of 4·αS_ST,
        // and the (negative) work is not counted.
        for &v in &[0.3, 2.0, 6.0] {
            let st = state(1.0, 1.0, 1.0, v, 1500.0, 1.0);
            let (r3, r10) = (m3.rates(&st), m10.rates(&st));
            assert!(r3.work_rate < 0.0);
            assert_eq!(r10.work_rate, 0.0);
            assert!(close(r10.sl_heat, r3.sl_heat * 0.3 / 4.0, 1e-12));
            let expect = 0.3 * alpha_s_st(4.8) * v;
            assert!(
                close(r10.sl_heat, expect, 1e-12),
                "{} vs {expect}",
                r10.sl_heat
            );
            assert_eq!(r10.activation_heat, r3.activation_heat);
            assert_eq!(r10.maintenance_heat, r3.maintenance_heat);
        }
    }
}

#[test]
fn uchida16_recruitment_follows_its_formula() {
    for r in [0.0, 0.35, 0.5, 0.8, 1.0] {
        assert_eq!(
            recruited_slow_fraction(r, 0.0),
            if r > 0.0 { 1.0 } else { 0.0 }
        );
        assert!(close(recruited_slow_fraction(r, 1.0), r, 1e-15));
        for &u in &[0.05, 0.3, 0.6, 0.95] {
            let x = std::f64::consts::FRAC_PI_2 * u;
            let direct = r * x.sin() / (r * x.sin() + (1.0 - r) * (1.0 - x.cos()));
            assert!(
                close(recruited_slow_fraction(r, u), direct, 1e-13),
                "{r} {u}"
            );
        }
        // Fewer slow fibres as excitation rises.
        if r > 0.0 && r < 1.0 {
            assert!(recruited_slow_fraction(r, 0.3) > recruited_slow_fraction(r, 0.6));
        }
    }
}

#[test]
fn uchida16_is_umb03_with_the_recruited_fast_fraction_when_power_is_positive() {
    let o = EnergyOptions::default();
    let ou = o.with_model(EnergyModel::Uchida16);
    for ft in [20.0, 50.0, 65.0] {
        for &stim in &[0.05, 0.4, 1.0] {
            let ft_eff = 100.0 * (1.0 - recruited_slow_fraction(1.0 - ft / 100.0, stim));
            let (mu, m3) = (model(ft, ou), model(ft_eff, o));
            for &v in &[-13.0, -4.0, -0.5, 0.0, 0.4] {
                let st = state(stim, 0.5, 1.15, v, 100.0, 0.8);
                let (ru, r3) = (mu.rates(&st), m3.rates(&st));
                assert!(r3.total >= 0.0);
                for (x, y) in [
                    (ru.activation_heat, r3.activation_heat),
                    (ru.maintenance_heat, r3.maintenance_heat),
                    (ru.sl_heat, r3.sl_heat),
                    (ru.work_rate, r3.work_rate),
                ] {
                    assert!(close(x, y, 1e-12), "{ft} {stim} {v}: {ru:?} {r3:?}");
                }
            }
        }
    }
    // At u = 0 only slow fibres: hAM = 25 W/kg whatever the muscle.
    let st = state(0.0, 1.0, 1.0, 0.0, 0.0, 1.0);
    let r = model(65.0, ou.with_aerobic_factor(1.0)).rates(&st);
    let a_am = 0.5_f64.powf(0.6); // A = (0 + 1)/2
    assert!(close(r.heat(), h_am_max(0.0) * a_am, 1e-12));
}

#[test]
fn uchida16_raises_sl_heat_so_no_muscle_has_negative_total() {
    let ou = EnergyOptions::default().with_model(EnergyModel::Uchida16);
    let m = model(50.0, ou);
    let m3 = model(50.0, EnergyOptions::default());
    for &f in &[1500.0, 2500.0, 3500.0] {
        let st = state(1.0, 1.0, 1.0, 3.0, f, 1.0);
        let r = m.rates(&st);
        let r3 = m3.rates(&st);
        assert!(r3.total < 0.0, "UMB03 keeps negative work: {r3:?}");
        assert!(r.total.abs() < 1e-12, "{r:?}");
        assert!(r.sl_heat > r3.sl_heat);
        assert_eq!(r.work_rate, r3.work_rate);
        assert!(close(r.activation_heat, r3.activation_heat, 1e-14));
    }
}

#[test]
fn bhargava04_terms_follow_its_equations() {
    let o = EnergyOptions::default().with_model(EnergyModel::BHARGAVA04);
    let m = model(50.0, o);
    // Full excitation, optimal length, isometric: Ȧ/m = 40·0.5 + 133·0.5, Ṁ/m = 74·0.5 + 111·0.5.
    let r = m.rates(&state(1.0, 1.0, 1.0, 0.0, 1500.0, 1.0));
    assert!(close(r.activation_heat, 86.5, 1e-12), "{r:?}");
    assert!(close(r.maintenance_heat, 92.5, 1e-12), "{r:?}");
    assert_eq!(r.sl_heat, 0.0);
    assert_eq!(r.work_rate, 0.0);
    // No aerobic factor.
    let r1 = model(50.0, o.with_aerobic_factor(1.0)).rates(&state(1.0, 1.0, 1.0, 0.0, 1500.0, 1.0));
    assert_eq!(r, r1);
    // Length dependence of maintenance heat, g through (0.5, 0.5), (1, 1), (1.5, 0).
    for (l, g) in [
        (0.2, 0.5),
        (0.5, 0.5),
        (0.75, 0.75),
        (1.0, 1.0),
        (1.25, 0.5),
        (1.5, 0.0),
        (1.8, 0.0),
    ] {
        assert!(close(length_dependence(l), g, 1e-15), "g({l})");
        let r = m.rates(&state(1.0, 1.0, l, 0.0, 0.0, 1.0));
        if g > 0.1 {
            assert!(close(r.maintenance_heat, 92.5 * g, 1e-12), "{l}: {r:?}");
        }
    }
    // Half excitation: recruitment terms.
    let (s, c) = recruitment(0.5);
    assert!(close(s, (std::f64::consts::PI / 4.0).sin(), 1e-15));
    assert!(close(c, 1.0 - (std::f64::consts::PI / 4.0).cos(), 1e-15));
    let r = m.rates(&state(0.5, 0.5, 1.0, 0.0, 0.0, 1.0));
    assert!(close(
        r.activation_heat,
        40.0 * 0.5 * s + 133.0 * 0.5 * c,
        1e-12
    ));
    // Shortening heat −α·V with α = 0.25·FCE, per kg; nothing while lengthening.
    let v = -0.4; // m/s
    let st = state(1.0, 1.0, 1.0, v / LOPT, 800.0, 1.0);
    let r = m.rates(&st);
    assert!(close(r.sl_heat, 0.25 * 800.0 * 0.4 / MASS, 1e-12));
    assert!(close(r.work_rate, 800.0 * 0.4 / MASS, 1e-12));
    let r = m.rates(&state(1.0, 1.0, 1.0, 5.0, 800.0, 1.0));
    assert_eq!(r.sl_heat, 0.0);
    assert!(r.work_rate < 0.0);
}

#[test]
fn bhargava04_force_dependent_shortening_uses_fiso_fmax_act() {
    let o = EnergyOptions::default().with_model(FORCE_DEPENDENT);
    let m = model(35.0, o);
    let (f, fiso, act, v) = (700.0, 0.8, 0.6, -0.3);
    let st = state(0.9, act, 1.1, v / LOPT, f, fiso);
    let r = m.rates(&st);
    let alpha = 0.16 * fiso * FMAX * act + 0.18 * f;
    assert!(close(r.sl_heat, alpha * 0.3 / MASS, 1e-12), "{r:?}");
    let st = state(0.9, act, 1.1, 0.3 / LOPT, f, fiso);
    let r = m.rates(&st);
    assert!(close(r.sl_heat, -0.157 * f * 0.3 / MASS, 1e-12), "{r:?}");
    // Without FMAX the model refuses to compile.
    let no_fmax = EnergyParams::new(35.0, MuscleMass::Kg(MASS)).unwrap();
    assert!(matches!(
        MuscleEnergy::new(&no_fmax, &o),
        Err(EnergyError::Missing {
            field: "fmax_n",
            ..
        })
    ));
    // Mass from FMAX records FMAX.
    let p = EnergyParams::new(35.0, MuscleMass::from_fmax(FMAX, LOPT)).unwrap();
    assert_eq!(p.fmax_n(), Some(FMAX));
    assert!(MuscleEnergy::new(&p, &o).is_ok());
}

#[test]
fn bhargava04_floor_holds_heat_at_rest() {
    let m = model(
        50.0,
        EnergyOptions::default().with_model(EnergyModel::BHARGAVA04),
    );
    let r = m.rates(&state(0.0, 0.0, 1.0, 0.0, 0.0, 1.0));
    assert!(close(r.heat(), 1.0, 1e-12), "{r:?}");
    assert!(close(
        r.activation_heat / r.maintenance_heat,
        0.4 / 0.6,
        1e-12
    ));
}

#[test]
fn models_have_names_and_serde_forms() {
    for m in MODELS {
        let json = serde_json::to_string(&m).unwrap();
        let back: EnergyModel = serde_json::from_str(&json).unwrap();
        assert_eq!(back, m, "{json}");
    }
    assert_eq!(
        serde_json::to_string(&EnergyModel::Umb10).unwrap(),
        "\"umb10\""
    );
    assert_eq!(
        serde_json::to_string(&FORCE_DEPENDENT).unwrap(),
        r#"{"bhargava04":{"shortening":"force_dependent"}}"#
    );
    assert_eq!(
        "UCHIDA16".parse::<EnergyModel>().unwrap(),
        EnergyModel::Uchida16
    );
    assert_eq!(
        "bhargava04".parse::<EnergyModel>().unwrap(),
        EnergyModel::BHARGAVA04
    );
    let err = "umb99".parse::<EnergyModel>().unwrap_err();
    assert!(err.to_string().contains("umb99") && err.to_string().contains("umb10"));
    let o: EnergyOptions =
        serde_json::from_str(r#"{"model": "uchida16", "smoothing": {"b": 20}}"#).unwrap();
    assert_eq!(o.model, EnergyModel::Uchida16);
    assert_eq!(o.smoothing.unwrap().epsilon(), 0.05);
    assert!(serde_json::from_str::<EnergyOptions>(r#"{"model": "nope"}"#).is_err());
    let bad = EnergyOptions::default().with_smoothing(-1.0);
    assert!(matches!(
        bad.validate(),
        Err(EnergyError::OutOfRange {
            field: "smoothing.b",
            ..
        })
    ));
    assert!(matches!(
        EnergyOptions::default().with_smoothing(f64::NAN).validate(),
        Err(EnergyError::NotFinite {
            field: "smoothing.b",
            ..
        })
    ));
}
