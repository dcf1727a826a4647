//! Checked conversions from the C structs to the energy crate's types.

use metab_energy::{
    limits, Bhargava04Shortening, EnergyModel, EnergyOptions, EnergyParams, EnergyRates, HeatFloor,
    MuscleEnergy, MuscleMass, MuscleState, SlowTwitchCap, Smoothing,
};

use crate::{
    MetabMuscle, MetabMuscleState, MetabOptions, MetabRates, METAB_HEAT_FLOOR_AM_BEFORE_S,
    METAB_HEAT_FLOOR_NONE, METAB_HEAT_FLOOR_TOTAL_AFTER_S, METAB_MODEL_BHARGAVA04,
    METAB_MODEL_BHARGAVA04_FORCE_DEPENDENT, METAB_MODEL_UCHIDA16, METAB_MODEL_UMB03,
    METAB_MODEL_UMB10, METAB_SLOW_TWITCH_CAP_AFTER_WEIGHTING,
    METAB_SLOW_TWITCH_CAP_BEFORE_WEIGHTING, METAB_SLOW_TWITCH_CAP_NONE,
};

/// The defaults of [`EnergyOptions`] as a [`MetabOptions`].
pub(crate) fn default_options() -> MetabOptions {
    let d = EnergyOptions::default();
    MetabOptions {
        model: METAB_MODEL_UMB03,
        heat_floor: METAB_HEAT_FLOOR_TOTAL_AFTER_S,
        slow_twitch_cap: METAB_SLOW_TWITCH_CAP_BEFORE_WEIGHTING,
        aerobic_factor: d.aerobic_factor,
        heat_floor_w_per_kg: d.heat_floor_w_per_kg,
        vmax_ft: d.vmax_ft,
        ft_st_vmax_ratio: d.ft_st_vmax_ratio,
        smooth_b: 0.0,
        smooth_epsilon: 0.0,
    }
}

/// The options, checked.
pub(crate) fn options(o: &MetabOptions) -> Result<EnergyOptions, String> {
    let model = match o.model {
        METAB_MODEL_UMB03 => EnergyModel::Umb03,
        METAB_MODEL_UMB10 => EnergyModel::Umb10,
        METAB_MODEL_UCHIDA16 => EnergyModel::Uchida16,
        METAB_MODEL_BHARGAVA04 => EnergyModel::BHARGAVA04,
        METAB_MODEL_BHARGAVA04_FORCE_DEPENDENT => EnergyModel::Bhargava04 {
            shortening: Bhargava04Shortening::ForceDependent,
        },
        other => {
            return Err(format!(
                "`model` = {other} is not a METAB_MODEL_* value (0 to 4)"
            ))
        }
    };
    let heat_floor = match o.heat_floor {
        METAB_HEAT_FLOOR_TOTAL_AFTER_S => HeatFloor::TotalHeatAfterS,
        METAB_HEAT_FLOOR_AM_BEFORE_S => HeatFloor::ActivationMaintenanceBeforeS,
        METAB_HEAT_FLOOR_NONE => HeatFloor::None,
        other => {
            return Err(format!(
                "`heat_floor` = {other} is not a METAB_HEAT_FLOOR_* value (0 to 2)"
            ))
        }
    };
    let slow_twitch_cap = match o.slow_twitch_cap {
        METAB_SLOW_TWITCH_CAP_BEFORE_WEIGHTING => SlowTwitchCap::BeforeWeighting,
        METAB_SLOW_TWITCH_CAP_AFTER_WEIGHTING => SlowTwitchCap::AfterWeighting,
        METAB_SLOW_TWITCH_CAP_NONE => SlowTwitchCap::None,
        other => {
            return Err(format!(
                "`slow_twitch_cap` = {other} is not a METAB_SLOW_TWITCH_CAP_* value (0 to 2)"
            ))
        }
    };
    let smoothing = if o.smooth_b == 0.0 {
        None
    } else {
        Some(Smoothing {
            b: o.smooth_b,
            epsilon: (o.smooth_epsilon != 0.0).then_some(o.smooth_epsilon),
        })
    };
    let opts = EnergyOptions {
        aerobic_factor: o.aerobic_factor,
        heat_floor,
        heat_floor_w_per_kg: o.heat_floor_w_per_kg,
        slow_twitch_cap,
        vmax_ft: o.vmax_ft,
        ft_st_vmax_ratio: o.ft_st_vmax_ratio,
        model,
        smoothing,
    };
    opts.validate().map_err(|e| e.to_string())?;
    Ok(opts)
}

/// One muscle's compiled model, checked.
pub(crate) fn muscle(m: &MetabMuscle, opts: &EnergyOptions) -> Result<MuscleEnergy, String> {
    let mut params =
        EnergyParams::new(m.ft_percent, MuscleMass::Kg(m.mass_kg)).map_err(|e| e.to_string())?;
    if m.fmax_n != 0.0 {
        params = params.with_fmax_n(m.fmax_n).map_err(|e| e.to_string())?;
    }
    MuscleEnergy::new(&params, opts).map_err(|e| e.to_string())
}

/// Whether `s` passes [`MuscleState::validate`]: the same conditions (the ranges of
/// [`limits`]) as comparisons only (NaN fails every one), combined without branches, for
/// the hot path.
#[inline]
pub(crate) fn state_ok(s: &MetabMuscleState) -> bool {
    (s.stim >= 0.0)
        & (s.stim <= 1.0)
        & (s.act >= 0.0)
        & (s.act <= 1.0)
        & (s.fiso >= 0.0)
        & (s.fiso <= 1.0)
        & (s.lce_m > 0.0)
        & (s.lce_m <= limits::LCE_M_MAX)
        & (s.lce_opt_m >= limits::LCE_OPT_M.0)
        & (s.lce_opt_m <= limits::LCE_OPT_M.1)
        & (s.fce_n >= 0.0)
        & (s.fce_n <= limits::FCE_N_MAX)
        & (s.fpe_n >= 0.0)
        & (s.fpe_n <= limits::FCE_N_MAX)
        & (s.vce_m_per_s.abs() <= limits::VCE_REL_MAX * s.lce_opt_m)
}

/// Whether every term of `r` is finite (the last guard before a rate leaves the library;
/// the ranges of [`limits`] are meant to make it always true).
#[inline]
pub(crate) fn rates_ok(r: &EnergyRates) -> bool {
    r.activation_heat.is_finite()
        & r.maintenance_heat.is_finite()
        & r.sl_heat.is_finite()
        & r.work_rate.is_finite()
        & r.total.is_finite()
}

/// The energy crate's state from the C one (unchecked: see [`state_ok`], [`state`]).
#[inline]
pub(crate) fn state_unchecked(s: &MetabMuscleState) -> MuscleState {
    MuscleState {
        stim: s.stim,
        act: s.act,
        lce: s.lce_m,
        lce_opt: s.lce_opt_m,
        vce: s.vce_m_per_s,
        fce: s.fce_n,
        fiso: s.fiso,
        fpe: s.fpe_n,
    }
}

/// The state, checked by the energy crate (its message names the field).
pub(crate) fn state(s: &MetabMuscleState) -> Result<MuscleState, String> {
    let st = state_unchecked(s);
    st.validate().map_err(|e| e.to_string())?;
    Ok(st)
}

impl From<EnergyRates> for MetabRates {
    #[inline]
    fn from(r: EnergyRates) -> Self {
        MetabRates {
            activation_heat: r.activation_heat,
            maintenance_heat: r.maintenance_heat,
            sl_heat: r.sl_heat,
            work_rate: r.work_rate,
            total: r.total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_check_agrees_with_the_energy_crates_validation() {
        let values = [
            f64::NAN,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            1e-308,
            1e-300,
            1e-7,
            0.5,
            1.0,
            1.0 + 1e-15,
            7.0,
            99.0,
            200.0,
            1e10,
            1e308,
            f64::INFINITY,
        ];
        let base = MetabMuscleState {
            stim: 0.5,
            act: 0.5,
            lce_m: 0.08,
            lce_opt_m: 0.08,
            vce_m_per_s: -0.1,
            fce_n: 100.0,
            fiso: 0.9,
            fpe_n: 50.0,
        };
        let mut checked = 0;
        for field in 0..8 {
            for &v in &values {
                let mut s = base;
                match field {
                    0 => s.stim = v,
                    1 => s.act = v,
                    2 => s.lce_m = v,
                    3 => s.lce_opt_m = v,
                    4 => s.vce_m_per_s = v,
                    5 => s.fce_n = v,
                    6 => s.fiso = v,
                    _ => s.fpe_n = v,
                }
                assert_eq!(state_ok(&s), state(&s).is_ok(), "field {field} = {v}");
                checked += 1;
            }
        }
        assert_eq!(checked, 8 * values.len());
    }
}
