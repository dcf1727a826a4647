//! UMB03 Fig. 4: vasti in cyclic concentric and eccentric contractions at the same rate —
//! total energy rate against force, and the ratio of the two slopes.
//!
//! # Protocol
//! * Vasti with SEE, musculotendon length a triangle wave (constant-speed shortening
//!   and lengthening, as on the isokinetic dynamometer of Hawkins & Molé 1997) centred on
//!   `L0 = LCEOPT + LSEE(FMAX)`. Knee speed [`Fig4Protocol::knee_speed_deg_per_s`] = 90°/s
//!   (the experiment's), knee range [`Fig4Protocol::range_deg`] = 90° (our choice, the
//!   range of the paper's knee-extension task, 80°→170°), constant vasti moment arm
//!   [`Fig4Protocol::moment_arm_m`] = 0.042 m (gait2d, `shared/reference/gait2d-parameters.json`
//!   `Vasti_r.moment_arm_knee`): MTU speed 0.066 m/s, excursion 0.066 m, cycle 0.5 Hz.
//! * Concentric: STIM = u during every shortening half-cycle and 0 during lengthening;
//!   eccentric: the reverse. Excitation levels [`Fig4Protocol::levels`] (submaximal,
//!   0.2–0.8).
//! * [`Fig4Protocol::cycles`] = 3 cycles from rest with the implicit muscle step
//!   (T/[`Fig4Protocol::steps_per_cycle`]); the last cycle is analysed.
//! * Per level: mean force over the cycle (FCE/FMAX) and mean total energy rate
//!   `(H + W_CE)/(m·T)`, W/kg, with S = 1.5 (steady exercise, pulmonary O2 uptake in the
//!   experiment); also S = 1.0.
//! * Least-squares lines of energy rate against force for each mode; the paper's
//!   measure is the ratio of the concentric to the eccentric slope (≈ 4).
//! * Sensitivity: the eccentric slope is the small difference of heat and absorbed work,
//!   so the ratio depends strongly on the CE speed; it is recomputed with the moment arm
//!   scaled by [`Fig4Protocol::speed_factors`] (MTU speed and excursion scaled, same
//!   cycle rate).

use metab_energy::EnergyOptions;
use metab_muscle::{MuscleParams, MuscleSet};
use serde::Serialize;

use crate::cyclic::{optimal_mtu_length, simulate, LengthCycle, RunSpec, Shape, StimPattern};
use crate::error::ReproduceError;
use crate::numeric::linear_fit;
use crate::plot::{Figure, Plot, Style};
use crate::report::{Band, Row, Section};

/// Settings of the Fig. 4 experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig4Protocol {
    /// Muscle. Default "vasti".
    pub muscle: String,
    /// Knee angular speed, °/s. Default 90.
    pub knee_speed_deg_per_s: f64,
    /// Knee range of motion, °. Default 90.
    pub range_deg: f64,
    /// Knee moment arm of the muscle, m. Default 0.042 (gait2d vasti).
    pub moment_arm_m: f64,
    /// Excitation levels. Default 0.2, 0.3, …, 0.8.
    pub levels: Vec<f64>,
    /// Cycles from rest (the last is analysed). Default 3.
    pub cycles: usize,
    /// Steps per cycle. Default 1000.
    pub steps_per_cycle: usize,
    /// Factors on the moment arm (so on the MTU speed and excursion, at the same cycle
    /// rate) of the sensitivity sweep of the slope ratio (empty: no sweep). Default
    /// 0.25, 0.5, 0.75, 1, 1.25.
    pub speed_factors: Vec<f64>,
}

impl Default for Fig4Protocol {
    fn default() -> Self {
        Fig4Protocol {
            muscle: "vasti".into(),
            knee_speed_deg_per_s: 90.0,
            range_deg: 90.0,
            moment_arm_m: 0.042,
            levels: (2..=8).map(|i| i as f64 / 10.0).collect(),
            cycles: 3,
            steps_per_cycle: 1000,
            speed_factors: vec![0.25, 0.5, 0.75, 1.0, 1.25],
        }
    }
}

/// One mode (concentric or eccentric) across excitation levels.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Fig4Mode {
    /// Mean force over the cycle / FMAX, per level.
    pub mean_force_rel: Vec<f64>,
    /// Mean total energy rate over the cycle, S = 1.5, W/kg.
    pub energy_rate_w_per_kg: Vec<f64>,
    /// The same with S = 1.0, W/kg.
    pub energy_rate_anaerobic_w_per_kg: Vec<f64>,
    /// Mean CE power over the cycle, W/kg (negative when absorbing).
    pub ce_power_w_per_kg: Vec<f64>,
    /// Mean ACT over the cycle.
    pub mean_act: Vec<f64>,
}

/// Fig. 4 results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig4Result {
    /// Cycle rate, Hz.
    pub cycle_hz: f64,
    /// Peak-to-peak MTU excursion, m.
    pub excursion_m: f64,
    /// Excitation levels.
    pub levels: Vec<f64>,
    /// Concentric mode.
    pub concentric: Fig4Mode,
    /// Eccentric mode.
    pub eccentric: Fig4Mode,
    /// Slope of energy rate (S = 1.5) against force, concentric, W/kg per FMAX.
    pub concentric_slope: f64,
    /// Same, eccentric.
    pub eccentric_slope: f64,
    /// concentric_slope / eccentric_slope.
    pub ratio: f64,
    /// The ratio with S = 1.0.
    pub ratio_anaerobic: f64,
    /// r² of the concentric and eccentric lines.
    pub r2: (f64, f64),
    /// Sensitivity of the ratio to the MTU speed.
    pub speed_sweep: Fig4SpeedSweep,
}

/// The slope ratio (S = 1.5) at other MTU speeds (moment arms), same cycle rate.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Fig4SpeedSweep {
    /// MTU speed, m/s.
    pub mtu_speed_m_per_s: Vec<f64>,
    /// MTU speed, LCEOPT/s.
    pub mtu_speed_lceopt_per_s: Vec<f64>,
    /// concentric/eccentric slope ratio.
    pub ratio: Vec<f64>,
}

fn run_mode(
    p: &MuscleParams,
    proto: &Fig4Protocol,
    cycle: &LengthCycle,
    onset: f64,
) -> Result<Fig4Mode, ReproduceError> {
    let energy = [EnergyOptions::aerobic(), EnergyOptions::anaerobic()];
    let mut mode = Fig4Mode::default();
    let m = p.mass_kg();
    for &u in &proto.levels {
        let stim = StimPattern {
            period_s: cycle.period(),
            onset,
            duty: 0.5,
            level: u,
        };
        let run = simulate(
            p,
            cycle,
            &stim,
            &energy,
            &RunSpec {
                cycles: proto.cycles,
                steps_per_cycle: proto.steps_per_cycle,
                analyse_from_cycle: proto.cycles - 1,
                record: false,
            },
        )?;
        let per = m * run.duration_s;
        mode.mean_force_rel.push(run.mean_force_n() / p.fmax());
        mode.energy_rate_w_per_kg
            .push((run.heat_j[0] + run.ce_work_j) / per);
        mode.energy_rate_anaerobic_w_per_kg
            .push((run.heat_j[1] + run.ce_work_j) / per);
        mode.ce_power_w_per_kg.push(run.ce_work_j / per);
        mode.mean_act.push(run.mean_act());
    }
    Ok(mode)
}

/// Runs the Fig. 4 protocol (module docs).
///
/// # Errors
/// [`ReproduceError::MissingMuscle`] if the muscle is not in `set`;
/// [`ReproduceError::Protocol`] for fewer than two levels, a level outside (0, 1], or a
/// non-positive speed, range or moment arm; [`ReproduceError::Muscle`] if a simulation
/// fails.
pub fn run(set: &MuscleSet, proto: &Fig4Protocol) -> Result<Fig4Result, ReproduceError> {
    let p = set
        .get(&proto.muscle)
        .map_err(|_| ReproduceError::MissingMuscle(proto.muscle.clone()))?;
    for (field, v) in [
        ("fig4.knee_speed_deg_per_s", proto.knee_speed_deg_per_s),
        ("fig4.range_deg", proto.range_deg),
        ("fig4.moment_arm_m", proto.moment_arm_m),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ReproduceError::Protocol {
                field,
                value: v,
                expected: "> 0",
            });
        }
    }
    if proto.levels.len() < 2 {
        return Err(ReproduceError::Protocol {
            field: "fig4.levels",
            value: proto.levels.len() as f64,
            expected: "at least 2 levels",
        });
    }
    if let Some(&u) = proto.levels.iter().find(|u| !(**u > 0.0 && **u <= 1.0)) {
        return Err(ReproduceError::Protocol {
            field: "fig4.levels",
            value: u,
            expected: "0 < level <= 1",
        });
    }
    let mut result = run_once(p, proto, proto.moment_arm_m)?;
    for &k in &proto.speed_factors {
        if !(k > 0.0 && k.is_finite()) {
            return Err(ReproduceError::Protocol {
                field: "fig4.speed_factors",
                value: k,
                expected: "> 0",
            });
        }
        let r = run_once(p, proto, k * proto.moment_arm_m)?;
        let speed = k * proto.moment_arm_m * proto.knee_speed_deg_per_s.to_radians();
        result.speed_sweep.mtu_speed_m_per_s.push(speed);
        result
            .speed_sweep
            .mtu_speed_lceopt_per_s
            .push(speed / p.lce_opt());
        result.speed_sweep.ratio.push(r.ratio);
    }
    Ok(result)
}

/// One run of the protocol with moment arm `arm` (m).
fn run_once(
    p: &MuscleParams,
    proto: &Fig4Protocol,
    arm: f64,
) -> Result<Fig4Result, ReproduceError> {
    let excursion = arm * proto.range_deg.to_radians();
    let cycle_hz = proto.knee_speed_deg_per_s / (2.0 * proto.range_deg);
    let cycle = LengthCycle {
        shape: Shape::Triangle,
        mean_m: optimal_mtu_length(p),
        amplitude_m: 0.5 * excursion,
        freq_hz: cycle_hz,
        phase: 0.0,
    };
    // Phase 0 is the longest length: shortening in the first half-cycle.
    let concentric = run_mode(p, proto, &cycle, 0.0)?;
    let eccentric = run_mode(p, proto, &cycle, 0.5)?;
    let fit = |m: &Fig4Mode, y: &[f64]| {
        linear_fit(&m.mean_force_rel, y).unwrap_or((f64::NAN, f64::NAN, f64::NAN))
    };
    let (cs, _, cr2) = fit(&concentric, &concentric.energy_rate_w_per_kg);
    let (es, _, er2) = fit(&eccentric, &eccentric.energy_rate_w_per_kg);
    let (cs1, _, _) = fit(&concentric, &concentric.energy_rate_anaerobic_w_per_kg);
    let (es1, _, _) = fit(&eccentric, &eccentric.energy_rate_anaerobic_w_per_kg);
    Ok(Fig4Result {
        cycle_hz,
        excursion_m: excursion,
        levels: proto.levels.clone(),
        concentric,
        eccentric,
        concentric_slope: cs,
        eccentric_slope: es,
        ratio: cs / es,
        ratio_anaerobic: cs1 / es1,
        r2: (cr2, er2),
        speed_sweep: Fig4SpeedSweep::default(),
    })
}

/// Acceptance band of the slope ratio (spec: between 3 and 5; paper ≈ 4).
pub const RATIO_BAND: (f64, f64) = (3.0, 5.0);

/// Report rows of Fig. 4.
pub fn section(r: &Fig4Result, proto: &Fig4Protocol) -> Section {
    let exp = format!("Fig. 4 {}", proto.muscle);
    let min_ecc = r
        .eccentric
        .energy_rate_w_per_kg
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let mut rows = vec![
        Row::info(
            &exp,
            "slope ratio concentric/eccentric, S = 1.5",
            "~4",
            "~4 (Hawkins & Mole 1997)",
            r.ratio,
            "",
        )
        .target(Band::new(RATIO_BAND.0, RATIO_BAND.1)),
        Row::info(
            &exp,
            "concentric slope",
            "-",
            "-",
            r.concentric_slope,
            "W/kg per FMAX",
        ),
        Row::info(
            &exp,
            "eccentric slope",
            "-",
            "-",
            r.eccentric_slope,
            "W/kg per FMAX",
        ),
        Row::info(
            &exp,
            "slope ratio, S = 1.0",
            "-",
            "-",
            r.ratio_anaerobic,
            "",
        ),
        Row::info(&exp, "r^2 concentric line", "-", "-", r.r2.0, ""),
        Row::info(&exp, "r^2 eccentric line", "-", "-", r.r2.1, ""),
        Row::info(
            &exp,
            "lowest eccentric energy rate (submaximal)",
            "> 0",
            "-",
            min_ecc,
            "W/kg",
        ),
    ];
    let sw = &r.speed_sweep;
    for i in 0..sw.ratio.len() {
        rows.push(Row::info(
            &exp,
            format!(
                "slope ratio at MTU speed {:.3} m/s ({:.2} LCEOPT/s)",
                sw.mtu_speed_m_per_s[i], sw.mtu_speed_lceopt_per_s[i]
            ),
            "-",
            "-",
            sw.ratio[i],
            "",
        ));
    }
    Section {
        id: "fig4".into(),
        title: "Fig. 4: vasti, cyclic concentric vs eccentric, energy rate against force".into(),
        protocol: format!(
            "triangle-wave MTU length centred on L0, {:.0} deg/s over {:.0} deg with a {:.3} m moment arm ({:.2} Hz); \
             STIM = u during shortening (concentric) or lengthening (eccentric), u = {:?}; last of {} cycles; \
             mean force vs mean total energy rate, least-squares slopes.",
            proto.knee_speed_deg_per_s, proto.range_deg, proto.moment_arm_m, r.cycle_hz, proto.levels, proto.cycles
        ),
        rows,
        notes: paper_consistency_note(r).into_iter().collect(),
    }
}

/// The slopes (W/kg per FMAX) of mean heat (S = 1.5) and of mean CE work rate against
/// mean force for one mode; they add up to the mode's energy-rate slope.
pub fn heat_and_work_slopes(m: &Fig4Mode) -> Option<(f64, f64)> {
    let heat: Vec<f64> = m
        .energy_rate_w_per_kg
        .iter()
        .zip(&m.ce_power_w_per_kg)
        .map(|(e, w)| e - w)
        .collect();
    let (hs, _, _) = linear_fit(&m.mean_force_rel, &heat)?;
    let (ws, _, _) = linear_fit(&m.mean_force_rel, &m.ce_power_w_per_kg)?;
    Some((hs, ws))
}

/// MTU speed (LCEOPT/s) where the sweep's slope ratio crosses `target`, by linear
/// interpolation between the first pair of sweep points that brackets it.
fn crossing_speed(sw: &Fig4SpeedSweep, target: f64) -> Option<f64> {
    let (v, q) = (&sw.mtu_speed_lceopt_per_s, &sw.ratio);
    (1..v.len().min(q.len())).find_map(|i| {
        let (a, b) = (q[i - 1] - target, q[i] - target);
        (a.is_finite() && b.is_finite() && a * b <= 0.0 && a != b)
            .then(|| v[i - 1] + (v[i] - v[i - 1]) * a / (a - b))
    })
}

/// Why the paper's ≈4 cannot be pinned from its constants, with the arithmetic: the
/// energy-rate slopes split into heat and CE work, and the ratio's dependence on speed.
pub fn paper_consistency_note(r: &Fig4Result) -> Option<String> {
    let (ch, cw) = heat_and_work_slopes(&r.concentric)?;
    let (eh, ew) = heat_and_work_slopes(&r.eccentric)?;
    let sw = &r.speed_sweep;
    let cross = crossing_speed(sw, 4.0).map_or("nowhere in the sweep".into(), |v| {
        format!("at an MTU speed of {v:.2} LCEOPT/s")
    });
    let (lo, hi) = sw
        .ratio
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    Some(format!(
        "Why the paper's Fig. 4 ratio cannot follow from its constants alone. Per FMAX of mean force, the concentric \
         energy rate rises by heat {ch:.1} + CE work {cw:.1} = {cs:.1} W/kg, the eccentric one by heat {eh:.1} + CE work \
         {ew:.1} = {es:.1} W/kg: in lengthening the work done on the CE cancels most of the extra heat, so the ratio \
         {cs:.1}/{es:.1} = {ratio:.1} is a small difference in its denominator and depends on the stretch speed \
         (from {lo:.2} to {hi:.0} over the sweep). It is 4 {cross}; the paper gives the knee rate (90 deg/s) but not the \
         vasti's moment arm, excursion or MTU speed, so its ~4 fixes a protocol, not a property of the constants.",
        cs = ch + cw,
        es = eh + ew,
        ratio = r.ratio,
    ))
}

/// Fig. 4 panel: energy rate against force for both modes, with the fitted lines.
pub fn figure(r: &Fig4Result) -> Figure {
    let line = |m: &Fig4Mode, slope: f64| {
        let n = m.mean_force_rel.len() as f64;
        let mx = m.mean_force_rel.iter().sum::<f64>() / n;
        let my = m.energy_rate_w_per_kg.iter().sum::<f64>() / n;
        let lo = m
            .mean_force_rel
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let hi = m
            .mean_force_rel
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        (
            vec![lo, hi],
            vec![my + slope * (lo - mx), my + slope * (hi - mx)],
        )
    };
    let (cx, cy) = line(&r.concentric, r.concentric_slope);
    let (ex, ey) = line(&r.eccentric, r.eccentric_slope);
    let plot = Plot::new(
        format!(
            "vasti, {:.2} Hz: ratio of slopes {:.2}",
            r.cycle_hz, r.ratio
        ),
        "mean force / FMAX",
        "mean total energy rate, S = 1.5 (W/kg)",
    )
    .points(
        "concentric",
        &r.concentric.mean_force_rel,
        &r.concentric.energy_rate_w_per_kg,
    )
    .points(
        "eccentric",
        &r.eccentric.mean_force_rel,
        &r.eccentric.energy_rate_w_per_kg,
    )
    .styled("concentric fit", &cx, &cy, Style::Dashed)
    .colour(0)
    .styled("eccentric fit", &ex, &ey, Style::Dashed)
    .colour(1)
    .size(640.0, 420.0);
    Figure::new(
        "UMB03 Fig. 4: cyclic concentric vs eccentric contractions",
        1,
    )
    .plot(plot)
}
