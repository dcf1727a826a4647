//! One module per subcommand.

pub mod energy;
pub mod knee;
pub mod mujoco_muscles;
pub mod optimise;
/// The /optimiser channel of a walking optimisation's run log.
pub mod optimiser_log;
pub mod plot;
/// `metab walk reflex`: closed-loop reflex walking.
pub mod reflex;
pub mod replay;
pub mod reproduce;
/// The walking rows and markdown report of `metab reproduce`.
pub mod reproduce_walk;
/// `metab walk search`: the staged search.
pub mod search;
/// `metab walk sweep` and its hidden task command.
pub mod sweep;
pub mod walk;
/// The run log of a walking simulation (used by walk, replay, plot and reproduce).
pub mod walk_log;
