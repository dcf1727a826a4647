//! Coupling to the energy model (`metab-energy`): the per-step quantities it needs.

use crate::implicit::StepOutput;
use crate::params::MuscleParams;
use crate::state::MuscleState;

/// The energy model's view of one muscle: `state` (ACT, LCE) with the excitation `stim`,
/// CE velocity `vce` (m/s, negative while shortening), CE force `fce` (N) and `fiso` that
/// go with it.
#[inline]
pub fn energy_state(
    p: &MuscleParams,
    state: &MuscleState,
    stim: f64,
    vce: f64,
    fce: f64,
    fiso: f64,
) -> metab_energy::MuscleState {
    metab_energy::MuscleState {
        stim,
        act: state.act,
        lce: state.lce,
        lce_opt: p.lce_opt(),
        vce,
        fce,
        fiso,
        // No parallel elastic element (passive effects are lumped at the joints): no
        // passive fibre force for BHARGAVA04's α.
        fpe: 0.0,
    }
}

impl StepOutput {
    /// The energy model's view of the end of this step: ACT⁺, LCE⁺, the step's STIM, and
    /// the VCE and FCE the update used (so `∫ẇCE·m dt` over steps equals Σ [`StepOutput::ce_work`]).
    #[inline]
    pub fn energy_state(&self, p: &MuscleParams) -> metab_energy::MuscleState {
        energy_state(p, &self.state, self.stim, self.vce, self.fce, self.fiso)
    }
}
