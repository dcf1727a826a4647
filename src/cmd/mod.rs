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

/// The cores this process may use (at least 1).
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
}

/// `--threads`: at least 1, and at most the available cores (issue #26, item 10: 5000
/// threads on 2 cores made a 0.1 s optimisation take 15 s and ignore SIGTERM); a larger
/// value is capped, which is said once on stderr.
///
/// # Errors
/// `--threads 0`.
pub fn cap_threads(threads: Option<usize>) -> anyhow::Result<Option<usize>> {
    let Some(t) = threads else { return Ok(None) };
    anyhow::ensure!(t >= 1, "--threads must be at least 1");
    let cores = available_cores();
    if t > cores {
        eprintln!("metab: --threads {t} is more than the {cores} available cores: using {cores}");
        return Ok(Some(cores));
    }
    Ok(Some(t))
}
