//! The input ranges of `metab_energy::limits` (issue #17, item 1): values that overflow
//! a rate are refused with an error naming the input, and every rate computed from
//! values inside the ranges is finite.

use metab_energy::{
    limits, Bhargava04Shortening, EnergyError, EnergyModel, EnergyOptions, EnergyParams, HeatFloor,
    MuscleEnergy, MuscleMass, MuscleState, SlowTwitchCap, Smoothing,
};

fn field_of(e: &EnergyError) -> String {
    e.to_string()
}

fn typical_state() -> MuscleState {
    MuscleState {
        stim: 1.0,
        act: 1.0,
        lce: 0.055,
        lce_opt: 0.055,
        vce: -0.3,
        fce: 100.0,
        fiso: 1.0,
        fpe: 0.0,
    }
}

#[test]
fn the_issues_reproducers_are_refused_naming_the_input() {
    // vce 1e308 passed "finite" and gave a NaN total (issue #17, item 1)
    let state = MuscleState {
        vce: 1e308,
        ..typical_state()
    };
    let e = state.validate().unwrap_err();
    assert!(field_of(&e).contains("vce_m_per_s"), "{e}");

    let opts = EnergyOptions::default().with_aerobic_factor(1e308);
    let e = opts.validate().unwrap_err();
    assert!(field_of(&e).contains("aerobic_factor"), "{e}");

    let opts = EnergyOptions::default().with_smoothing(1e-308);
    let e = opts.validate().unwrap_err();
    assert!(field_of(&e).contains("smoothing"), "{e}");

    let e = EnergyParams::new(20.0, MuscleMass::Kg(1e308)).unwrap_err();
    assert!(field_of(&e).contains("mass_kg"), "{e}");
    let e = EnergyParams::new(20.0, MuscleMass::from_fmax(1e-308, 0.055)).unwrap_err();
    assert!(field_of(&e).contains("fmax_n"), "{e}");
}

#[test]
fn checked_rates_refuses_what_rates_would_turn_into_nan() {
    let params = EnergyParams::new(20.0, MuscleMass::Kg(0.2)).unwrap();
    let model = MuscleEnergy::new(&params, &EnergyOptions::default()).unwrap();
    let state = MuscleState {
        vce: 1e308,
        ..typical_state()
    };
    assert!(!model.rates(&state).total.is_finite() || !model.rates(&state).work_rate.is_finite());
    assert!(model.checked_rates(&state).is_err());
    assert!(model.checked_rates(&typical_state()).is_ok());
}

/// A small seeded generator (no dependency): xorshift64*.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// One of the two ends of `range` or a value between them (log-uniform if both > 0).
    fn pick(&mut self, range: (f64, f64)) -> f64 {
        match self.next() % 3 {
            0 => range.0,
            1 => range.1,
            _ => {
                let u = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
                if range.0 > 0.0 {
                    (range.0.ln() + u * (range.1.ln() - range.0.ln())).exp()
                } else {
                    range.0 + u * (range.1 - range.0)
                }
            }
        }
    }
}

#[test]
fn every_rate_from_inputs_inside_the_limits_is_finite() {
    let models = [
        EnergyModel::Umb03,
        EnergyModel::Umb10,
        EnergyModel::Uchida16,
        EnergyModel::BHARGAVA04,
        EnergyModel::Bhargava04 {
            shortening: Bhargava04Shortening::ForceDependent,
        },
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for case in 0..40_000 {
        let smoothing = match rng.next() % 3 {
            0 => None,
            1 => Some(Smoothing::new(rng.pick(limits::SMOOTHING_B))),
            _ => Some(Smoothing {
                b: rng.pick(limits::SMOOTHING_B),
                epsilon: Some(rng.pick(limits::SMOOTHING_EPSILON)),
            }),
        };
        let opts = EnergyOptions {
            aerobic_factor: rng.pick(limits::AEROBIC_FACTOR),
            heat_floor: [
                HeatFloor::TotalHeatAfterS,
                HeatFloor::ActivationMaintenanceBeforeS,
                HeatFloor::None,
            ][(rng.next() % 3) as usize],
            heat_floor_w_per_kg: rng.pick((0.0, limits::HEAT_FLOOR_W_PER_KG_MAX)),
            slow_twitch_cap: [
                SlowTwitchCap::BeforeWeighting,
                SlowTwitchCap::AfterWeighting,
                SlowTwitchCap::None,
            ][(rng.next() % 3) as usize],
            vmax_ft: rng.pick(limits::VMAX_FT),
            ft_st_vmax_ratio: rng.pick(limits::FT_ST_VMAX_RATIO),
            model: models[(rng.next() % 5) as usize],
            smoothing,
        };
        let mass = rng.pick(limits::MASS_KG);
        let params = EnergyParams::new(rng.pick((0.0, 100.0)), MuscleMass::Kg(mass))
            .unwrap()
            .with_fmax_n(rng.pick(limits::FMAX_N))
            .unwrap();
        let lce_opt = rng.pick(limits::LCE_OPT_M);
        let vmax = limits::VCE_REL_MAX * lce_opt;
        let state = MuscleState {
            stim: rng.pick((0.0, 1.0)),
            act: rng.pick((0.0, 1.0)),
            lce: rng.pick((1e-300, limits::LCE_M_MAX)),
            lce_opt,
            vce: rng.pick((-vmax, vmax)),
            fce: rng.pick((0.0, limits::FCE_N_MAX)),
            fiso: rng.pick((0.0, 1.0)),
            fpe: 0.0,
        };
        let model = MuscleEnergy::new(&params, &opts).unwrap_or_else(|e| panic!("{e}"));
        let r = model
            .checked_rates(&state)
            .unwrap_or_else(|e| panic!("case {case}: {e}\n{opts:?}\n{params:?}"));
        assert!(r.total_w(mass).is_finite(), "case {case}: {state:?}");
    }
}
