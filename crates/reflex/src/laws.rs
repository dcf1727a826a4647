//! The reflex laws of Geyer & Herr (2010), one function per muscle, each on the delayed
//! sensors of its joint and gated by its leg's [`GaitPhase`]. `[x]+ = max(x, 0)`; S0 is
//! the pre-stimulation. Each returns the muscle's STIM before clipping to 0–1 (the
//! controller clips).
//!
//! Rectus femoris has no law in Geyer & Herr. We give it a **length reflex in lift-off
//! and swing** (Ong et al. 2019's role, not SCONE's second hip flexor): in pre-swing the
//! knee flexes fast and stretches rectus femoris, whose burst in people (Perry: 55–66 % of
//! the cycle) brakes that flexion and helps flex the hip. A second copy of the hip flexor's
//! laws would duplicate iliopsoas (they share the hip moment arm's sign) and leave the
//! knee unbraked at toe-off, where our open-loop gaits overshoot knee flexion.

use crate::params::ReflexController;
use crate::phase::GaitPhase;

/// Hip-delayed sensors of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HipSensors {
    /// Glutei force, F/FMAX.
    pub f_glu: f64,
    /// Hamstrings force, F/FMAX.
    pub f_ham: f64,
    /// Iliopsoas length, LCE/LCEOPT.
    pub l_hfl: f64,
    /// Hamstrings length, LCE/LCEOPT.
    pub l_ham: f64,
    /// Rectus femoris length, LCE/LCEOPT.
    pub l_rf: f64,
    /// Trunk pitch, forward lean from vertical, rad.
    pub pitch: f64,
    /// Trunk pitch rate, rad/s.
    pub pitch_rate: f64,
    /// This leg's load, body weights.
    pub load_bw: f64,
}

/// Knee-delayed sensors of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KneeSensors {
    /// Vasti force, F/FMAX.
    pub f_vas: f64,
    /// Knee flexion, rad (0 straight).
    pub knee_flexion: f64,
    /// Knee flexion rate, rad/s (negative while extending).
    pub knee_flexion_rate: f64,
    /// The other leg's load, body weights.
    pub contralateral_load_bw: f64,
}

/// Ankle-delayed sensors of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AnkleSensors {
    /// Soleus force, F/FMAX.
    pub f_sol: f64,
    /// Gastrocnemius force, F/FMAX.
    pub f_gas: f64,
    /// Tibialis anterior length, LCE/LCEOPT.
    pub l_ta: f64,
}

#[inline]
fn pos(x: f64) -> f64 {
    x.max(0.0)
}

/// Geyer & Herr 2010, soleus: S0 + G_SOL·F_SOL in stance, S0 in swing.
pub fn soleus(c: &ReflexController, phase: GaitPhase, a: &AnkleSensors) -> f64 {
    let s0 = c.pre_stim;
    if phase.is_stance() {
        s0 + c.soleus.force_gain * a.f_sol
    } else {
        s0
    }
}

/// Geyer & Herr 2010, tibialis anterior: S0 + G_TA·[l_TA − l_off]+ in every state, minus
/// G_SOL,TA·F_SOL in stance.
pub fn tibialis_anterior(c: &ReflexController, phase: GaitPhase, a: &AnkleSensors) -> f64 {
    let p = &c.tibialis_anterior;
    let length = c.pre_stim + p.length_gain * pos(a.l_ta - p.length_offset);
    if phase.is_stance() {
        length - p.soleus_force_gain * a.f_sol
    } else {
        length
    }
}

/// Geyer & Herr 2010, gastrocnemius: S0 + G_GAS·F_GAS in stance, S0 in swing.
pub fn gastrocnemius(c: &ReflexController, phase: GaitPhase, a: &AnkleSensors) -> f64 {
    let s0 = c.pre_stim;
    if phase.is_stance() {
        s0 + c.gastrocnemius.force_gain * a.f_gas
    } else {
        s0
    }
}

/// Geyer & Herr 2010, vasti: in landing and stance S0,VAS + G_VAS·F_VAS, minus
/// k_φ·[φ_off − φ]+ while the knee extends (φ̇ < 0) nearly straight (φ < φ_off: knee
/// flexion φ); in lift-off also minus the other leg's load times its gain (double
/// support hands the body over). S0 in swing.
pub fn vasti(c: &ReflexController, phase: GaitPhase, k: &KneeSensors) -> f64 {
    let p = &c.vasti;
    match phase {
        GaitPhase::Swing => c.pre_stim,
        _ => {
            let mut s = p.stance_stim + p.force_gain * k.f_vas;
            if k.knee_flexion_rate < 0.0 {
                s -= p.knee_gain * pos(p.knee_flexion_offset_rad - k.knee_flexion);
            }
            if phase == GaitPhase::Liftoff {
                s -= p.contralateral_load_gain * k.contralateral_load_bw;
            }
            s
        }
    }
}

/// Geyer & Herr 2010, trunk balance of a stance hip muscle: the PD term
/// `k_p·(θ − θ_ref) + k_d·θ̇` of the trunk pitch θ, weighted by this leg's load (the leg
/// that bears the body balances it), for an extensor (`extensor`: `[PD]+`, it pulls a
/// forward-pitching trunk back) or a flexor (`[−PD]+`).
pub fn stance_balance(
    c: &ReflexController,
    b: &crate::params::StanceBalance,
    h: &HipSensors,
    extensor: bool,
) -> f64 {
    let pd = b.pitch_gain * (h.pitch - c.trunk.pitch_ref_rad) + b.pitch_rate_gain * h.pitch_rate;
    let drive = if extensor { pos(pd) } else { pos(-pd) };
    b.stance_stim + h.load_bw.clamp(0.0, 1.0) * drive
}

/// Geyer & Herr 2010, hamstrings: trunk balance in stance; S0 + G_HAM·F_HAM in swing and
/// landing (the late-swing brake).
pub fn hamstrings(c: &ReflexController, phase: GaitPhase, h: &HipSensors) -> f64 {
    if phase.is_stance() {
        c.pre_stim + stance_balance(c, &c.hamstrings.stance, h, true)
    } else {
        c.pre_stim + c.hamstrings.swing_force_gain * h.f_ham
    }
}

/// Geyer & Herr 2010, glutei: trunk balance in stance, minus ΔS in lift-off (swing
/// initiation); S0 + G_GLU·F_GLU in swing and landing.
pub fn glutei(c: &ReflexController, phase: GaitPhase, h: &HipSensors) -> f64 {
    if phase.is_stance() {
        let s = c.pre_stim + stance_balance(c, &c.glutei.stance, h, true);
        if phase == GaitPhase::Liftoff {
            s - c.swing_initiation.stim_change
        } else {
            s
        }
    } else {
        c.pre_stim + c.glutei.swing_force_gain * h.f_glu
    }
}

/// Geyer & Herr 2010, iliopsoas (hip flexor): trunk balance in stance, plus ΔS in
/// lift-off (swing initiation); in swing and landing S0 + G_HFL·[l_HFL − l_off]+ −
/// G_HAM,HFL·[l_HAM − l_off,HAM]+ + k_lean·(θ − θ_ref) (flex the hip, less so as the
/// hamstrings stretch at the end of swing, more with a forward-leaning trunk).
pub fn iliopsoas(c: &ReflexController, phase: GaitPhase, h: &HipSensors) -> f64 {
    let p = &c.iliopsoas;
    if phase.is_stance() {
        let s = c.pre_stim + stance_balance(c, &p.stance, h, false);
        if phase == GaitPhase::Liftoff {
            s + c.swing_initiation.stim_change
        } else {
            s
        }
    } else {
        c.pre_stim + p.swing_length_gain * pos(h.l_hfl - p.swing_length_offset)
            - p.hamstring_length_gain * pos(h.l_ham - p.hamstring_length_offset)
            + p.trunk_lean_gain * (h.pitch - c.trunk.pitch_ref_rad)
    }
}

/// Rectus femoris (our role, see the module docs): S0 + G_RF·[l_RF − l_off]+ in lift-off
/// and swing, S0 otherwise.
pub fn rectus_femoris(c: &ReflexController, phase: GaitPhase, h: &HipSensors) -> f64 {
    let p = &c.rectus_femoris;
    match phase {
        GaitPhase::Liftoff | GaitPhase::Swing => {
            c.pre_stim + p.length_gain * pos(h.l_rf - p.length_offset)
        }
        _ => c.pre_stim,
    }
}

/// The eight STIMs of one leg, in `metab_gait::names::MUSCLE_GROUPS` order, clipped to
/// 0–1.
pub fn leg_stims(
    c: &ReflexController,
    phase: GaitPhase,
    h: &HipSensors,
    k: &KneeSensors,
    a: &AnkleSensors,
) -> [f64; 8] {
    [
        iliopsoas(c, phase, h),
        glutei(c, phase, h),
        hamstrings(c, phase, h),
        rectus_femoris(c, phase, h),
        vasti(c, phase, k),
        gastrocnemius(c, phase, a),
        soleus(c, phase, a),
        tibialis_anterior(c, phase, a),
    ]
    .map(|s| s.clamp(0.0, 1.0))
}
