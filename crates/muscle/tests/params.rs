//! Parameter validation, derived constants and the time-constant rules.

use metab_muscle::{
    MuscleError, MuscleParams, MuscleSpec, TableITimeConstants, TimeConstantRule, DEFAULT_ACT_MIN,
    DEFAULT_ECC_LINEAR_FROM, DEFAULT_FASYMPT, DEFAULT_FISO_MIN, DEFAULT_SEE_STRAIN_AT_FMAX,
    DEFAULT_SLOPFAC, DEFAULT_WIDTH, VMAX_LCEOPT_PER_S,
};

fn soleus_spec() -> MuscleSpec {
    MuscleSpec::new(20.0, 3883.0, 0.055, 0.245)
}

/// Which field an error names, for asserting on it.
fn field_of(e: &MuscleError) -> &'static str {
    match e {
        MuscleError::NotFinite { field, .. } | MuscleError::OutOfRange { field, .. } => field,
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn defaults_are_the_documented_constants() {
    let MuscleSpec {
        ft_percent,
        fmax_n,
        lce_opt_m,
        lslack_m,
        width,
        see_strain_at_fmax,
        act_min,
        vmax_lceopt_per_s,
        fasympt,
        slopfac,
        ecc_linear_from,
        fiso_min,
        time_constant_rule,
        table_i,
        mass_kg,
    } = soleus_spec();
    assert_eq!(
        (ft_percent, fmax_n, lce_opt_m, lslack_m),
        (20.0, 3883.0, 0.055, 0.245)
    );
    assert_eq!(width, 0.56);
    assert_eq!(see_strain_at_fmax, 0.04);
    // (calibrated from the spec's 0.01: models/muscles.json "changes")
    assert_eq!(act_min, 1e-4);
    assert_eq!(vmax_lceopt_per_s, 12.0);
    assert_eq!(fasympt, 1.5);
    assert_eq!(slopfac, 2.0);
    assert_eq!(ecc_linear_from, 0.95);
    assert_eq!(fiso_min, 1e-5);
    assert_eq!(time_constant_rule, TimeConstantRule::Eq4);
    assert_eq!(table_i, None);
    assert_eq!(mass_kg, None);
    // The named constants say the same.
    assert_eq!(
        [
            DEFAULT_WIDTH,
            DEFAULT_SEE_STRAIN_AT_FMAX,
            DEFAULT_ACT_MIN,
            VMAX_LCEOPT_PER_S,
            DEFAULT_FASYMPT,
            DEFAULT_SLOPFAC,
            DEFAULT_ECC_LINEAR_FROM,
            DEFAULT_FISO_MIN
        ],
        [0.56, 0.04, 1e-4, 12.0, 1.5, 2.0, 0.95, 1e-5]
    );
    // Serde defaults match MuscleSpec::new.
    let from_json: MuscleSpec = serde_json::from_str(
        r#"{"ft_percent": 20, "fmax_n": 3883, "lce_opt_m": 0.055, "lslack_m": 0.245}"#,
    )
    .unwrap();
    assert_eq!(from_json, soleus_spec());
}

#[test]
fn bad_parameters_are_typed_errors_naming_the_field() {
    type Edit = fn(&mut MuscleSpec);
    let cases: Vec<(&str, Edit)> = vec![
        ("ft_percent", |s| s.ft_percent = -1.0),
        ("ft_percent", |s| s.ft_percent = 100.5),
        ("ft_percent", |s| s.ft_percent = f64::NAN),
        ("fmax_n", |s| s.fmax_n = 0.0),
        ("fmax_n", |s| s.fmax_n = f64::INFINITY),
        ("lce_opt_m", |s| s.lce_opt_m = -0.05),
        ("lce_opt_m", |s| s.lce_opt_m = f64::NAN),
        ("lslack_m", |s| s.lslack_m = 0.0),
        ("width", |s| s.width = 0.0),
        ("width", |s| s.width = 1.2),
        ("width", |s| s.width = f64::NAN),
        ("see_strain_at_fmax", |s| s.see_strain_at_fmax = 0.0),
        ("see_strain_at_fmax", |s| s.see_strain_at_fmax = f64::NAN),
        ("act_min", |s| s.act_min = 0.0),
        ("act_min", |s| s.act_min = 1.0),
        ("act_min", |s| s.act_min = f64::NAN),
        ("vmax_lceopt_per_s", |s| s.vmax_lceopt_per_s = -12.0),
        ("fasympt", |s| s.fasympt = 1.0),
        ("fasympt", |s| s.fasympt = f64::NAN),
        ("slopfac", |s| s.slopfac = 0.0),
        ("ecc_linear_from", |s| s.ecc_linear_from = 0.5), // below 1/fasympt
        ("ecc_linear_from", |s| s.ecc_linear_from = 1.0),
        ("fiso_min", |s| s.fiso_min = 0.0),
        ("table_i.t_act_ms", |s| {
            s.table_i = Some(TableITimeConstants {
                t_act_ms: -70.0,
                t_deact_ms: 83.0,
            })
        }),
        ("mass_kg", |s| s.mass_kg = Some(0.0)),
    ];
    for (field, edit) in cases {
        let mut spec = soleus_spec();
        edit(&mut spec);
        let err = MuscleParams::new(spec).expect_err(field);
        assert_eq!(field_of(&err), field, "{err}");
        // Deserialising validates the same way.
        let json = serde_json::to_string(&spec).unwrap();
        assert!(
            serde_json::from_str::<MuscleParams>(&json).is_err(),
            "{field}"
        );
    }
    let spec = MuscleSpec {
        time_constant_rule: TimeConstantRule::TableI,
        ..soleus_spec()
    };
    assert!(matches!(
        MuscleParams::new(spec),
        Err(MuscleError::MissingTableI)
    ));
}

#[test]
fn unknown_fields_in_a_spec_are_errors() {
    let r = serde_json::from_str::<MuscleSpec>(
        r#"{"ft_percent": 20, "fmax_n": 3883, "lce_opt_m": 0.055, "lslack_m": 0.245, "widht": 0.5}"#,
    );
    assert!(r.is_err());
}

#[test]
fn serde_round_trip_keeps_parameters() {
    let p = MuscleParams::new(MuscleSpec {
        mass_kg: Some(0.9),
        table_i: Some(TableITimeConstants {
            t_act_ms: 70.0,
            t_deact_ms: 83.0,
        }),
        ..soleus_spec()
    })
    .unwrap();
    let json = serde_json::to_string(&p).unwrap();
    let back: MuscleParams = serde_json::from_str(&json).unwrap();
    assert_eq!(back, p);
}

/// AREL = 0.1 + 0.4·%FT/100 and BREL = 12·AREL reproduce UMB03 Table I within its printed
/// rounding (two decimals).
#[test]
fn arel_brel_reproduce_table_i() {
    // (%FT, AREL, BREL) as printed in UMB03 Table I.
    let table = [
        (20.0, 0.18, 2.16),
        (50.0, 0.30, 3.60),
        (65.0, 0.36, 4.32),
        (45.0, 0.28, 3.36),
        (35.0, 0.24, 2.88),
        (25.0, 0.20, 2.40),
    ];
    for (ft, arel, brel) in table {
        let p = MuscleParams::new(MuscleSpec::new(ft, 1000.0, 0.1, 0.2)).unwrap();
        assert!((p.arel() - arel).abs() <= 0.005, "AREL at {ft}%");
        assert!((p.brel() - brel).abs() <= 0.005, "BREL at {ft}%");
        assert!((p.brel() / p.arel() - 12.0).abs() < 1e-12);
    }
}

/// Eq. 4 rule: τ = A1 − A2·%FT with A1 = 80/90 ms, A2 = 0.47/0.56 ms; c1, c2 by Eq. 3.
#[test]
fn eq4_rule_reproduces_the_formula() {
    for ft in [0.0, 20.0, 45.0, 65.0, 100.0] {
        let p = MuscleParams::new(MuscleSpec::new(ft, 1000.0, 0.1, 0.2)).unwrap();
        assert!((p.t_act() - (80.0 - 0.47 * ft) * 1e-3).abs() < 1e-15);
        assert!((p.t_deact() - (90.0 - 0.56 * ft) * 1e-3).abs() < 1e-15);
        assert!((p.c2() - 1.0 / p.t_deact()).abs() < 1e-12);
        assert!((p.c1() + p.c2() - 1.0 / p.t_act()).abs() < 1e-12);
    }
}

#[test]
fn table_i_rule_uses_the_table_values() {
    let spec = MuscleSpec {
        table_i: Some(TableITimeConstants {
            t_act_ms: 70.0,
            t_deact_ms: 83.0,
        }),
        ..soleus_spec()
    };
    let eq4 = MuscleParams::new(spec).unwrap();
    let t1 = eq4
        .with_time_constant_rule(TimeConstantRule::TableI)
        .unwrap();
    assert_eq!((t1.t_act(), t1.t_deact()), (0.070, 0.083));
    // Soleus: Eq. 4 gives 70.6 / 78.8 ms, so the two rules really differ.
    assert!((eq4.t_act() - 0.0706).abs() < 1e-12);
    assert!((eq4.t_deact() - 0.0788).abs() < 1e-12);
}

#[test]
fn derived_constants_and_mass() {
    let p = MuscleParams::new(soleus_spec()).unwrap();
    // kSEE = FMAX/(0.04·LSLACK)².
    assert!((p.k_see() - 3883.0 / (0.04f64 * 0.245).powi(2)).abs() < 1e-6);
    // Mass = FMAX/σ·ρ·LCEOPT (UMB03 Eqs. 5–6).
    let m = 3883.0 / 0.25e6 * 1059.7 * 0.055;
    assert!((p.mass_kg() - m).abs() < 1e-12);
    assert_eq!(p.energy_params().mass_kg(), p.mass_kg());
    assert_eq!(p.energy_params().ft_percent(), 20.0);
    let given = MuscleParams::new(MuscleSpec {
        mass_kg: Some(0.8),
        ..soleus_spec()
    })
    .unwrap();
    assert_eq!(given.mass_kg(), 0.8);
}
