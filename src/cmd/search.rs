//! `metab walk search`: the staged search of the shipped gait (three fresh CMA-ES stages,
//! each from the previous stage's best step) at a prescribed step time; the library
//! `metab_optimise::staged` does the work, this module parses and prints.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;
use metab_gait::{SimOptions, StepParams};
use metab_optimise::driver::{Budget, ProgressLine, ProgressSink, RunSpec, SolverKind};
use metab_optimise::staged::{
    run_staged, stage_dir, StageEvent, StagedSpec, StepTimeRule, DEFAULT_FREE_BUDGET,
};

use super::walk_args::{parse_budgets, step_time_rule, StagedModelArgs, EXIT_INTERRUPTED};
use super::walk_log::{simulate_and_log, ModelSource};

/// Arguments of `metab walk search`.
#[derive(Debug, Args)]
#[command(
    verbatim_doc_comment,
    after_help = "Examples:
  metab walk search                                   # the shipped gait: 1.2 m/s, T 0.55 s, seed 7, gait2d-re99
  metab walk search --speed 1.4 --cadence human --out runs/walk-1.4
  metab walk search --budgets 600,400,800 --out /tmp/tiny   # a quick look
  metab walk search --out runs/walk-1.2               # again: finished stages kept, the rest resumed"
)]
pub struct SearchArgs {
    /// Target mean walking speed, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 1.2)]
    speed: f64,
    /// Prescribed step time T, s (0.2-1.5) [default: 0.55, the shipped gait's: people
    /// walk 1.2 m/s with 0.54-0.57 s steps (reference/human-gait/gait-temporal.json)].
    /// Conflicts with --cadence.
    #[arg(long, value_name = "S", conflicts_with = "cadence")]
    step_time: Option<f64>,
    /// Take T from people's cadence at --speed instead: `human` is
    /// T(v) = 0.553 s x (v / 1.3 m/s)^-0.58 (Umberger & Martin 2007; Grieve 1968 via Kuo
    /// 2001), 0.579 s at 1.2 m/s.
    #[arg(long, value_name = "human")]
    cadence: Option<String>,
    /// Random seed of every stage.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Evaluations of stages 1-3 (and of stage 4 with --free), comma-separated.
    #[arg(
        long,
        value_name = "B1,B2,B3[,B4]",
        default_value = "40000,30000,90000"
    )]
    budgets: String,
    /// Add stage 4: cost of transport with the step time free in 0.40-0.70 s, σ₀ 0.05
    /// (budget B4, default 80000).
    #[arg(long)]
    free: bool,
    #[command(flatten)]
    model: StagedModelArgs,
    /// Output folder: staged.json, stage1/ … (each a `walk optimise` folder), and at the
    /// end summary.json, best.json (the last stage's) and best.mcap. Run the same command
    /// again to continue an interrupted search.
    #[arg(long, value_name = "DIR", default_value = "runs/walk-1.2")]
    out: PathBuf,
    /// Worker threads for the parallel evaluations [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
}

/// Progress of one stage on stderr: a line every 50 generations.
struct Lines {
    stage: usize,
}

impl ProgressSink for Lines {
    fn generation(&mut self, l: &ProgressLine) {
        if l.generation.is_multiple_of(50) {
            eprintln!(
                "  stage {} {:7.1} s  gen {} evals {} best {:.4}",
                self.stage, l.wall_s, l.generation, l.evaluations, l.best_cost
            );
        }
    }
    fn message(&mut self, text: &str) {
        eprintln!("  stage {}: {text}", self.stage);
    }
}

/// Runs `metab walk search`.
///
/// # Errors
/// Bad arguments, a folder holding another search, a stage's error.
pub fn run(a: SearchArgs) -> anyhow::Result<ExitCode> {
    let threads = super::cap_threads(a.threads)?;
    let (budgets, free_budget) = parse_budgets(&a.budgets, a.free)?;
    let rule = step_time_rule(
        a.cadence.as_deref(),
        a.step_time,
        StepTimeRule::Fixed(metab_optimise::staged::SHIPPED_STEP_TIME_S),
    )?;
    let t = rule.step_time_s(a.speed)?;
    let mut base = RunSpec::new(a.speed, SolverKind::Cmaes, Budget::Evaluations(1), a.seed);
    base.settings = a.model.settings()?;
    base.settings.target_speed_m_per_s = a.speed;
    base.model = a.model.model_files()?;
    base.command = std::env::args().collect::<Vec<_>>().join(" ");
    let mut spec = StagedSpec::walk(base, t, budgets)?;
    if a.free {
        spec = spec.with_free_stage(free_budget.unwrap_or(DEFAULT_FREE_BUDGET))?;
    }
    let source = ModelSource {
        model_path: spec
            .base
            .model
            .mjcf
            .clone()
            .unwrap_or_else(metab_gait::default_model_path),
        muscles_path: spec.base.model.muscles.clone(),
        timestep_s: None,
    };
    let model = Arc::new(source.load()?);
    let n = spec.stages.len();
    eprintln!(
        "walk search {}: {} m/s, step time {t} s ({}), seed {}, {n} stages",
        a.out.display(),
        a.speed,
        match rule {
            StepTimeRule::Human => "human cadence",
            StepTimeRule::Fixed(_) => "prescribed",
        },
        a.seed
    );
    let out = a.out.clone();
    let summary = run_staged(model.clone(), &spec, &a.out, threads, None, |k, ev| {
        let d = stage_dir(&out, k);
        match ev {
            StageEvent::Kept => {
                eprintln!("== stage {} of {n}: done earlier ({})", k + 1, d.display())
            }
            StageEvent::Resuming => {
                eprintln!("== stage {} of {n}: resuming {}", k + 1, d.display())
            }
            StageEvent::Starting => eprintln!("== stage {} of {n}: {}", k + 1, d.display()),
        }
        Lines { stage: k + 1 }
    })
    .with_context(|| format!("staged search in {}", a.out.display()))?;
    let Some(summary) = summary else {
        eprintln!(
            "interrupted: run the same command again to continue ({} keeps every checkpoint)",
            a.out.display()
        );
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    };
    let best = StepParams::from_path(&summary.best_file)?;
    simulate_and_log(
        &a.out.join("best.mcap"),
        &source,
        &model,
        &best,
        &SimOptions::default(),
        Some(&summary.best_file),
    )
    .context("logging the best step")?;
    for (k, s) in summary.stages.iter().enumerate() {
        println!(
            "stage {}: cost {:.4} after {} evaluations ({}), {:.1} s",
            k + 1,
            s.best_cost,
            s.evaluations,
            s.stop,
            s.wall_s
        );
    }
    let last = summary.last();
    if let Some(s) = &last.best.summary {
        println!(
            "best: speed {:.3} m/s, step {:.3} s, {:.3} W/kg, CoT {:.3} J/(kg·m), periodicity {:.3}; targets {}",
            s.mean_speed_m_per_s,
            s.step_duration_s,
            s.metabolic_rate_w_per_kg,
            s.cost_of_transport_j_per_kg_m,
            s.periodicity.scaled_ms,
            if last.meets_targets { "met" } else { "NOT met" }
        );
    }
    println!(
        "wrote {0}/best.json, {0}/summary.json and {0}/best.mcap ({1:.1} s of search)",
        a.out.display(),
        summary.wall_s
    );
    Ok(ExitCode::SUCCESS)
}
