//! Calibration check against normal gait: Winter's joint angles run through the muscle
//! paths, and each muscle's operating range on its force-length curve over the cycle.
//!
//! For each of the eight muscle groups (both legs have the same paths and the same cycle,
//! half a cycle apart) and each Winter sample: LMTU from the constant-moment-arm path, then
//! LCE under two stated assumptions:
//! * **slack** — the SEE at its slack length, `LCE = LMTU − LSLACK` (a relaxed muscle; the
//!   longest LCE the path allows);
//! * **isometric at full activation** — `F_SEE(LMTU − LCE) = FMAX·FISO(LCE)` (the SEE
//!   stretched by a maximal isometric force; the shortest LCE of an active muscle).
//!
//! The target (issue 4, section 3): every muscle reaches FISO ≥ 0.5 somewhere in the cycle.
//!
//! Issue 14's targets, in [`CalibrationReport`] ([`calibration_report`]):
//! * **active fibre length**: over the Winter samples inside each group's Perry EMG
//!   window ([`crate::emg`]), LCE/LCEOPT of the muscle held isometric at
//!   [`ACTIVE_ACT`] lies in [`ACTIVE_LREL_BAND`] (people work near optimal length while
//!   active: soleus 0.70–0.94, vastus lateralis ≈ 0.91, `shared/reference/human-gait/
//!   operating-lengths.json`);
//! * **isometric joint strength**: the maximal (ACT = 1) isometric moment of the agonists
//!   at a test posture lies in a reference band ([`STRENGTH_TESTS`]).

use metab_muscle::see::see_force;
use metab_muscle::{force_length::fiso, MuscleParams, MuscleState};
use serde::{Deserialize, Serialize};

use crate::emg::{cycle_bursts, in_bursts};
use crate::error::GaitError;
use crate::model::GaitModel;
use crate::names::{muscle_name, MUSCLE_GROUPS, NQ, N_MUSCLES, Q_RIGHT};
use crate::physics::PhysicsModel;
use crate::winter::WinterGait;

/// The target of the calibration: FISO reached somewhere in the gait cycle.
pub const FISO_TARGET: f64 = 0.5;

/// Operating range of one muscle group over Winter's gait cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatingRange {
    /// Muscle group name.
    pub muscle: String,
    /// LCEOPT, m.
    pub lce_opt_m: f64,
    /// LSLACK, m.
    pub lslack_m: f64,
    /// Path offset lmtu0 (LMTU at q = 0), m.
    pub lmtu0_m: f64,
    /// LCE/LCEOPT standing (q = 0), SEE slack.
    pub lrel_standing: f64,
    /// Min and max LCE/LCEOPT over the cycle, SEE slack.
    pub lrel_slack: [f64; 2],
    /// Largest FISO over the cycle, SEE slack.
    pub fiso_max_slack: f64,
    /// Gait-cycle percent where that FISO is reached.
    pub fiso_max_slack_at_pct: f64,
    /// Min and max LCE/LCEOPT over the cycle, isometric at full activation.
    pub lrel_isometric: [f64; 2],
    /// Largest FISO over the cycle, isometric at full activation.
    pub fiso_max_isometric: f64,
}

impl OperatingRange {
    /// Whether the muscle meets [`FISO_TARGET`] under both assumptions.
    pub fn meets_target(&self) -> bool {
        self.fiso_max_slack >= FISO_TARGET && self.fiso_max_isometric >= FISO_TARGET
    }
}

/// The table for all eight groups (right-leg muscles; the left leg is identical).
///
/// # Errors
/// [`GaitError::Data`] from the Winter data.
pub fn operating_ranges<P: PhysicsModel>(
    model: &GaitModel<P>,
) -> Result<Vec<OperatingRange>, GaitError> {
    let w = WinterGait::shipped()?;
    let mut out = Vec::with_capacity(8);
    for (g, name) in MUSCLE_GROUPS.iter().enumerate() {
        let i = g; // right-side muscle of group g
        let p = model.muscle(i);
        let s = p.spec();
        let lopt = p.lce_opt();
        let mut q = [0.0; NQ];
        let lrel_standing = (model.lmtu(i, &q) - p.lslack()) / lopt;
        let mut r = OperatingRange {
            muscle: name.to_string(),
            lce_opt_m: lopt,
            lslack_m: p.lslack(),
            lmtu0_m: model.lmtu(i, &[0.0; NQ]),
            lrel_standing,
            lrel_slack: [f64::INFINITY, f64::NEG_INFINITY],
            fiso_max_slack: 0.0,
            fiso_max_slack_at_pct: 0.0,
            lrel_isometric: [f64::INFINITY, f64::NEG_INFINITY],
            fiso_max_isometric: 0.0,
        };
        for k in 0..w.len() {
            let pct = w.percent[k];
            q[Q_RIGHT..Q_RIGHT + 3].copy_from_slice(&w.right_leg(pct));
            let lmtu = model.lmtu(i, &q);
            let lr = (lmtu - p.lslack()) / lopt;
            r.lrel_slack[0] = r.lrel_slack[0].min(lr);
            r.lrel_slack[1] = r.lrel_slack[1].max(lr);
            let f = fiso(lr, s.width, 0.0);
            if f > r.fiso_max_slack {
                r.fiso_max_slack = f;
                r.fiso_max_slack_at_pct = pct;
            }
            if let Ok(st) = MuscleState::isometric(p, lmtu, 1.0) {
                let li = st.lce / lopt;
                r.lrel_isometric[0] = r.lrel_isometric[0].min(li);
                r.lrel_isometric[1] = r.lrel_isometric[1].max(li);
                r.fiso_max_isometric = r.fiso_max_isometric.max(fiso(li, s.width, 0.0));
            }
        }
        out.push(r);
    }
    Ok(out)
}

/// The table as aligned text.
pub fn format_table(rows: &[OperatingRange]) -> String {
    let mut s = String::new();
    s.push_str("LCE/LCEOPT over Winter's normal gait cycle (SEE slack | isometric at ACT = 1)\n");
    s.push_str(&format!(
        "{:<18} {:>7} {:>7} {:>7} {:>8} {:>15} {:>9} {:>6} {:>15} {:>9} {:>6}\n",
        "muscle",
        "LCEOPT",
        "LSLACK",
        "lmtu0",
        "standing",
        "slack range",
        "FISOmax",
        "at %",
        "isom. range",
        "FISOmax",
        "target"
    ));
    for r in rows {
        s.push_str(&format!(
            "{:<18} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>7.3}..{:<6.3} {:>9.2} {:>6.0} {:>7.3}..{:<6.3} {:>9.2} {:>6}\n",
            r.muscle,
            r.lce_opt_m,
            r.lslack_m,
            r.lmtu0_m,
            r.lrel_standing,
            r.lrel_slack[0],
            r.lrel_slack[1],
            r.fiso_max_slack,
            r.fiso_max_slack_at_pct,
            r.lrel_isometric[0],
            r.lrel_isometric[1],
            r.fiso_max_isometric,
            if r.meets_target() { "ok" } else { "MISSED" }
        ));
    }
    s
}

/// Activation of the "active" fibre length: the muscle held isometric at half activation,
/// so its tendon carries half the maximal isometric force at that length — between a
/// relaxed muscle (tendon slack, the longest fibre) and a maximal contraction (the
/// shortest). It is the "tendon carrying 0.5 Fmax" case of
/// `shared/reference/human-gait/musculotendon-calibration.json`; peak activations in
/// walking are well below 1.
pub const ACTIVE_ACT: f64 = 0.5;

/// The band the active LCE/LCEOPT must stay in over the EMG window (issue 14).
pub const ACTIVE_LREL_BAND: [f64; 2] = [0.70, 1.05];

/// Active fibre length of one muscle group inside its EMG window, over Winter's gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActiveRange {
    /// Muscle group name.
    pub muscle: String,
    /// Perry's EMG bursts, % of the gait cycle of the same leg.
    pub emg_windows_pct: Vec<[f64; 2]>,
    /// Number of Winter samples (every 2 % of the cycle) inside the windows.
    pub samples: usize,
    /// Min and max LCE/LCEOPT inside the windows, isometric at [`ACTIVE_ACT`].
    pub lrel_active: [f64; 2],
    /// Min and max LCE/LCEOPT inside the windows, SEE slack (relaxed).
    pub lrel_slack: [f64; 2],
    /// Min and max LCE/LCEOPT inside the windows, isometric at ACT = 1.
    pub lrel_full: [f64; 2],
    /// The band [`ACTIVE_LREL_BAND`].
    pub band: [f64; 2],
    /// Whether `lrel_active` lies inside `band`.
    pub pass: bool,
}

/// Isometric LCE of muscle `p` at `lmtu` and `act`, m.
fn isometric_lce(p: &MuscleParams, i: usize, lmtu: f64, act: f64) -> Result<f64, GaitError> {
    MuscleState::isometric(p, lmtu, act)
        .map(|s| s.lce)
        .map_err(|e| GaitError::Muscle {
            muscle: muscle_name(i),
            what: format!("isometric state at LMTU {lmtu} m, ACT {act}: {e}"),
        })
}

fn widen(r: &mut [f64; 2], x: f64) {
    r[0] = r[0].min(x);
    r[1] = r[1].max(x);
}

/// Active fibre lengths of all eight groups inside their EMG windows (right-leg muscles).
///
/// # Errors
/// [`GaitError::Data`] from the Winter or EMG data, [`GaitError::Muscle`] if an
/// isometric state cannot be solved.
pub fn active_ranges<P: PhysicsModel>(model: &GaitModel<P>) -> Result<Vec<ActiveRange>, GaitError> {
    let w = WinterGait::shipped()?;
    let bursts = cycle_bursts()?;
    let mut out = Vec::with_capacity(8);
    for (i, name) in MUSCLE_GROUPS.iter().enumerate() {
        let p = model.muscle(i);
        let lopt = p.lce_opt();
        let empty = [f64::INFINITY, f64::NEG_INFINITY];
        let mut r = ActiveRange {
            muscle: name.to_string(),
            emg_windows_pct: bursts[i].clone(),
            samples: 0,
            lrel_active: empty,
            lrel_slack: empty,
            lrel_full: empty,
            band: ACTIVE_LREL_BAND,
            pass: false,
        };
        let mut q = [0.0; NQ];
        for (k, &pct) in w.percent.iter().enumerate() {
            if !in_bursts(&bursts[i], pct) {
                continue;
            }
            q[Q_RIGHT..Q_RIGHT + 3].copy_from_slice(&[w.hip[k], w.knee[k], w.ankle[k]]);
            let lmtu = model.lmtu(i, &q);
            r.samples += 1;
            widen(&mut r.lrel_slack, (lmtu - p.lslack()) / lopt);
            widen(
                &mut r.lrel_active,
                isometric_lce(p, i, lmtu, ACTIVE_ACT)? / lopt,
            );
            widen(&mut r.lrel_full, isometric_lce(p, i, lmtu, 1.0)? / lopt);
        }
        r.pass = r.samples > 0 && r.band[0] <= r.lrel_active[0] && r.lrel_active[1] <= r.band[1];
        out.push(r);
    }
    Ok(out)
}

/// Which way a strength test pushes the joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// The joint coordinate increases (hip flexion, knee extension, ankle dorsiflexion).
    Positive,
    /// The joint coordinate decreases (hip extension, knee flexion, plantarflexion).
    Negative,
}

/// Unit of a strength band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StrengthUnit {
    /// N·m per kg of body mass.
    #[serde(rename = "N m/kg")]
    NmPerKg,
    /// N·m.
    #[serde(rename = "N m")]
    Nm,
}

/// One isometric strength test: posture, direction, reference band and its source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrengthTest {
    /// Name of the exertion (`knee_extension`, …).
    pub name: &'static str,
    /// Index of the joint in the leg (0 hip, 1 knee, 2 ankle).
    pub joint: usize,
    /// Which way the moment acts.
    pub direction: Direction,
    /// Test posture of the leg, degrees in the model's signs (hip + flexion, knee −
    /// flexion, ankle + dorsiflexion).
    pub posture_deg: [f64; 3],
    /// The reference values as read (voluntary MVC), low and high.
    pub reference: [f64; 2],
    /// The band the model's maximal (ACT = 1) moment must lie in:
    /// `[reference_low / 0.95, reference_high / 0.85]` (a voluntary contraction activates
    /// 85–95 % of a muscle, `joint-strength.json` caveats).
    pub band: [f64; 2],
    /// Unit of `reference` and `band`.
    pub unit: StrengthUnit,
    /// Where the reference comes from and how sure it is.
    pub source: &'static str,
}

/// Voluntary activation of a maximal voluntary contraction, low and high (85–95 %:
/// `shared/reference/human-gait/joint-strength.json` caveats).
pub const VOLUNTARY_ACTIVATION: [f64; 2] = [0.85, 0.95];

const fn test(
    name: &'static str,
    joint: usize,
    direction: Direction,
    posture_deg: [f64; 3],
    reference: [f64; 2],
    unit: StrengthUnit,
    source: &'static str,
) -> StrengthTest {
    StrengthTest {
        name,
        joint,
        direction,
        posture_deg,
        reference,
        band: [
            reference[0] / VOLUNTARY_ACTIVATION[1],
            reference[1] / VOLUNTARY_ACTIVATION[0],
        ],
        unit,
        source,
    }
}

/// The strength tests, from `shared/reference/human-gait/joint-strength.json` (young adult
/// men; the model is a 75 kg man).
pub const STRENGTH_TESTS: [StrengthTest; 6] = [
    test(
        "hip_extension",
        0,
        Direction::Negative,
        [75.0, -90.0, 0.0],
        [2.5, 4.0],
        StrengthUnit::NmPerKg,
        "young men 2.5-4 N m/kg at 60-90 deg hip flexion (Anderson, Madigan & Nussbaum 2007 \
         J Biomech 40:3105; Cahalan 1989; Waters 1974): memory of the literature, not \
         verified; posture hip 75 deg (mid-range), knee flexed 90 deg",
    ),
    test(
        "hip_flexion",
        0,
        Direction::Positive,
        [45.0, -90.0, 0.0],
        [1.5, 2.3],
        StrengthUnit::NmPerKg,
        "young men about 1.5-2.3 N m/kg (Anderson et al. 2007 and general literature): \
         memory of the literature, not verified; posture hip 45 deg, knee flexed 90 deg \
         (seated-like)",
    ),
    test(
        "knee_extension",
        1,
        Direction::Positive,
        [90.0, -60.0, 0.0],
        [2.92, 3.45],
        StrengthUnit::NmPerKg,
        "adult healthy males, mid-range knee angle, 95 % CI 2.92-3.45 N m/kg (Sarabon, \
         Kozinc & Perman 2021 Front Physiol 12:767941, meta-analysis; abstract read); \
         posture seated: hip 90 deg, knee 60 deg flexion",
    ),
    test(
        "knee_flexion",
        1,
        Direction::Negative,
        [90.0, -60.0, 0.0],
        [1.15, 1.62],
        StrengthUnit::NmPerKg,
        "adult healthy males, mid-range knee angle, 95 % CI 1.15-1.62 N m/kg (Sarabon et \
         al. 2021; abstract read); posture seated: hip 90 deg, knee 60 deg flexion",
    ),
    test(
        "ankle_plantarflexion",
        2,
        Direction::Negative,
        [0.0, 0.0, 25.0],
        [169.7, 245.9],
        StrengthUnit::Nm,
        "10 untrained men, 207.8 +/- 38.1 N m (mean +/- 1 SD) at 25 deg dorsiflexion, the \
         angle of highest torque (Solianik et al., Baltic J Sport Health Sci; abstract \
         read); posture knee extended",
    ),
    test(
        "ankle_dorsiflexion",
        2,
        Direction::Positive,
        [0.0, 0.0, -25.0],
        [39.1, 55.3],
        StrengthUnit::Nm,
        "10 untrained men, 47.2 +/- 8.1 N m (mean +/- 1 SD) at 25 deg plantarflexion \
         (Solianik et al.; abstract read); posture knee extended",
    ),
];

/// The model's result of one strength test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrengthCheck {
    /// Name of the exertion.
    pub name: String,
    /// Joint (`hip`, `knee`, `ankle`).
    pub joint: String,
    /// Test posture (hip, knee, ankle), degrees.
    pub posture_deg: [f64; 3],
    /// Maximal isometric moment of the agonists (ACT = 1, antagonists off), N·m.
    pub moment_nm: f64,
    /// The same per kg of body mass, N·m/kg.
    pub moment_nm_per_kg: f64,
    /// Each agonist's share, N·m.
    pub by_muscle_nm: Vec<(String, f64)>,
    /// The model's moment in the band's unit.
    pub value: f64,
    /// The reference values as read (voluntary MVC).
    pub reference: [f64; 2],
    /// The band for the model's maximal moment.
    pub band: [f64; 2],
    /// Unit of `value`, `reference` and `band`.
    pub unit: StrengthUnit,
    /// Source of the reference.
    pub source: String,
    /// Whether `value` lies in `band`.
    pub pass: bool,
}

/// Maximal isometric moments of the model at the [`STRENGTH_TESTS`] (right leg).
///
/// # Errors
/// [`GaitError::Muscle`] if an isometric state cannot be solved.
pub fn strength_checks<P: PhysicsModel>(
    model: &GaitModel<P>,
) -> Result<Vec<StrengthCheck>, GaitError> {
    let mass = model.body_mass_kg();
    let mut out = Vec::with_capacity(STRENGTH_TESTS.len());
    for t in &STRENGTH_TESTS {
        let mut q = [0.0; NQ];
        for (k, a) in t.posture_deg.iter().enumerate() {
            q[Q_RIGHT + k] = a.to_radians();
        }
        let j = Q_RIGHT + t.joint;
        let sign = match t.direction {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        };
        let mut by_muscle = Vec::new();
        for i in 0..N_MUSCLES / 2 {
            let arm = model.moment_arm(i, j) * sign;
            if arm <= 0.0 {
                continue;
            }
            let p = model.muscle(i);
            let lmtu = model.lmtu(i, &q);
            let lce = isometric_lce(p, i, lmtu, 1.0)?;
            let f = see_force(p.k_see(), p.lslack(), lmtu - lce);
            by_muscle.push((MUSCLE_GROUPS[i].to_string(), f * arm));
        }
        let moment: f64 = by_muscle.iter().map(|(_, m)| m).sum();
        let value = match t.unit {
            StrengthUnit::NmPerKg => moment / mass,
            StrengthUnit::Nm => moment,
        };
        out.push(StrengthCheck {
            name: t.name.to_string(),
            joint: ["hip", "knee", "ankle"][t.joint].to_string(),
            posture_deg: t.posture_deg,
            moment_nm: moment,
            moment_nm_per_kg: moment / mass,
            by_muscle_nm: by_muscle,
            value,
            reference: t.reference,
            band: t.band,
            unit: t.unit,
            source: t.source.to_string(),
            pass: t.band[0] <= value && value <= t.band[1],
        });
    }
    Ok(out)
}

/// What `metab walk calibrate --json` prints: the active fibre lengths inside the EMG
/// windows, the joint strengths, and the whole-cycle operating ranges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The muscle set's name or file, as the caller gave it.
    pub muscle_set: String,
    /// Body mass, kg.
    pub body_mass_kg: f64,
    /// Activation of the active fibre lengths ([`ACTIVE_ACT`]).
    pub active_act: f64,
    /// Per muscle group: active LCE/LCEOPT inside its EMG window.
    pub active: Vec<ActiveRange>,
    /// Per strength test: the model against the reference band.
    pub strength: Vec<StrengthCheck>,
    /// Per muscle group: LCE/LCEOPT over the whole cycle (issue 4's table).
    pub operating_ranges: Vec<OperatingRange>,
    /// Whether every active range and every strength passes.
    pub pass: bool,
}

/// Computes the [`CalibrationReport`] of `model`; `muscle_set` names the muscles.
///
/// # Errors
/// As [`active_ranges`], [`strength_checks`] and [`operating_ranges`].
pub fn calibration_report<P: PhysicsModel>(
    model: &GaitModel<P>,
    muscle_set: &str,
) -> Result<CalibrationReport, GaitError> {
    let active = active_ranges(model)?;
    let strength = strength_checks(model)?;
    let pass = active.iter().all(|a| a.pass) && strength.iter().all(|s| s.pass);
    Ok(CalibrationReport {
        muscle_set: muscle_set.to_string(),
        body_mass_kg: model.body_mass_kg(),
        active_act: ACTIVE_ACT,
        active,
        strength,
        operating_ranges: operating_ranges(model)?,
        pass,
    })
}

/// The active ranges and strengths as aligned text.
pub fn format_report(r: &CalibrationReport) -> String {
    let ok = |p: bool| if p { "ok" } else { "FAIL" };
    let mut s = format!(
        "muscle set {} (body mass {:.1} kg)\n\nActive LCE/LCEOPT inside Perry's EMG windows over Winter's gait \
         (isometric at ACT = {}; band {:.2}-{:.2})\n",
        r.muscle_set, r.body_mass_kg, r.active_act, ACTIVE_LREL_BAND[0], ACTIVE_LREL_BAND[1]
    );
    s.push_str(&format!(
        "{:<18} {:<22} {:>15} {:>15} {:>15} {:>5}\n",
        "muscle", "EMG window (%)", "active", "slack", "ACT = 1", ""
    ));
    for a in &r.active {
        let win: Vec<String> = a
            .emg_windows_pct
            .iter()
            .map(|w| format!("{:.0}-{:.0}", w[0], w[1]))
            .collect();
        let rng = |x: [f64; 2]| format!("{:.3}..{:.3}", x[0], x[1]);
        s.push_str(&format!(
            "{:<18} {:<22} {:>15} {:>15} {:>15} {:>5}\n",
            a.muscle,
            win.join(", "),
            rng(a.lrel_active),
            rng(a.lrel_slack),
            rng(a.lrel_full),
            ok(a.pass)
        ));
    }
    s.push_str(
        "\nMaximal isometric joint moments (ACT = 1, agonists only) against the reference bands\n",
    );
    s.push_str(&format!(
        "{:<21} {:>22} {:>9} {:>10} {:>17} {:>5}\n",
        "exertion", "posture hip/knee/ankle", "N m", "value", "band", ""
    ));
    for c in &r.strength {
        let unit = match c.unit {
            StrengthUnit::NmPerKg => "N m/kg",
            StrengthUnit::Nm => "N m",
        };
        s.push_str(&format!(
            "{:<21} {:>22} {:>9.1} {:>10.2} {:>17} {:>5}\n",
            c.name,
            format!(
                "{:.0}/{:.0}/{:.0} deg",
                c.posture_deg[0], c.posture_deg[1], c.posture_deg[2]
            ),
            c.moment_nm,
            c.value,
            format!("{:.2}-{:.2} {unit}", c.band[0], c.band[1]),
            ok(c.pass)
        ));
    }
    s.push_str(&format!(
        "\ncalibration targets: {}\n",
        if r.pass { "all met" } else { "NOT all met" }
    ));
    s
}
