//! The relaxed muscle: at STIM = 0 and ACT = ACT_min each of the eight UMB03 muscles
//! liberates the paper's resting heat floor (1 W/kg) and nothing more, at any length
//! around its optimum, aerobic or not. This is what the calibration of ACT_min (0.01 →
//! 1e-4, `models/muscles.json` "changes") is for: the paper's whole-body rate charges the
//! tissue at rest 1.2 W/kg, so a relaxed muscle must not cost several times that.

use metab_energy::{rates, EnergyOptions, HeatFloor};
use metab_muscle::{umb03_eight, MuscleParams, MuscleState};

/// UMB03's resting floor on the heat rate, W/kg.
const FLOOR_W_PER_KG: f64 = 1.0;

/// The energy rates of `p` relaxed (excitation `stim`, ACT = `act`, isometric) with its
/// CE at `lce_rel`·LCEOPT: `(heat ḣAM + ḣSL, total)`, W/kg.
fn relaxed(
    p: &MuscleParams,
    stim: f64,
    act: f64,
    lce_rel: f64,
    opts: &EnergyOptions,
) -> (f64, f64) {
    let lce = lce_rel * p.lce_opt();
    let s = p.spec();
    let fiso = metab_muscle::force_length::fiso(lce_rel, s.width, s.fiso_min);
    let state = MuscleState::new(act, lce);
    let es = metab_muscle::energy_state(p, &state, stim, 0.0, act * fiso * p.fmax(), fiso);
    let r = rates(&p.energy_params(), opts, &es);
    (r.activation_heat + r.maintenance_heat + r.sl_heat, r.total)
}

#[test]
fn a_relaxed_muscle_liberates_the_resting_floor_and_no_more() {
    let set = umb03_eight().unwrap();
    for opts in [EnergyOptions::anaerobic(), EnergyOptions::aerobic()] {
        for m in set.iter() {
            let p = &m.params;
            for lce_rel in [0.7, 1.0, 1.3] {
                let (heat, total) = relaxed(p, 0.0, p.act_min(), lce_rel, &opts);
                assert!(
                    (heat - FLOOR_W_PER_KG).abs() < 1e-12 && (total - heat).abs() < 1e-12,
                    "{} at {lce_rel} LCEOPT, S = {}: heat {heat} W/kg, total {total} W/kg",
                    m.name,
                    opts.aerobic_factor
                );
            }
        }
    }
}

/// The reason for the calibration, as a check that it matters: at the former ACT_min and
/// STIM floor of 0.01, A^0.6 = 0.063 puts a relaxed muscle at hAM·0.01^0.6·S, from
/// 4.8 W/kg (soleus, 20 % FT) to 10.2 W/kg (rectus femoris, 65 % FT) at S = 1.5 and
/// LCE ≤ LCEOPT.
#[test]
fn at_the_former_act_min_a_relaxed_muscle_costs_five_to_ten_times_the_floor() {
    let set = umb03_eight().unwrap();
    let opts = EnergyOptions::aerobic();
    assert_eq!(opts.heat_floor, HeatFloor::TotalHeatAfterS);
    for m in set.iter() {
        let p = &m.params;
        let ft = p.spec().ft_percent;
        let expected = (1.28 * ft + 25.0) * 0.01f64.powf(0.6) * opts.aerobic_factor;
        let (heat, _) = relaxed(p, 0.01, 0.01, 1.0, &opts);
        assert!(
            (heat - expected).abs() < 1e-9 * expected && heat > 4.7 * FLOOR_W_PER_KG,
            "{}: {heat} W/kg, expected {expected}",
            m.name
        );
    }
}
