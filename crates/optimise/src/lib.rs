//! # metab-optimise
//!
//! CMA-ES written as an [argmin](https://docs.rs/argmin) `Solver`, with populations evaluated
//! in parallel through argmin's rayon-backed `bulk_cost`, a smooth box transform for bounded
//! parameters, per-run file checkpoints, and argmin's particle swarm as a baseline.
//! The walking problem (block excitations of the gait model, cost of transport at a target
//! speed) builds on these.
//!
//! * [`cmaes`] — the (μ/μ_w, λ)-CMA-ES solver ([`CmaEs`], [`CmaesConfig`]).
//! * [`bounds`] — periodic-reflective piecewise-quadratic box transform ([`BoxTransform`]).
//! * [`checkpoint`] — checkpoint files named per run ([`RunCheckpoint`]).
//! * [`pso`] — argmin's `ParticleSwarm` with a swarm seeded around a starting point.
//! * [`problem`] — the walking problem on the unit box ([`WalkProblem`]): three-block
//!   excitations of 16 muscles, initial posture and velocities, step duration; tiered cost
//!   (simulation error > fall > clean step: periodicity + speed + CoT + borrowed energy).
//! * [`emg`] — the EMG-timed starting excitations (Perry 1992 timing).
//! * [`staged`] — the staged search (`metab walk search`): fresh searches in a row, each
//!   from the previous best step, each in its own folder, resumable.
//! * [`driver`] — `metab walk optimise` as a function: run directory, per-run checkpoint,
//!   resume, Ctrl-C, progress log, `best.json` / `summary.json`.
//!
//! Same seed, same result: all sampling happens in the solver thread and results come
//! back in population order, so a run is bit-identical at any rayon thread count.
//!
//! ## Example
//!
//! ```
//! use argmin::core::{CostFunction, Error, Executor, State};
//! use metab_optimise::{BoxTransform, CmaEs, CmaesConfig};
//!
//! struct Sphere;
//! impl CostFunction for Sphere {
//!     type Param = Vec<f64>;
//!     type Output = f64;
//!     fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
//!         Ok(x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum())
//!     }
//! }
//!
//! let cfg = CmaesConfig {
//!     sigma0: 0.2,
//!     seed: 7,
//!     bounds: Some(BoxTransform::unit(5)),
//!     max_evals: Some(5_000),
//!     ..Default::default()
//! };
//! let solver = CmaEs::new(vec![0.8; 5], cfg)?;
//! let res = Executor::new(Sphere, solver).run()?;
//! let best = res.state.get_best_param().unwrap();
//! assert!(res.state.get_best_cost() < 1e-8);
//! assert!(best.iter().all(|v| (v - 0.3).abs() < 1e-4));
//! # Ok::<(), Box<dyn std::error::Error + Send + Sync>>(())
//! ```

pub mod bounds;
pub mod checkpoint;
pub mod cmaes;
pub mod driver;
pub mod emg;
pub mod error;
pub mod interrupt;
pub mod problem;
pub mod pso;
pub mod reflex;
pub mod reflex_driver;
pub mod staged;

pub use bounds::BoxTransform;
pub use checkpoint::RunCheckpoint;
pub use cmaes::{CmaEs, CmaesConfig, CmaesState, CmaesStop};
pub use error::OptimiseError;
pub use problem::{Evaluation, Objective, WalkProblem, WalkSettings};
