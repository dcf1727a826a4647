//! The local backend: the machine's cores shared by the sweep's tasks.
//!
//! `cores` are split into `jobs = min(cores, pending tasks)` workers, each running one
//! task at a time with a rayon pool of `cores / jobs` threads for its population's
//! evaluations, so at most `cores` threads compute at any time (no oversubscription).
//! Workers take the next pending task as they finish one, so a slow task does not hold
//! up the others. (The workers are plain threads, not rayon ones: a rayon worker waiting
//! on another pool steals work meanwhile and would start a second task on the same core.)

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use crate::error::SweepError;
use crate::plan::{task_dir, TaskSpec};
use crate::task::{run_task, TaskRun};

/// What happened to one task of a local run.
#[derive(Debug)]
pub enum LocalEvent<'a> {
    /// A worker started (or resumed) the task.
    Started(&'a TaskSpec),
    /// The task ran; what it did.
    Ran(&'a TaskSpec, &'a Result<TaskRun, SweepError>),
}

/// How a local run went.
#[derive(Debug, Default)]
pub struct LocalReport {
    /// Tasks that ran to their end now.
    pub finished: usize,
    /// Tasks that had a result already.
    pub skipped: usize,
    /// Tasks the stop flag ended (resumable).
    pub stopped: usize,
    /// Failed tasks: index and error.
    pub failed: Vec<(usize, String)>,
    /// Workers and threads per task used.
    pub jobs: usize,
    /// Rayon threads per task.
    pub threads_per_task: usize,
    /// Wall-clock seconds of the whole run.
    pub wall_s: f64,
}

/// How `cores` split over `pending` tasks: (workers, threads per task).
pub fn split_cores(cores: usize, pending: usize) -> (usize, usize) {
    let cores = cores.max(1);
    let jobs = cores.min(pending.max(1));
    (jobs, (cores / jobs).max(1))
}

/// Runs the `tasks` of the sweep in `dir` on `cores` cores; `stop` ends every running task
/// after its current generation and starts no new one. `on_event` sees each start and end
/// (from the worker threads).
///
/// # Errors
/// None of its own: a task's error is reported in [`LocalReport::failed`].
pub fn run_local(
    dir: &Path,
    tasks: &[TaskSpec],
    cores: usize,
    stop: &Arc<AtomicBool>,
    on_event: &(dyn Fn(LocalEvent<'_>) + Sync),
) -> LocalReport {
    let start = std::time::Instant::now();
    let pending: Vec<&TaskSpec> = tasks
        .iter()
        .filter(|t| !task_dir(dir, t.index).join(crate::RESULT_FILE).exists())
        .collect();
    let (jobs, threads) = split_cores(cores, pending.len());
    let report = Mutex::new(LocalReport {
        skipped: tasks.len() - pending.len(),
        jobs,
        threads_per_task: threads,
        ..LocalReport::default()
    });
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(t) = pending.get(i) else { break };
                on_event(LocalEvent::Started(t));
                let r = run_task(&task_dir(dir, t.index), threads, Some(stop.clone()));
                on_event(LocalEvent::Ran(t, &r));
                let mut rep = report.lock().unwrap_or_else(PoisonError::into_inner);
                match r {
                    Ok(TaskRun::Finished(_)) => rep.finished += 1,
                    Ok(TaskRun::AlreadyDone(_)) => rep.skipped += 1,
                    Ok(TaskRun::Stopped) => rep.stopped += 1,
                    Err(e) => rep.failed.push((t.index, e.to_string())),
                }
            });
        }
    });
    let mut rep = report.into_inner().unwrap_or_else(PoisonError::into_inner);
    rep.wall_s = start.elapsed().as_secs_f64();
    rep
}

#[cfg(test)]
mod tests {
    use super::split_cores;

    #[test]
    fn cores_are_never_oversubscribed() {
        for cores in 1..=16 {
            for pending in 0..=20 {
                let (jobs, threads) = split_cores(cores, pending);
                assert!(jobs >= 1 && threads >= 1);
                assert!(jobs * threads <= cores, "{cores} cores, {pending} tasks");
                assert!(jobs <= pending.max(1));
            }
        }
        assert_eq!(split_cores(2, 6), (2, 1));
        assert_eq!(split_cores(8, 2), (2, 4));
    }
}
