//! The smooth forms: convergence to the exact models as b grows, and a continuous
//! derivative across every switch (where the exact form's derivative jumps).

use metab_energy::{
    Bhargava04Shortening, EnergyModel, EnergyOptions, EnergyParams, EnergyRates, HeatFloor,
    MuscleEnergy, MuscleMass, MuscleState, Smoothing,
};

const LOPT: f64 = 0.08;
const MASS: f64 = 0.5;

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

fn model(ft: f64, m: EnergyModel, smoothing: Option<Smoothing>) -> MuscleEnergy {
    model_with_floor(ft, m, smoothing, 1.0)
}

fn model_with_floor(
    ft: f64,
    m: EnergyModel,
    smoothing: Option<Smoothing>,
    heat_floor_w_per_kg: f64,
) -> MuscleEnergy {
    model_with(
        ft,
        EnergyOptions {
            model: m,
            smoothing,
            heat_floor_w_per_kg,
            ..Default::default()
        },
    )
}

fn model_with(ft: f64, o: EnergyOptions) -> MuscleEnergy {
    let p = EnergyParams::new(ft, MuscleMass::Kg(MASS))
        .unwrap()
        .with_fmax_n(2000.0)
        .unwrap();
    MuscleEnergy::new(&p, &o).unwrap()
}

/// A force-length value with a slope at LCEOPT (so the LCE > LCEOPT switch is a real kink
/// of the exact model), 1 at LCEOPT (so the exact model is continuous there), and smooth
/// through LCEOPT itself (above 1 below LCEOPT, where the exact models do not use it).
fn fiso(lrel: f64) -> f64 {
    (1.0 - 0.8 * (lrel - 1.0)).max(0.0)
}

fn state(stim: f64, act: f64, lrel: f64, v_rel: f64, fce: f64) -> MuscleState {
    MuscleState {
        stim,
        act,
        lce: lrel * LOPT,
        lce_opt: LOPT,
        vce: v_rel * LOPT,
        fce,
        fiso: fiso(lrel),
        fpe: 0.0,
    }
}

fn terms(r: &EnergyRates) -> [f64; 5] {
    [
        r.activation_heat,
        r.maintenance_heat,
        r.sl_heat,
        r.work_rate,
        r.total,
    ]
}

fn max_diff(a: &EnergyRates, b: &EnergyRates) -> f64 {
    terms(a)
        .iter()
        .zip(terms(b))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn smooth_forms_converge_to_the_exact_models() {
    // States on and off every switch: v = 0, −ṼMAX_ST, STIM = ACT, LCE = LCEOPT, the
    // floor (tiny activation), negative power (lengthening under load), BHARGAVA04's
    // length kinks.
    let mut states = Vec::new();
    for &stim in &[0.0, 0.001, 0.5, 1.0] {
        for &act in &[0.0, 0.0005, 0.5, 1.0] {
            for &l in &[0.5, 0.8, 1.0, 1.2, 1.5, 1.7] {
                for &v in &[-14.0, -4.8, -1.0, -0.01, 0.0, 0.01, 2.0] {
                    for &f in &[0.0, 400.0, 3000.0] {
                        states.push(state(stim, act, l, v, f));
                    }
                }
            }
        }
    }
    for m in MODELS {
        for ft in [0.0, 40.0, 100.0] {
            let exact = model(ft, m, None);
            let mut errors = Vec::new();
            for b in [1e2, 1e3, 1e4, 1e5, 1e6] {
                let smooth = model(ft, m, Some(Smoothing::new(b)));
                let err = states
                    .iter()
                    .map(|st| max_diff(&smooth.rates(st), &exact.rates(st)))
                    .fold(0.0, f64::max);
                errors.push(err);
            }
            for w in errors.windows(2) {
                assert!(w[1] < 0.5 * w[0], "{m:?} ft {ft}: errors {errors:?}");
            }
            // Errors scale as 1/b (ε = 1/b on slopes of up to ~2000 W/kg per unit).
            assert!(errors[4] < 5e-3, "{m:?} ft {ft}: errors {errors:?}");
        }
    }
}

/// Largest jump over the breakdown's terms of the derivative d/dx of `f` between
/// `x0 − δ` and `x0 + δ` (central differences with step δ/4).
fn derivative_jump(f: &dyn Fn(f64) -> EnergyRates, x0: f64, delta: f64) -> f64 {
    let h = delta / 4.0;
    let d = |x: f64| {
        let (p, m) = (terms(&f(x + h)), terms(&f(x - h)));
        std::array::from_fn::<f64, 5, _>(|i| (p[i] - m[i]) / (2.0 * h))
    };
    let (lo, hi) = (d(x0 - delta), d(x0 + delta));
    (0..5).map(|i| (hi[i] - lo[i]).abs()).fold(0.0, f64::max)
}

/// A switch of a model: the state as a function of the switched input, and where it
/// switches.
struct Switch {
    name: &'static str,
    models: &'static [EnergyModel],
    ft: f64,
    at: f64,
    /// Distance from the switch where the derivative is compared, well inside the smooth
    /// form's transition (whose width is ~1/b or ε over the slope, in the input's unit).
    delta: f64,
    /// Resting heat floor, W/kg (1 but for the floor's own test).
    floor: f64,
    state: fn(f64) -> MuscleState,
}

/// Bisection for the input where `g` changes sign.
fn root(g: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(g(lo) * g(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn smooth_derivatives_are_continuous_across_every_switch() {
    const UMB: &[EnergyModel] = &[
        EnergyModel::Umb03,
        EnergyModel::Umb10,
        EnergyModel::Uchida16,
    ];
    const ALL: &[EnergyModel] = &MODELS;
    const BHA: &[EnergyModel] = &[EnergyModel::BHARGAVA04, FORCE_DEPENDENT];
    let mut switches = vec![
        Switch {
            name: "velocity sign",
            models: ALL,
            ft: 40.0,
            at: 0.0,
            delta: 1e-6,
            floor: 1.0,
            state: |v| state(0.8, 0.7, 1.0, v, 900.0),
        },
        Switch {
            name: "STIM > ACT",
            models: UMB,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: 0.5,
            state: |u| state(u, 0.5, 0.9, -2.0, 900.0),
        },
        Switch {
            name: "LCE > LCEOPT",
            models: UMB,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: 1.0,
            state: |l| state(0.8, 0.7, l, -2.0, 900.0),
        },
        Switch {
            name: "slow-twitch cap",
            models: UMB,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: -4.8,
            state: |v| state(1.0, 1.0, 1.0, v, 300.0),
        },
        Switch {
            name: "g kink at 0.5",
            models: BHA,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: 0.5,
            state: |l| state(0.8, 0.7, l, 0.0, 0.0),
        },
        Switch {
            name: "g kink at 1",
            models: BHA,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: 1.0,
            state: |l| state(0.8, 0.7, l, 0.0, 0.0),
        },
        Switch {
            name: "g kink at 1.5",
            models: BHA,
            ft: 40.0,
            delta: 1e-6,
            floor: 1.0,
            at: 1.5,
            state: |l| state(0.8, 0.7, l, 0.0, 0.0),
        },
    ];
    // Where the exact models cross the heat floor (ACT rising from rest, STIM = 0) and
    // where UCHIDA16's unclamped total crosses zero (force rising while lengthening).
    let floor_state: fn(f64) -> MuscleState = |u| state(u, 0.0, 1.0, 0.0, 0.0);
    let clamp_state: fn(f64) -> MuscleState = |f| state(1.0, 1.0, 1.0, 2.0, f);

    let b = 200.0;
    let mut checked = 0;
    // `at` is where the exact model switches, `at_smooth` where the smooth one does (the
    // same but for the floor and the clamp, whose smooth switch moves by ~ε with the soft
    // velocity split).
    let mut run = |sw: &Switch, m: EnergyModel, at: f64, at_smooth: f64| {
        let exact = model_with_floor(sw.ft, m, None, sw.floor);
        let smooth = model_with_floor(sw.ft, m, Some(Smoothing::new(b)), sw.floor);
        let fe = |x: f64| exact.rates(&(sw.state)(x));
        let fs = |x: f64| smooth.rates(&(sw.state)(x));
        let delta = sw.delta;
        let exact_jump = derivative_jump(&fe, at, delta);
        let smooth_jump = derivative_jump(&fs, at_smooth, delta);
        let smooth_jump_closer = derivative_jump(&fs, at_smooth, delta / 10.0);
        eprintln!(
            "{:>22} {:>50}: derivative jump exact {exact_jump:.3e}, smooth {smooth_jump:.3e} \
             (δ/10: {smooth_jump_closer:.3e})",
            sw.name,
            format!("{m:?}")
        );
        // The exact model really switches here...
        assert!(
            exact_jump > 0.1,
            "{} {m:?}: exact jump {exact_jump}",
            sw.name
        );
        // ...the smooth one's derivative does not jump: tiny, and shrinking with δ.
        assert!(
            smooth_jump < 1e-2 * exact_jump,
            "{} {m:?}: smooth jump {smooth_jump} vs exact {exact_jump}",
            sw.name
        );
        assert!(
            smooth_jump_closer < 0.3 * smooth_jump + 1e-6 * exact_jump,
            "{} {m:?}: {smooth_jump_closer} vs {smooth_jump}",
            sw.name
        );
        checked += 1;
    };
    for sw in &switches {
        for &m in sw.models {
            run(sw, m, sw.at, sw.at);
        }
    }
    // The floor raised to 20 W/kg for this test, so that it switches at STIM ≈ 0.05, clear
    // of the STIM > ACT blend (width 1/b) that a 1 W/kg floor (STIM ≈ 3e-4) would sit in.
    for &m in ALL {
        let floor = 20.0;
        let exact = model_with_floor(40.0, m, None, floor);
        let raw = |u: f64| {
            // Unfloored heat = floor where the floored heat starts to rise above it.
            exact.rates(&floor_state(u)).heat() - floor * (1.0 + 1e-12)
        };
        let at = root(raw, 1e-12, 1.0);
        assert!(at > 0.02, "{m:?}: floor at STIM {at}");
        let unfloored = model_with(
            40.0,
            EnergyOptions {
                model: m,
                smoothing: Some(Smoothing::new(b)),
                heat_floor: HeatFloor::None,
                ..Default::default()
            },
        );
        let at_smooth = root(
            |u| unfloored.rates(&floor_state(u)).heat() - floor,
            1e-12,
            1.0,
        );
        let sw = Switch {
            name: "heat floor",
            models: ALL,
            ft: 40.0,
            at,
            delta: 1e-7,
            floor,
            state: floor_state,
        };
        run(&sw, m, at, at_smooth);
    }
    {
        let m = EnergyModel::Uchida16;
        let umb03 = model(40.0, EnergyModel::Umb03, None);
        let heat = umb03.rates(&clamp_state(0.0)).heat();
        // Unclamped total heat − F·V/m = 0 (UCHIDA16 with u = 1 has UMB03's heat).
        let at = heat * MASS / (2.0 * LOPT);
        let smooth03 = model(40.0, EnergyModel::Umb03, Some(Smoothing::new(b)));
        let at_smooth = smooth03.rates(&clamp_state(0.0)).heat() * MASS / (2.0 * LOPT);
        let sw = Switch {
            name: "negative-power clamp",
            models: &[EnergyModel::Uchida16],
            ft: 40.0,
            at,
            delta: 1e-6,
            floor: 1.0,
            state: clamp_state,
        };
        run(&sw, m, at, at_smooth);
    }
    switches.clear();
    assert_eq!(checked, 5 + 3 + 3 + 3 + 2 + 2 + 2 + 5 + 1);
}
