//! # metab-sweep
//!
//! `metab walk sweep` as a library: one staged walking search
//! ([`metab_optimise::staged`], what `metab walk search --speed V --step-time T --seed S
//! --budgets …` runs) per (speed, seed), at the step time the plan's rule prescribes for
//! the speed (people's cadence by default), in its own folder, so a task's result depends
//! only on its speed, seed, step time and settings (and, with a warm start, on the results
//! it starts from), never on the backend, the thread count or the order tasks run.
//!
//! Layout of a sweep folder `DIR`:
//! * `plan.json` ([`SweepPlan`]): speeds, seeds, the search; a re-run with another plan is
//!   refused, one with the same plan continues;
//! * `sweep.lock`: held by the process driving the sweep (a second one is refused);
//! * `tasks/task-K/`: `task.json` ([`TaskSpec`]), `run/` (the staged search's folder:
//!   `staged.json`, `stage1/`…`stage3/` each with `run.json`, `checkpoint/`,
//!   `progress.jsonl`, `best.json`, `summary.json`; then `best.json`, `summary.json`),
//!   `status.json` while unfinished ([`TaskStatus`]), `result.json` when done
//!   ([`TaskResult`], written atomically: temp file + rename), `task.lock`;
//! * after gathering: `sweep.json` ([`SweepReport`]), `cot-vs-speed.svg`,
//!   `best/speed-V.json` and `best/speed-V.mcap` (the best gait per speed).
//!
//! Backends: [`local::run_local`] (this machine's cores) and [`slurm`] (one `sbatch
//! --array`, each array task running `metab walk sweep-task DIR/tasks/task-K`).
//!
//! ```
//! // The speeds of a sweep, as `--speeds` gives them (inclusive ranges or lists).
//! let speeds = metab_sweep::parse_speeds("0.8:1.6:0.1")?;
//! assert_eq!(speeds.len(), 9);
//! assert_eq!(metab_sweep::parse_speeds("1.0,1.2")?, [1.0, 1.2]);
//! # Ok::<(), metab_sweep::SweepError>(())
//! ```

pub mod error;
pub mod files;
pub mod gather;
pub mod local;
pub mod plan;
pub mod slurm;
pub mod task;

pub use error::SweepError;
pub use gather::{gather, task_states, SweepReport, SweepRow, TaskProgress};
pub use plan::{
    parse_speeds, prepare, prepare_with_progress, read_plan, task_dir, SweepPlan, TaskSpec,
    WarmStart, MAX_SEEDS,
};
pub use task::{run_task, TaskFound, TaskResult, TaskRun, TaskState, TaskStatus};

/// The plan of a sweep folder.
pub const PLAN_FILE: &str = "plan.json";
/// The lock of the process driving a sweep.
pub const SWEEP_LOCK: &str = "sweep.lock";
/// The task folders.
pub const TASKS_DIR: &str = "tasks";
/// A task's definition.
pub const TASK_FILE: &str = "task.json";
/// A task's lock.
pub const TASK_LOCK: &str = "task.lock";
/// A task's result.
pub const RESULT_FILE: &str = "result.json";
/// A task's status while unfinished.
pub const STATUS_FILE: &str = "status.json";
/// The optimiser's folder of a task.
pub const RUN_DIR: &str = "run";
/// The gathered sweep.
pub const SWEEP_FILE: &str = "sweep.json";
/// The cost-of-transport curve.
pub const CURVE_FILE: &str = "cot-vs-speed.svg";
/// The best gaits.
pub const BEST_DIR: &str = "best";
