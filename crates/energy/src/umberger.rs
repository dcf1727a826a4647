//! The Umberger family (UMB03, UMB10, UCHIDA16) evaluated over exact or smooth switches.
//!
//! One assembly of UMB03 Eqs. 7–18 ([`crate::heat`]) in which each switch is a
//! [`Switches`] call, with the variants' changes ([`crate::umb10`], [`crate::uchida16`]) as
//! flags of the compiled model. The exact default UMB03 path does not come here: it is
//! [`MuscleEnergy::rates`]'s own branchy code, kept as it was (and checked equal to this
//! one with [`crate::smooth::Exact`] switches by the tests).

use crate::heat;
use crate::options::SlowTwitchCap;
use crate::rates::{floor_heat, EnergyRates, MuscleEnergy};
use crate::smooth::Switches;
use crate::state::MuscleState;
use crate::{uchida16, umb10};

/// Activation scaling `A` (UMB03 Eq. 15) over switches: `STIM` if STIM > ACT, else
/// `(STIM + ACT)/2`.
#[inline]
pub(crate) fn activation_scaling_sw<S: Switches>(sw: S, stim: f64, act: f64) -> f64 {
    sw.select(stim - act, stim, 0.5 * (stim + act))
}

/// Shortening heat before activation, length and S scaling (UMB03 Eq. 11) over switches,
/// at `v_s ≤ 0` (the velocity's shortening part, LCEOPT/s); the slow-twitch cap is a
/// (soft) minimum with width ε·αS_ST in W/kg (ε in LCEOPT/s).
#[inline]
pub(crate) fn shortening_heat_full_sw<S: Switches>(
    sw: S,
    v_s: f64,
    ft: f64,
    m: &MuscleEnergy,
) -> f64 {
    let st_raw = -m.alpha_s_st * v_s;
    let st_max = m.alpha_s_st * m.vmax_st;
    let st_weighted = match m.cap {
        SlowTwitchCap::BeforeWeighting => (1.0 - ft) * sw.min(st_raw, st_max, m.alpha_s_st),
        SlowTwitchCap::AfterWeighting => sw.min((1.0 - ft) * st_raw, st_max, m.alpha_s_st),
        SlowTwitchCap::None => (1.0 - ft) * st_raw,
    };
    st_weighted - ft * m.alpha_s_ft * v_s
}

/// The breakdown of one state for UMB03, UMB10 or UCHIDA16, W/kg.
#[inline]
pub(crate) fn rates<S: Switches>(m: &MuscleEnergy, st: &MuscleState, sw: S) -> EnergyRates {
    let s = m.s;
    let length_factor = sw.select((st.lce - st.lce_opt) / st.lce_opt, st.fiso, 1.0);
    let a = activation_scaling_sw(sw, st.stim, st.act);

    // UCHIDA16: recruited fibre fractions in place of the muscle's.
    let (ft, h_am) = if m.recruitment {
        let ft = 1.0 - uchida16::recruited_slow_fraction(1.0 - m.ft, st.stim);
        (ft, heat::h_am_max(100.0 * ft))
    } else {
        (m.ft, m.h_am)
    };
    let (activation_heat, maintenance_heat) =
        heat::activation_maintenance_heat(h_am, heat::a_am(a), length_factor, s);

    // The velocity sign: shortening part v_s ≤ 0 and lengthening part v_l ≥ 0 of Ṽ.
    let vce_s = -sw.pos(-st.vce, st.lce_opt);
    let vce_l = sw.pos(st.vce, st.lce_opt);
    let (v_s, v_l) = (vce_s / st.lce_opt, vce_l / st.lce_opt);
    let shortening = shortening_heat_full_sw(sw, v_s, ft, m) * heat::a_s(a);
    let lengthening = heat::lengthening_heat_full(v_l, m.alpha_l) * a;
    let mut sl_heat = (shortening + lengthening) * length_factor * s;

    let (activation_heat, maintenance_heat) = floor_heat(
        sw,
        m.floor,
        m.floor_w_per_kg,
        s,
        activation_heat,
        maintenance_heat,
        sl_heat,
    );

    let work_rate = if m.work_shortening_only {
        umb10::work_rate_shortening_sw(sw, st.fce, st.vce, st.lce_opt, m.mass_kg)
    } else {
        heat::work_rate(st.fce, st.vce, 1.0) * m.inv_mass
    };
    if m.no_negative_total {
        let total = activation_heat + maintenance_heat + sl_heat + work_rate;
        sl_heat += uchida16::clamp_negative_total_sw(sw, total);
    }
    EnergyRates::from_terms(activation_heat, maintenance_heat, sl_heat, work_rate)
}
