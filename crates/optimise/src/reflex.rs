//! The closed-loop walking problem: a reflex controller's gains, offsets and stance load
//! threshold, and small offsets of its initial pose, scored by a closed-loop walk
//! ([`metab_reflex::walk()`], [`metab_reflex::score`]).
//!
//! The parameter vector is in the controller's own units, one coordinate per entry of
//! [`ReflexProblem::parameters`]; the box is each field's validated range
//! ([`ReflexController::fields`]) and the initial standard deviations follow SCONE's
//! convention (5 % of the starting value, with a floor), so CMA-ES starts with
//! [`crate::CmaesConfig::initial_std`] rather than one σ. Pose offsets move the trunk and the six
//! leg joints (σ 0.01 rad) and the forward root velocity (σ 0.05 m/s); after them the body
//! is lowered or raised so its lowest heel/toe point stays where it was.

use std::sync::Arc;

use argmin::core::{CostFunction, Error};
use metab_gait::names::{NQ, Q_ROOT_Z};
use metab_gait::physics::{PhysicsModel, PlanarBody};
use metab_gait::GaitModel;
use metab_reflex::{score, walk, ReflexController, SpeedGoal, Terms, WalkOptions, Weights};
use serde::{Deserialize, Serialize};

use crate::bounds::BoxTransform;
use crate::error::OptimiseError;

/// Controller fields not optimised: physiology (delays) and the pre-stimulation.
pub const FIXED_FIELDS: [&str; 4] = [
    "pre_stim",
    "delays.hip_s",
    "delays.knee_s",
    "delays.ankle_s",
];

/// One coordinate of the problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// JSON path in the controller (`vasti.knee_gain`, `initial.qpos[3]`).
    pub path: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Initial standard deviation.
    pub std: f64,
}

/// What a reflex search optimises for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflexSettings {
    /// The speed goal.
    pub goal: SpeedGoal,
    /// Weights of the objective's terms.
    #[serde(default)]
    pub weights: Weights,
    /// Simulated time per evaluation, s (SCONE's GH2010 examples: 10).
    pub duration_s: f64,
    /// Pushes in every evaluation (robustness in training).
    #[serde(default)]
    pub pushes: Vec<metab_reflex::Push>,
    /// Optimise the initial pose offsets too.
    #[serde(default = "yes")]
    pub pose: bool,
}

fn yes() -> bool {
    true
}

impl ReflexSettings {
    /// A search at `goal` over `duration_s` with the default weights, no pushes, with pose
    /// offsets.
    pub fn new(goal: SpeedGoal, duration_s: f64) -> Self {
        ReflexSettings {
            goal,
            weights: Weights::default(),
            duration_s,
            pushes: Vec::new(),
            pose: true,
        }
    }

    /// The walk options of one evaluation.
    pub fn walk_options(&self) -> WalkOptions {
        WalkOptions {
            duration_s: self.duration_s,
            pushes: self.pushes.clone(),
            // the Winter-shape term needs the angles (every 2nd step is enough)
            record: (self.weights.winter_shape > 0.0).then_some(
                metab_gait::params::RecordOptions {
                    every: 2,
                    detail: false,
                },
            ),
            ..WalkOptions::default()
        }
    }
}

/// One evaluation's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReflexEvaluation {
    /// The objective's terms.
    pub terms: Terms,
    /// When it fell, s.
    pub fell_at_s: Option<f64>,
    /// Heel strikes.
    pub steps: usize,
    /// Simulation error, if the walk could not start.
    pub error: Option<String>,
}

/// The problem (see the module docs).
pub struct ReflexProblem {
    model: Arc<GaitModel>,
    base: ReflexController,
    params: Vec<Parameter>,
    settings: ReflexSettings,
    /// The lowest heel/toe height of the base pose, m.
    base_lowest_m: f64,
}

/// The lowest heel/toe point of pose `q`, m.
fn lowest_foot_point<P: PhysicsModel>(
    model: &GaitModel<P>,
    q: &[f64; NQ],
) -> Result<f64, OptimiseError> {
    let mut body = model
        .physics()
        .new_body()
        .map_err(|e| OptimiseError::Problem(e.to_string()))?;
    body.set_state(0.0, q, &[0.0; NQ])
        .map_err(|e| OptimiseError::Problem(e.to_string()))?;
    Ok((0..4)
        .map(|k| body.site(k)[1])
        .fold(f64::INFINITY, f64::min))
}

impl ReflexProblem {
    /// The problem around controller `base` on `model`.
    ///
    /// # Errors
    /// [`OptimiseError::Problem`] for an invalid controller or settings.
    pub fn new(
        model: Arc<GaitModel>,
        base: ReflexController,
        settings: ReflexSettings,
    ) -> Result<Self, OptimiseError> {
        base.validate()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        settings
            .goal
            .validate()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        settings
            .walk_options()
            .validate()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        let mut params: Vec<Parameter> = base
            .fields()
            .into_iter()
            .filter(|f| !FIXED_FIELDS.contains(&f.0))
            .map(|(path, lo, hi, v)| Parameter {
                path: path.to_string(),
                lower: lo,
                upper: hi,
                // SCONE: 5 % of |mean|; a floor of 2 % of the range for values near 0
                std: (0.05 * v.abs()).max(0.02 * (hi - lo).min(1.0)),
            })
            .collect();
        if settings.pose {
            for k in 2..NQ {
                let q = base.initial.qpos[k];
                params.push(Parameter {
                    path: format!("initial.qpos[{k}]"),
                    lower: q - 0.2,
                    upper: q + 0.2,
                    std: 0.01,
                });
            }
            let v = base.initial.qvel[0];
            params.push(Parameter {
                path: "initial.qvel[0]".into(),
                lower: v - 0.5,
                upper: v + 0.5,
                std: 0.05,
            });
        }
        let base_lowest_m = lowest_foot_point(&model, &base.initial.qpos)?;
        Ok(ReflexProblem {
            model,
            base,
            params,
            settings,
            base_lowest_m,
        })
    }

    /// The coordinates, in order.
    pub fn parameters(&self) -> &[Parameter] {
        &self.params
    }

    /// The settings.
    pub fn settings(&self) -> &ReflexSettings {
        &self.settings
    }

    /// The model.
    pub fn model(&self) -> &GaitModel {
        &self.model
    }

    /// The starting point: the base controller's values.
    pub fn start(&self) -> Vec<f64> {
        self.params
            .iter()
            .map(|p| {
                self.base
                    .get(&p.path)
                    .expect("parameters name controller numbers")
            })
            .collect()
    }

    /// The box of the coordinates.
    ///
    /// # Errors
    /// [`OptimiseError`] if a range is empty.
    pub fn bounds(&self) -> Result<BoxTransform, OptimiseError> {
        BoxTransform::new(
            self.params.iter().map(|p| p.lower).collect(),
            self.params.iter().map(|p| p.upper).collect(),
        )
    }

    /// The initial standard deviations.
    pub fn initial_std(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.std).collect()
    }

    /// The controller of a point, with its body placed on the ground as the base's.
    ///
    /// # Errors
    /// [`OptimiseError::DimensionMismatch`], or [`OptimiseError::Problem`] if the point
    /// gives an invalid controller.
    pub fn decode(&self, x: &[f64]) -> Result<ReflexController, OptimiseError> {
        if x.len() != self.params.len() {
            return Err(OptimiseError::DimensionMismatch {
                what: "reflex parameter vector",
                expected: self.params.len(),
                got: x.len(),
            });
        }
        let mut c = self.base.clone();
        for (p, &v) in self.params.iter().zip(x) {
            c.set(&p.path, v.clamp(p.lower, p.upper))
                .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        }
        if self.settings.pose {
            let lowest = lowest_foot_point(&self.model, &c.initial.qpos)?;
            c.initial.qpos[Q_ROOT_Z] += self.base_lowest_m - lowest;
        }
        c.validate()
            .map_err(|e| OptimiseError::Problem(e.to_string()))?;
        Ok(c)
    }

    /// Walks a controller and scores it.
    pub fn evaluate_controller(&self, c: &ReflexController) -> ReflexEvaluation {
        match walk(&self.model, c, &self.settings.walk_options()) {
            Ok(o) => ReflexEvaluation {
                terms: score(&o, &self.settings.goal, &self.settings.weights),
                fell_at_s: o.fell.as_ref().map(|f| f.t_s),
                steps: o.heel_strikes.len(),
                error: None,
            },
            Err(e) => self.failed(e.to_string()),
        }
    }

    /// The evaluation of a point or controller that cannot walk at all: twice the fall
    /// weight, as if it fell at once.
    fn failed(&self, error: String) -> ReflexEvaluation {
        ReflexEvaluation {
            terms: Terms {
                fall: self.settings.weights.fall,
                speed: 0.0,
                cost_of_transport: 0.0,
                grf: 0.0,
                joint_limit: 0.0,
                winter_shape: 0.0,
                total: 2.0 * self.settings.weights.fall,
                window: None,
            },
            fell_at_s: Some(0.0),
            steps: 0,
            error: Some(error),
        }
    }

    /// Decodes and evaluates a point (an invalid point costs twice the fall weight).
    pub fn evaluate(&self, x: &[f64]) -> ReflexEvaluation {
        match self.decode(x) {
            Ok(c) => self.evaluate_controller(&c),
            Err(e) => self.failed(e.to_string()),
        }
    }
}

impl CostFunction for ReflexProblem {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        if crate::interrupt::requested() {
            return Err(Error::msg(crate::interrupt::MESSAGE));
        }
        Ok(self.evaluate(x).terms.total)
    }

    /// One rayon task per evaluation, results in population order (the same at any thread
    /// count).
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + Sync,
    {
        crate::problem::population_costs(params, |x| self.cost(x))
    }
}
