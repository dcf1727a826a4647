//! `EnergyLanes` gives the rates of `MuscleEnergy::rates` muscle by muscle, bit for bit,
//! on every branch (shortening/lengthening, below/beyond LCEOPT, STIM above/below ACT,
//! the resting floor active or not) and for every option set (the shared exact UMB03
//! path, its hoisted variants, and the per-muscle fallback for other models).
#![allow(clippy::needless_range_loop)]

use metab_energy::{
    EnergyLanes, EnergyModel, EnergyOptions, EnergyParams, HeatFloor, LaneRates, LaneStates,
    MuscleEnergy, MuscleMass, SlowTwitchCap,
};

const N: usize = 8;

/// The arrays of a `LaneStates`: STIM, ACT, LCE, LCEOPT, VCE, FCE, FISO, FPE.
fn states(k: usize) -> [[f64; N]; 8] {
    let f = |i: usize, a: f64, b: f64| {
        // a spread of values in [a, b] that differs by lane and case
        let x = ((i * 7 + k * 13) % 17) as f64 / 16.0;
        a + (b - a) * x
    };
    let lce_opt: [f64; N] = std::array::from_fn(|i| 0.05 + 0.01 * i as f64);
    [
        std::array::from_fn(|i| {
            if (i + k).is_multiple_of(5) {
                0.0
            } else {
                f(i, 0.0, 1.0)
            }
        }),
        std::array::from_fn(|i| f(i + 3, 0.01, 1.0)),
        std::array::from_fn(|i| lce_opt[i] * f(i + 5, 0.6, 1.4)),
        lce_opt,
        std::array::from_fn(|i| lce_opt[i] * f(i + 1, -8.0, 4.0)),
        std::array::from_fn(|i| f(i + 2, 0.0, 900.0)),
        std::array::from_fn(|i| f(i + 4, 0.1, 1.0)),
        std::array::from_fn(|i| f(i + 6, 0.0, 300.0)),
    ]
}

#[test]
fn lanes_equal_per_muscle_rates_bit_for_bit() {
    let params: [EnergyParams; N] = std::array::from_fn(|i| {
        EnergyParams::new(10.0 * i as f64 + 5.0, MuscleMass::Kg(0.1 + 0.2 * i as f64)).unwrap()
    });
    let mut option_sets = Vec::new();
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
            for floor_w in [1.0, 40.0] {
                option_sets.push(EnergyOptions {
                    slow_twitch_cap: cap,
                    heat_floor: floor,
                    heat_floor_w_per_kg: floor_w,
                    ..EnergyOptions::aerobic()
                });
            }
        }
    }
    option_sets.push(EnergyOptions {
        model: EnergyModel::Umb10,
        ..EnergyOptions::default()
    });
    option_sets.push(EnergyOptions::default().with_smoothing(1000.0));
    option_sets.push(EnergyOptions::default().with_model(EnergyModel::BHARGAVA04));
    let mut floor_hit = 0;
    for opts in &option_sets {
        let models: [MuscleEnergy; N] =
            std::array::from_fn(|i| MuscleEnergy::new(&params[i], opts).unwrap());
        let lanes = EnergyLanes::new(models);
        for k in 0..40 {
            let v = states(k);
            let s = LaneStates {
                stim: &v[0],
                act: &v[1],
                lce: &v[2],
                lce_opt: &v[3],
                vce: &v[4],
                fce: &v[5],
                fiso: &v[6],
                fpe: if k % 2 == 0 { Some(&v[7]) } else { None },
            };
            for i in 0..N {
                let fpe = if k % 2 == 0 { v[7][i] } else { 0.0 };
                assert_eq!(s.get(i).fpe, fpe, "case {k} muscle {i}");
            }
            let mut out = LaneRates::default();
            lanes.rates(&s, &mut out);
            for i in 0..N {
                let want = models[i].rates(&s.get(i));
                let got = [
                    out.activation_heat[i],
                    out.maintenance_heat[i],
                    out.sl_heat[i],
                    out.work_rate[i],
                    out.total[i],
                ];
                let want_v = [
                    want.activation_heat,
                    want.maintenance_heat,
                    want.sl_heat,
                    want.work_rate,
                    want.total,
                ];
                assert_eq!(
                    got.map(f64::to_bits),
                    want_v.map(f64::to_bits),
                    "{opts:?} case {k} muscle {i}"
                );
                if want.activation_heat + want.maintenance_heat + want.sl_heat
                    <= opts.heat_floor_w_per_kg * (1.0 + 1e-12)
                {
                    floor_hit += 1;
                }
            }
        }
    }
    assert!(floor_hit > 0, "the resting floor was never reached");
}
