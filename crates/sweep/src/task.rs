//! One task: the staged search `metab walk search` runs (started, with a warm start, from
//! the best gait of the tasks it depends on), in the task's folder, with an atomic
//! result file and a status file.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

use metab_gait::metrics::{gait_metrics, GaitMetrics};
use metab_gait::params::RecordOptions;
use metab_gait::{simulate, GaitModel, SimOptions, StepParams};
use metab_optimise::driver::{ModelFiles, Quiet};
use metab_optimise::staged::run_staged;
use metab_optimise::Evaluation;
use metab_walk_log::ModelSource;
use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::files::{hostname, read_json, read_json_if_exists, write_json_atomic, FolderLock};
use crate::plan::TaskSpec;
use crate::{RESULT_FILE, RUN_DIR, STATUS_FILE, TASK_FILE, TASK_LOCK};

/// What a task's search found: everything here depends only on the task's speed, seed and
/// settings (never on the backend, the thread count, the order tasks ran or a resume), so
/// two runs of a sweep give bit-identical [`TaskFound`]s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskFound {
    /// The last stage's best cost.
    pub best_cost: f64,
    /// Each stage's best cost, in order.
    pub stage_costs: Vec<f64>,
    /// Why the last stage stopped.
    pub stop: String,
    /// Cost evaluations of all stages.
    pub evaluations: u64,
    /// Generations of all stages.
    pub generations: u64,
    /// The task it warm-started from (its best gait was stage 1's start), if any.
    pub warm_started_from: Option<usize>,
    /// The best step's evaluation (tier, cost terms, speed, W/kg, CoT, periodicity, ...).
    pub evaluation: Evaluation,
    /// Whether it meets the optimiser's targets (speed ±0.05, 4.0–4.6 W/kg, clean,
    /// periodic).
    pub meets_targets: bool,
    /// Correlation of hip, knee and ankle angles with Winter's.
    pub winter_correlation_hip_knee_ankle: Option<[f64; 3]>,
    /// Human-gait metrics of the best step (`None`: see `gait_error`).
    pub gait: Option<GaitMetrics>,
    /// Why there are no gait metrics.
    pub gait_error: Option<String>,
    /// The best step parameters (`best.json` without its notes, which name the run).
    pub params: StepParams,
}

/// Where and how long a task ran (varies from run to run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskTiming {
    /// Wall-clock seconds of the search, all stages (accumulated across resumes).
    pub wall_s: f64,
    /// Rayon threads of the search (of its last part, if resumed).
    pub threads: usize,
    /// Host of the last part.
    pub host: String,
    /// Whether the search continued earlier work (a kept stage or a checkpoint).
    pub resumed: bool,
    /// Unix time the result was written.
    pub finished_unix_s: u64,
}

/// A finished task (`result.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    /// Task index.
    pub index: usize,
    /// Target speed, m/s.
    pub speed_m_per_s: f64,
    /// Seed.
    pub seed: u64,
    /// What the search found (deterministic).
    pub found: TaskFound,
    /// How it ran.
    pub timing: TaskTiming,
}

/// State of an unfinished task (`status.json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskState {
    /// A process is (or was, if it died) running the task.
    Running,
    /// Stopped on request after a finished generation; a re-run resumes it.
    Interrupted,
    /// Failed with an error (or a nonzero exit code seen by the Slurm script).
    Failed,
}

/// `status.json` of a task without a result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskStatus {
    /// State.
    pub state: TaskState,
    /// Error message or note.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// Exit code (written by the Slurm script).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exit_code: Option<i32>,
    /// Process and host.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<u32>,
    /// Host.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host: Option<String>,
    /// Unix time of the status.
    #[serde(default)]
    pub unix_s: u64,
}

/// What running a task did.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskRun {
    /// It had a result already: nothing ran.
    AlreadyDone(Box<TaskResult>),
    /// It ran (or resumed) to its end.
    Finished(Box<TaskResult>),
    /// The stop flag ended it; it resumes from its checkpoint next time.
    Stopped,
}

fn now_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Writes a task's status (atomically).
///
/// # Errors
/// An unwritable folder.
pub fn write_status(
    dir: &Path,
    state: TaskState,
    message: Option<String>,
) -> Result<(), SweepError> {
    write_json_atomic(
        &dir.join(STATUS_FILE),
        &TaskStatus {
            state,
            message,
            exit_code: None,
            pid: Some(std::process::id()),
            host: Some(hostname()),
            unix_s: now_s(),
        },
    )
}

/// Reads a task's result, if it has one. A result file that does not parse as a result (a
/// damaged or truncated `result.json`) is no result: the task is not done, runs again and
/// replaces it (issue #26, item 13: it was counted as "already done").
///
/// # Errors
/// An unreadable result file.
pub fn read_result(dir: &Path) -> Result<Option<TaskResult>, SweepError> {
    match read_json_if_exists(&dir.join(RESULT_FILE)) {
        Err(SweepError::Json { .. }) => Ok(None),
        other => other,
    }
}

/// Whether the task in `dir` has a result ([`read_result`]).
pub fn has_result(dir: &Path) -> bool {
    matches!(read_result(dir), Ok(Some(_)))
}

/// Reads a task's status, if it has one.
///
/// # Errors
/// An unreadable status file.
pub fn read_status(dir: &Path) -> Result<Option<TaskStatus>, SweepError> {
    read_json_if_exists(&dir.join(STATUS_FILE))
}

/// The model source of a task's model files (the shipped model when none are named).
pub fn model_source(files: &ModelFiles) -> ModelSource {
    ModelSource {
        model_path: files
            .mjcf
            .clone()
            .unwrap_or_else(metab_gait::default_model_path),
        muscles_path: files.muscles.clone(),
        timestep_s: None,
    }
}

/// Loads a task's model, refusing files that changed since the sweep was planned.
///
/// # Errors
/// Unreadable or changed files, a model that does not load.
pub fn load_model(files: &ModelFiles) -> Result<GaitModel, SweepError> {
    let source = model_source(files);
    let (mjcf, muscles) = source.hashes()?;
    for (what, path, then, now) in [
        ("model", source.model_path.clone(), &files.mjcf_sha256, mjcf),
        (
            "muscle file",
            source.muscles_path.clone().unwrap_or_default(),
            &files.muscles_sha256,
            muscles,
        ),
    ] {
        if let Some(then) = then {
            if *then != now {
                return Err(SweepError::ModelChanged {
                    what,
                    path,
                    then: then.clone(),
                    now,
                });
            }
        }
    }
    Ok(source.load()?)
}

/// Runs the task in `dir` (a `tasks/task-K` folder): skips it if it has a result, resumes
/// it from its checkpoint if it has one, else starts its search; writes `status.json`
/// while it runs and `result.json` (atomically) at the end. `threads` is the search's
/// rayon thread count; `stop` ends it after the current generation.
///
/// # Errors
/// Another process running the same task ([`SweepError::Locked`]), an unreadable task,
/// changed model files, the search's error (also written to `status.json`).
pub fn run_task(
    dir: &Path,
    threads: usize,
    stop: Option<Arc<AtomicBool>>,
) -> Result<TaskRun, SweepError> {
    let _lock = FolderLock::acquire(dir, TASK_LOCK, &crate::files::holder("sweep task"))?;
    if let Some(r) = read_result(dir)? {
        return Ok(TaskRun::AlreadyDone(Box::new(r)));
    }
    let task: TaskSpec = read_json(&dir.join(TASK_FILE))?;
    match run_search_of(dir, &task, threads, stop) {
        Ok(Some(r)) => Ok(TaskRun::Finished(Box::new(r))),
        Ok(None) => {
            write_status(
                dir,
                TaskState::Interrupted,
                Some("stopped; a re-run resumes it from its checkpoint".into()),
            )?;
            Ok(TaskRun::Stopped)
        }
        Err(e) => {
            let _ = write_status(dir, TaskState::Failed, Some(e.to_string()));
            Err(e)
        }
    }
}

/// The start of a warm-started task: the best gait (lowest final cost, ties to the lower
/// task) of the tasks it depends on, and which task that is.
fn warm_start_of(
    sweep_tasks: &Path,
    task: &TaskSpec,
) -> Result<Option<(usize, StepParams)>, SweepError> {
    let mut best: Option<TaskResult> = None;
    for &k in &task.depends_on {
        let d = sweep_tasks.join(format!("task-{k}"));
        let r = read_result(&d)?.ok_or_else(|| SweepError::NotReady {
            task: task.index,
            missing: k,
        })?;
        if best
            .as_ref()
            .is_none_or(|b| r.found.best_cost < b.found.best_cost)
        {
            best = Some(r);
        }
    }
    Ok(best.map(|b| (b.index, b.found.params)))
}

fn run_search_of(
    dir: &Path,
    task: &TaskSpec,
    threads: usize,
    stop: Option<Arc<AtomicBool>>,
) -> Result<Option<TaskResult>, SweepError> {
    let mut search = task.search.clone();
    let warm = match dir.parent() {
        Some(tasks) if !task.depends_on.is_empty() => warm_start_of(tasks, task)?,
        _ => None,
    };
    if let Some((_, p)) = &warm {
        search.base.init = Some(p.clone());
    }
    let model = Arc::new(load_model(&search.base.model)?);
    let run = dir.join(RUN_DIR);
    write_status(dir, TaskState::Running, None)?;
    let Some(summary) = run_staged(
        model.clone(),
        &search,
        &run,
        Some(threads.max(1)),
        stop,
        |_, _| Quiet,
    )?
    else {
        return Ok(None);
    };
    let last = summary.last().clone();
    let mut params = StepParams::from_path(&summary.best_file)?;
    params.notes = None;
    let (gait, gait_error) = measure_gait(&model, &params);
    let result = TaskResult {
        index: task.index,
        speed_m_per_s: task.speed_m_per_s,
        seed: task.seed,
        found: TaskFound {
            best_cost: last.best_cost,
            stage_costs: summary.stages.iter().map(|s| s.best_cost).collect(),
            stop: last.stop,
            evaluations: summary.evaluations,
            generations: summary.stages.iter().map(|s| s.generations).sum(),
            warm_started_from: warm.map(|(k, _)| k),
            meets_targets: last.meets_targets,
            evaluation: last.best,
            winter_correlation_hip_knee_ankle: last.winter_correlation_hip_knee_ankle,
            gait,
            gait_error,
            params,
        },
        timing: TaskTiming {
            wall_s: summary.wall_s,
            threads: last.threads,
            host: hostname(),
            resumed: summary.resumed,
            finished_unix_s: now_s(),
        },
    };
    write_json_atomic(&dir.join(RESULT_FILE), &result)?;
    let _ = std::fs::remove_file(dir.join(STATUS_FILE));
    Ok(Some(result))
}

/// The human-gait metrics of a step (or why there are none).
fn measure_gait(model: &GaitModel, params: &StepParams) -> (Option<GaitMetrics>, Option<String>) {
    let opts = SimOptions {
        record: Some(RecordOptions::default()),
        ..SimOptions::default()
    };
    match simulate(model, params, &opts) {
        Ok(o) => match gait_metrics(model, params.step_duration_s, &o) {
            Ok(g) => (Some(g), None),
            Err(e) => (None, Some(e.to_string())),
        },
        Err(e) => (None, Some(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damaged `result.json` is not "already done" (issue #26, item 13).
    #[test]
    fn a_corrupt_result_is_no_result() {
        let dir = std::env::temp_dir().join(format!("sweep-corrupt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(!has_result(&dir));
        std::fs::write(dir.join(RESULT_FILE), "{\"task\": 3, \"fou").unwrap();
        assert!(read_result(&dir).unwrap().is_none());
        assert!(!has_result(&dir));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
