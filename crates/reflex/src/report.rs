//! The summary of a closed-loop walk (`metab walk reflex simulate --json`): speed, cost,
//! step times and the stride-averaged gait after the settling time, and each push's
//! outcome.

use metab_gait::metrics::{GaitMetrics, MetricsError};
use serde::{Deserialize, Serialize};

use crate::gait::stride_metrics;
use crate::walk::{Push, WalkOutcome};

/// A push counts as recovered if the model walks this long after it without falling, s.
pub const RECOVERY_S: f64 = 10.0;

/// What became of one push.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushOutcome {
    /// Start, s.
    pub t_s: f64,
    /// Impulse, N·s.
    pub impulse_ns: f64,
    /// Whether the model walked [`RECOVERY_S`] after it without falling (`None`: the run
    /// ended sooner without a fall, so it cannot be told).
    pub recovered: Option<bool>,
}

/// The summary of a walk (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkReport {
    /// Time simulated, s.
    pub duration_s: f64,
    /// When it fell (`None` if it did not).
    pub fell_at_s: Option<f64>,
    /// Why it fell.
    pub fall_cause: Option<String>,
    /// Heel strikes over the whole run.
    pub steps: usize,
    /// Mean speed after the settling time, m/s.
    pub mean_speed_m_per_s: Option<f64>,
    /// Gross cost of transport after the settling time, J/(kg·m).
    pub cost_of_transport_j_per_kg_m: Option<f64>,
    /// Whole-body metabolic rate after the settling time, W/kg.
    pub metabolic_rate_w_per_kg: Option<f64>,
    /// Mean step time after the settling time, s.
    pub step_time_s: Option<f64>,
    /// Coefficient of variation of the step times after the settling time.
    pub step_time_cv: Option<f64>,
    /// Mean step time ending in a right heel strike over that ending in a left one.
    pub left_right_step_time_ratio: Option<f64>,
    /// Peak vertical GRF of one foot over the run, BW.
    pub peak_foot_grf_bw: f64,
    /// Stride-averaged gait metrics after the settling time (`None` without a recorded
    /// trajectory or a full stride).
    pub gait: Option<GaitMetrics>,
    /// Each push's outcome.
    pub pushes: Vec<PushOutcome>,
    /// The settling time, s.
    pub settle_s: f64,
}

/// Whether the model recovered from `p` (see [`PushOutcome::recovered`]).
pub fn recovered(o: &WalkOutcome, p: &Push) -> Option<bool> {
    let until = p.t_s + RECOVERY_S;
    match &o.fell {
        Some(f) if f.t_s < until => Some(false),
        Some(_) => Some(true),
        None if o.duration_s + 1e-9 >= until => Some(true),
        None => None,
    }
}

/// The summary of `o`; the pushes are those the walk was given.
///
/// # Errors
/// [`MetricsError`] if the reference data for the gait metrics fail to load.
pub fn report(o: &WalkOutcome, pushes: &[Push]) -> Result<WalkReport, MetricsError> {
    let settled = o.settled();
    let steps = o.step_times(o.settle_s);
    let times: Vec<f64> = steps.iter().map(|s| s.1).collect();
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let step_time = mean(&times);
    let cv = step_time.and_then(|m| {
        (times.len() > 1).then(|| {
            let var = times.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (times.len() - 1) as f64;
            var.sqrt() / m
        })
    });
    let by_leg = |leg: usize| {
        mean(
            &steps
                .iter()
                .filter(|s| s.0 == leg)
                .map(|s| s.1)
                .collect::<Vec<_>>(),
        )
    };
    let ratio = match (by_leg(0), by_leg(1)) {
        (Some(r), Some(l)) => Some(r / l),
        _ => None,
    };
    let gait = match &o.trajectory {
        Some(_) => stride_metrics(o, o.settle_s)?,
        None => None,
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    Ok(WalkReport {
        duration_s: o.duration_s,
        fell_at_s: o.fell.as_ref().map(|f| f.t_s),
        fall_cause: o.fell.as_ref().map(|f| f.cause.clone()),
        steps: o.heel_strikes.len(),
        mean_speed_m_per_s: settled.map(|w| w.speed_m_per_s),
        cost_of_transport_j_per_kg_m: settled.and_then(|w| finite(w.cost_of_transport_j_per_kg_m)),
        metabolic_rate_w_per_kg: settled.map(|w| w.metabolic_rate_w_per_kg),
        step_time_s: step_time,
        step_time_cv: cv,
        left_right_step_time_ratio: ratio,
        peak_foot_grf_bw: o.peak_foot_grf_bw,
        gait,
        pushes: pushes
            .iter()
            .map(|p| PushOutcome {
                t_s: p.t_s,
                impulse_ns: p.impulse_ns,
                recovered: recovered(o, p),
            })
            .collect(),
        settle_s: o.settle_s,
    })
}

/// Where in the stride a push lands, % of the right stride after its heel strike.
pub const PUSH_PHASES: [(&str, f64); 4] = [
    ("heel strike", 0.0),
    ("mid-stance", 30.0),
    ("push-off", 50.0),
    ("mid-swing", 80.0),
];

/// One push of a push test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushTrial {
    /// Phase name ([`PUSH_PHASES`]).
    pub phase: String,
    /// The push and whether it was recovered.
    pub push: PushOutcome,
    /// When the walk fell, if it did.
    pub fell_at_s: Option<f64>,
}

/// The times of the [`PUSH_PHASES`] in the first right stride that starts at or after
/// `after_s` of an unpushed walk `o`, s (`None` if it has no such stride).
pub fn push_times(o: &WalkOutcome, after_s: f64) -> Option<[f64; 4]> {
    let (a, b) = *crate::gait::strides(o, after_s).first()?;
    Some(PUSH_PHASES.map(|(_, pct)| a + pct / 100.0 * (b - a)))
}

/// Pushes of `impulse_ns` forward and backward at each of the [`PUSH_PHASES`] of the
/// first right stride after `after_s`, each in its own walk that goes on
/// [`RECOVERY_S`] after the push: eight walks.
///
/// # Errors
/// [`crate::ReflexError`] if a walk cannot start, or [`crate::ReflexError::Invalid`] if the
/// unpushed walk has no stride after `after_s`.
pub fn push_test<P: metab_gait::physics::PhysicsModel>(
    model: &metab_gait::GaitModel<P>,
    c: &crate::ReflexController,
    impulse_ns: f64,
    after_s: f64,
) -> Result<Vec<PushTrial>, crate::ReflexError> {
    use crate::walk::{walk, WalkOptions};
    let base = walk(
        model,
        c,
        &WalkOptions {
            duration_s: after_s + 3.0,
            ..WalkOptions::default()
        },
    )?;
    let times = push_times(&base, after_s).ok_or_else(|| {
        crate::ReflexError::invalid(
            "push test",
            format!("the unpushed walk has no full right stride after {after_s} s"),
        )
    })?;
    let mut trials = Vec::new();
    for (k, (phase, _)) in PUSH_PHASES.iter().enumerate() {
        for sign in [1.0, -1.0] {
            let p = Push {
                t_s: times[k],
                impulse_ns: sign * impulse_ns,
            };
            let o = walk(
                model,
                c,
                &WalkOptions {
                    // a step past the recovery time: the run's length is a whole number
                    // of timesteps, which may fall short of it by a fraction of one
                    duration_s: p.t_s + RECOVERY_S + 0.01,
                    pushes: vec![p],
                    ..WalkOptions::default()
                },
            )?;
            trials.push(PushTrial {
                phase: phase.to_string(),
                push: PushOutcome {
                    t_s: p.t_s,
                    impulse_ns: p.impulse_ns,
                    recovered: recovered(&o, &p),
                },
                fell_at_s: o.fell.as_ref().map(|f| f.t_s),
            });
        }
    }
    Ok(trials)
}
