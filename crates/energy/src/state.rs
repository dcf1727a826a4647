//! The instantaneous state of one muscle, as the energy model sees it.

use serde::{Deserialize, Serialize};

use crate::error::{finite, magnitude, within, EnergyError};
use crate::limits;

/// One muscle's state at an instant: the inputs of the energy-rate model.
///
/// Units are SI. The CE velocity `vce` is **negative while shortening** (the paper's
/// convention) and positive while lengthening.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MuscleState {
    /// Neural excitation STIM, 0–1.
    pub stim: f64,
    /// Active state ACT, 0–1.
    pub act: f64,
    /// Contractile-element length LCE, m.
    pub lce: f64,
    /// Optimal CE length LCEOPT, m.
    pub lce_opt: f64,
    /// CE velocity VCE, m/s (negative = shortening).
    pub vce: f64,
    /// CE force FCE, N.
    pub fce: f64,
    /// Normalised isometric force at the current length, FISO (0–1). Used only when
    /// LCE > LCEOPT.
    pub fiso: f64,
    /// Passive fibre force FPE (of the parallel elastic element), N, ≥ 0; 0 (the serde
    /// default) when the muscle has none or it is not known. Only BHARGAVA04 reads it:
    /// its shortening-heat coefficient α scales with the whole fibre force FCE + FPE, as
    /// OpenSim's Bhargava2004 probes take it ([`crate::bhargava04`]); every work rate
    /// stays that of the active force FCE.
    #[serde(default)]
    pub fpe: f64,
}

impl MuscleState {
    /// Checks that every field is finite and in range: STIM and ACT in `[0, 1]`,
    /// LCE in `(0, 100 m]`, LCEOPT in `[1 µm, 10 m]`, |VCE| ≤ 1000 LCEOPT/s, FCE in
    /// `[0, 1e9 N]`, FISO in `[0, 1]`, FPE in `[0, 1e9 N]` (the ranges of
    /// [`crate::limits`]).
    ///
    /// [`crate::rates`] does not check (it is on the hot path of a simulation); call this
    /// on states that come from outside.
    ///
    /// # Errors
    /// [`EnergyError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), EnergyError> {
        within("stim", self.stim, 0.0, 1.0, "0 to 1")?;
        within("act", self.act, 0.0, 1.0, "0 to 1")?;
        magnitude(
            "lce_m",
            self.lce,
            (0.0, limits::LCE_M_MAX),
            "0 < LCE <= 100 m",
        )?;
        magnitude(
            "lce_opt_m",
            self.lce_opt,
            limits::LCE_OPT_M,
            "1e-6 m to 10 m",
        )?;
        finite("vce_m_per_s", self.vce)?;
        if self.vce.abs() > limits::VCE_REL_MAX * self.lce_opt {
            return Err(EnergyError::OutOfRange {
                field: "vce_m_per_s",
                value: self.vce,
                expected: "|VCE| <= 1000 LCEOPT/s (VMAX is 12 LCEOPT/s)",
            });
        }
        finite("fce_n", self.fce)?;
        if self.fce < 0.0 {
            return Err(EnergyError::OutOfRange {
                field: "fce_n",
                value: self.fce,
                expected: ">= 0 (a muscle only pulls)",
            });
        }
        within("fce_n", self.fce, 0.0, limits::FCE_N_MAX, "0 to 1e9 N")?;
        within("fiso", self.fiso, 0.0, 1.0, "0 to 1")?;
        within("fpe_n", self.fpe, 0.0, limits::FCE_N_MAX, "0 to 1e9 N")?;
        Ok(())
    }

    /// Normalised CE velocity Ṽ = VCE / LCEOPT, LCEOPT/s.
    #[inline]
    pub fn v_rel(&self) -> f64 {
        self.vce / self.lce_opt
    }

    /// Whether the fibres are longer than optimal, where FISO scales maintenance and
    /// shortening/lengthening heat.
    #[inline]
    pub fn beyond_optimum(&self) -> bool {
        self.lce > self.lce_opt
    }
}
