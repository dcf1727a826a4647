//! `metab walk optimise`: search the minimum cost-of-transport walking step at a target
//! speed (block excitations, CMA-ES or PSO), with checkpoints, resume and progress.
//!
//! Writes into `--out`: `run.json`, `checkpoint/<run-id>.arg`, `progress.jsonl`,
//! `best.json` (a `metab walk simulate` file), `summary.json`, the run log
//! `optimise.mcap` (`optimise-resumed-<time>.mcap` after `--resume`) and `best.mcap` (the
//! best step's simulation log).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use metab_gait::{default_model_path, ContactKind, SimOptions, StepParams};
use metab_optimise::driver::{
    run_search_locked, Budget, Invocation, Manifest, ModelFiles, ProgressLine, ProgressSink,
    RunLock, RunSpec, SolverKind,
};
use metab_optimise::WalkProblem;

use super::walk_args::{model_files, read_settings, EXIT_INTERRUPTED};
use super::walk_log::optimiser::{optimiser_metadata, OptimiserLog};
use super::walk_log::{git_commit, simulate_and_log, ModelSource};

/// Arguments of `metab walk optimise`.
#[derive(Debug, Args)]
pub struct OptimiseArgs {
    /// Target mean walking speed, m/s [default: 1.2].
    #[arg(long, value_name = "M_PER_S")]
    speed: Option<f64>,
    /// Budget: evaluations ("20000"), minutes ("10m") or seconds ("90s") [default: 10m].
    /// An evaluation budget gives the same result on any machine and thread count; a
    /// time budget stops wherever the machine got to.
    #[arg(long)]
    budget: Option<String>,
    /// Output directory (run.json, checkpoint/, progress.jsonl, best.json, summary.json).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Random seed [default: 1].
    #[arg(long)]
    seed: Option<u64>,
    /// Solver: cmaes or pso [default: cmaes].
    #[arg(long)]
    solver: Option<String>,
    /// Initial step size in unit-box units (CMA-ES σ₀, PSO spread) [default: 0.1].
    #[arg(long)]
    sigma0: Option<f64>,
    /// Population size (CMA-ES λ, PSO particles) [default: 4 + ⌊3 ln n⌋, even].
    #[arg(long)]
    popsize: Option<usize>,
    /// CMA-ES: run the first N generations as separable CMA-ES (diagonal covariance, which
    /// learns the 130 coordinate scales fast), then adapt the full covariance (which can
    /// follow a curved valley); "all" stays separable [default: all].
    #[arg(long, value_name = "N|all")]
    diagonal_generations: Option<String>,
    /// CMA-ES: IPOP restarts. When a search stops by itself (stagnation, flat costs) before
    /// the budget is used, start again from the start point with twice the population, at
    /// most N times; the best step over all restarts is kept [default: 0].
    #[arg(long, value_name = "N")]
    restarts: Option<u32>,
    /// Problem settings as JSON (any subset of the fields of `WalkSettings`: step duration
    /// range, initial-state ranges, cost weights, fall height, ...; see the metab-optimise
    /// docs). Fields not given keep their defaults; --speed, when given, wins over the
    /// file's target speed.
    #[arg(long, value_name = "FILE")]
    settings: Option<PathBuf>,
    /// Objective: cot (minimum cost of transport, the paper's) or track-winter (a start
    /// stage: follow Winter's normal-gait joint angles; feed its best.json to --init of a
    /// cot run) [default: cot, or the --settings file's].
    #[arg(long)]
    objective: Option<String>,
    /// Start from this step parameter file (e.g. runs/track/best.json) instead of the
    /// EMG-timed start. Its step duration and initial state must lie inside the problem's
    /// ranges.
    #[arg(long, value_name = "FILE")]
    init: Option<PathBuf>,
    /// MJCF model [default: the repository's models/gait2d.xml, the explicit heel/toe
    /// contact law]. The ground contact follows the file: models/gait2d-mjcontact.xml
    /// uses MuJoCo's own contacts. Recorded in run.json (with its SHA-256); --resume
    /// reloads it.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Muscle parameters: a named set (`shipped` = models/muscles.json, the default;
    /// `calibrated` = models/muscles-calibrated.json) or a muscle file. Recorded like
    /// --model (a named set as its file).
    #[arg(long, value_name = "NAME|FILE")]
    muscles: Option<PathBuf>,
    /// Continue the run in --out from its checkpoint (its settings are kept).
    #[arg(long)]
    resume: bool,
    /// Worker threads for the parallel evaluations [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar (one line per 50 generations instead).
    #[arg(long)]
    quiet: bool,
}

struct Bar {
    bar: ProgressBar,
    plain: bool,
}

impl ProgressSink for Bar {
    fn generation(&mut self, l: &ProgressLine) {
        let msg = match &l.best {
            Some(b) => format!(
                "gen {} best {:.4} CoT {} speed {:.3} m/s periodicity {:.3} ({:.1}°)",
                l.generation,
                l.best_cost,
                cot_text(b.cost_of_transport_j_per_kg_m),
                b.mean_speed_m_per_s,
                b.periodicity.scaled_ms,
                b.periodicity.angle_rms_deg
            ),
            None => format!("gen {} best {:.4}", l.generation, l.best_cost),
        };
        if self.plain {
            if l.generation.is_multiple_of(50) {
                eprintln!("{:7.1} s  {msg}", l.wall_s);
            }
        } else {
            self.bar.set_position(l.evaluations);
            self.bar.set_message(msg);
        }
    }
    fn message(&mut self, text: &str) {
        if self.plain {
            eprintln!("{text}");
        } else {
            self.bar.println(text);
        }
    }
}

/// Runs `metab walk optimise`.
///
/// # Errors
/// Bad arguments, an output directory that already holds a run (without `--resume`), a
/// missing checkpoint or changed model files (with `--resume`), a model that does not load,
/// file errors.
pub fn run(a: OptimiseArgs) -> anyhow::Result<ExitCode> {
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let spec = if a.resume {
        // On resume the run is defined by its run.json; a setting given again must match.
        if a.speed.is_some()
            || a.budget.is_some()
            || a.seed.is_some()
            || a.solver.is_some()
            || a.sigma0.is_some()
            || a.popsize.is_some()
            || a.diagonal_generations.is_some()
            || a.restarts.is_some()
            || a.settings.is_some()
            || a.objective.is_some()
            || a.init.is_some()
            || a.model.is_some()
            || a.muscles.is_some()
        {
            anyhow::bail!(
                "--resume continues the run in {} with its own settings; give only --out (and --threads)",
                a.out.display()
            );
        }
        None
    } else {
        let budget: Budget = a.budget.as_deref().unwrap_or("10m").parse()?;
        let solver: SolverKind = a.solver.as_deref().unwrap_or("cmaes").parse()?;
        let mut spec = RunSpec::new(a.speed.unwrap_or(1.2), solver, budget, a.seed.unwrap_or(1));
        if let Some(s) = a.sigma0 {
            spec.sigma0 = s;
        }
        spec.popsize = a.popsize;
        if let Some(r) = a.restarts {
            anyhow::ensure!(
                solver == SolverKind::Cmaes || r == 0,
                "--restarts applies to --solver cmaes"
            );
            spec.restarts = r;
        }
        if let Some(g) = &a.diagonal_generations {
            spec.diagonal_generations = match g.as_str() {
                "all" => u64::MAX,
                n => n.parse().with_context(|| {
                    format!(
                        "--diagonal-generations {n}: expected a number of generations or \"all\""
                    )
                })?,
            };
        }
        if let Some(path) = &a.settings {
            let mut settings = read_settings(Some(path))?;
            if let Some(v) = a.speed {
                settings.target_speed_m_per_s = v;
            }
            settings
                .validate()
                .with_context(|| format!("--settings: {}", path.display()))?;
            spec.settings = settings;
        }
        if let Some(o) = &a.objective {
            spec.settings.objective = o.parse().with_context(|| format!("--objective {o}"))?;
        }
        if let Some(path) = &a.init {
            spec.init = Some(
                StepParams::from_path(path)
                    .with_context(|| format!("--init: reading {}", path.display()))?,
            );
        }
        spec.model = model_files(a.model.as_deref(), a.muscles.as_deref())?;
        spec.command = command;
        // before anything is written into --out
        spec.validate()?;
        Some(spec)
    };
    let threads = super::cap_threads(a.threads)?;
    // The run log (MCAP): one /optimiser record per generation, flushed as it goes.
    let logged_spec = match &spec {
        Some(s) => s.clone(),
        None => {
            let path = a.out.join("run.json");
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("--resume: reading {}", path.display()))?;
            serde_json::from_str::<Manifest>(&text)
                .with_context(|| format!("--resume: parsing {}", path.display()))?
                .spec
        }
    };
    let source = model_source(&logged_spec.model);
    if a.resume {
        check_unchanged(&logged_spec.model, &source)?;
    }
    let model = Arc::new(source.load()?);
    let start = logged_spec.start(&WalkProblem::new(
        model.clone(),
        logged_spec.settings.clone(),
    )?)?;
    let log_name = if a.resume {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        format!("optimise-resumed-{secs}.mcap")
    } else {
        "optimise.mcap".to_string()
    };
    let plain = a.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = if plain {
        ProgressBar::hidden()
    } else {
        let len = match spec.as_ref().map(|s| s.budget) {
            Some(Budget::Evaluations(n)) => n,
            _ => 0,
        };
        let b = if len > 0 {
            ProgressBar::new(len)
        } else {
            ProgressBar::no_length()
        };
        b.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos} evals  {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let inv = Invocation {
        out: a.out.clone(),
        resume: a.resume,
        threads,
        stop: None,
    };
    // One optimiser per directory (issue #17, item 6): the lock comes before anything is
    // written there, the run log included.
    let lock = RunLock::acquire(&a.out)?;
    // run_search refuses a directory that already holds a run; check before starting the
    // log there, for a clear message and no stray log file.
    if !a.resume && a.out.join("run.json").exists() {
        anyhow::bail!(
            "{} already holds a run; resume it with --resume or choose another --out",
            a.out.display()
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let log = OptimiserLog::create(
        &a.out.join(&log_name),
        &optimiser_metadata(
            serde_json::to_value(&logged_spec)?,
            logged_spec.seed,
            start,
            &source,
            model.timestep(),
            git_commit(),
        )?,
    )?;
    let sink = log.sink(Bar {
        bar: bar.clone(),
        plain,
    });
    let result = run_search_locked(model.clone(), spec, &inv, sink, &lock);
    let written = log.finish();
    if let Err(e @ metab_optimise::OptimiseError::Interrupted(_)) = &result {
        eprintln!("metab: {e}");
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    let summary = result.with_context(|| format!("walking optimisation in {}", a.out.display()))?;
    written
        .with_context(|| format!("finishing the run log {}", a.out.join(&log_name).display()))?;
    bar.finish_and_clear();
    // The best step as a simulation log, which `metab replay` re-checks bit for bit.
    let best_path = a.out.join("best.json");
    let best = StepParams::from_path(&best_path)?;
    simulate_and_log(
        &a.out.join("best.mcap"),
        &source,
        &model,
        &best,
        &SimOptions::default(),
        Some(&best_path),
    )
    .context("logging the best step")?;
    let b = &summary.best;
    println!(
        "model: {} ({} contact)",
        source.model_path.display(),
        match model.options().contact_kind {
            ContactKind::Explicit => "explicit heel/toe",
            ContactKind::Mujoco => "MuJoCo",
        }
    );
    if summary.interrupted {
        eprintln!(
            "interrupted: checkpoint and best-so-far saved in {}; continue with `metab walk optimise --out {} --resume`",
            a.out.display(),
            a.out.display()
        );
    }
    println!(
        "run {}: {} after {} evaluations, {} generations, {:.1} s wall ({} threads)",
        summary.run_id,
        summary.stop,
        summary.evaluations,
        summary.generations,
        summary.wall_s,
        summary.threads
    );
    match &b.summary {
        Some(s) => {
            println!(
                "best: cost {:.4} ({:?}); speed {:.3} m/s, step {:.3} s, metabolic rate {:.3} W/kg, CoT {}",
                summary.best_cost,
                b.tier,
                s.mean_speed_m_per_s,
                s.step_duration_s,
                s.metabolic_rate_w_per_kg,
                cot_text(s.cost_of_transport_j_per_kg_m)
            );
            println!(
                "periodicity: scaled {:.3}, angles {:.2}° RMS, angular velocities {:.1}°/s RMS, hip height {:+.3} m, hip velocity [{:+.3}, {:+.3}] m/s",
                s.periodicity.scaled_ms,
                s.periodicity.angle_rms_deg,
                s.periodicity.angular_velocity_rms_deg_s,
                s.periodicity.hip_height_m,
                s.periodicity.root_velocity_m_s[0],
                s.periodicity.root_velocity_m_s[1]
            );
            println!(
                "stored energy, end − start: kinetic + gravity {:+.2} J, joint limits + tendons {:+.2} J, ground under the feet {:+.2} J",
                s.mechanical_energy_change_j, s.elastic_energy_change_j, s.ground_energy_change_j
            );
            if let Some(c) = summary.winter_correlation_hip_knee_ankle {
                println!(
                    "correlation with Winter: hip {:.3}, knee {:.3}, ankle {:.3}",
                    c[0], c[1], c[2]
                );
            }
            println!(
                "targets (speed ±0.05 m/s, 4.0–4.6 W/kg, only feet on the ground, periodicity ≤ 1): {}",
                if summary.meets_targets {
                    "met"
                } else {
                    "NOT met"
                }
            );
        }
        None => println!("best: cost {:.4} (simulation failed)", summary.best_cost),
    }
    println!(
        "wrote {0}/best.json, {0}/summary.json, {0}/best.mcap and {0}/{1}",
        a.out.display(),
        log_name
    );
    if summary.interrupted {
        // scripts can tell an interrupted run from a finished one (issue #17, item 7)
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    Ok(ExitCode::SUCCESS)
}

/// Where a run's model comes from (older runs without model files: the shipped model).
fn model_source(files: &ModelFiles) -> ModelSource {
    ModelSource {
        model_path: files.mjcf.clone().unwrap_or_else(default_model_path),
        muscles_path: files.muscles.clone(),
        timestep_s: None,
    }
}

/// A resumed run must continue on the files it started with.
fn check_unchanged(files: &ModelFiles, source: &ModelSource) -> anyhow::Result<()> {
    let (mjcf_sha, muscles_sha) = source
        .hashes()
        .context("--resume: reading the run's model files")?;
    for (name, path, then, now) in [
        (
            "model",
            source.model_path.display().to_string(),
            &files.mjcf_sha256,
            mjcf_sha,
        ),
        (
            "muscle file",
            source
                .muscles_path
                .as_ref()
                .map_or("(shipped)".into(), |p| p.display().to_string()),
            &files.muscles_sha256,
            muscles_sha,
        ),
    ] {
        if let Some(then) = then {
            anyhow::ensure!(
                *then == now,
                "--resume: the run's {name} {path} changed since the run started (SHA-256 {then} then, {now} now); a search cannot continue on a different model"
            );
        }
    }
    Ok(())
}

/// A cost of transport for people: undefined (not "inf") for a step that went nowhere or
/// backwards (issue #17: every number printed is finite).
fn cot_text(cot: f64) -> String {
    if cot.is_finite() {
        format!("{cot:.3} J/(kg·m)")
    } else {
        "undefined (no forward distance)".to_string()
    }
}
