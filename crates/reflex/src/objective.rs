//! The objective of a closed-loop walk (SCONE's `MeasureGait10` in our terms), every term
//! named with its weight:
//!
//! | term | value | weight |
//! |---|---|---|
//! | `fall` | unsimulated fraction of the run, `1 − simulated / requested` | [`Weights::fall`] = 100 |
//! | `speed` | shortfall, m/s: outside the band `V ± band` (a target) or below `V_min` (free speed) | [`Weights::speed`] = 100 per m/s |
//! | `cost_of_transport` | UMB03 gross CoT, J/(kg·m), whole-body energy over the walk after the second heel strike divided by `max(distance, 1 m)` | [`Weights::cost_of_transport`] = 1 |
//! | `grf` | mean vertical GRF above 1.4 BW over the run, BW | [`Weights::grf`] = 10 |
//! | `joint_limit` | mean soft-limit moment magnitude over the run, N·m | [`Weights::joint_limit`] = 0.01 |
//! | `winter_shape` | optional: mean RMS difference, degrees, of the stride-averaged hip, knee and ankle angles from Winter's over the percent of the stride (a shape, with no time scale: the step time stays free); 60° without a full stride | [`Weights::winter_shape`] = 0 (off) |
//!
//! The fall and speed terms dominate until the model walks: a run that falls halfway pays
//! 50, far more than any cost of transport (3–5), and falling later is always better.
//! Speed and CoT are measured from the second heel strike (the start-up from the initial
//! state is not walking yet); a run with fewer strikes is measured from its start.

use serde::{Deserialize, Serialize};

use crate::error::ReflexError;
use crate::walk::{WalkOutcome, Window};

/// What speed the walk must have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedGoal {
    /// Within `band` of `speed` (m/s).
    Target {
        /// Target speed, m/s.
        speed: f64,
        /// Half-width of the band, m/s (0.05 by default).
        band: f64,
    },
    /// At least `speed` (m/s); above it the model chooses.
    Minimum {
        /// Minimum speed, m/s.
        speed: f64,
    },
}

impl SpeedGoal {
    /// The default band of a target speed, m/s.
    pub const BAND: f64 = 0.05;

    /// Checks the numbers.
    ///
    /// # Errors
    /// [`ReflexError::Invalid`].
    pub fn validate(&self) -> Result<(), ReflexError> {
        let (v, band) = match *self {
            SpeedGoal::Target { speed, band } => (speed, band),
            SpeedGoal::Minimum { speed } => (speed, 0.0),
        };
        if !(v > 0.0 && v <= 3.0) {
            return Err(ReflexError::invalid(
                "speed",
                format!("{v} m/s is outside 0 … 3"),
            ));
        }
        if !(0.0..=1.0).contains(&band) {
            return Err(ReflexError::invalid(
                "band",
                format!("{band} m/s is outside 0 … 1"),
            ));
        }
        Ok(())
    }

    /// How far `v` (m/s) is from the goal, m/s (0 inside it).
    pub fn shortfall(&self, v: f64) -> f64 {
        match *self {
            SpeedGoal::Target { speed, band } => ((v - speed).abs() - band).max(0.0),
            SpeedGoal::Minimum { speed } => (speed - v).max(0.0),
        }
    }
}

/// Weights of the terms (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Weights {
    /// Per unit of unsimulated fraction.
    pub fall: f64,
    /// Per m/s of speed shortfall.
    pub speed: f64,
    /// Per J/(kg·m).
    pub cost_of_transport: f64,
    /// Per BW of mean GRF excess.
    pub grf: f64,
    /// Per N·m of mean soft-limit moment.
    pub joint_limit: f64,
    /// Per degree of RMS difference from Winter's angle shapes (0: off; needs a recorded
    /// trajectory).
    #[serde(default)]
    pub winter_shape: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            fall: 100.0,
            speed: 100.0,
            cost_of_transport: 1.0,
            grf: 10.0,
            joint_limit: 0.01,
            winter_shape: 0.0,
        }
    }
}

/// The terms of one evaluation, weighted, and their measured values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Terms {
    /// Weighted fall term.
    pub fall: f64,
    /// Weighted speed term.
    pub speed: f64,
    /// Weighted cost-of-transport term.
    pub cost_of_transport: f64,
    /// Weighted GRF term.
    pub grf: f64,
    /// Weighted joint-limit term.
    pub joint_limit: f64,
    /// Weighted Winter-shape term (0 when off).
    #[serde(default)]
    pub winter_shape: f64,
    /// Sum of the weighted terms.
    pub total: f64,
    /// The window the speed and CoT were measured over.
    pub window: Option<Window>,
}

/// Scores a walk against `goal` with `w` (see the module docs).
pub fn score(o: &WalkOutcome, goal: &SpeedGoal, w: &Weights) -> Terms {
    let unsimulated = (1.0 - o.duration_s / o.requested_s).clamp(0.0, 1.0);
    let from = o.strike_mark(2).copied().unwrap_or(o.marks[0]);
    let window = Window::between(&from, o.end(), o.body_mass_kg);
    let (speed, cot) = match &window {
        Some(win) => {
            let energy = win.metabolic_rate_w_per_kg * win.duration_s;
            (win.speed_m_per_s, energy / win.distance_m.max(1.0))
        }
        None => (0.0, 0.0),
    };
    let d = o.duration_s.max(1e-9);
    let mut t = Terms {
        fall: w.fall * unsimulated,
        speed: w.speed * goal.shortfall(speed),
        cost_of_transport: w.cost_of_transport * cot,
        grf: w.grf * o.grf_excess_bw_s / d,
        joint_limit: w.joint_limit * o.joint_limit_nm_s / d,
        winter_shape: if w.winter_shape > 0.0 {
            w.winter_shape * winter_shape_rms_deg(o).unwrap_or(NO_STRIDE_RMS_DEG)
        } else {
            0.0
        },
        total: 0.0,
        window,
    };
    t.total = t.fall + t.speed + t.cost_of_transport + t.grf + t.joint_limit + t.winter_shape;
    if !t.total.is_finite() {
        t.total = 1e6;
    }
    t
}

/// The Winter-shape value of a walk without a full stride after its second heel strike,
/// degrees.
pub const NO_STRIDE_RMS_DEG: f64 = 60.0;

/// Mean over hip, knee and ankle of the RMS difference, degrees, between the
/// stride-averaged angles after the second heel strike and Winter's mean at the same
/// percent of the stride (`None` without a recorded trajectory or a full stride).
pub fn winter_shape_rms_deg(o: &WalkOutcome) -> Option<f64> {
    let tr = o.trajectory.as_ref()?;
    let from = o.heel_strikes.get(1)?.t_s;
    let strides = crate::gait::strides(o, from);
    let c = crate::gait::stride_curves(tr, &strides, o.body_mass_kg * metab_gait::planar::GRAVITY)?;
    let w = metab_gait::winter::WinterGait::shipped().ok()?;
    let fit = metab_gait::metrics::winter_fit(&w, &c.pct, &c.angles);
    Some((fit.hip.rms_deg + fit.knee.rms_deg + fit.ankle.rms_deg) / 3.0)
}
