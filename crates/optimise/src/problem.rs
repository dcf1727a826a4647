//! The walking problem: one step (right heel strike → left heel strike) of the gait model
//! driven by three-block excitations, as an argmin [`CostFunction`] on the unit box.
//!
//! ## Parameters (all in `[0, 1]`, n = 130)
//! * `u[0]`: step duration `T = T_lo + u·(T_hi − T_lo)`.
//! * `u[1..10]`: initial generalised velocities, `q̇₀ = q̇_W + h·(2u − 1)` around
//!   Winter's velocities at right heel strike (`q̇_W`, the gait model's default initial
//!   state) with half-ranges `h`.
//! * `u[10..17]`: initial trunk and leg angles `qpos[2..9]`, Winter's ± half-ranges.
//! * `u[17]`: initial hip height, as a drop below the height that puts the lowest heel/toe
//!   point on the ground (`hip_drop_range_m`, default −1 to +3 cm: a loaded foot sinks
//!   into the ground spring).
//! * `u[18 + 7m ..]`, muscle `m` (model order): switching times as cumulative fractions
//!   `t₀ = u₀T`, `t_k = t_{k−1} + u_k(T − t_{k−1})` — every point of the box is a valid,
//!   ordered pattern — then the three amplitudes (STIM).
//!
//! ## Cost (staged by tiers, lower is better; never flat, never a panic)
//! * Simulation error (divergence, failed muscle solve, NaN): `C_ERR + mean (u − ½)²`,
//!   pulling the search back to the middle of the box.
//! * Fall (hip below `fall_hip_height_m`) or a non-foot point on the ground at `t_f`:
//!   `C_FALL + 500·(1 − t_f/T) + 500·shortfall`, with `shortfall = clamp(1 − d/(v*T), 0, 1)`
//!   (SCONE's idea: surviving longer and getting further always pays).
//! * A clean step: `raw = w_p·P + w_v·((v̄ − v*)/tol)² + w_c·CoT + w_b·B + (touchdown,
//!   slip terms below)`, soft-capped
//!   below `C_FALL` as `C_FALL·(1 − exp(−raw/C_FALL))` (monotone, ≈ raw for raw ≪ C_FALL).
//!   `P` is the mean squared scaled periodicity error ([`periodicity`]), `CoT` the
//!   whole-body metabolic energy per kg and metre (UMB03 with S = 1.5), and `B` the
//!   mechanical energy (kinetic + potential, plus the elastic energy of the joint limits,
//!   the tendons and the ground under the feet) the step lost between its start and its
//!   end, charged at muscle efficiency η = 0.25 per kg and metre: `max(0, −ΔE_mech)/(η·m·d)`.
//!   `B` is zero for a periodic step; without it the optimiser finds steps that end lower
//!   and slower than they began and "walk on credit" (measured: −28 J per step, worth
//!   ≈ 0.6 J/(kg·m) at η = 0.25, with P ≈ 1). It is an addition to the paper's objective,
//!   reported separately; the CoT reported is the metabolic one alone.
//! * Two more clean-step terms hold the step to its definition (right heel strike → left
//!   heel strike) and keep the feet from skating: `w_t·((early² + late²)/(0.01 s)²)` for a
//!   swing-foot touchdown more than 10 ms before the end (a left foot with no toe-off after
//!   the opening double support counts as a whole step early) and a right heel strike more
//!   than 10 ms after the start, and `w_s·((slip − 2 cm)/1 cm)²`
//!   for loaded heel/toe points sliding more than 2 cm in all. Without them the optimiser
//!   found steps that start with the body in the air, land the swing foot 98 ms early at
//!   3.3 m/s and let friction brake it (0.22 m of slip, 8.9 J of friction loss per step,
//!   measured on the step shipped before 2026-12-13). Like `B`, additions to the paper's
//!   objective, reported separately.
//! * A ground-reaction-force term, SCONE's (`ReactionForceMeasure`, H0918 gait
//!   optimisations): `w_g·(1/T)∫max(0, F_z/BW − 1.4) dt`, the time-mean of the vertical
//!   GRF of both feet above 1.4 body weights, with SCONE's weight ratio (w_g = 100 per
//!   J/(kg·m) of CoT). People land with a first peak of 1.1–1.2 BW; without the term the
//!   optimiser landed on a stiff leg and let the contact law's damping absorb the
//!   collision (peaks of 2.5–3.4 BW, measured). Zero for a step within the limit.
//! * [`Objective::TrackWinter`] replaces the CoT term with the mean squared difference to
//!   Winter's hip, knee and ankle angles: a start stage for `--init`, never the final
//!   objective.

use std::sync::Arc;

use argmin::core::{CostFunction, Error};
use metab_gait::excitation::DEFAULT_STIM_FLOOR;
use metab_gait::initial::initial_body_state;
use metab_gait::metrics::{joint_cycles, mean_squared_difference, winter_angles, winter_fit};
use metab_gait::names::{muscle_name, NQ, N_MUSCLES};
use metab_gait::params::RecordOptions;
use metab_gait::physics::{PhysicsModel, PlanarBody};
use metab_gait::winter::WinterGait;
use metab_gait::{
    mirror, simulate, BlockExcitation, GaitModel, GaitState, InitialState, Outcome, SimOptions,
    StepParams, DEFAULT_GRF_LIMIT_BW,
};
use serde::{Deserialize, Serialize};

use crate::emg::emg_excitations;
use crate::error::OptimiseError;

/// Parameters per muscle: 4 switching times + 3 amplitudes.
pub const PER_MUSCLE: usize = 7;
/// Index of the step-duration parameter.
pub const IDX_STEP: usize = 0;
/// Index of the first initial-velocity parameter.
pub const IDX_QVEL: usize = 1;
/// Index of the first initial-posture parameter.
pub const IDX_QPOS: usize = IDX_QVEL + NQ;
/// Number of initial-posture parameters (trunk + 6 leg angles, `qpos[2..9]`).
pub const N_POSTURE: usize = NQ - 2;
/// Index of the initial hip-height parameter (see [`WalkSettings::hip_drop_range_m`]).
pub const IDX_HIP_DROP: usize = IDX_QPOS + N_POSTURE;
/// Index of the first muscle parameter.
pub const IDX_MUSCLES: usize = IDX_HIP_DROP + 1;
/// Number of parameters.
pub const N_PARAMS: usize = IDX_MUSCLES + PER_MUSCLE * N_MUSCLES;

/// Cost floor of a simulation that failed numerically.
pub const C_ERR: f64 = 1.0e4;
/// Cost floor of a fall / non-foot contact; clean steps always cost less.
pub const C_FALL: f64 = 1.0e3;

/// Scales of the periodicity error: qpos[1..9] (hip height m, trunk and joint angles rad)
/// and qvel[0..9] (root m/s, angles rad/s). An error of one scale in every component gives
/// `P = 1`. The hip height (1 cm) and hip velocity (0.05 m/s) scales are tight on purpose:
/// a step that ends lower or slower than it began borrows mechanical energy from its
/// initial state (1 cm of hip height ≈ 7 J, 0.05 m/s ≈ 4.5 J against ≈ 180 J metabolic per
/// step), which would make its cost of transport look better than a periodic gait's.
/// The trunk (0.02 rad, 0.2 rad/s) is tight for the same reason: with 0.05 rad the
/// optimiser found steps that pitch the trunk from 9° backward to 9° forward (measured:
/// CoT 3.5 J/(kg·m) at a trunk error of 0.31 rad), which no periodic gait can repeat.
pub const PERIODICITY_QPOS_SCALE: [f64; NQ] = [0.0, 0.01, 0.02, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05];
/// See [`PERIODICITY_QPOS_SCALE`].
pub const PERIODICITY_QVEL_SCALE: [f64; NQ] = [0.05, 0.05, 0.2, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5];

/// Weights of the clean-step cost terms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CostWeights {
    /// Weight of the periodicity error `P`. Default 1.
    pub periodicity: f64,
    /// Weight of the speed penalty `((v̄ − v*)/tol)²`. Default 1.
    pub speed: f64,
    /// Weight of the cost of transport, per J/(kg·m). Default 1.
    pub cot: f64,
    /// Weight of the borrowed-energy term, per J/(kg·m). Default 1.
    pub borrowed: f64,
    /// Weight of the early-touchdown term `(early/scale)²` (see
    /// [`WalkSettings::touchdown_grace_s`]). Default 1.
    pub touchdown: f64,
    /// Weight of the foot-slip term `(slip beyond grace / scale)²` (see
    /// [`WalkSettings::slip_grace_m`]). Default 1.
    pub slip: f64,
    /// Weight of the ground-reaction-force term: the time-mean of the vertical GRF above
    /// [`WalkSettings::grf_limit_bw`], in body weights. Default [`DEFAULT_GRF_WEIGHT`].
    pub grf: f64,
}

/// Default weight of the GRF term, per body weight of mean excess: 100, SCONE's ratio in
/// its H0918 gait optimisations (`MeasureGait10Grf.scone`: `ReactionForceMeasure` range
/// penalty weight 10 beside an effort measure of weight 0.1 in J/(kg·m)).
pub const DEFAULT_GRF_WEIGHT: f64 = 100.0;

impl Default for CostWeights {
    fn default() -> Self {
        CostWeights {
            periodicity: 1.0,
            speed: 1.0,
            cot: 1.0,
            borrowed: 1.0,
            touchdown: 1.0,
            slip: 1.0,
            grf: DEFAULT_GRF_WEIGHT,
        }
    }
}

/// What the clean-step cost minimises besides periodicity, speed and borrowed energy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Cost of transport (the paper's objective; the default).
    #[default]
    Cot,
    /// Tracking of Winter's normal-gait hip, knee and ankle angles (both legs): a start
    /// stage only. It shapes a human-like starting point for a `Cot` run (`--init`), never
    /// the final objective.
    TrackWinter,
}

impl std::str::FromStr for Objective {
    type Err = OptimiseError;
    /// The command-line names: `cot`, `track-winter`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cot" => Ok(Objective::Cot),
            "track-winter" => Ok(Objective::TrackWinter),
            o => Err(OptimiseError::InvalidConfig(format!(
                "unknown objective {o:?}: expected cot or track-winter"
            ))),
        }
    }
}

/// Settings of the walking problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkSettings {
    /// Target mean speed v*, m/s. Default 1.2.
    pub target_speed_m_per_s: f64,
    /// Speed tolerance (scale of the quadratic speed penalty), m/s. Default 0.05.
    pub speed_tolerance_m_per_s: f64,
    /// Range of the step duration, s. Default [0.40, 0.70].
    pub step_duration_range_s: [f64; 2],
    /// Half-ranges of the initial velocities around Winter's (root m/s, angles rad/s).
    /// Default root x 0.6, root z 0.4, trunk 1.5, joints 3.
    pub qvel_half_range: [f64; NQ],
    /// Half-ranges of the initial trunk and leg angles (`qpos[2..9]`) around Winter's at
    /// right heel strike, rad. Default trunk 0.1, joints 0.3. The hip height follows: the
    /// lowest heel/toe point is placed on the ground.
    pub qpos_half_range: [f64; N_POSTURE],
    /// How far the hip starts below the height that puts the lowest heel/toe point exactly
    /// on the ground, m: `[lowest, highest]` drop (negative: above). Default
    /// [−0.01, 0.03]. A loaded foot sinks into the contact law's cubic spring (≈ 2 cm at
    /// half body weight per point), so a step whose end has both feet loaded can only be
    /// repeated from a start whose trailing foot is loaded too; with the lowest point
    /// fixed at the surface every step began with the body in the air.
    pub hip_drop_range_m: [f64; 2],
    /// Cost weights.
    pub weights: CostWeights,
    /// Hip height below which the step counts as a fall (and stops), m. Default 0.8
    /// (0.84 of the initial hip height 0.948 m; SCONE uses 0.85 of the COM height).
    pub fall_hip_height_m: f64,
    /// STIM outside the blocks. Default [`DEFAULT_STIM_FLOOR`] (0: an "off" muscle
    /// relaxes to ACT_min).
    pub stim_floor: f64,
    /// Efficiency at which mechanical energy borrowed from the initial state is charged as
    /// metabolic energy (see [`WalkProblem::score`]). Default 0.25 (muscle efficiency in
    /// walking, Umberger et al. 2003).
    pub borrowed_energy_efficiency: f64,
    /// The step runs from right heel strike to left heel strike, so the swing (left) foot
    /// must not touch the ground before the end, and the right foot must bear weight from
    /// the start: a touchdown earlier than `T − grace` is `early` seconds early, a right
    /// heel strike later than `grace` is `late` seconds late, and the step pays
    /// `w_t·((early² + late²)/touchdown_scale_s²)`; a left foot that never leaves the
    /// ground is `T` early, a right foot that never lands `T` late. Default grace 0.01 s.
    ///
    /// Without the heel-strike half the optimiser phase-shifted the step instead: the right
    /// foot hung above the ground for the first 0.12 s and the left landed after the end
    /// (measured on the first step shipped with the touchdown rule).
    ///
    /// Without it the optimiser lands the swing foot mid-swing and lets it slide: the
    /// shipped 1.2 m/s step of 2026-12 touched down 98 ms early at 3.3 m/s forward and
    /// lost 8.9 J per step to friction (measured), about half of all contact losses.
    pub touchdown_grace_s: f64,
    /// Scale of the early-touchdown term, s. Default 0.01.
    pub touchdown_scale_s: f64,
    /// Feet do not skate: loaded heel/toe points that slide more than this in total
    /// ([`Outcome::foot_slip_m`], summed over the four points) pay
    /// `w_s·((slip − grace)/slip_scale_m)²`. Default 0.02 m.
    pub slip_grace_m: f64,
    /// Scale of the foot-slip term, m. Default 0.01.
    pub slip_scale_m: f64,
    /// Vertical GRF (both feet together) above which the GRF term charges, body weights.
    /// Default [`DEFAULT_GRF_LIMIT_BW`] (1.4, SCONE's limit; people peak at 1.1–1.2 BW).
    ///
    /// Without it the optimiser lands on a stiff leg and lets the ground's damping take the
    /// step's collision: a heel-and-toe slap of 3.35 BW 56 ms after heel strike on the best
    /// step at 0.52 s of 2026-12-19 (measured), with the trailing foot already unloaded.
    pub grf_limit_bw: f64,
    /// Objective term of the clean-step cost. Default [`Objective::Cot`].
    pub objective: Objective,
    /// Scale of the Winter tracking error ([`Objective::TrackWinter`]), degrees: a mean
    /// squared angle error of one scale costs 1 (like one J/(kg·m) of CoT). Default 5°.
    pub tracking_scale_deg: f64,
}

impl Default for WalkSettings {
    fn default() -> Self {
        WalkSettings {
            target_speed_m_per_s: 1.2,
            speed_tolerance_m_per_s: 0.05,
            step_duration_range_s: [0.40, 0.70],
            qvel_half_range: [0.6, 0.4, 1.5, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0],
            qpos_half_range: [0.1, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3],
            hip_drop_range_m: [-0.01, 0.03],
            weights: CostWeights::default(),
            fall_hip_height_m: 0.8,
            stim_floor: DEFAULT_STIM_FLOOR,
            borrowed_energy_efficiency: 0.25,
            touchdown_grace_s: 0.01,
            touchdown_scale_s: 0.01,
            slip_grace_m: 0.02,
            slip_scale_m: 0.01,
            grf_limit_bw: DEFAULT_GRF_LIMIT_BW,
            objective: Objective::Cot,
            tracking_scale_deg: 5.0,
        }
    }
}

/// The smallest [`WalkSettings::speed_tolerance_m_per_s`], m/s (smaller makes the speed
/// term's square overflow for any step off the target).
pub const MIN_SPEED_TOLERANCE: f64 = 1e-4;
/// The largest [`WalkSettings::speed_tolerance_m_per_s`], m/s.
pub const MAX_SPEED_TOLERANCE: f64 = 5.0;
/// The largest cost weight (the default GRF weight is 100).
pub const MAX_WEIGHT: f64 = 1e6;

impl WalkSettings {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), OptimiseError> {
        let bad = |m: String| Err(OptimiseError::InvalidConfig(m));
        if !(self.target_speed_m_per_s > 0.0 && self.target_speed_m_per_s < 5.0) {
            return bad(format!(
                "target speed {} m/s must be in (0, 5)",
                self.target_speed_m_per_s
            ));
        }
        let tol = self.speed_tolerance_m_per_s;
        if !(MIN_SPEED_TOLERANCE..=MAX_SPEED_TOLERANCE).contains(&tol) {
            return bad(format!(
                "speed_tolerance_m_per_s must be in [{MIN_SPEED_TOLERANCE}, \
                 {MAX_SPEED_TOLERANCE}] m/s, got {tol:e}"
            ));
        }
        let [lo, hi] = self.step_duration_range_s;
        if !(lo > 0.05 && hi > lo && hi < 3.0) {
            return bad(format!("step duration range [{lo}, {hi}] s is not valid"));
        }
        if self
            .qvel_half_range
            .iter()
            .chain(&self.qpos_half_range)
            .any(|h| !(h.is_finite() && *h >= 0.0))
        {
            return bad("initial velocity half-ranges must be finite and >= 0".into());
        }
        let [d0, d1] = self.hip_drop_range_m;
        if !(d0.is_finite() && d1.is_finite() && d1 >= d0 && d0 > -0.2 && d1 < 0.2) {
            return bad(format!(
                "hip drop range [{d0}, {d1}] m must be ordered and within ±0.2 m"
            ));
        }
        let w = &self.weights;
        if !(self.borrowed_energy_efficiency > 0.0 && self.borrowed_energy_efficiency <= 1.0) {
            return bad("borrowed-energy efficiency must be in (0, 1]".into());
        }
        if !(self.touchdown_grace_s >= 0.0
            && self.touchdown_grace_s.is_finite()
            && self.touchdown_scale_s > 0.0
            && self.touchdown_scale_s.is_finite())
        {
            return bad("touchdown grace must be >= 0 and its scale > 0".into());
        }
        if !(self.slip_grace_m >= 0.0
            && self.slip_grace_m.is_finite()
            && self.slip_scale_m > 0.0
            && self.slip_scale_m.is_finite())
        {
            return bad("slip grace must be >= 0 and its scale > 0".into());
        }
        if !(self.grf_limit_bw > 0.0 && self.grf_limit_bw.is_finite()) {
            return bad(format!(
                "GRF limit {} BW must be positive and finite",
                self.grf_limit_bw
            ));
        }
        for (name, v) in [
            ("periodicity", w.periodicity),
            ("speed", w.speed),
            ("cot", w.cot),
            ("borrowed", w.borrowed),
            ("touchdown", w.touchdown),
            ("slip", w.slip),
            ("grf", w.grf),
        ] {
            if !(0.0..=MAX_WEIGHT).contains(&v) {
                return bad(format!(
                    "weights.{name} must be in [0, {MAX_WEIGHT:e}], got {v:e} (larger weights \
                     overflow the cost of every step to the same value)"
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.stim_floor) {
            return bad("stim floor must be in [0, 1]".into());
        }
        if !(self.tracking_scale_deg > 0.0 && self.tracking_scale_deg.is_finite()) {
            return bad("tracking scale must be positive".into());
        }
        if !self.fall_hip_height_m.is_finite() {
            return bad("fall height must be finite".into());
        }
        Ok(())
    }
}

/// Periodicity (bilateral symmetry) error of a step: final state vs the mirrored initial
/// state (left and right swapped), positions relative to the hip (root x excluded).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Periodicity {
    /// Mean squared scaled error over qpos[1..9] and qvel[0..9] (see the scale constants).
    pub scaled_ms: f64,
    /// RMS error of the trunk and joint angles, degrees.
    pub angle_rms_deg: f64,
    /// RMS error of the trunk and joint angular velocities, degrees/s.
    pub angular_velocity_rms_deg_s: f64,
    /// Hip height error, m.
    pub hip_height_m: f64,
    /// Forward and vertical hip velocity errors, m/s.
    pub root_velocity_m_s: [f64; 2],
}

/// Periodicity error of a step that started in `initial` and ended in `last`.
pub fn periodicity(initial: &GaitState, last: &GaitState) -> Periodicity {
    let m = mirror(initial);
    // Ordered sums (deterministic): qpos[1..9], then qvel[0..9].
    let terms_q = (1..NQ).map(|j| ((last.qpos[j] - m.qpos[j]) / PERIODICITY_QPOS_SCALE[j]).powi(2));
    let terms_v = (0..NQ).map(|j| ((last.qvel[j] - m.qvel[j]) / PERIODICITY_QVEL_SCALE[j]).powi(2));
    let (sum, count) = terms_q
        .chain(terms_v)
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
        (s / n as f64).sqrt()
    };
    Periodicity {
        scaled_ms: sum / count as f64,
        angle_rms_deg: rms(&mut (2..NQ).map(|j| last.qpos[j] - m.qpos[j])).to_degrees(),
        angular_velocity_rms_deg_s: rms(&mut (2..NQ).map(|j| last.qvel[j] - m.qvel[j]))
            .to_degrees(),
        hip_height_m: last.qpos[1] - m.qpos[1],
        root_velocity_m_s: [last.qvel[0] - m.qvel[0], last.qvel[1] - m.qvel[1]],
    }
}

/// Which tier of the staged cost an evaluation landed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tier {
    /// The simulation failed numerically.
    SimError,
    /// Fell, or something other than the feet touched the ground.
    Fell,
    /// A clean step.
    Clean,
}

/// Summary numbers of one evaluated step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepSummary {
    /// Step duration, s.
    pub step_duration_s: f64,
    /// Simulated time (shorter than the step after a fall), s.
    pub simulated_s: f64,
    /// COM distance, m.
    pub distance_m: f64,
    /// Mean speed, m/s.
    pub mean_speed_m_per_s: f64,
    /// Whole-body metabolic rate, W/kg body mass.
    pub metabolic_rate_w_per_kg: f64,
    /// Cost of transport, J/(kg·m).
    pub cost_of_transport_j_per_kg_m: f64,
    /// Periodicity error.
    pub periodicity: Periodicity,
    /// Fall time, s.
    pub fell_at_s: Option<f64>,
    /// First non-foot ground contact (site, time s).
    pub non_foot_contact: Option<(String, f64)>,
    /// Skeleton mechanical energy (kinetic + gravitational) at the end minus at the start,
    /// J (negative: the step borrowed energy from its initial state).
    pub mechanical_energy_change_j: f64,
    /// Elastic energy (joint limits + tendons) at the end minus at the start, J.
    #[serde(default)]
    pub elastic_energy_change_j: f64,
    /// Elastic energy stored in the ground under the feet at the end minus at the start, J
    /// ([`Outcome::ground_energy_j`]).
    #[serde(default)]
    pub ground_energy_change_j: f64,
    /// How much earlier than the step's end the swing foot touched down, s (0: at the end;
    /// the step duration if it never left the ground).
    #[serde(default)]
    pub touchdown_before_end_s: f64,
    /// When the right foot first bore weight, s (the step duration if it never did).
    #[serde(default)]
    pub heel_strike_s: f64,
    /// Foot slip, m ([`Outcome::foot_slip_m`]).
    #[serde(default)]
    pub foot_slip_m: f64,
    /// Largest vertical GRF, both feet together, body weights
    /// ([`Outcome::peak_vertical_grf_bw`]).
    #[serde(default)]
    pub peak_vertical_grf_bw: f64,
}

/// Number of clean-step cost terms ([`Evaluation::terms`]).
pub const N_TERMS: usize = 7;

/// The result of one evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Cost (what the optimiser sees).
    pub cost: f64,
    /// Tier of the staged cost.
    pub tier: Tier,
    /// Clean-step cost terms before the soft cap:
    /// `[w_p·P, w_v·speed, w_c·CoT (or tracking), w_b·B, w_t·early touchdown, w_s·slip,
    /// w_g·GRF excess]`.
    pub terms: Option<[f64; N_TERMS]>,
    /// Step numbers (absent after a simulation error).
    pub summary: Option<StepSummary>,
    /// The simulation error, if any.
    pub error: Option<String>,
}

/// The walking problem (see the module docs). Cheap to clone (the model is shared).
#[derive(Clone)]
pub struct WalkProblem {
    model: Arc<GaitModel>,
    settings: WalkSettings,
    winter: Arc<WinterGait>,
    base_qpos: [f64; NQ],
    base_qvel: [f64; NQ],
}

impl WalkProblem {
    /// The problem on `model` with `settings`.
    pub fn new(model: Arc<GaitModel>, settings: WalkSettings) -> Result<Self, OptimiseError> {
        settings.validate()?;
        let init = InitialState {
            speed_m_per_s: settings.target_speed_m_per_s,
            ..InitialState::default()
        };
        let (base_qpos, base_qvel) =
            initial_body_state(&model, &init).map_err(|e| OptimiseError::Problem(e.to_string()))?;
        let winter =
            Arc::new(WinterGait::shipped().map_err(|e| OptimiseError::Problem(e.to_string()))?);
        Ok(WalkProblem {
            model,
            settings,
            winter,
            base_qpos,
            base_qvel,
        })
    }

    /// The model.
    pub fn model(&self) -> &GaitModel {
        &self.model
    }

    /// The settings.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }

    /// Initial positions (Winter at right heel strike, on the ground).
    pub fn initial_qpos(&self) -> [f64; NQ] {
        self.base_qpos
    }

    /// Problem dimension.
    pub fn dim(&self) -> usize {
        N_PARAMS
    }

    /// Step parameters of the unit vector `u`.
    pub fn decode(&self, u: &[f64]) -> Result<StepParams, OptimiseError> {
        if u.len() != N_PARAMS {
            return Err(OptimiseError::DimensionMismatch {
                what: "walking parameters",
                expected: N_PARAMS,
                got: u.len(),
            });
        }
        if let Some(i) = u.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(OptimiseError::OutOfBounds {
                index: i,
                value: u[i],
                lower: 0.0,
                upper: 1.0,
            });
        }
        let [lo, hi] = self.settings.step_duration_range_s;
        let t = lo + u[IDX_STEP] * (hi - lo);
        let mut qvel = self.base_qvel;
        for j in 0..NQ {
            qvel[j] += self.settings.qvel_half_range[j] * (2.0 * u[IDX_QVEL + j] - 1.0);
        }
        let mut qpos = self.base_qpos;
        for k in 0..N_POSTURE {
            qpos[2 + k] += self.settings.qpos_half_range[k] * (2.0 * u[IDX_QPOS + k] - 1.0);
        }
        let [d0, d1] = self.settings.hip_drop_range_m;
        qpos[1] = self.ground_hip_height(&qpos)? - (d0 + u[IDX_HIP_DROP] * (d1 - d0));
        let mut excitations = std::collections::BTreeMap::new();
        for m in 0..N_MUSCLES {
            let p = &u[IDX_MUSCLES + PER_MUSCLE * m..IDX_MUSCLES + PER_MUSCLE * (m + 1)];
            let mut times = [0.0; 4];
            let mut prev = 0.0;
            for k in 0..4 {
                let tk = prev + p[k] * (t - prev);
                times[k] = tk.clamp(prev, t); // rounding guard: keeps the order exact
                prev = times[k];
            }
            excitations.insert(
                muscle_name(m),
                BlockExcitation {
                    times_s: times,
                    amplitudes: [p[4], p[5], p[6]],
                },
            );
        }
        Ok(StepParams {
            step_duration_s: t,
            stim_floor: self.settings.stim_floor,
            initial: InitialState {
                qpos: Some(qpos),
                qvel: Some(qvel),
                speed_m_per_s: self.settings.target_speed_m_per_s,
            },
            excitations,
            notes: None,
            muscles: None,
            model: None,
        })
    }

    /// Hip height that puts the lowest heel/toe point of posture `q` on the ground, m.
    fn ground_hip_height(&self, q: &[f64; NQ]) -> Result<f64, OptimiseError> {
        let err = |e: metab_gait::GaitError| OptimiseError::Problem(e.to_string());
        let mut body = self.model.physics().new_body().map_err(err)?;
        let mut probe = *q;
        probe[1] = 1.0;
        body.set_state(0.0, &probe, &[0.0; NQ]).map_err(err)?;
        let lowest = (0..4)
            .map(|k| body.site(k)[1])
            .fold(f64::INFINITY, f64::min);
        Ok(1.0 - lowest)
    }

    /// The unit vector of step parameters (inverse of [`decode`](Self::decode)). The initial
    /// trunk and leg angles and the velocities default to Winter's (u = ½); the root
    /// positions are not parameters (x = 0, hip height from the ground contact); values
    /// outside the ranges are an error.
    pub fn encode(&self, p: &StepParams) -> Result<Vec<f64>, OptimiseError> {
        p.validate()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        let mut u = vec![0.5; N_PARAMS];
        let [lo, hi] = self.settings.step_duration_range_s;
        let t = p.step_duration_s;
        u[IDX_STEP] = (t - lo) / (hi - lo);
        let q = p.initial.qpos.unwrap_or(self.base_qpos);
        let drop = self.ground_hip_height(&q)? - q[1];
        let [d0, d1] = self.settings.hip_drop_range_m;
        u[IDX_HIP_DROP] = if d1 > d0 {
            (drop - d0) / (d1 - d0)
        } else if (drop - d0).abs() < 1e-12 {
            0.5
        } else {
            f64::NAN // reported as out of bounds below
        };
        if let Some(q) = p.initial.qpos {
            for k in 0..N_POSTURE {
                let h = self.settings.qpos_half_range[k];
                u[IDX_QPOS + k] = if h > 0.0 {
                    0.5 + (q[2 + k] - self.base_qpos[2 + k]) / (2.0 * h)
                } else {
                    0.5
                };
            }
        }
        if let Some(v) = p.initial.qvel {
            for j in 0..NQ {
                let h = self.settings.qvel_half_range[j];
                u[IDX_QVEL + j] = if h > 0.0 {
                    0.5 + (v[j] - self.base_qvel[j]) / (2.0 * h)
                } else {
                    0.5
                };
            }
        }
        let patterns = p
            .patterns()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        for (m, e) in patterns.iter().enumerate() {
            let base = IDX_MUSCLES + PER_MUSCLE * m;
            let mut prev = 0.0;
            for k in 0..4 {
                let tk = e.times_s[k].min(t);
                let room = t - prev;
                u[base + k] = if room > 0.0 { (tk - prev) / room } else { 0.0 };
                prev = tk.max(prev);
            }
            u[base + 4..base + 7].copy_from_slice(&e.amplitudes);
        }
        // a tolerance for the round trip through decode (the hip height is recomputed)
        for v in u.iter_mut() {
            if (-1e-9..0.0).contains(v) {
                *v = 0.0;
            } else if (1.0..1.0 + 1e-9).contains(v) {
                *v = 1.0;
            }
        }
        if let Some(i) = u.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(OptimiseError::OutsideRanges(
                self.outside_ranges(i, u[i], t, drop),
            ));
        }
        Ok(u)
    }

    /// What a unit-box coordinate `i` = `value` outside `[0, 1]` means in the settings'
    /// terms (issue #17, item 10: the error spoke of "coordinate 0 = 7.5").
    fn outside_ranges(&self, i: usize, value: f64, step_s: f64, drop_m: f64) -> String {
        let st = &self.settings;
        if i == IDX_STEP {
            let [lo, hi] = st.step_duration_range_s;
            format!("step duration {step_s} s is outside step_duration_range_s [{lo}, {hi}]")
        } else if i == IDX_HIP_DROP {
            let [d0, d1] = st.hip_drop_range_m;
            format!(
                "hip drop {drop_m:.4} m (hip height below the one that puts the feet on the \
                 ground) is outside hip_drop_range_m [{d0}, {d1}]"
            )
        } else if (IDX_QVEL..IDX_QPOS).contains(&i) {
            let j = i - IDX_QVEL;
            let h = st.qvel_half_range[j];
            format!(
                "initial velocity of coordinate {j} is outside Winter's {:.4} ± qvel_half_range[{j}] ({h})",
                self.base_qvel[j]
            )
        } else if (IDX_QPOS..IDX_HIP_DROP).contains(&i) {
            let k = i - IDX_QPOS;
            let h = st.qpos_half_range[k];
            format!(
                "initial posture angle {k} (qpos[{}]) is outside Winter's {:.4} ± qpos_half_range[{k}] ({h})",
                k + 2,
                self.base_qpos[k + 2]
            )
        } else if (IDX_MUSCLES..N_PARAMS).contains(&i) {
            let m = (i - IDX_MUSCLES) / PER_MUSCLE;
            let k = (i - IDX_MUSCLES) % PER_MUSCLE;
            let what = if k < 4 {
                format!("switch time {k} (as a fraction of the time left in the step)")
            } else {
                format!("amplitude {}", k - 4)
            };
            format!(
                "muscle {}: {what} = {value} is outside [0, 1]",
                muscle_name(m)
            )
        } else {
            format!("parameter {i} = {value} is outside [0, 1]")
        }
    }

    /// The EMG-timed starting point: step duration `step_s`, Winter's initial velocities,
    /// `high` in each muscle's Perry window and `low` elsewhere (see [`crate::emg`]).
    ///
    /// The start adapts to the settings (issue #17, item 10): a `step_s` outside
    /// `step_duration_range_s` is moved to the range's nearer end, and the hip height is set
    /// so that its drop lies inside `hip_drop_range_m` (Winter's when it does already).
    pub fn emg_start(&self, step_s: f64, low: f64, high: f64) -> Result<Vec<f64>, OptimiseError> {
        let [lo, hi] = self.settings.step_duration_range_s;
        let step_s = if step_s.is_finite() {
            step_s.clamp(lo, hi)
        } else {
            step_s // refused by emg_excitations
        };
        let ex = emg_excitations(step_s, low, high)?;
        let mut qpos = self.base_qpos;
        let ground = self.ground_hip_height(&qpos)?;
        let [d0, d1] = self.settings.hip_drop_range_m;
        let drop = ground - qpos[1];
        if !(d0..=d1).contains(&drop) {
            qpos[1] = ground - drop.clamp(d0, d1);
        }
        let p = StepParams {
            step_duration_s: step_s,
            stim_floor: self.settings.stim_floor,
            initial: InitialState {
                qpos: Some(qpos),
                qvel: Some(self.base_qvel),
                speed_m_per_s: self.settings.target_speed_m_per_s,
            },
            excitations: (0..N_MUSCLES).map(|m| (muscle_name(m), ex[m])).collect(),
            notes: None,
            muscles: None,
            model: None,
        };
        self.encode(&p)
    }

    /// Simulation options used for evaluations.
    pub fn sim_options(&self) -> SimOptions {
        SimOptions {
            fall_hip_height_m: self.settings.fall_hip_height_m,
            stop_on_fall: true,
            // the tracking objective needs the joint angles over the step
            record: (self.settings.objective == Objective::TrackWinter).then_some(RecordOptions {
                every: TRACKING_EVERY,
                detail: false,
            }),
            grf_limit_bw: self.settings.grf_limit_bw,
            ..SimOptions::default()
        }
    }

    /// Simulate `p` (the problem's options; optionally recording a trajectory).
    pub fn simulate(&self, p: &StepParams, record: bool) -> Result<Outcome, OptimiseError> {
        let mut opts = self.sim_options();
        if record {
            opts.record = Some(RecordOptions::default());
        }
        simulate(&self.model, p, &opts).map_err(|e| OptimiseError::Problem(e.to_string()))
    }

    /// Evaluate the unit vector `u`: decode, simulate, score (see the module docs).
    /// Never panics and never returns a NaN cost.
    pub fn evaluate(&self, u: &[f64]) -> Evaluation {
        let error_cost = |u: &[f64]| {
            let d = u
                .iter()
                .map(|v| {
                    if v.is_finite() {
                        (v - 0.5).powi(2)
                    } else {
                        1.0
                    }
                })
                .sum::<f64>()
                / u.len().max(1) as f64;
            C_ERR + d
        };
        let params = match self.decode(u) {
            Ok(p) => p,
            Err(e) => {
                return Evaluation {
                    cost: error_cost(u),
                    tier: Tier::SimError,
                    terms: None,
                    summary: None,
                    error: Some(e.to_string()),
                }
            }
        };
        match simulate(&self.model, &params, &self.sim_options()) {
            Err(e) => Evaluation {
                cost: error_cost(u),
                tier: Tier::SimError,
                terms: None,
                summary: None,
                error: Some(e.to_string()),
            },
            Ok(o) => self.score(&params, &o).unwrap_or_else(|| Evaluation {
                cost: error_cost(u),
                tier: Tier::SimError,
                terms: None,
                summary: None,
                error: Some("non-finite outcome".into()),
            }),
        }
    }

    /// Score an outcome; `None` if any number needed is not finite.
    pub fn score(&self, p: &StepParams, o: &Outcome) -> Option<Evaluation> {
        let s = &self.settings;
        let t = p.step_duration_s;
        let per = periodicity(&o.initial_state, &o.final_state);
        let target_d = s.target_speed_m_per_s * t;
        // CoT with the distance floored at 30 % of the target (SCONE floors it at 1 m):
        // a step that stands still must not look free.
        let kg_m = self.model.body_mass_kg() * o.distance_m.max(0.3 * target_d);
        let cot_eff = o.metabolic_energy_j / kg_m;
        // Mechanical energy the step took from its initial state, charged at muscle
        // efficiency, per kg and metre (a non-periodic step must not walk on credit):
        // skeleton kinetic + potential, and the elastic energy of joint limits and tendons
        // (a step that started with a knee wound 3° into its limit spring took 9.5 J from
        // the elastic stores, measured, while its kinetic + potential energy balanced), and
        // the ground's spring under the feet (the step shipped before 2026-12-13 started
        // with its stance foot pressed 3 cm into the ground, 21 J stored against 2 J at
        // its end, measured: a launch the other terms did not see).
        let [d_kinetic, d_elastic, d_ground] = o.stored_energy_changes_j();
        let d_stored = d_kinetic + d_elastic + d_ground;
        let borrowed = (-d_stored).max(0.0) / s.borrowed_energy_efficiency / kg_m;
        let touchdown_before_end_s = match (o.foot_events.liftoff_s, o.foot_events.touchdown_s) {
            (None, _) => t,
            (Some(_), Some(td)) => (t - td).max(0.0),
            (Some(_), None) => 0.0,
        };
        let early = (touchdown_before_end_s - s.touchdown_grace_s).max(0.0);
        let heel_strike_s = o.foot_events.heel_strike_s.unwrap_or(t);
        let late = (heel_strike_s - s.touchdown_grace_s).max(0.0);
        let summary = StepSummary {
            step_duration_s: t,
            simulated_s: o.duration_s,
            distance_m: o.distance_m,
            mean_speed_m_per_s: o.mean_speed_m_per_s,
            metabolic_rate_w_per_kg: o.metabolic_rate_w_per_kg,
            cost_of_transport_j_per_kg_m: o.cost_of_transport_j_per_kg_m,
            periodicity: per,
            fell_at_s: o.fell_at_s,
            non_foot_contact: o
                .non_foot_contact
                .as_ref()
                .map(|g| (g.site.clone(), g.time_s)),
            mechanical_energy_change_j: d_kinetic,
            elastic_energy_change_j: d_elastic,
            ground_energy_change_j: d_ground,
            touchdown_before_end_s,
            heel_strike_s,
            foot_slip_m: o.foot_slip_m,
            peak_vertical_grf_bw: o.peak_vertical_grf_bw,
        };
        let fail_t = match (o.fell_at_s, o.non_foot_contact.as_ref().map(|g| g.time_s)) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let (cost, tier, terms) = match fail_t {
            Some(tf) => {
                if !(tf.is_finite() && o.distance_m.is_finite()) {
                    return None;
                }
                let shortfall = (1.0 - o.distance_m / target_d).clamp(0.0, 1.0);
                let c = C_FALL + 500.0 * (1.0 - tf / t).clamp(0.0, 1.0) + 500.0 * shortfall;
                (c, Tier::Fell, None)
            }
            None => {
                let w = &s.weights;
                let objective = match s.objective {
                    Objective::Cot => cot_eff,
                    Objective::TrackWinter => {
                        let ms = tracking_error_ms(&self.winter, o, t)?;
                        ms / s.tracking_scale_deg.to_radians().powi(2)
                    }
                };
                let terms = [
                    w.periodicity * per.scaled_ms,
                    w.speed
                        * ((o.mean_speed_m_per_s - s.target_speed_m_per_s)
                            / s.speed_tolerance_m_per_s)
                            .powi(2),
                    w.cot * objective,
                    w.borrowed * borrowed,
                    w.touchdown * (early.powi(2) + late.powi(2)) / s.touchdown_scale_s.powi(2),
                    w.slip * ((o.foot_slip_m - s.slip_grace_m).max(0.0) / s.slip_scale_m).powi(2),
                    w.grf * o.grf_excess_bw_s / t,
                ];
                let raw: f64 = terms.iter().sum();
                if !raw.is_finite() {
                    return None;
                }
                (
                    C_FALL * (1.0 - (-raw / C_FALL).exp()),
                    Tier::Clean,
                    Some(terms),
                )
            }
        };
        Some(Evaluation {
            cost,
            tier,
            terms,
            summary: Some(summary),
            error: None,
        })
    }
}

impl CostFunction for WalkProblem {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        if crate::interrupt::requested() {
            return Err(Error::msg(crate::interrupt::MESSAGE));
        }
        Ok(self.evaluate(u).cost)
    }

    /// The population in parallel, one rayon task per evaluation (argmin's default splits
    /// the population into halves and balances only by stealing halves of what is left;
    /// walking evaluations differ several-fold in length, as falls stop early). Results in
    /// population order, so the same at any thread count.
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + Sync,
    {
        population_costs(params, |u| self.cost(u))
    }
}

/// Pearson correlation of the simulated hip, knee and ankle angles over the step with
/// Winter's normal gait (both legs pooled: the right leg at 0–50 % of its cycle, the left
/// at 50–100 %, [`metab_gait::metrics::right_leg_cycle`]), from a recorded trajectory.
pub fn winter_correlation(o: &Outcome, step_s: f64) -> Result<[f64; 3], OptimiseError> {
    let err = |e: &dyn std::fmt::Display| OptimiseError::Problem(e.to_string());
    let tr = o
        .trajectory
        .as_ref()
        .ok_or_else(|| OptimiseError::Problem("no trajectory recorded".into()))?;
    let w = WinterGait::shipped().map_err(|e| err(&e))?;
    let (pct, angles) = joint_cycles(tr, step_s).map_err(|e| err(&e))?;
    let fit = winter_fit(&w, &pct, &angles);
    Ok([fit.hip.r, fit.knee.r, fit.ankle.r])
}

/// Recorded steps between tracking samples ([`Objective::TrackWinter`]): every 10 ms at
/// dt = 2 ms, 40–70 samples per step.
pub const TRACKING_EVERY: usize = 5;

/// Mean squared difference, rad², between the simulated hip, knee and ankle angles of both
/// legs and Winter's normal gait at the same fraction of the cycle (the step is 0–50 % of
/// the right leg's cycle, as in [`winter_correlation`]), over a recorded trajectory.
/// `None` without a trajectory or with a non-finite angle.
pub fn tracking_error_ms(w: &WinterGait, o: &Outcome, step_s: f64) -> Option<f64> {
    let (pct, angles) = joint_cycles(o.trajectory.as_ref()?, step_s).ok()?;
    let reference = winter_angles(w, &pct);
    let ms = (0..3)
        .map(|j| mean_squared_difference(&angles[j], &reference[j]))
        .sum::<f64>()
        / 3.0;
    ms.is_finite().then_some(ms)
}

/// The costs of a population in parallel, one rayon task per evaluation (argmin's default
/// splits the population into halves and balances only by stealing halves of what is left;
/// walking evaluations differ several-fold in length, as falls stop early). Results in
/// population order, so the same at any thread count.
pub(crate) fn population_costs<P>(
    params: &[P],
    cost: impl Fn(&Vec<f64>) -> Result<f64, Error> + Sync,
) -> Result<Vec<f64>, Error>
where
    P: std::borrow::Borrow<Vec<f64>> + Sync,
{
    use rayon::prelude::*;
    params
        .par_iter()
        .with_max_len(1)
        .map(|u| cost(u.borrow()))
        .collect()
}
