//! The CLI side of a walking simulation's run log: the `--log` options of simulating
//! commands and the git commit this binary was built from. The log itself (metadata,
//! channels, the Foxglove scene) is assembled by the `metab-walk-log` library, re-exported
//! here so the commands can keep naming it `walk_log::…`.

use std::path::{Path, PathBuf};

use clap::Args;
use metab_gait::{GaitModel, Outcome, SimOptions, StepParams};
use metab_runlog::{Sampling, WriteSummary};
pub use metab_walk_log::*;

/// Options of the run log of a simulating command.
#[derive(Debug, Clone, Args)]
pub struct LogArgs {
    /// Write the run log (MCAP) to FILE [default: <excitations file name>.mcap in the
    /// current directory]. An earlier file there is replaced only once the new log is
    /// complete.
    #[arg(long, value_name = "FILE", conflicts_with = "no_log")]
    pub log: Option<PathBuf>,
    /// Do not write a run log.
    #[arg(long)]
    pub no_log: bool,
    /// Log the state channels every N-th step [default: 1, every step; replay then checks
    /// every step].
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub log_every: u32,
    /// Log the 3D view (/tf, /scene) every N-th step, a multiple of --log-every
    /// [default: 5, or the next multiple of --log-every].
    #[arg(long, value_name = "N")]
    pub viz_every: Option<u32>,
}

impl LogArgs {
    /// The sampling these options ask for at time step `timestep_s`.
    ///
    /// # Errors
    /// Zero, or a `--viz-every` that is not a multiple of `--log-every`.
    pub fn sampling(&self, timestep_s: f64) -> anyhow::Result<Sampling> {
        Ok(sampling(timestep_s, self.log_every, self.viz_every)?)
    }
}

/// The git commit the binary was built from (`build.rs`), if it was built in a git tree.
pub fn git_commit() -> Option<String> {
    option_env!("METAB_GIT_COMMIT")
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
}

/// Starts the run log of `metab walk simulate` as `args` ask (`None` with `--no-log`).
///
/// # Errors
/// Bad sampling options, an unwritable log path, unreadable model files.
pub fn start_walk_simulate(
    args: &LogArgs,
    excitations: &Path,
    source: &ModelSource,
    model: &GaitModel,
    params: &StepParams,
    opts: &SimOptions,
) -> anyhow::Result<Option<WalkLog>> {
    if args.no_log {
        return Ok(None);
    }
    let sampling = args.sampling(model.timestep())?;
    let path = args
        .log
        .clone()
        .unwrap_or_else(|| default_log_path(excitations));
    let opts = recording(opts, &sampling);
    let inputs = LogInputs {
        model,
        source,
        params,
        opts: &opts,
        excitations: Some(excitations),
        sampling,
        git_commit: git_commit(),
    };
    Ok(WalkLog::create(&path, &inputs).map(Some)?)
}

/// [`metab_walk_log::simulate_and_log`] recording this binary's git commit.
///
/// # Errors
/// As the library function.
pub fn simulate_and_log(
    path: &Path,
    source: &ModelSource,
    model: &GaitModel,
    params: &StepParams,
    opts: &SimOptions,
    excitations: Option<&Path>,
) -> anyhow::Result<(Outcome, WriteSummary)> {
    Ok(metab_walk_log::simulate_and_log(
        path,
        source,
        model,
        params,
        opts,
        excitations,
        git_commit(),
    )?)
}
