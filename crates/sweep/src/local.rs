//! The local backend: the machine's cores shared by the sweep's tasks.
//!
//! `cores` are split into `jobs = min(cores, pending tasks)` workers, each running one
//! task at a time with a rayon pool of `cores / jobs` threads for its population's
//! evaluations, so at most `cores` threads compute at any time (no oversubscription).
//! Workers take the next pending task as they finish one, so a slow task does not hold
//! up the others; a warm-started task waits for the tasks it starts from. (The workers are plain threads, not rayon ones: a rayon worker waiting
//! on another pool steals work meanwhile and would start a second task on the same core.)

use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};

use serde::{Deserialize, Serialize};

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
    /// The task cannot run: a task it warm-starts from did not finish.
    Blocked(&'a TaskSpec, usize),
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
    /// Cores given.
    pub cores: usize,
    /// Wall-clock seconds of the whole run.
    pub wall_s: f64,
    /// Wall-clock seconds of each task run to its end now (in this process).
    pub task_wall_s: Vec<f64>,
}

/// The local backend's efficiency of one run (in `sweep.json` and printed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalEfficiency {
    /// Tasks run to their end in the run.
    pub tasks: usize,
    /// Their mean wall-clock seconds (each measured around the task in the run).
    pub mean_task_wall_s: f64,
    /// Rayon threads per task.
    pub threads_per_task: usize,
    /// Wall-clock seconds of the run.
    pub wall_s: f64,
    /// Cores given.
    pub cores: usize,
    /// tasks × mean task wall × threads per task / (wall × cores): 1 when every core
    /// computed a task all the time (lower: idle cores, e.g. the last tasks running
    /// alone, or tasks waiting for a warm-start neighbour).
    pub efficiency: f64,
}

impl LocalReport {
    /// The run's efficiency (`None` when no task ran to its end).
    pub fn efficiency(&self) -> Option<LocalEfficiency> {
        let n = self.task_wall_s.len();
        if n == 0 || self.wall_s <= 0.0 {
            return None;
        }
        let mean = self.task_wall_s.iter().sum::<f64>() / n as f64;
        Some(LocalEfficiency {
            tasks: n,
            mean_task_wall_s: mean,
            threads_per_task: self.threads_per_task,
            wall_s: self.wall_s,
            cores: self.cores,
            efficiency: n as f64 * mean * self.threads_per_task as f64
                / (self.wall_s * self.cores as f64),
        })
    }
}

/// How `cores` split over `pending` tasks: (workers, threads per task).
pub fn split_cores(cores: usize, pending: usize) -> (usize, usize) {
    let cores = cores.max(1);
    let jobs = cores.min(pending.max(1));
    (jobs, (cores / jobs).max(1))
}

/// Which tasks have results, which are taken, which failed: the workers' shared state.
struct Board {
    done: HashSet<usize>,
    taken: Vec<bool>,
    dead: HashSet<usize>,
    running: usize,
}

enum Pick {
    Run(usize),
    Blocked(usize, usize),
    Wait,
    Finished,
}

impl Board {
    fn pick(&mut self, pending: &[&TaskSpec]) -> Pick {
        let mut waiting = false;
        for (i, t) in pending.iter().enumerate() {
            if self.taken[i] {
                continue;
            }
            if let Some(&d) = t.depends_on.iter().find(|d| self.dead.contains(d)) {
                self.taken[i] = true;
                self.dead.insert(t.index);
                return Pick::Blocked(i, d);
            }
            if t.depends_on.iter().all(|d| self.done.contains(d)) {
                self.taken[i] = true;
                self.running += 1;
                return Pick::Run(i);
            }
            waiting = true;
        }
        if waiting && self.running > 0 {
            Pick::Wait
        } else if waiting {
            // what they wait for will never finish in this run (e.g. not in `tasks`)
            match pending.iter().enumerate().find(|(i, _)| !self.taken[*i]) {
                Some((i, t)) => {
                    self.taken[i] = true;
                    self.dead.insert(t.index);
                    let d = t
                        .depends_on
                        .iter()
                        .copied()
                        .find(|d| !self.done.contains(d))
                        .unwrap_or(t.index);
                    Pick::Blocked(i, d)
                }
                None => Pick::Finished,
            }
        } else {
            Pick::Finished
        }
    }
}

/// Runs the `tasks` of the sweep in `dir` on `cores` cores; `stop` ends every running task
/// after its current generation and starts no new one. `on_event` sees each start and end
/// (from the worker threads). A task with [`TaskSpec::depends_on`] (warm start) starts
/// once those have results; if one of them fails or stops, it does not run.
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
    let has_result = |k: usize| crate::task::has_result(&task_dir(dir, k));
    let pending: Vec<&TaskSpec> = tasks.iter().filter(|t| !has_result(t.index)).collect();
    let (jobs, threads) = split_cores(cores, pending.len());
    let report = Mutex::new(LocalReport {
        skipped: tasks.len() - pending.len(),
        jobs,
        threads_per_task: threads,
        cores: cores.max(1),
        ..LocalReport::default()
    });
    let board = Mutex::new(Board {
        done: tasks
            .iter()
            .map(|t| t.index)
            .filter(|&k| has_result(k))
            .collect(),
        taken: vec![false; pending.len()],
        dead: HashSet::new(),
        running: 0,
    });
    let changed = Condvar::new();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                if stop.load(Ordering::SeqCst) {
                    break;
                }
                let pick = {
                    let mut b = board.lock().unwrap_or_else(PoisonError::into_inner);
                    loop {
                        match b.pick(&pending) {
                            Pick::Wait => {
                                b = changed
                                    .wait_timeout(b, std::time::Duration::from_millis(200))
                                    .unwrap_or_else(PoisonError::into_inner)
                                    .0;
                                if stop.load(Ordering::SeqCst) {
                                    break Pick::Finished;
                                }
                            }
                            p => break p,
                        }
                    }
                };
                let i = match pick {
                    Pick::Run(i) => i,
                    Pick::Blocked(i, d) => {
                        let t = pending[i];
                        on_event(LocalEvent::Blocked(t, d));
                        let mut rep = report.lock().unwrap_or_else(PoisonError::into_inner);
                        rep.failed.push((
                            t.index,
                            format!("not run: task {d}, which it warm-starts from, did not finish"),
                        ));
                        changed.notify_all();
                        continue;
                    }
                    Pick::Wait | Pick::Finished => break,
                };
                let t = pending[i];
                on_event(LocalEvent::Started(t));
                let t0 = std::time::Instant::now();
                let r = run_task(&task_dir(dir, t.index), threads, Some(stop.clone()));
                let took = t0.elapsed().as_secs_f64();
                on_event(LocalEvent::Ran(t, &r));
                {
                    let mut b = board.lock().unwrap_or_else(PoisonError::into_inner);
                    b.running -= 1;
                    match &r {
                        Ok(TaskRun::Finished(_) | TaskRun::AlreadyDone(_)) => {
                            b.done.insert(t.index);
                        }
                        _ => {
                            b.dead.insert(t.index);
                        }
                    }
                }
                changed.notify_all();
                let mut rep = report.lock().unwrap_or_else(PoisonError::into_inner);
                match r {
                    Ok(TaskRun::Finished(_)) => {
                        rep.finished += 1;
                        rep.task_wall_s.push(took);
                    }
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
