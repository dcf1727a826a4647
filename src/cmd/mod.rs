//! One module per subcommand.

pub mod energy;
pub mod knee;
pub mod mujoco_muscles;
pub mod optimise;
pub mod plot;
/// `metab walk reflex`: closed-loop reflex walking.
pub mod reflex;
pub mod replay;
pub mod reproduce;
/// `metab walk search`: the staged search.
pub mod search;
/// `metab walk sweep` and its hidden task command.
pub mod sweep;
pub mod walk;
/// The arguments `optimise`, `search`, `sweep` and `walk` share.
pub mod walk_args;
/// The run log of a walking simulation (used by walk, replay, plot and reproduce).
pub mod walk_log;
