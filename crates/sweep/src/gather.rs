//! Gathering a sweep: `sweep.json`, the best gait per speed, `cot-vs-speed.svg` and one
//! run log (MCAP) per best gait.

use std::path::{Path, PathBuf};

use metab_gait::metrics::GaitMetrics;
use metab_gait::SimOptions;
use metab_optimise::driver::Budget;
use metab_optimise::problem::Tier;
use metab_reproduce::plot::{Plot, Style};
use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::files::{hostname, write_atomic, write_json_atomic};
use crate::plan::{read_plan, task_dir, SweepPlan};
use crate::task::{load_model, model_source, read_result, read_status, TaskResult, TaskState};
use crate::{BEST_DIR, CURVE_FILE, SWEEP_FILE};

/// Where a task stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskProgress {
    /// Has its result.
    Done,
    /// A process is running it.
    Running,
    /// Stopped; a re-run resumes it.
    Interrupted,
    /// Failed (status with an error or exit code).
    Failed,
    /// Its process ended without result or status (killed, node lost).
    Lost,
    /// Not started.
    Pending,
}

impl std::fmt::Display for TaskProgress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TaskProgress::Done => "done",
            TaskProgress::Running => "running",
            TaskProgress::Interrupted => "interrupted",
            TaskProgress::Failed => "failed",
            TaskProgress::Lost => "lost",
            TaskProgress::Pending => "pending",
        })
    }
}

/// One task's row of `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Task index.
    pub index: usize,
    /// Target speed, m/s.
    pub speed_m_per_s: f64,
    /// Seed.
    pub seed: u64,
    /// Where it stands.
    pub status: TaskProgress,
    /// Error or note of an unfinished task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// Optimiser's best cost.
    pub best_cost: Option<f64>,
    /// Cost tier of the best step.
    pub tier: Option<Tier>,
    /// Whether the best step meets the optimiser's targets.
    pub meets_targets: Option<bool>,
    /// Mean speed of the best step, m/s.
    pub mean_speed_m_per_s: Option<f64>,
    /// Cost of transport, J/(kg·m).
    pub cost_of_transport_j_per_kg_m: Option<f64>,
    /// Whole-body metabolic rate, W/kg.
    pub metabolic_rate_w_per_kg: Option<f64>,
    /// Step time, s.
    pub step_time_s: Option<f64>,
    /// Step length, m (gait metrics).
    pub step_length_m: Option<f64>,
    /// The human-gait metrics of the best step.
    pub gait: Option<GaitMetrics>,
    /// Evaluations.
    pub evaluations: Option<u64>,
    /// Wall-clock seconds of the search.
    pub wall_s: Option<f64>,
}

/// The best gait of one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedBest {
    /// Target speed, m/s.
    pub speed_m_per_s: f64,
    /// The task with the lowest optimiser cost at this speed.
    pub task: usize,
    /// Its seed.
    pub seed: u64,
    /// Its cost.
    pub best_cost: f64,
    /// Its cost of transport, J/(kg·m).
    pub cost_of_transport_j_per_kg_m: Option<f64>,
    /// Its step parameters (a `metab walk simulate` file).
    pub params_file: PathBuf,
    /// Its run log (`metab replay` checks it), if written.
    pub mcap: Option<PathBuf>,
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    /// Target speeds, m/s.
    pub speeds: Vec<f64>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Budget of each task.
    pub budget: Budget,
    /// The command of one task (`metab walk optimise …`), with the sweep's settings file.
    pub task_command: String,
    /// Tasks done / all.
    pub done: usize,
    /// All tasks.
    pub tasks_total: usize,
    /// Per task.
    pub tasks: Vec<SweepRow>,
    /// Best gait per speed (speeds with at least one finished task).
    pub best: Vec<SpeedBest>,
}

/// A task's row and its result, if it has one.
pub type TaskEntry = (SweepRow, Option<TaskResult>);

/// Where each task of the sweep in `dir` stands, with its result if it has one.
///
/// # Errors
/// No sweep in `dir`, unreadable task files.
pub fn task_states(dir: &Path) -> Result<(SweepPlan, Vec<TaskEntry>), SweepError> {
    let plan = read_plan(dir)?;
    let host = hostname();
    let mut rows = Vec::new();
    for t in plan.tasks() {
        let d = task_dir(dir, t.index);
        let result = read_result(&d)?;
        let (status, message) = match (&result, read_status(&d)?) {
            (Some(_), _) => (TaskProgress::Done, None),
            (None, None) => {
                if d.join(crate::RUN_DIR).exists() {
                    (TaskProgress::Lost, None)
                } else {
                    (TaskProgress::Pending, None)
                }
            }
            (None, Some(s)) => match s.state {
                TaskState::Failed => (TaskProgress::Failed, s.message),
                TaskState::Interrupted => (TaskProgress::Interrupted, s.message),
                TaskState::Running => {
                    // The runner holds the task's lock while it runs (the OS releases it
                    // however the runner ends): a free lock means nobody will finish it.
                    // Where the lock cannot tell (another host's lock on a file system
                    // without shared locks), a process of this host that is gone did not.
                    let free = crate::files::FolderLock::acquire(
                        &d,
                        crate::TASK_LOCK,
                        &crate::files::holder("status check"),
                    )
                    .is_ok();
                    let gone = s.host.as_deref() == Some(host.as_str())
                        && s.pid
                            .is_some_and(|p| !Path::new(&format!("/proc/{p}")).exists());
                    if free || gone {
                        (
                            TaskProgress::Lost,
                            Some("its process ended without a result".into()),
                        )
                    } else {
                        (TaskProgress::Running, None)
                    }
                }
            },
        };
        rows.push((
            row(
                t.index,
                t.speed_m_per_s,
                t.seed,
                status,
                message,
                result.as_ref(),
            ),
            result,
        ));
    }
    Ok((plan, rows))
}

fn row(
    index: usize,
    speed: f64,
    seed: u64,
    status: TaskProgress,
    message: Option<String>,
    r: Option<&TaskResult>,
) -> SweepRow {
    let f = r.map(|r| &r.found);
    let s = f.and_then(|f| f.evaluation.summary.as_ref());
    SweepRow {
        index,
        speed_m_per_s: speed,
        seed,
        status,
        message,
        best_cost: f.map(|f| f.best_cost),
        tier: f.map(|f| f.evaluation.tier),
        meets_targets: f.map(|f| f.meets_targets),
        mean_speed_m_per_s: s.map(|s| s.mean_speed_m_per_s),
        cost_of_transport_j_per_kg_m: s.map(|s| s.cost_of_transport_j_per_kg_m),
        metabolic_rate_w_per_kg: s.map(|s| s.metabolic_rate_w_per_kg),
        step_time_s: f.map(|f| f.params.step_duration_s),
        step_length_m: f.and_then(|f| f.gait.as_ref()).map(|g| g.step_length_m),
        gait: f.and_then(|f| f.gait.clone()),
        evaluations: f.map(|f| f.evaluations),
        wall_s: r.map(|r| r.timing.wall_s),
    }
}

/// Gathers the sweep in `dir`: writes `sweep.json`, `cot-vs-speed.svg`, and per speed the
/// best gait's step parameters and (with `mcaps`) its run log under `best/`.
/// `git_commit` goes into the run logs' metadata.
///
/// # Errors
/// No sweep, unreadable results, a best step whose run log cannot be written.
pub fn gather(
    dir: &Path,
    mcaps: bool,
    git_commit: Option<String>,
) -> Result<SweepReport, SweepError> {
    let (plan, rows) = task_states(dir)?;
    let best_dir = dir.join(BEST_DIR);
    let mut best = Vec::new();
    let mut model = None;
    for &v in &plan.speeds {
        let Some((r, res)) = rows
            .iter()
            .filter(|(r, _)| r.speed_m_per_s == v)
            .filter_map(|(r, res)| res.as_ref().map(|res| (r, res)))
            .min_by(|a, b| a.1.found.best_cost.total_cmp(&b.1.found.best_cost))
        else {
            continue;
        };
        std::fs::create_dir_all(&best_dir).map_err(SweepError::io(&best_dir))?;
        let stem = format!("speed-{v:.3}");
        let params_file = best_dir.join(format!("{stem}.json"));
        let mut params = res.found.params.clone();
        params.notes = Some(format!(
            "metab walk sweep: best of {} seeds at {v} m/s (task {}, seed {}, cost {:.6})",
            plan.seeds.len(),
            r.index,
            r.seed,
            res.found.best_cost
        ));
        write_json_atomic(&params_file, &params)?;
        let mcap = if mcaps {
            let m = match model.take() {
                Some(m) => m,
                None => load_model(&plan.base.model)?,
            };
            let path = best_dir.join(format!("{stem}.mcap"));
            metab_walk_log::simulate_and_log(
                &path,
                &model_source(&plan.base.model),
                &m,
                &params,
                &SimOptions::default(),
                Some(&params_file),
                git_commit.clone(),
            )?;
            model = Some(m);
            Some(path)
        } else {
            None
        };
        best.push(SpeedBest {
            speed_m_per_s: v,
            task: r.index,
            seed: r.seed,
            best_cost: res.found.best_cost,
            cost_of_transport_j_per_kg_m: r.cost_of_transport_j_per_kg_m,
            params_file,
            mcap,
        });
    }
    let tasks: Vec<SweepRow> = rows.into_iter().map(|(r, _)| r).collect();
    let report = SweepReport {
        speeds: plan.speeds.clone(),
        seeds: plan.seeds.clone(),
        budget: plan.base.budget,
        task_command: plan
            .tasks()
            .first()
            .map(|t| t.equivalent_command.clone())
            .unwrap_or_default(),
        done: tasks
            .iter()
            .filter(|t| t.status == TaskProgress::Done)
            .count(),
        tasks_total: tasks.len(),
        tasks,
        best,
    };
    write_json_atomic(&dir.join(SWEEP_FILE), &report)?;
    write_atomic(
        &dir.join(CURVE_FILE),
        cot_curve(&report).to_svg().as_bytes(),
    )?;
    Ok(report)
}

/// The cost-of-transport curve: every finished task (at its mean speed) and the best gait
/// per speed.
pub fn cot_curve(r: &SweepReport) -> Plot {
    let done: Vec<&SweepRow> = r
        .tasks
        .iter()
        .filter(|t| t.status == TaskProgress::Done)
        .collect();
    let pick = |f: fn(&SweepRow) -> Option<f64>| -> Vec<f64> {
        done.iter().map(|t| f(t).unwrap_or(f64::NAN)).collect()
    };
    let xs = pick(|t| t.mean_speed_m_per_s);
    let ys = pick(|t| t.cost_of_transport_j_per_kg_m);
    let bx: Vec<f64> = r.best.iter().map(|b| b.speed_m_per_s).collect();
    let by: Vec<f64> = r
        .best
        .iter()
        .map(|b| b.cost_of_transport_j_per_kg_m.unwrap_or(f64::NAN))
        .collect();
    Plot::new(
        format!(
            "Cost of transport vs speed ({} speeds x {} seeds)",
            r.speeds.len(),
            r.seeds.len()
        ),
        "speed (m/s)",
        "CoT (J/(kg·m))",
    )
    .points("every task (mean speed)", &xs, &ys)
    .styled("best per target speed", &bx, &by, Style::LinePoints)
}
