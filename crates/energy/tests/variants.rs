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
        // r_eff = 1 at u = 0 for every r, all-fast included (OpenSim's probe and
        // energy-variants.md), though the formula's limit u → 0 is 0 for r = 0.
        assert_eq!(recruited_slow_fraction(r, 0.0), 1.0, "r = {r}");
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
fn uchida16_all_fast_muscle_at_zero_excitation_is_costed_as_all_slow() {
    let ou = EnergyOptions::default().with_model(EnergyModel::Uchida16);
    // r = 0 (FT 100 %) and r = 1 (FT 0 %) give the same breakdown at u = 0, and it is
    // that of a slow muscle (hAM of FT 0 %), in both the exact and the smooth form.
    for opts in [ou, ou.with_smoothing(1000.0)] {
        let (all_fast, all_slow) = (model(100.0, opts), model(0.0, opts));
        let mut nonzero = 0;
        for &act in &[0.0, 0.2, 1.0] {
            for &(l, fiso) in &[(0.8, 0.7), (1.0, 1.0), (1.3, 0.6)] {
                for &v in &[-6.0, -1.0, 0.0, 2.0] {
                    let st = state(0.0, act, l, v, 300.0, fiso);
                    let (rf, rs) = (all_fast.rates(&st), all_slow.rates(&st));
                    assert_eq!(rf, rs, "act {act} l {l} v {v}");
                    nonzero += usize::from(rf.total > 1.0);
                }
            }
        }
        assert!(nonzero > 10, "{nonzero}");
    }
    // Just above u = 0 the all-fast muscle is all fast again (r_eff = 0).
    assert_eq!(recruited_slow_fraction(0.0, 1e-9), 0.0);
    assert_eq!(recruited_slow_fraction(0.0, 0.5), 0.0);
    // Where r > 0 the formula is continuous at u = 0.
    for r in [0.01, 0.2, 0.9] {
        assert!(close(recruited_slow_fraction(r, 1e-12), 1.0, 1e-9), "{r}");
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
fn bhargava04_alpha_takes_active_plus_passive_force_when_the_passive_is_given() {
    let (fce, fpe, fiso, act) = (600.0, 250.0, 0.7, 0.6);
    let with = |st: MuscleState| MuscleState { fpe, ..st };
    for shortening in [
        Bhargava04Shortening::Constant,
        Bhargava04Shortening::ForceDependent,
    ] {
        let m = model(
            35.0,
            EnergyOptions::default().with_model(EnergyModel::Bhargava04 { shortening }),
        );
        let fd = shortening == Bhargava04Shortening::ForceDependent;
        for v in [-0.3, 0.3] {
            // Long fibres (1.3 LCEOPT), where a passive force acts.
            let st = state(0.9, act, 1.3, v / LOPT, fce, fiso);
            let (r0, rp) = (m.rates(&st), m.rates(&with(st)));
            // α of FCE + FPE (OpenSim's getFiberForce), the work of FCE alone.
            let f = fce + fpe;
            let alpha = match (fd, v < 0.0) {
                (false, true) => 0.25 * f,
                (false, false) => 0.0,
                (true, true) => 0.16 * fiso * FMAX * act + 0.18 * f,
                (true, false) => 0.157 * f,
            };
            assert!(close(rp.sl_heat, -alpha * v / MASS, 1e-12), "{v}: {rp:?}");
            assert_eq!(rp.work_rate, r0.work_rate);
            assert!(close(rp.work_rate, -fce * v / MASS, 1e-12), "{rp:?}");
            assert_eq!(rp.activation_heat, r0.activation_heat);
            assert_eq!(rp.maintenance_heat, r0.maintenance_heat);
            if alpha != 0.0 {
                assert!((rp.sl_heat - r0.sl_heat).abs() > 1.0, "{rp:?} {r0:?}");
            } else {
                assert_eq!(rp.sl_heat, r0.sl_heat);
            }
            // FPE = 0 (not given) is the model as before: α of FCE.
            let alpha0 = match (fd, v < 0.0) {
                (false, true) => 0.25 * fce,
                (false, false) => 0.0,
                (true, true) => 0.16 * fiso * FMAX * act + 0.18 * fce,
                (true, false) => 0.157 * fce,
            };
            assert!(close(r0.sl_heat, -alpha0 * v / MASS, 1e-12), "{v}: {r0:?}");
        }
        // The smooth form tends to the same.
        let st = with(state(0.9, act, 1.3, -0.3 / LOPT, fce, fiso));
        let smooth = model(
            35.0,
            EnergyOptions::default()
                .with_model(EnergyModel::Bhargava04 { shortening })
                .with_smoothing(1e6),
        );
        assert!(close(smooth.rates(&st).sl_heat, m.rates(&st).sl_heat, 1e-4));
    }
}

#[test]
fn only_bhargava04_reads_the_passive_fibre_force() {
    for model_kind in [
        EnergyModel::Umb03,
        EnergyModel::Umb10,
        EnergyModel::Uchida16,
    ] {
        for opts in [
            EnergyOptions::default().with_model(model_kind),
            EnergyOptions::default()
                .with_model(model_kind)
                .with_smoothing(1000.0),
        ] {
            let m = model(50.0, opts);
            for st in grid() {
                let given = MuscleState { fpe: 400.0, ..st };
                assert_eq!(m.rates(&st), m.rates(&given), "{model_kind:?} {st:?}");
            }
        }
    }
}

#[test]
fn passive_fibre_force_is_checked_and_defaults_to_zero() {
    let st = state(0.5, 0.5, 1.2, -1.0, 100.0, 0.9);
    assert!(st.validate().is_ok());
    for bad in [-1.0, f64::NAN, f64::INFINITY, 2e9] {
        let e = MuscleState { fpe: bad, ..st }.validate().unwrap_err();
        assert!(e.to_string().contains("fpe_n"), "{bad}: {e}");
    }
    // A JSON state without `fpe` has none.
    let json =
        r#"{"stim":0.5,"act":0.5,"lce":0.096,"lce_opt":0.08,"vce":-0.08,"fce":100.0,"fiso":0.9}"#;
    let parsed: MuscleState = serde_json::from_str(json).unwrap();
    assert_eq!(parsed.fpe, 0.0);
    assert!(parsed.validate().is_ok());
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
