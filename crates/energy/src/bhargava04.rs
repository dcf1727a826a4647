//! BHARGAVA04: Bhargava, Pandy & Anderson (2004), *A phenomenological model for estimating
//! metabolic energy consumption in muscle contraction*, J. Biomech. 37:81–88, as
//! `energy-variants.md` restates it.
//!
//! The paper gives rates in W per muscle, `m·[...]` for activation and maintenance; this
//! crate returns every term per kg of muscle like the other models, so the activation and
//! maintenance functions here are the bracketed terms and the shortening heat is divided by
//! the mass. u is the excitation STIM, r the slow-twitch fraction, f = 1 − r. There is no
//! aerobic factor S. The same resting floor on heat as UMB03 applies
//! ([`crate::HeatFloor`], with S = 1) and the whole-body basal rate is UMB03's.
//!
//! The force of the shortening-heat coefficient α is the whole fibre force, active +
//! passive: `FCE + FPE` ([`fibre_force`], [`crate::MuscleState::fpe`]), as OpenSim's
//! `Bhargava2004MuscleMetabolicsProbe` and `Bhargava2004SmoothedMuscleMetabolics` take it
//! (`getFiberForce`); the work rate is of the active force FCE alone (OpenSim's
//! `getActiveFiberForce`). The paper's "F_CE" does not say which; a muscle with no parallel
//! elastic element, or whose passive force is not given (FPE = 0), gets the same α either
//! way.

use std::f64::consts::FRAC_PI_2;

use crate::options::Bhargava04Shortening;
use crate::rates::{floor_heat, EnergyRates, MuscleEnergy};
use crate::smooth::{Exact, Switches};
use crate::state::MuscleState;

/// Recruitment terms `(sin(πu/2), 1 − cos(πu/2))` of slow and fast fibres at excitation u.
/// `1 − cos` is evaluated as `2·sin²(πu/4)` (no cancellation at small u).
#[inline]
pub fn recruitment(stim: f64) -> (f64, f64) {
    let q = (0.5 * FRAC_PI_2 * stim).sin();
    ((FRAC_PI_2 * stim).sin(), 2.0 * q * q)
}

/// Activation heat rate `Ȧ/m = 40·r·sin(πu/2) + 133·f·(1 − cos(πu/2))`, W/kg
/// (BHARGAVA04 activation heat).
#[inline]
pub fn activation_heat(slow_fraction: f64, sin_u: f64, one_minus_cos_u: f64) -> f64 {
    40.0 * slow_fraction * sin_u + 133.0 * (1.0 - slow_fraction) * one_minus_cos_u
}

/// Maintenance heat rate `Ṁ/m = g(LCE/LCEOPT)·[74·r·sin(πu/2) + 111·f·(1 − cos(πu/2))]`,
/// W/kg (BHARGAVA04 maintenance heat); `g` is [`length_dependence`].
#[inline]
pub fn maintenance_heat(slow_fraction: f64, sin_u: f64, one_minus_cos_u: f64, g: f64) -> f64 {
    g * (74.0 * slow_fraction * sin_u + 111.0 * (1.0 - slow_fraction) * one_minus_cos_u)
}

/// Length dependence of maintenance heat `g(l)`, l = LCE/LCEOPT (BHARGAVA04): piecewise
/// linear through (0, 0.5), (0.5, 0.5), (1, 1), (1.5, 0), and 0 beyond 1.5.
#[inline]
pub fn length_dependence(l: f64) -> f64 {
    length_dependence_sw(Exact, l)
}

/// [`length_dependence`] over exact or smooth switches, as its kinks:
/// `0.5 + max(l − 0.5, 0) − 3·max(l − 1, 0) + 2·max(l − 1.5, 0)` (ε in LCE/LCEOPT).
#[inline]
pub(crate) fn length_dependence_sw<S: Switches>(sw: S, l: f64) -> f64 {
    0.5 + sw.pos(l - 0.5, 1.0) - 3.0 * sw.pos(l - 1.0, 1.0) + 2.0 * sw.pos(l - 1.5, 1.0)
}

/// The fibre force that the shortening-heat coefficient α scales with, N: active +
/// passive, `F = FCE + FPE` (OpenSim's Bhargava2004 probes; FPE = 0 when not given).
#[inline]
pub fn fibre_force(fce: f64, fpe: f64) -> f64 {
    fce + fpe
}

/// Shortening-heat coefficient while shortening, N (BHARGAVA04):
/// `α = 0.25·F` (constant form) or `0.16·FISO·FMAX·ACT + 0.18·F` (force-dependent), F the
/// fibre force [`fibre_force`].
#[inline]
pub fn alpha_shortening(force_dependent: bool, f: f64, fiso: f64, fmax: f64, act: f64) -> f64 {
    if force_dependent {
        0.16 * fiso * fmax * act + 0.18 * f
    } else {
        0.25 * f
    }
}

/// Shortening-heat coefficient while lengthening, N (BHARGAVA04): 0 (constant form) or
/// `0.157·F` (force-dependent), F the fibre force [`fibre_force`].
#[inline]
pub fn alpha_lengthening(force_dependent: bool, f: f64) -> f64 {
    if force_dependent {
        0.157 * f
    } else {
        0.0
    }
}

/// Shortening heat rate of the muscle `Ṡ = −α·V`, W (BHARGAVA04), V in m/s (negative while
/// shortening), α from [`alpha_shortening`] or [`alpha_lengthening`].
#[inline]
pub fn shortening_heat_w(alpha: f64, vce: f64) -> f64 {
    -alpha * vce
}

/// The BHARGAVA04 breakdown of one state, W/kg, over exact or smooth switches.
///
/// The velocity sign splits VCE into its negative (shortening) and positive (lengthening)
/// parts, each with its own α (of the fibre force FCE + FPE); the work rate is −FCE·V; the
/// length curve and the floor are soft maxima when smooth.
#[inline]
pub(crate) fn rates<S: Switches>(
    m: &MuscleEnergy,
    st: &MuscleState,
    sw: S,
    shortening: Bhargava04Shortening,
) -> EnergyRates {
    let slow = 1.0 - m.ft;
    let (sin_u, omc_u) = recruitment(st.stim);
    let g = length_dependence_sw(sw, st.lce / st.lce_opt);
    let mut activation_heat = activation_heat(slow, sin_u, omc_u);
    let mut maintenance_heat = maintenance_heat(slow, sin_u, omc_u, g);

    let force_dependent = shortening == Bhargava04Shortening::ForceDependent;
    let vce_shortening = -sw.pos(-st.vce, st.lce_opt);
    let vce_lengthening = sw.pos(st.vce, st.lce_opt);
    let f = fibre_force(st.fce, st.fpe);
    let sl_w = shortening_heat_w(
        alpha_shortening(force_dependent, f, st.fiso, m.fmax_n, st.act),
        vce_shortening,
    ) + shortening_heat_w(alpha_lengthening(force_dependent, f), vce_lengthening);
    let sl_heat = sl_w * m.inv_mass;

    // No aerobic factor in BHARGAVA04: the floor reading is applied with S = 1.
    (activation_heat, maintenance_heat) = floor_heat(
        sw,
        m.floor,
        m.floor_w_per_kg,
        1.0,
        activation_heat,
        maintenance_heat,
        sl_heat,
    );
    let work_rate = -st.fce * st.vce * m.inv_mass;
    EnergyRates::from_terms(activation_heat, maintenance_heat, sl_heat, work_rate)
}
