//! The muscle with its SEE removed, fully active (STIM = ACT = 1): the CE moves at the
//! imposed velocity and its force follows from the force-velocity-length relation
//! directly (the setting of UMB03 Figs. 1 and 2).

use metab_energy::{rates, EnergyOptions, EnergyParams, EnergyRates, MuscleState};
use metab_muscle::force_velocity::afactor;
use metab_muscle::{ForceVelocity, MuscleParams};

/// The energy model's view of the fully active CE (STIM = ACT = 1) at length `lce` (m)
/// moving at `v_rel` LCEOPT/s (negative = shortening), SEE removed: FCE = FMAX·f(v_rel)
/// with f the normalised force-velocity relation at `lce`.
pub fn tetanic_state(p: &MuscleParams, lce: f64, v_rel: f64) -> MuscleState {
    let fv = ForceVelocity::of_muscle(p, afactor(1.0), lce);
    MuscleState {
        stim: 1.0,
        act: 1.0,
        lce,
        lce_opt: p.lce_opt(),
        vce: v_rel * p.lce_opt(),
        fce: fv.force(v_rel) * p.fmax(),
        fiso: fv.fiso(),
        fpe: 0.0,
    }
}

/// Unloaded shortening speed of the fully active CE at LCEOPT, LCEOPT/s (positive):
/// VMAX = BREL/AREL = 12 LCEOPT/s for every UMB03 muscle.
pub fn vmax_lceopt_per_s(p: &MuscleParams) -> f64 {
    ForceVelocity::of_muscle(p, afactor(1.0), p.lce_opt()).unloaded_speed()
}

/// Energy rates (W/kg) of the fully active CE at `lce` moving at `v_rel` LCEOPT/s.
pub fn tetanic_rates(
    p: &MuscleParams,
    energy: &EnergyParams,
    opts: &EnergyOptions,
    lce: f64,
    v_rel: f64,
) -> EnergyRates {
    rates(energy, opts, &tetanic_state(p, lce, v_rel))
}
