//! `metab walk reflex`: closed-loop reflex walking (optimise a controller, simulate one).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use metab_gait::params::RecordOptions;
use metab_gait::StepParams;
use metab_optimise::driver::Invocation;
use metab_optimise::reflex::ReflexSettings;
use metab_optimise::reflex_driver::{
    run_reflex_search, ReflexProgressLine, ReflexRunSpec, ReflexSink,
};
use metab_reflex::{
    geyer_herr_2010, model_for, report, walk, InitialPose, Push, ReflexController, SpeedGoal,
    WalkOptions, WalkReport,
};

/// Closed-loop reflex walking: Geyer & Herr reflexes switched by a per-leg gait state
/// machine, with neural delays, optimised for metabolic cost over many steps.
#[derive(Debug, Args)]
pub struct ReflexArgs {
    #[command(subcommand)]
    command: ReflexCommand,
}

#[derive(Debug, Subcommand)]
enum ReflexCommand {
    /// Optimise a controller with CMA-ES (checkpoint every generation, --resume).
    Optimise(OptimiseArgs),
    /// Walk a controller and report speed, cost, step times, gait and pushes.
    Simulate(SimulateArgs),
    /// Push test: ±IMPULSE on the trunk at heel strike, mid-stance, push-off and
    /// mid-swing of the first right stride after --after, each walk going on 10 s after
    /// its push; reports which were recovered.
    PushTest(PushTestArgs),
}

#[derive(Debug, Args)]
struct PushTestArgs {
    /// Controller file.
    #[arg(long, value_name = "FILE")]
    controller: PathBuf,
    /// Impulse, N·s (pushed forward and backward).
    #[arg(long, value_name = "N·S", default_value_t = 10.0)]
    impulse: f64,
    /// The pushes land in the first right stride after this time, s.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    after: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct OptimiseArgs {
    /// Target speed, m/s (band ±0.05).
    #[arg(long, value_name = "M/S", conflicts_with = "min_speed", required_unless_present_any = ["min_speed", "resume"])]
    speed: Option<f64>,
    /// Free speed above this minimum, m/s (speed, step length and cadence emerge).
    #[arg(long, value_name = "M/S")]
    min_speed: Option<f64>,
    /// Run directory (run.json, checkpoint/, progress.jsonl, best.json, summary.json).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    resume: bool,
    /// CMA-ES seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Budget: cost evaluations.
    #[arg(long, default_value_t = 8000)]
    evals: u64,
    /// Population size (default 4 + 3 ln n).
    #[arg(long)]
    popsize: Option<usize>,
    /// Simulated time per evaluation, s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    duration: f64,
    /// Training push T:IMPULSE (s : N·s, forward positive) in every evaluation; repeat
    /// for several.
    #[arg(long = "push", value_name = "T:IMPULSE")]
    pushes: Vec<Push>,
    /// Start from this controller (default: Geyer & Herr's gains at the shipped step's
    /// initial state, models/walk-1.2.json, on its body and muscles).
    #[arg(long, value_name = "FILE")]
    start: Option<PathBuf>,
    /// Weight of the optional Winter-shape term, per degree of RMS difference of the
    /// stride-averaged angles from Winter's over the percent of the stride (no time scale:
    /// the step time stays free). Default 0 (off).
    #[arg(long, value_name = "W", default_value_t = 0.0)]
    winter_shape: f64,
    /// Keep the initial pose fixed (optimise the reflexes only).
    #[arg(long)]
    no_pose: bool,
    /// Rayon threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar (a line per 25 generations instead).
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct SimulateArgs {
    /// Controller file (e.g. models/reflex-1.2.json).
    #[arg(long, value_name = "FILE")]
    controller: PathBuf,
    /// Simulated time, s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    duration: f64,
    /// Push T:IMPULSE: a horizontal impulse in N·s on the trunk's centre of mass over
    /// 0.1 s from T s, forward positive; repeat for several.
    #[arg(long = "push", value_name = "T:IMPULSE")]
    pushes: Vec<Push>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `metab walk reflex …`.
///
/// # Errors
/// Bad arguments or files, a run directory in use or holding another run, failed runs.
pub fn run(args: ReflexArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ReflexCommand::Optimise(a) => run_optimise(a),
        ReflexCommand::Simulate(a) => run_simulate(a),
        ReflexCommand::PushTest(a) => run_push_test(a),
    }
}

/// The default start: Geyer & Herr's gains at the shipped open-loop step's initial state.
fn default_start() -> anyhow::Result<ReflexController> {
    let path = metab_gait::data::model_file("walk-1.2.json");
    let step =
        StepParams::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
    let (Some(qpos), Some(qvel)) = (step.initial.qpos, step.initial.qvel) else {
        anyhow::bail!("{} has no explicit initial state", path.display());
    };
    let mut c = geyer_herr_2010(InitialPose { qpos, qvel });
    c.model = step.model.clone();
    c.muscles = step.muscles.clone();
    c.notes = Some("Geyer & Herr (2010) gains at the initial state of models/walk-1.2.json".into());
    Ok(c)
}

struct Bar {
    bar: ProgressBar,
    plain: bool,
}

impl ReflexSink for Bar {
    fn generation(&mut self, l: &ReflexProgressLine) {
        let msg = format!(
            "gen {} best {:.4} (gen {:.4})",
            l.generation, l.best_cost, l.generation_best
        );
        if self.plain {
            if l.generation.is_multiple_of(25) {
                eprintln!("{:7.1} s  {} evals  {msg}", l.wall_s, l.evaluations);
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

fn run_optimise(a: OptimiseArgs) -> anyhow::Result<ExitCode> {
    let spec = if a.resume {
        None
    } else {
        let goal = match (a.speed, a.min_speed) {
            (Some(v), None) => SpeedGoal::Target {
                speed: v,
                band: SpeedGoal::BAND,
            },
            (None, Some(v)) => SpeedGoal::Minimum { speed: v },
            _ => anyhow::bail!("give one of --speed V or --min-speed V"),
        };
        let start = match &a.start {
            Some(p) => ReflexController::from_path(p)?,
            None => default_start()?,
        };
        let mut settings = ReflexSettings::new(goal, a.duration);
        settings.pushes = a.pushes.clone();
        settings.pose = !a.no_pose;
        anyhow::ensure!(
            a.winter_shape >= 0.0 && a.winter_shape.is_finite(),
            "--winter-shape must be a finite weight ≥ 0"
        );
        settings.weights.winter_shape = a.winter_shape;
        anyhow::ensure!(a.evals > 0, "--evals must be at least 1");
        Some(ReflexRunSpec {
            settings,
            start,
            seed: a.seed,
            max_evals: a.evals,
            popsize: a.popsize,
        })
    };
    let model_of = match &spec {
        Some(s) => s.start.clone(),
        None => metab_optimise::reflex_driver::read_run_spec(&a.out)?.start,
    };
    let model = Arc::new(model_for(&model_of)?);
    let plain = a.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = if plain {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(spec.as_ref().map_or(0, |s| s.max_evals));
        b.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos} evals  {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
    let inv = Invocation {
        out: a.out.clone(),
        resume: a.resume,
        threads: a.threads,
        stop: None,
    };
    // each invocation's command line, for the provenance of what ships
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let line = std::env::args().collect::<Vec<_>>().join(" ");
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(a.out.join("commands.txt"))
        .with_context(|| format!("writing {}/commands.txt", a.out.display()))?;
    writeln!(f, "{line}")?;
    let s = run_reflex_search(
        model,
        spec,
        &inv,
        Bar {
            bar: bar.clone(),
            plain,
        },
    )?;
    bar.finish_and_clear();
    let t = &s.best.terms;
    println!(
        "walk reflex optimise: {} evaluations, {} generations, {:.0} s ({}{})",
        s.evaluations,
        s.generations,
        s.wall_s,
        s.stop,
        if s.interrupted {
            "; resume with --resume"
        } else {
            ""
        }
    );
    println!(
        "  best cost {:.4} = fall {:.3} + speed {:.3} + CoT {:.3} + GRF {:.3} + joint limits {:.3} + Winter shape {:.3}",
        t.total, t.fall, t.speed, t.cost_of_transport, t.grf, t.joint_limit, t.winter_shape
    );
    match s.best.fell_at_s {
        Some(f) => println!("  fell at {f:.2} s after {} steps", s.best.steps),
        None => println!("  walked the whole evaluation: {} steps", s.best.steps),
    }
    if let Some(w) = &t.window {
        println!(
            "  after the second step: {:.3} m/s, {:.2} W/kg, CoT {:.2} J/(kg·m)",
            w.speed_m_per_s, w.metabolic_rate_w_per_kg, w.cost_of_transport_j_per_kg_m
        );
    }
    println!("  controller: {}", a.out.join("best.json").display());
    Ok(if s.interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}

fn opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.digits$}{unit}"))
}

fn run_simulate(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let c = ReflexController::from_path(&a.controller)?;
    let model = model_for(&c)?;
    let opts = WalkOptions {
        duration_s: a.duration,
        pushes: a.pushes.clone(),
        record: Some(RecordOptions::default()),
        ..WalkOptions::default()
    };
    let o =
        walk(&model, &c, &opts).with_context(|| format!("walking {}", a.controller.display()))?;
    let r: WalkReport = report(&o, &opts.pushes)?;
    let mut out = std::io::stdout().lock();
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&r)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        out,
        "walk reflex simulate: {} ({:.2} s of {:.2} s simulated)",
        a.controller.display(),
        r.duration_s,
        a.duration
    )?;
    match (&r.fell_at_s, &r.fall_cause) {
        (Some(t), Some(c)) => writeln!(out, "  fell                     at {t:.2} s: {c}")?,
        _ => writeln!(out, "  fell                     no")?,
    }
    writeln!(out, "  steps                    {}", r.steps)?;
    writeln!(out, "  after {:.0} s:", r.settle_s)?;
    writeln!(
        out,
        "    mean speed             {}",
        opt(r.mean_speed_m_per_s, 3, " m/s")
    )?;
    writeln!(
        out,
        "    metabolic rate         {}",
        opt(r.metabolic_rate_w_per_kg, 2, " W/kg")
    )?;
    writeln!(
        out,
        "    cost of transport      {}",
        opt(r.cost_of_transport_j_per_kg_m, 2, " J/(kg·m)")
    )?;
    writeln!(
        out,
        "    step time              {} (CV {}, right/left {})",
        opt(r.step_time_s, 3, " s"),
        opt(r.step_time_cv, 3, ""),
        opt(r.left_right_step_time_ratio, 3, "")
    )?;
    for p in &r.pushes {
        writeln!(
            out,
            "  push {:+.1} N·s at {:.2} s: {}",
            p.impulse_ns,
            p.t_s,
            match p.recovered {
                Some(true) => "recovered (walked 10 s after it)",
                Some(false) => "fell within 10 s",
                None => "run ended within 10 s of it without a fall",
            }
        )?;
    }
    if let Some(g) = &r.gait {
        // the metrics' table, under a heading that says how they were taken
        let text = g.to_string();
        let body = text.split_once('\n').map_or("", |(_, rest)| rest);
        writeln!(
            out,
            "  gait (right strides after {:.0} s, stride-averaged):",
            r.settle_s
        )?;
        write!(out, "{body}")?;
    }
    Ok(ExitCode::SUCCESS)
}

fn run_push_test(a: PushTestArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        a.impulse.is_finite() && a.impulse > 0.0,
        "--impulse must be a positive number of N·s"
    );
    anyhow::ensure!(
        a.after.is_finite() && a.after >= 0.0,
        "--after must be a time ≥ 0"
    );
    let c = ReflexController::from_path(&a.controller)?;
    let model = model_for(&c)?;
    let trials = metab_reflex::report::push_test(&model, &c, a.impulse, a.after)?;
    let mut out = std::io::stdout().lock();
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&trials)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let ok = trials
        .iter()
        .filter(|t| t.push.recovered == Some(true))
        .count();
    writeln!(
        out,
        "walk reflex push-test: {} ±{} N·s: {ok} of {} recovered",
        a.controller.display(),
        a.impulse,
        trials.len()
    )?;
    for t in &trials {
        writeln!(
            out,
            "  {:<12} {:+6.1} N·s at {:6.3} s  {}",
            t.phase,
            t.push.impulse_ns,
            t.push.t_s,
            match t.fell_at_s {
                Some(f) => format!("fell at {f:.2} s"),
                None => "recovered".into(),
            }
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
