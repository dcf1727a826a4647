//! The Slurm backend: one `sbatch --array` of the pending tasks, each array task running
//! `metab walk sweep-task DIR/tasks/task-K`; the driver polls `squeue` until no array task
//! is active, then reads each task's files (no Slurm accounting needed): `result.json` =
//! done, `status.json` only = failed or interrupted, neither = lost.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::files::{read_json_if_exists, write_atomic, write_json_atomic};
use crate::TASKS_DIR;

/// Folder of the batch script, the job record and the array tasks' output.
pub const SLURM_DIR: &str = "slurm";
/// The record of the last submitted array.
pub const JOB_FILE: &str = "job.json";
/// Exit code of `metab walk sweep-task` when another process runs the task (the batch
/// script then writes no status: the other process owns it).
pub const EXIT_BUSY: i32 = 75;

/// Squeue states of a job that has not ended.
const ACTIVE: &[&str] = &[
    "PENDING",
    "RUNNING",
    "CONFIGURING",
    "COMPLETING",
    "SUSPENDED",
    "REQUEUED",
    "REQUEUE_HOLD",
    "REQUEUE_FED",
    "RESIZING",
    "SIGNALING",
    "STAGE_OUT",
    "STOPPED",
    "RESV_DEL_HOLD",
];

/// What `sbatch` gets besides the array.
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats: `MM`, `HH:MM:SS`, `D-HH`, ...).
    pub time: Option<String>,
    /// `--cpus-per-task`, also each task's rayon threads.
    pub cpus_per_task: usize,
    /// The `metab` binary the array tasks run.
    pub metab: PathBuf,
}

/// The record of a submitted array (`slurm/job.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    /// Slurm job id of the array.
    pub job_id: String,
    /// Task indices submitted.
    pub tasks: Vec<usize>,
}

/// Quotes `s` for a POSIX shell.
fn sh_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The batch script of the array.
pub fn batch_script(dir: &Path, metab: &Path) -> String {
    let tasks = sh_quote(&dir.join(TASKS_DIR).display().to_string());
    let metab = sh_quote(&metab.display().to_string());
    format!(
        r#"#!/bin/bash
# metab walk sweep: array task K runs the sweep task in tasks/task-K.
set -u
task={tasks}/task-"$SLURM_ARRAY_TASK_ID"
{metab} walk sweep-task "$task" --threads "${{SLURM_CPUS_PER_TASK:-1}}"
rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne {EXIT_BUSY} ] && [ ! -e "$task/result.json" ] \
    && ! grep -q '"state": "\(failed\|interrupted\)"' "$task/status.json" 2>/dev/null; then
    tmp="$task/.status.json.tmp-$$"
    printf '{{"state": "failed", "exit_code": %d, "message": "metab exited with status %d on %s", "unix_s": %d}}\n' \
        "$rc" "$rc" "$(hostname -s)" "$(date +%s)" > "$tmp" && mv "$tmp" "$task/status.json"
fi
exit "$rc"
"#
    )
}

fn run(cmd: &mut Command) -> Result<(bool, String, String), SweepError> {
    let name = cmd.get_program().to_string_lossy().into_owned();
    let out = cmd.output().map_err(|e| {
        SweepError::Slurm(format!(
            "cannot run {name}: {e} (is Slurm installed and on PATH? scripts/slurm-up starts a throwaway cluster)"
        ))
    })?;
    Ok((
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).trim().to_owned(),
        String::from_utf8_lossy(&out.stderr).trim().to_owned(),
    ))
}

/// The states of the array's tasks that have not ended (empty: all ended, or Slurm forgot
/// the job after `MinJobAge`).
///
/// # Errors
/// `squeue` missing or failing for another reason than an unknown job.
pub fn active_states(job_id: &str) -> Result<Vec<String>, SweepError> {
    let (ok, out, err) =
        run(Command::new("squeue").args(["-h", "-j", job_id, "-t", "all", "-o", "%T"]))?;
    if !ok {
        if err.contains("Invalid job id") {
            return Ok(Vec::new());
        }
        return Err(SweepError::Slurm(format!("squeue -j {job_id}: {err}")));
    }
    Ok(out
        .lines()
        .map(str::trim)
        .filter(|s| ACTIVE.contains(s))
        .map(str::to_owned)
        .collect())
}

/// The last array submitted for the sweep in `dir`, if any.
///
/// # Errors
/// An unreadable record.
pub fn last_job(dir: &Path) -> Result<Option<JobRecord>, SweepError> {
    read_json_if_exists(&dir.join(SLURM_DIR).join(JOB_FILE))
}

/// Submits the tasks `indices` of the sweep in `dir` as one array; returns its record.
///
/// # Errors
/// An array of this sweep still active, bad options, `sbatch` refusing.
pub fn submit(dir: &Path, indices: &[usize], opts: &SlurmOptions) -> Result<JobRecord, SweepError> {
    if opts.cpus_per_task == 0 {
        return Err(SweepError::InvalidArgument(
            "--cpus-per-task must be at least 1".into(),
        ));
    }
    if let Some(job) = last_job(dir)? {
        let active = active_states(&job.job_id)?;
        if !active.is_empty() {
            return Err(SweepError::Slurm(format!(
                "array job {} of this sweep still has {} active tasks; wait for it or `scancel {}`",
                job.job_id,
                active.len(),
                job.job_id
            )));
        }
    }
    let sdir = dir.join(SLURM_DIR);
    std::fs::create_dir_all(&sdir).map_err(SweepError::io(&sdir))?;
    let script = sdir.join("sweep.sbatch");
    write_atomic(&script, batch_script(dir, &opts.metab).as_bytes())?;
    let array = indices
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable")
        .arg("--job-name=metab-sweep")
        .arg(format!("--array={array}"))
        .arg(format!("--cpus-per-task={}", opts.cpus_per_task))
        .arg(format!("--output={}/%A_%a.out", sdir.display()))
        .arg(format!("--chdir={}", dir.display()));
    if let Some(p) = &opts.partition {
        cmd.arg(format!("--partition={p}"));
    }
    if let Some(t) = &opts.time {
        cmd.arg(format!("--time={t}"));
    }
    cmd.arg(&script);
    let (ok, out, err) = run(&mut cmd)?;
    if !ok {
        return Err(SweepError::Slurm(format!(
            "sbatch refused the array: {err}"
        )));
    }
    // --parsable: "JOBID" or "JOBID;CLUSTER"
    let job_id = out
        .split(';')
        .next()
        .filter(|j| !j.is_empty() && j.chars().all(|c| c.is_ascii_digit()))
        .ok_or_else(|| SweepError::Slurm(format!("sbatch printed no job id: {out:?} {err}")))?
        .to_owned();
    let rec = JobRecord {
        job_id,
        tasks: indices.to_vec(),
    };
    write_json_atomic(&sdir.join(JOB_FILE), &rec)?;
    Ok(rec)
}

/// Cancels the array.
///
/// # Errors
/// `scancel` failing.
pub fn cancel(job_id: &str) -> Result<(), SweepError> {
    let (ok, _, err) = run(Command::new("scancel").arg(job_id))?;
    if ok {
        Ok(())
    } else {
        Err(SweepError::Slurm(format!("scancel {job_id}: {err}")))
    }
}

/// Waits until no task of the array is active, polling every `poll`; when `stop` is set,
/// cancels the array once and keeps waiting for its tasks to end. `on_poll` sees the
/// active states each time. Returns whether it cancelled.
///
/// # Errors
/// `squeue` or `scancel` failing.
pub fn wait(
    job_id: &str,
    stop: &AtomicBool,
    poll: Duration,
    on_poll: &mut dyn FnMut(&[String]),
) -> Result<bool, SweepError> {
    let mut cancelled = false;
    loop {
        let active = active_states(job_id)?;
        on_poll(&active);
        if active.is_empty() {
            return Ok(cancelled);
        }
        if stop.load(Ordering::SeqCst) && !cancelled {
            cancel(job_id)?;
            cancelled = true;
        }
        std::thread::sleep(poll);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_batch_script_quotes_paths() {
        let s = batch_script(Path::new("/tmp/it's here"), Path::new("/bin/metab"));
        assert!(s.contains(r"'/tmp/it'\''s here/tasks'/task-"));
        assert!(s.contains("'/bin/metab' walk sweep-task"));
    }
}
