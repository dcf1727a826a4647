//! UMB03 Fig. 1: isovelocity shortening from the plateau of a maximal tetanus, SEE
//! removed — force, power, total energy rate and initial mechanical efficiency against
//! shortening speed.
//!
//! # Protocol
//! * Fully active CE (STIM = ACT = 1, the tetanus plateau), SEE removed so the CE
//!   velocity is the imposed velocity (UMB03 "Isolated Muscle Actions"), at LCE = LCEOPT.
//! * Shortening speeds `v/vmax` from 0 to 1 in [`Fig1Protocol::points`] steps, with
//!   `vmax = BREL/AREL = 12 LCEOPT/s` (the unloaded speed at ACT = 1).
//! * Force `FCE/FMAX` from the force-velocity relation; power `ẇ = FCE·(−VCE)/m` and
//!   total energy rate `Ė = ḣA + ḣM + ḣSL + ẇ`, W/kg, from `metab-energy`, with
//!   S = 1.0 (anaerobic, the paper's Fig. 1 setting) and S = 1.5 (aerobic).
//! * Initial mechanical efficiency `ẇ/(ḣ + ẇ)` (Barclay et al. 1993: heat and work of
//!   the shortening only, no recovery heat) at the start of the ramp, so a function of
//!   velocity only. Its peak is found by golden-section search over `0 < v < vmax`.
//! * Two checks on that reading: the same ratio of **integrals** of work and of
//!   heat + work over a finite shortening ramp of [`Fig1Protocol::ramp_lceopt`] LCEOPT
//!   centred on LCEOPT (FISO < 1 on both sides), and the peak with the muscle mass from a
//!   specific tension of 0.50 MPa instead of 0.25 (same FMAX, half the mass; the paper
//!   reports 0.85 for it).

use std::collections::BTreeMap;

use metab_energy::{
    rates, EnergyOptions, EnergyParams, MuscleMass, MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA,
};
use metab_muscle::{MuscleParams, MuscleSet};
use serde::Serialize;

use crate::error::ReproduceError;
use crate::isovelocity::{tetanic_rates, tetanic_state, vmax_lceopt_per_s};
use crate::numeric::{golden_max, simpson};
use crate::plot::{Figure, Plot, Style};
use crate::report::{Band, Row, Section};

/// Settings of the Fig. 1 experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fig1Protocol {
    /// Number of speeds from 0 to vmax (inclusive). Default 41.
    pub points: usize,
    /// Length of the finite ramp of the ramp check, LCEOPT (centred on LCEOPT). Default 0.1.
    pub ramp_lceopt: f64,
    /// Specific tension of the σ check, Pa. Default 0.5e6.
    pub alt_specific_tension_pa: f64,
}

impl Default for Fig1Protocol {
    fn default() -> Self {
        Fig1Protocol {
            points: 41,
            ramp_lceopt: 0.1,
            alt_specific_tension_pa: 0.5e6,
        }
    }
}

/// Fig. 1 results for one muscle (arrays indexed by speed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig1Muscle {
    /// %FT.
    pub ft_percent: f64,
    /// vmax = BREL/AREL, LCEOPT/s.
    pub vmax_lceopt_per_s: f64,
    /// Shortening speed / vmax.
    pub v_over_vmax: Vec<f64>,
    /// FCE/FMAX.
    pub force_rel: Vec<f64>,
    /// CE power ẇ, W/kg.
    pub power_w_per_kg: Vec<f64>,
    /// Total energy rate Ė at S = 1.0, W/kg.
    pub total_rate_w_per_kg: Vec<f64>,
    /// Total energy rate Ė at S = 1.5, W/kg.
    pub total_rate_aerobic_w_per_kg: Vec<f64>,
    /// Initial efficiency ẇ/(ḣ + ẇ) at S = 1.0.
    pub efficiency: Vec<f64>,
    /// Initial efficiency at S = 1.5.
    pub efficiency_aerobic: Vec<f64>,
    /// Peak initial efficiency at S = 1.0.
    pub peak_efficiency_anaerobic: f64,
    /// Speed of that peak / vmax.
    pub peak_v_over_vmax_anaerobic: f64,
    /// Peak initial efficiency at S = 1.5.
    pub peak_efficiency_aerobic: f64,
    /// Peak (S = 1.0) of work/(heat + work) integrated over the finite ramp.
    pub peak_efficiency_ramp_anaerobic: f64,
    /// Peak initial efficiency (S = 1.0) with the mass from the alternative specific tension.
    pub peak_efficiency_alt_tension_anaerobic: f64,
    /// CE work rate ẇ at the S = 1.0 peak, W/kg.
    pub peak_work_rate_w_per_kg: f64,
    /// Heat rate ḣAM + ḣSL (S = 1.0) at the S = 1.0 peak, W/kg.
    pub peak_heat_rate_w_per_kg: f64,
}

/// Initial efficiency ẇ/(ḣ + ẇ) at LCEOPT and shortening speed `s` LCEOPT/s (> 0).
fn efficiency_at(p: &MuscleParams, e: &EnergyParams, o: &EnergyOptions, s: f64) -> f64 {
    let r = tetanic_rates(p, e, o, p.lce_opt(), -s);
    if r.total > 0.0 {
        r.work_rate / r.total
    } else {
        0.0
    }
}

/// work/(heat + work) integrated over a shortening ramp of `ramp` LCEOPT centred on
/// LCEOPT at speed `s` LCEOPT/s. At constant speed dt ∝ dLCE, so both integrals are
/// taken over length (Simpson, 64 intervals).
fn ramp_efficiency(
    p: &MuscleParams,
    e: &EnergyParams,
    o: &EnergyOptions,
    s: f64,
    ramp: f64,
) -> f64 {
    let (a, b) = (
        p.lce_opt() * (1.0 - ramp / 2.0),
        p.lce_opt() * (1.0 + ramp / 2.0),
    );
    let work = simpson(|l| tetanic_rates(p, e, o, l, -s).work_rate, a, b, 64);
    let total = simpson(|l| tetanic_rates(p, e, o, l, -s).total, a, b, 64);
    if total > 0.0 {
        work / total
    } else {
        0.0
    }
}

/// Runs the Fig. 1 protocol (module docs) for muscle `p`.
///
/// # Errors
/// [`ReproduceError::Protocol`] for fewer than 3 points or a ramp outside (0, 1);
/// [`ReproduceError::Energy`] for a bad alternative specific tension.
pub fn isovelocity_shortening(
    p: &MuscleParams,
    proto: &Fig1Protocol,
) -> Result<Fig1Muscle, ReproduceError> {
    if proto.points < 3 {
        return Err(ReproduceError::Protocol {
            field: "fig1.points",
            value: proto.points as f64,
            expected: ">= 3",
        });
    }
    if !(proto.ramp_lceopt > 0.0 && proto.ramp_lceopt < 1.0) {
        return Err(ReproduceError::Protocol {
            field: "fig1.ramp_lceopt",
            value: proto.ramp_lceopt,
            expected: "0 < ramp < 1",
        });
    }
    let e = p.energy_params();
    let an = EnergyOptions::anaerobic();
    let ae = EnergyOptions::aerobic();
    let vmax = vmax_lceopt_per_s(p);
    let n = proto.points;
    let mut out = Fig1Muscle {
        ft_percent: p.ft_percent(),
        vmax_lceopt_per_s: vmax,
        v_over_vmax: Vec::with_capacity(n),
        force_rel: Vec::with_capacity(n),
        power_w_per_kg: Vec::with_capacity(n),
        total_rate_w_per_kg: Vec::with_capacity(n),
        total_rate_aerobic_w_per_kg: Vec::with_capacity(n),
        efficiency: Vec::with_capacity(n),
        efficiency_aerobic: Vec::with_capacity(n),
        peak_efficiency_anaerobic: 0.0,
        peak_v_over_vmax_anaerobic: 0.0,
        peak_efficiency_aerobic: 0.0,
        peak_efficiency_ramp_anaerobic: 0.0,
        peak_efficiency_alt_tension_anaerobic: 0.0,
        peak_work_rate_w_per_kg: 0.0,
        peak_heat_rate_w_per_kg: 0.0,
    };
    for i in 0..n {
        let x = i as f64 / (n - 1) as f64;
        let s = x * vmax;
        let state = tetanic_state(p, p.lce_opt(), -s);
        let r1 = rates(&e, &an, &state);
        let r15 = rates(&e, &ae, &state);
        out.v_over_vmax.push(x);
        out.force_rel.push(state.fce / p.fmax());
        out.power_w_per_kg.push(r1.work_rate);
        out.total_rate_w_per_kg.push(r1.total);
        out.total_rate_aerobic_w_per_kg.push(r15.total);
        out.efficiency.push(if r1.total > 0.0 {
            r1.work_rate / r1.total
        } else {
            0.0
        });
        out.efficiency_aerobic.push(if r15.total > 0.0 {
            r15.work_rate / r15.total
        } else {
            0.0
        });
    }

    let tol = 1e-7 * vmax;
    let (s_peak, peak) = golden_max(|s| efficiency_at(p, &e, &an, s), 0.0, vmax, tol);
    out.peak_efficiency_anaerobic = peak;
    out.peak_v_over_vmax_anaerobic = s_peak / vmax;
    let at_peak = tetanic_rates(p, &e, &an, p.lce_opt(), -s_peak);
    out.peak_work_rate_w_per_kg = at_peak.work_rate;
    out.peak_heat_rate_w_per_kg = at_peak.heat();
    out.peak_efficiency_aerobic = golden_max(|s| efficiency_at(p, &e, &ae, s), 0.0, vmax, tol).1;
    out.peak_efficiency_ramp_anaerobic = golden_max(
        |s| ramp_efficiency(p, &e, &an, s, proto.ramp_lceopt),
        0.0,
        vmax,
        tol,
    )
    .1;
    let alt = EnergyParams::new(
        p.ft_percent(),
        MuscleMass::FromFmax {
            fmax_n: p.fmax(),
            lce_opt_m: p.lce_opt(),
            specific_tension_pa: proto.alt_specific_tension_pa,
            density_kg_per_m3: MUSCLE_DENSITY_KG_PER_M3,
        },
    )?;
    out.peak_efficiency_alt_tension_anaerobic =
        golden_max(|s| efficiency_at(p, &alt, &an, s), 0.0, vmax, tol).1;
    Ok(out)
}

/// Runs Fig. 1 for every muscle of `set`, keyed by name.
///
/// # Errors
/// As [`isovelocity_shortening`].
pub fn run(
    set: &MuscleSet,
    proto: &Fig1Protocol,
) -> Result<BTreeMap<String, Fig1Muscle>, ReproduceError> {
    set.iter()
        .map(|m| Ok((m.name.clone(), isovelocity_shortening(&m.params, proto)?)))
        .collect()
}

/// Tolerance on the Fig. 1 peak efficiencies (the same ±0.05 as the spec gives the
/// cyclic efficiencies; the paper states "about 0.60" / "over 0.60" and "0.50").
pub const PEAK_EFFICIENCY_TOL: f64 = 0.05;
/// The paper's peak initial efficiency, anaerobic (S = 1.0).
pub const PAPER_PEAK_ANAEROBIC: f64 = 0.60;
/// The paper's peak initial efficiency, aerobic (S = 1.5).
pub const PAPER_PEAK_AEROBIC: f64 = 0.50;
/// The paper's peak efficiency with σ = 0.50 MPa.
pub const PAPER_PEAK_ALT_TENSION: f64 = 0.85;

/// Muscles shown in the paper's Fig. 1 (and given target rows here).
pub const FIG1_MUSCLES: [&str; 2] = ["soleus", "rectus_femoris"];

/// Report rows: the peak efficiencies of the Fig. 1 muscles as targets, the checks and
/// the other muscles as information.
pub fn section(results: &BTreeMap<String, Fig1Muscle>, proto: &Fig1Protocol) -> Section {
    let mut rows = Vec::new();
    for name in FIG1_MUSCLES {
        let Some(r) = results.get(name) else { continue };
        let exp = format!("Fig. 1 {name}");
        let mouse = if r.ft_percent < 50.0 {
            "mouse ST ~0.30"
        } else {
            "mouse FT ~0.30"
        };
        rows.push(
            Row::info(
                &exp,
                "peak initial efficiency, S = 1.0",
                "> 0.60 (~0.60)",
                mouse,
                r.peak_efficiency_anaerobic,
                "",
            )
            .target(Band::around(PAPER_PEAK_ANAEROBIC, PEAK_EFFICIENCY_TOL)),
        );
        rows.push(
            Row::info(
                &exp,
                "peak initial efficiency, S = 1.5",
                "~0.50",
                "-",
                r.peak_efficiency_aerobic,
                "",
            )
            .target(Band::around(PAPER_PEAK_AEROBIC, PEAK_EFFICIENCY_TOL)),
        );
        rows.push(Row::info(
            &exp,
            "speed of peak efficiency (S = 1.0)",
            "-",
            "-",
            r.peak_v_over_vmax_anaerobic,
            "vmax",
        ));
        rows.push(Row::info(
            &exp,
            format!(
                "peak efficiency over a {:.2} LCEOPT ramp, S = 1.0",
                proto.ramp_lceopt
            ),
            "-",
            "-",
            r.peak_efficiency_ramp_anaerobic,
            "",
        ));
        rows.push(Row::info(
            &exp,
            format!(
                "peak efficiency, sigma = {:.2} MPa, S = 1.0",
                proto.alt_specific_tension_pa / 1e6
            ),
            "0.85",
            "-",
            r.peak_efficiency_alt_tension_anaerobic,
            "",
        ));
        let peak_power = r.power_w_per_kg.iter().copied().fold(0.0, f64::max);
        rows.push(Row::info(
            &exp,
            "peak power (grid)",
            "-",
            "-",
            peak_power,
            "W/kg",
        ));
    }
    for (name, r) in results
        .iter()
        .filter(|(n, _)| !FIG1_MUSCLES.contains(&n.as_str()))
    {
        rows.push(Row::info(
            format!("Fig. 1 {name}"),
            "peak initial efficiency, S = 1.0 / 1.5",
            "-",
            "-",
            r.peak_efficiency_anaerobic,
            format!("(S = 1.5: {:.3})", r.peak_efficiency_aerobic),
        ));
    }
    Section {
        id: "fig1".into(),
        title: "Fig. 1: isovelocity shortening from a maximal tetanus, SEE removed".into(),
        protocol: format!(
            "STIM = ACT = 1 at LCEOPT, CE speed imposed, {} speeds 0..vmax (vmax = BREL/AREL = 12 LCEOPT/s); \
             initial efficiency = work rate/(heat + work rate) at the start of the ramp; peak by golden section. \
             Muscle mass from the model's specific tension, sigma = {:.2} MPa, in every row but one check. \
             Checks: ratio of integrals over a {:.2} LCEOPT ramp centred on LCEOPT; the peak with the mass from sigma = {:.2} MPa.",
            proto.points,
            SPECIFIC_TENSION_PA / 1e6,
            proto.ramp_lceopt,
            proto.alt_specific_tension_pa / 1e6
        ),
        rows,
        notes: results
            .get(FIG1_MUSCLES[0])
            .map(|r| vec![paper_consistency_note(r, proto)])
            .unwrap_or_default(),
    }
}

/// Peak initial efficiency after scaling the work per kg by `k` (mass ∝ 1/σ: heat per kg
/// does not depend on σ, work per kg is (σ/ρ)·(FCE/FMAX)·Ṽ) or the heat by `k_heat` (S):
/// at the speed that maximises ẇ/(ḣ + ẇ) the ratio ḣ/ẇ is smallest, and scaling either
/// term by a constant keeps that speed, so `e' = k·e / (k·e + k_heat·(1 − e))`.
pub fn rescaled_peak_efficiency(e: f64, k_work: f64, k_heat: f64) -> f64 {
    k_work * e / (k_work * e + k_heat * (1.0 - e))
}

/// Why the paper's Fig. 1 numbers cannot all follow from its own constants, with the
/// arithmetic, for muscle result `r` (the report's note).
pub fn paper_consistency_note(r: &Fig1Muscle, proto: &Fig1Protocol) -> String {
    let k = proto.alt_specific_tension_pa / SPECIFIC_TENSION_PA;
    let (e, paper) = (r.peak_efficiency_anaerobic, PAPER_PEAK_ANAEROBIC);
    let s_aer = EnergyOptions::aerobic().aerobic_factor / EnergyOptions::anaerobic().aerobic_factor;
    let needed_ratio = (1.0 - paper) / paper;
    let ratio = r.peak_heat_rate_w_per_kg / r.peak_work_rate_w_per_kg;
    format!(
        "Why the paper's Fig. 1 numbers cannot all follow from its constants (soleus). Heat per kg does not depend \
         on sigma and work per kg is (sigma/rho)(FCE/FMAX)V, so with sigma x{k:.1} the peak efficiency is exactly \
         {k:.0}e/({k:.0}e + 1 - e) of the peak e at {s0:.2} MPa (the speed of the peak does not move); S = {s_aer:.1} gives \
         e/(e + {s_aer:.1}(1 - e)). The paper's {paper:.2} implies {p_alt:.3} at {s1:.2} MPa (it reports {pa:.2}; {pa:.2} \
         would need {inv:.3} at {s0:.2} MPa) and {p_aer:.3} aerobic (it reports {paer:.2}: consistent). Ours: {e:.3} \
         gives {o_alt:.3} (the sigma row measures {m_alt:.3}) and {o_aer:.3} (measured {m_aer:.3}). {paper:.2} needs \
         heat/work = {needed_ratio:.3} at the best speed; at {v:.3} vmax the published constants give work {w:.1} W/kg \
         and heat {h:.1} W/kg (hAM = 1.28 %FT + 25 = {ham:.1} plus shortening heat), heat/work = {ratio:.3}: the heat \
         would have to be {more:.0} % higher, or the work {less:.0} % lower (sigma = {s_need:.3} MPa).",
        s0 = SPECIFIC_TENSION_PA / 1e6,
        s1 = proto.alt_specific_tension_pa / 1e6,
        p_alt = rescaled_peak_efficiency(paper, k, 1.0),
        pa = PAPER_PEAK_ALT_TENSION,
        inv = rescaled_peak_efficiency(PAPER_PEAK_ALT_TENSION, 1.0 / k, 1.0),
        p_aer = rescaled_peak_efficiency(paper, 1.0, s_aer),
        paer = PAPER_PEAK_AEROBIC,
        o_alt = rescaled_peak_efficiency(e, k, 1.0),
        m_alt = r.peak_efficiency_alt_tension_anaerobic,
        o_aer = rescaled_peak_efficiency(e, 1.0, s_aer),
        m_aer = r.peak_efficiency_aerobic,
        v = r.peak_v_over_vmax_anaerobic,
        w = r.peak_work_rate_w_per_kg,
        h = r.peak_heat_rate_w_per_kg,
        ham = metab_energy::heat::h_am_max(r.ft_percent),
        more = 100.0 * (needed_ratio / ratio - 1.0),
        less = 100.0 * (1.0 - ratio / needed_ratio),
        s_need = SPECIFIC_TENSION_PA / 1e6 * ratio / needed_ratio,
    )
}

/// The four panels of Fig. 1 (A–D) for the Fig. 1 muscles.
pub fn figure(results: &BTreeMap<String, Fig1Muscle>) -> Figure {
    let mut force = Plot::new("A. Force", "v / vmax", "FCE / FMAX");
    let mut power = Plot::new("B. Power", "v / vmax", "power (W/kg)");
    let mut rate = Plot::new("C. Total energy rate", "v / vmax", "energy rate (W/kg)");
    let mut eff =
        Plot::new("D. Initial efficiency", "v / vmax", "work / (heat + work)").y_range(0.0, 1.0);
    for (c, name) in FIG1_MUSCLES.into_iter().enumerate() {
        let Some(r) = results.get(name) else { continue };
        let x = &r.v_over_vmax;
        force = force.series(name, x, &r.force_rel).colour(c);
        power = power.series(name, x, &r.power_w_per_kg).colour(c);
        rate = rate
            .series(format!("{name} S=1.0"), x, &r.total_rate_w_per_kg)
            .colour(c)
            .styled(
                format!("{name} S=1.5"),
                x,
                &r.total_rate_aerobic_w_per_kg,
                Style::Dashed,
            )
            .colour(c);
        eff = eff
            .series(format!("{name} S=1.0"), x, &r.efficiency)
            .colour(c)
            .styled(
                format!("{name} S=1.5"),
                x,
                &r.efficiency_aerobic,
                Style::Dashed,
            )
            .colour(c);
    }
    Figure::new(
        "UMB03 Fig. 1: isovelocity shortening (SEE removed, full tetanus)",
        2,
    )
    .plot(force)
    .plot(power)
    .plot(rate)
    .plot(eff)
}
