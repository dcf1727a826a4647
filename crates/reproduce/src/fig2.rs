//! UMB03 Fig. 2: isovelocity lengthening from the plateau of a maximal tetanus, SEE
//! removed — work done on the CE, heat and total energy against lengthening speed.
//!
//! # Protocol
//! * Fully active CE (STIM = ACT = 1), SEE removed, stretched at constant speed `V` from
//!   LCEOPT to `LCEOPT·(1 + stretch)`, [`Fig2Protocol::stretch_lceopt`] = 0.1 by default
//!   (our choice: a stretch of about a tenth of the fibre length from the optimum, the
//!   order of the stretches of Constable et al. 1997; the paper does not state its
//!   amplitude).
//! * Speeds `V/vmax` from [`Fig2Protocol::v_min_over_vmax`] to 1, vmax = 12 LCEOPT/s.
//! * Over the stretch, in J per kg of muscle: work done **on** the CE
//!   `W = ∫FCE·VCE dt/m = ∫FCE dLCE/m`, heat `H = ∫(ḣA + ḣM + ḣL) dt` and total
//!   `E = H − W = ∫Ė dt` (the model's total, negative when more work is absorbed than
//!   heat given off). S = 1.0 (isolated muscle, anaerobic). At constant speed
//!   `dt = dLCE/V`, so all integrals are Simpson quadratures over length.
//! * The paper: work ≈ 2 × heat at all speeds above 0.2 vmax, total negative.

use std::collections::BTreeMap;

use metab_energy::{heat, rates, EnergyOptions, MUSCLE_DENSITY_KG_PER_M3, SPECIFIC_TENSION_PA};
use metab_muscle::{MuscleParams, MuscleSet};
use serde::Serialize;

use crate::error::ReproduceError;
use crate::isovelocity::{tetanic_state, vmax_lceopt_per_s};
use crate::numeric::simpson;
use crate::plot::{Figure, Plot, Style};
use crate::report::{Band, Row, Section};

/// Settings of the Fig. 2 experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fig2Protocol {
    /// Stretch from LCEOPT, LCEOPT. Default 0.1.
    pub stretch_lceopt: f64,
    /// Slowest speed, fraction of vmax. Default 0.05.
    pub v_min_over_vmax: f64,
    /// Number of speeds from the slowest to vmax. Default 20.
    pub points: usize,
}

impl Default for Fig2Protocol {
    fn default() -> Self {
        Fig2Protocol {
            stretch_lceopt: 0.1,
            v_min_over_vmax: 0.05,
            points: 20,
        }
    }
}

/// Fig. 2 results for one muscle (arrays indexed by speed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig2Muscle {
    /// %FT.
    pub ft_percent: f64,
    /// Lengthening speed / vmax.
    pub v_over_vmax: Vec<f64>,
    /// Work done on the CE over the stretch, J/kg.
    pub work_j_per_kg: Vec<f64>,
    /// Heat over the stretch (S = 1.0), J/kg.
    pub heat_j_per_kg: Vec<f64>,
    /// Total energy `heat − work on CE`, J/kg.
    pub total_j_per_kg: Vec<f64>,
    /// Work on CE / heat.
    pub work_heat_ratio: Vec<f64>,
    /// Activation + maintenance heat over the stretch at the fastest speed, J/kg (the rest
    /// of that speed's heat is lengthening heat).
    pub fastest_am_heat_j_per_kg: f64,
}

/// Work on the CE, heat and total (J/kg) for a stretch of `stretch` LCEOPT from LCEOPT at
/// `v_rel` LCEOPT/s (> 0).
pub fn stretch_energy(p: &MuscleParams, v_rel: f64, stretch: f64) -> (f64, f64, f64) {
    let e = p.energy_params();
    let o = EnergyOptions::anaerobic();
    let (a, b) = (p.lce_opt(), p.lce_opt() * (1.0 + stretch));
    let speed = v_rel * p.lce_opt();
    let work = simpson(|l| tetanic_state(p, l, v_rel).fce, a, b, 64) / e.mass_kg();
    let heat = simpson(
        |l| rates(&e, &o, &tetanic_state(p, l, v_rel)).heat(),
        a,
        b,
        64,
    ) / speed;
    let total = simpson(
        |l| rates(&e, &o, &tetanic_state(p, l, v_rel)).total,
        a,
        b,
        64,
    ) / speed;
    (work, heat, total)
}

/// Activation + maintenance heat (S = 1.0, J/kg) over the stretch of [`stretch_energy`].
pub fn stretch_am_heat(p: &MuscleParams, v_rel: f64, stretch: f64) -> f64 {
    let e = p.energy_params();
    let o = EnergyOptions::anaerobic();
    let (a, b) = (p.lce_opt(), p.lce_opt() * (1.0 + stretch));
    simpson(
        |l| {
            let r = rates(&e, &o, &tetanic_state(p, l, v_rel));
            r.activation_heat + r.maintenance_heat
        },
        a,
        b,
        64,
    ) / (v_rel * p.lce_opt())
}

/// Why the paper's "work ≈ 2 × heat" cannot follow from its constants, with the
/// arithmetic at the fastest stretch, for muscle `name` with result `r` (the report's note).
pub fn paper_consistency_note(name: &str, r: &Fig2Muscle, proto: &Fig2Protocol) -> Option<String> {
    let (w, h) = (*r.work_j_per_kg.last()?, *r.heat_j_per_kg.last()?);
    let am = r.fastest_am_heat_j_per_kg;
    let sl = h - am;
    let sigma_over_rho = SPECIFIC_TENSION_PA / MUSCLE_DENSITY_KG_PER_M3;
    let force = w / (sigma_over_rho * proto.stretch_lceopt);
    let (lo, hi, _) = above_threshold(r);
    let o = EnergyOptions::anaerobic();
    let alpha_l = heat::alpha_l(heat::alpha_s_st(o.vmax_ft / o.ft_st_vmax_ratio));
    let k = (w / 2.0 - am) / sl;
    Some(format!(
        "Why the paper's Fig. 2 ratio cannot follow from its constants ({name}). Over a stretch of {st:.2} LCEOPT \
         the work done on the CE is (sigma/rho) x mean FCE/FMAX x stretch = {sr:.1} J/kg x {force:.3} x {st:.2} = {w:.1} J/kg \
         at vmax, while the heat is {h:.1} J/kg: {am:.1} activation + maintenance (it shrinks as the stretch gets \
         faster) and {sl:.1} lengthening heat (alphaL = 4 alphaS_ST = {al:.1} W/kg per LCEOPT/s, times the stretch). \
         Work/heat is therefore {lo:.2}-{hi:.2} above 0.2 vmax and tends to (sigma/rho) FCE/(alphaL FMAX) at speed; \
         a ratio of 2 at vmax needs lengthening heat {need:.1} J/kg (alphaL x{k:.2} = {al2:.0}) or a mean \
         eccentric force of {f2:.3} FMAX instead of {force:.3} (van Soest & Bobbert's eccentric branch).",
        st = proto.stretch_lceopt,
        sr = sigma_over_rho,
        al = alpha_l,
        need = w / 2.0 - am,
        al2 = k * alpha_l,
        f2 = force * 2.0 * h / w,
    ))
}

/// Runs the Fig. 2 protocol (module docs) for muscle `p`.
///
/// # Errors
/// [`ReproduceError::Protocol`] for a stretch outside (0, 0.5], a slowest speed outside
/// (0, 1) or fewer than 2 points.
pub fn isovelocity_lengthening(
    p: &MuscleParams,
    proto: &Fig2Protocol,
) -> Result<Fig2Muscle, ReproduceError> {
    if !(proto.stretch_lceopt > 0.0 && proto.stretch_lceopt <= 0.5) {
        return Err(ReproduceError::Protocol {
            field: "fig2.stretch_lceopt",
            value: proto.stretch_lceopt,
            expected: "0 < stretch <= 0.5",
        });
    }
    if !(proto.v_min_over_vmax > 0.0 && proto.v_min_over_vmax < 1.0) {
        return Err(ReproduceError::Protocol {
            field: "fig2.v_min_over_vmax",
            value: proto.v_min_over_vmax,
            expected: "0 < v_min < 1",
        });
    }
    if proto.points < 2 {
        return Err(ReproduceError::Protocol {
            field: "fig2.points",
            value: proto.points as f64,
            expected: ">= 2",
        });
    }
    let vmax = vmax_lceopt_per_s(p);
    let mut out = Fig2Muscle {
        ft_percent: p.ft_percent(),
        v_over_vmax: Vec::new(),
        work_j_per_kg: Vec::new(),
        heat_j_per_kg: Vec::new(),
        total_j_per_kg: Vec::new(),
        work_heat_ratio: Vec::new(),
        fastest_am_heat_j_per_kg: 0.0,
    };
    let (lo, n) = (proto.v_min_over_vmax, proto.points);
    for i in 0..n {
        let x = lo + (1.0 - lo) * i as f64 / (n - 1) as f64;
        let (w, h, t) = stretch_energy(p, x * vmax, proto.stretch_lceopt);
        out.v_over_vmax.push(x);
        out.work_j_per_kg.push(w);
        out.heat_j_per_kg.push(h);
        out.total_j_per_kg.push(t);
        out.work_heat_ratio.push(w / h);
    }
    out.fastest_am_heat_j_per_kg = stretch_am_heat(p, vmax, proto.stretch_lceopt);
    Ok(out)
}

/// Runs Fig. 2 for every muscle of `set`, keyed by name.
///
/// # Errors
/// As [`isovelocity_lengthening`].
pub fn run(
    set: &MuscleSet,
    proto: &Fig2Protocol,
) -> Result<BTreeMap<String, Fig2Muscle>, ReproduceError> {
    set.iter()
        .map(|m| Ok((m.name.clone(), isovelocity_lengthening(&m.params, proto)?)))
        .collect()
}

/// Speeds (fraction of vmax) from which the paper's "work ≈ 2 × heat" holds.
pub const RATIO_FROM_V_OVER_VMAX: f64 = 0.2;
/// Acceptance band of work/heat above 0.2 vmax: "roughly twice", read as 2 ± 25 %.
pub const RATIO_BAND: (f64, f64) = (1.5, 2.5);

/// Muscles shown in the paper's Fig. 2.
pub const FIG2_MUSCLES: [&str; 2] = ["soleus", "rectus_femoris"];

/// Minimum and maximum of work/heat, and the largest total, over speeds ≥ 0.2 vmax.
pub fn above_threshold(r: &Fig2Muscle) -> (f64, f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut total = f64::NEG_INFINITY;
    for i in 0..r.v_over_vmax.len() {
        if r.v_over_vmax[i] >= RATIO_FROM_V_OVER_VMAX - 1e-12 {
            lo = lo.min(r.work_heat_ratio[i]);
            hi = hi.max(r.work_heat_ratio[i]);
            total = total.max(r.total_j_per_kg[i]);
        }
    }
    (lo, hi, total)
}

/// Report rows of Fig. 2.
pub fn section(results: &BTreeMap<String, Fig2Muscle>, proto: &Fig2Protocol) -> Section {
    let mut rows = Vec::new();
    let band = Band::new(RATIO_BAND.0, RATIO_BAND.1);
    for name in FIG2_MUSCLES {
        let Some(r) = results.get(name) else { continue };
        let exp = format!("Fig. 2 {name}");
        let (lo, hi, total) = above_threshold(r);
        rows.push(
            Row::info(
                &exp,
                "min work on CE / heat, v >= 0.2 vmax",
                "~2",
                "Constable 1997 (mouse)",
                lo,
                "",
            )
            .target(band),
        );
        rows.push(
            Row::info(
                &exp,
                "max work on CE / heat, v >= 0.2 vmax",
                "~2",
                "Constable 1997 (mouse)",
                hi,
                "",
            )
            .target(band),
        );
        rows.push(
            Row::info(
                &exp,
                "largest total (heat - work), v >= 0.2 vmax",
                "< 0",
                "-",
                total,
                "J/kg",
            )
            .target(Band::new(f64::NEG_INFINITY, 0.0)),
        );
        rows.push(Row::info(
            &exp,
            "work on CE / heat at slowest speed",
            "-",
            "-",
            r.work_heat_ratio[0],
            "",
        ));
    }
    Section {
        id: "fig2".into(),
        title: "Fig. 2: isovelocity lengthening from a maximal tetanus, SEE removed".into(),
        protocol: format!(
            "STIM = ACT = 1, CE stretched from LCEOPT by {:.2} LCEOPT at {} speeds {:.2}..1 vmax; work done on the CE, \
             heat (S = 1.0) and total over the stretch, J/kg (Simpson over length).",
            proto.stretch_lceopt, proto.points, proto.v_min_over_vmax
        ),
        rows,
        notes: FIG2_MUSCLES
            .into_iter()
            .take(1)
            .filter_map(|n| paper_consistency_note(n, results.get(n)?, proto))
            .collect(),
    }
}

/// Fig. 2 panels: work, heat and total per muscle, and the work/heat ratio.
pub fn figure(results: &BTreeMap<String, Fig2Muscle>) -> Figure {
    let mut energy = Plot::new(
        "A. Energy over the stretch",
        "v / vmax (lengthening)",
        "J/kg",
    );
    let mut ratio = Plot::new("B. Work on CE / heat", "v / vmax (lengthening)", "ratio");
    for (c, name) in FIG2_MUSCLES.into_iter().enumerate() {
        let Some(r) = results.get(name) else { continue };
        let x = &r.v_over_vmax;
        energy = energy
            .series(format!("{name} work on CE"), x, &r.work_j_per_kg)
            .colour(c)
            .styled(format!("{name} heat"), x, &r.heat_j_per_kg, Style::Dashed)
            .colour(c)
            .styled(
                format!("{name} total"),
                x,
                &r.total_j_per_kg,
                Style::LinePoints,
            )
            .colour(c);
        ratio = ratio.series(name, x, &r.work_heat_ratio).colour(c);
    }
    let xs = [0.0, 1.0];
    ratio = ratio
        .styled("paper: 2", &xs, &[2.0, 2.0], Style::Dashed)
        .colour(7);
    Figure::new(
        "UMB03 Fig. 2: isovelocity lengthening (SEE removed, full tetanus)",
        2,
    )
    .plot(energy)
    .plot(ratio)
}
