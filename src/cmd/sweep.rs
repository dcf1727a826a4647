//! `metab walk sweep`: one staged walking search per (speed, seed), each what `metab walk
//! search` runs at the speed's prescribed step time, on this machine's cores or as a
//! Slurm job array; then the
//! gathered `sweep.json`, `cot-vs-speed.svg` and the best gait per speed (the library
//! `metab-sweep` does the work; this module parses, prints and handles Ctrl-C).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use metab_optimise::driver::{Budget, RunSpec, SolverKind};
use metab_optimise::staged::StepTimeRule;
use metab_sweep::files::{holder, FolderLock};

use super::walk_args::{parse_budgets, step_time_rule, StagedModelArgs};
use metab_sweep::gather::SweepReport;
use metab_sweep::local::{run_local, LocalEvent};
use metab_sweep::slurm::{self, SlurmOptions, EXIT_BUSY};
use metab_sweep::{
    gather, parse_speeds, prepare_with_progress, run_task, task_dir, task_states, SweepError,
    SweepPlan, TaskProgress, TaskRun, WarmStart, SWEEP_LOCK,
};

/// Where the tasks run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    /// This machine: the tasks share its cores (--threads).
    Local,
    /// One `sbatch --array` of the tasks (needs sbatch, squeue and scancel on PATH).
    Slurm,
}

/// Arguments of `metab walk sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Target speeds, m/s: LO:HI:STEP (inclusive: 0.8:1.6:0.1 is nine speeds) or a list
    /// (1.0,1.2,1.4).
    #[arg(
        long,
        value_name = "LO:HI:STEP|LIST",
        required_unless_present = "status"
    )]
    speeds: Option<String>,
    /// Seeds per speed: K..=K+N-1 with K = --first-seed [default: 1].
    #[arg(long, value_name = "N")]
    seeds: Option<u64>,
    /// The first seed, K (the shipped 1.2 m/s search uses seed 7) [default: 1].
    #[arg(long, value_name = "K")]
    first_seed: Option<u64>,
    /// Evaluations of the three stages of each task's staged search (as `walk search
    /// --budgets`).
    #[arg(long, value_name = "B1,B2,B3", default_value = "40000,30000,90000")]
    budgets: String,
    /// Step time of each speed from people's cadence: `human` is
    /// T(v) = 0.553 s x (v / 1.3 m/s)^-0.58 rounded to 1 ms (Umberger & Martin 2007;
    /// Grieve 1968 via Kuo 2001; reference/human-gait/gait-temporal.json): 0.733 s at
    /// 0.8 m/s, 0.579 s at 1.2, 0.490 s at 1.6 [default: human]. Conflicts with
    /// --step-time.
    #[arg(long, value_name = "human", conflicts_with = "step_time")]
    cadence: Option<String>,
    /// The same prescribed step time at every speed, s (instead of --cadence).
    #[arg(long, value_name = "S")]
    step_time: Option<f64>,
    /// `neighbour`: each task starts from the best gait of the neighbouring speed, outward
    /// from the speed nearest 1.2 m/s (whose tasks start from the EMG start), so tasks
    /// wait for their neighbour (local backend only); `off`: independent tasks.
    #[arg(long, value_name = "off|neighbour", default_value = "off")]
    warm_start: String,
    /// Population size of each task (CMA-ES λ) [default: 4 + ⌊3 ln n⌋, even].
    #[arg(long)]
    popsize: Option<usize>,
    #[command(flatten)]
    model: StagedModelArgs,
    /// Sweep folder: plan.json, tasks/task-K/, sweep.json, cot-vs-speed.svg, best/.
    /// Re-running the same sweep skips finished tasks and resumes checkpointed ones.
    #[arg(long, value_name = "DIR", required_unless_present = "status")]
    out: Option<PathBuf>,
    /// Where the tasks run.
    #[arg(long, value_enum, default_value_t = Backend::Local)]
    backend: Backend,
    /// Local backend: cores the tasks share [default: all].
    #[arg(long)]
    threads: Option<usize>,
    /// Slurm: partition.
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: time limit of each task (Slurm's formats, e.g. 30, 1:00:00).
    #[arg(long)]
    time: Option<String>,
    /// Slurm: CPUs of each task (its threads) [default: 1].
    #[arg(long, value_name = "C")]
    cpus_per_task: Option<usize>,
    /// Only show where each task of the sweep in DIR stands (done, running, interrupted,
    /// failed, lost, pending), for either backend.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["speeds", "out"])]
    status: Option<PathBuf>,
}

/// Arguments of the hidden `metab walk sweep-task` (what each Slurm array task runs).
#[derive(Debug, Args)]
pub struct SweepTaskArgs {
    /// The task folder (DIR/tasks/task-K).
    dir: PathBuf,
    /// Rayon threads of the search.
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

/// A stop flag set by Ctrl-C (and SIGTERM, as `scancel` sends); a second signal exits at
/// once.
fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let count = AtomicU32::new(0);
    ctrlc::set_handler(move || {
        if count.fetch_add(1, Ordering::SeqCst) > 0 {
            std::process::exit(130);
        }
        s.store(true, Ordering::SeqCst);
        eprintln!("metab: stopping after the current generation of each running task (again to quit at once)");
    })
    .context("installing the Ctrl-C handler")?;
    Ok(stop)
}

/// Runs the hidden `metab walk sweep-task DIR`.
///
/// # Errors
/// A task folder that does not hold a task, the search's error.
pub fn run_task_command(a: SweepTaskArgs) -> anyhow::Result<ExitCode> {
    let threads = super::cap_threads(Some(a.threads))?.unwrap_or(1);
    let stop = stop_flag()?;
    match run_task(&a.dir, threads, Some(stop)) {
        Ok(TaskRun::AlreadyDone(_)) => {
            eprintln!("{}: already done", a.dir.display());
            Ok(ExitCode::SUCCESS)
        }
        Ok(TaskRun::Finished(r)) => {
            eprintln!(
                "{}: done, cost {:.4} after {} evaluations, {:.1} s",
                a.dir.display(),
                r.found.best_cost,
                r.found.evaluations,
                r.timing.wall_s
            );
            Ok(ExitCode::SUCCESS)
        }
        Ok(TaskRun::Stopped) => {
            eprintln!("{}: stopped; a re-run resumes it", a.dir.display());
            Ok(ExitCode::from(130))
        }
        Err(e @ SweepError::Locked { .. }) => {
            eprintln!("metab: error: {e}");
            Ok(ExitCode::from(EXIT_BUSY as u8))
        }
        Err(e) => Err(e).with_context(|| format!("sweep task {}", a.dir.display())),
    }
}

/// Runs `metab walk sweep`.
///
/// # Errors
/// Bad arguments, a folder holding another sweep or in use, a backend that cannot start.
pub fn run(a: SweepArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.status {
        print_status(dir)?;
        return Ok(ExitCode::SUCCESS);
    }
    let out = a.out.clone().context("--out is required")?;
    let speeds = parse_speeds(a.speeds.as_deref().unwrap_or_default())?;
    let (budgets, _) = parse_budgets(&a.budgets, false)?;
    let rule = step_time_rule(a.cadence.as_deref(), a.step_time, StepTimeRule::Human)?;
    let warm: WarmStart = a.warm_start.parse()?;
    anyhow::ensure!(
        !(warm == WarmStart::Neighbour && a.backend == Backend::Slurm),
        "--warm-start neighbour runs on --backend local only (its tasks wait for each other)"
    );
    let first = a.first_seed.unwrap_or(1);
    let n = a.seeds.unwrap_or(1);
    anyhow::ensure!(n >= 1, "--seeds must be at least 1");
    anyhow::ensure!(
        n <= metab_sweep::MAX_SEEDS,
        "--seeds {n}: at most {} seeds per speed",
        metab_sweep::MAX_SEEDS
    );
    let last = first
        .checked_add(n - 1)
        .ok_or_else(|| anyhow::anyhow!("--first-seed {first} with --seeds {n} overflows"))?;
    let seeds = first..=last;
    if a.backend == Backend::Local {
        for (flag, given) in [
            ("--partition", a.partition.is_some()),
            ("--time", a.time.is_some()),
            ("--cpus-per-task", a.cpus_per_task.is_some()),
        ] {
            anyhow::ensure!(!given, "{flag} applies to --backend slurm");
        }
    } else {
        anyhow::ensure!(
            a.threads.is_none(),
            "--threads applies to --backend local (with slurm, use --cpus-per-task)"
        );
    }
    let threads = super::cap_threads(a.threads)?;
    let mut base = RunSpec::new(1.0, SolverKind::Cmaes, Budget::Evaluations(1), 1);
    base.settings = a.model.settings()?;
    base.popsize = a.popsize;
    base.model = a.model.model_files()?;
    let plan = SweepPlan::new(speeds, seeds, base, rule, budgets, warm)?;
    let _lock = FolderLock::acquire(&out, SWEEP_LOCK, &holder("metab walk sweep"))?;
    let tasks = prepare_with_progress(&out, &plan, &mut |done, total| {
        if total >= metab_sweep::plan::PROGRESS_FROM_TASKS
            && (done % metab_sweep::plan::PROGRESS_FROM_TASKS == 0 || done == total)
        {
            eprintln!(
                "sweep {}: wrote {done} of {total} task folders",
                out.display()
            );
        }
    })?;
    let stop = stop_flag()?;
    eprintln!(
        "sweep {}: {} speeds x {} seeds = {} tasks, staged search {} each, {}{} ({} backend)",
        out.display(),
        plan.speeds.len(),
        plan.seeds.len(),
        tasks.len(),
        a.budgets,
        plan.step_time_relation,
        if warm == WarmStart::Neighbour {
            "; warm start from the neighbouring speed"
        } else {
            ""
        },
        match a.backend {
            Backend::Local => "local",
            Backend::Slurm => "slurm",
        }
    );
    let mut efficiency = None;
    match a.backend {
        Backend::Local => {
            let cores = threads.unwrap_or_else(super::available_cores);
            let report = run_local(&out, &tasks, cores, &stop, &|e| match e {
                LocalEvent::Started(t) => eprintln!(
                    "  task {} ({} m/s, seed {}) started",
                    t.index, t.speed_m_per_s, t.seed
                ),
                LocalEvent::Ran(t, Ok(TaskRun::Finished(r))) => eprintln!(
                    "  task {} ({} m/s, seed {}) done: cost {:.4}, {:.1} s",
                    t.index, t.speed_m_per_s, t.seed, r.found.best_cost, r.timing.wall_s
                ),
                LocalEvent::Ran(t, Ok(TaskRun::Stopped)) => {
                    eprintln!("  task {} stopped (resumable)", t.index)
                }
                LocalEvent::Ran(_, Ok(TaskRun::AlreadyDone(_))) => {}
                LocalEvent::Ran(t, Err(e)) => eprintln!("  task {} failed: {e}", t.index),
                LocalEvent::Blocked(t, d) => eprintln!(
                    "  task {} not run: task {d}, which it warm-starts from, did not finish",
                    t.index
                ),
            });
            efficiency = report.efficiency();
            eprintln!(
                "local: {} ran, {} already done, {} stopped, {} failed in {:.1} s ({} at a time, {} threads each)",
                report.finished,
                report.skipped,
                report.stopped,
                report.failed.len(),
                report.wall_s,
                report.jobs,
                report.threads_per_task
            );
        }
        Backend::Slurm => {
            let pending: Vec<usize> = tasks
                .iter()
                .map(|t| t.index)
                .filter(|&k| !metab_sweep::task::has_result(&task_dir(&out, k)))
                .collect();
            if pending.is_empty() {
                eprintln!("slurm: every task is done already");
            } else {
                let opts = SlurmOptions {
                    partition: a.partition.clone(),
                    time: a.time.clone(),
                    cpus_per_task: a.cpus_per_task.unwrap_or(1),
                    metab: std::env::current_exe().context("locating the metab binary")?,
                };
                let out_abs = std::fs::canonicalize(&out)
                    .with_context(|| format!("resolving {}", out.display()))?;
                let job = slurm::submit(&out_abs, &pending, &opts)?;
                eprintln!(
                    "slurm: submitted array job {} ({} tasks); Ctrl-C cancels it",
                    job.job_id,
                    pending.len()
                );
                let mut last = String::new();
                let cancelled = slurm::wait(
                    &job.job_id,
                    &stop,
                    Duration::from_millis(500),
                    &mut |states| {
                        let running = states.iter().filter(|s| *s == "RUNNING").count();
                        let now = format!(
                            "{} active ({running} running, {} pending)",
                            states.len(),
                            states.iter().filter(|s| *s == "PENDING").count()
                        );
                        if now != last {
                            eprintln!("  slurm {}: {now}", job.job_id);
                            last = now;
                        }
                    },
                )?;
                if cancelled {
                    eprintln!("slurm: cancelled array job {}", job.job_id);
                }
            }
        }
    }
    let report = gather(&out, true, super::walk_log::git_commit(), efficiency)
        .with_context(|| format!("gathering {}", out.display()))?;
    print_report(&out, &report)?;
    if report.done == report.tasks_total {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "{} of {} tasks unfinished; re-run the same command to finish them (finished tasks are skipped, interrupted ones resume)",
            report.tasks_total - report.done,
            report.tasks_total
        );
        // interrupted (SIGINT/SIGTERM) is 130, as `walk search` and `walk optimise`; a
        // sweep that ran to its end with failed tasks is 1 (issue #26, item 13)
        if stop.load(Ordering::SeqCst) {
            Ok(ExitCode::from(super::walk_args::EXIT_INTERRUPTED))
        } else {
            Ok(ExitCode::from(1))
        }
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn print_report(dir: &Path, r: &SweepReport) -> anyhow::Result<()> {
    let mut o = std::io::stdout().lock();
    writeln!(
        o,
        "{:>4} {:>6} {:>4} {:>11} {:>9} {:>7} {:>7} {:>7} {:>7} {:>8}",
        "task", "speed", "seed", "status", "cost", "CoT", "W/kg", "step s", "step m", "wall s"
    )?;
    for t in &r.tasks {
        writeln!(
            o,
            "{:>4} {:>6.3} {:>4} {:>11} {:>9} {:>7} {:>7} {:>7} {:>7} {:>8}",
            t.index,
            t.speed_m_per_s,
            t.seed,
            t.status.to_string(),
            opt(t.best_cost, 4),
            opt(t.cost_of_transport_j_per_kg_m, 3),
            opt(t.metabolic_rate_w_per_kg, 3),
            opt(t.step_time_s, 3),
            opt(t.step_length_m, 3),
            opt(t.wall_s, 1)
        )?;
    }
    for b in &r.best {
        writeln!(
            o,
            "best at {:.3} m/s: task {} (seed {}), cost {:.4}, CoT {} J/(kg·m){}",
            b.speed_m_per_s,
            b.task,
            b.seed,
            b.best_cost,
            opt(b.cost_of_transport_j_per_kg_m, 3),
            b.mcap
                .as_ref()
                .map_or(String::new(), |m| format!(", {}", m.display()))
        )?;
    }
    match &r.step_length_exponent {
        Some(f) => writeln!(
            o,
            "step length ~ v^{:.3} over {} best gaits (R² {:.3}; people ≈ 0.4-0.5)",
            f.beta, f.points, f.r_squared
        )?,
        None => writeln!(
            o,
            "step length exponent: fewer than two best gaits with a step length"
        )?,
    }
    if let Some(e) = &r.local_efficiency {
        writeln!(
            o,
            "local efficiency {:.3}: {} tasks x {:.1} s mean x {} threads / ({:.1} s wall x {} cores)",
            e.efficiency, e.tasks, e.mean_task_wall_s, e.threads_per_task, e.wall_s, e.cores
        )?;
    }
    writeln!(
        o,
        "wrote {0}/{1} and {0}/{2}",
        dir.display(),
        metab_sweep::SWEEP_FILE,
        metab_sweep::CURVE_FILE
    )?;
    Ok(())
}

fn print_status(dir: &Path) -> anyhow::Result<()> {
    let (_, rows) = task_states(dir)?;
    let mut o = std::io::stdout().lock();
    if let Some(job) = slurm::last_job(dir)? {
        let active = slurm::active_states(&job.job_id).map_or_else(
            |e| format!("squeue unavailable: {e}"),
            |s| format!("{} active", s.len()),
        );
        writeln!(o, "slurm array job {}: {active}", job.job_id)?;
    }
    for (r, _) in &rows {
        writeln!(
            o,
            "task {:>3}  {:>6.3} m/s  seed {:>3}  {}{}",
            r.index,
            r.speed_m_per_s,
            r.seed,
            r.status,
            r.message
                .as_ref()
                .map_or(String::new(), |m| format!(": {m}"))
        )?;
    }
    let count = |s: TaskProgress| rows.iter().filter(|(r, _)| r.status == s).count();
    writeln!(
        o,
        "{} done, {} running, {} interrupted, {} failed, {} lost, {} pending",
        count(TaskProgress::Done),
        count(TaskProgress::Running),
        count(TaskProgress::Interrupted),
        count(TaskProgress::Failed),
        count(TaskProgress::Lost),
        count(TaskProgress::Pending)
    )?;
    Ok(())
}
