//! `metab walk`: simulate the planar gait model, and check its calibration against
//! Winter's normal gait.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};
use metab_gait::calibration::{calibration_report, format_report, format_table};
use metab_gait::metrics::{gait_metrics, GaitMetrics};
use metab_gait::params::RecordOptions;
use metab_gait::{default_model_path, simulate, GaitModel, GaitOptions, SimOptions, StepParams};
use serde::Serialize;

use super::walk_args::{muscle_source, muscles_file};

/// The planar 9-DOF, 16-muscle walking model.
#[derive(Debug, Args)]
pub struct WalkArgs {
    #[command(subcommand)]
    command: WalkCommand,
}

#[derive(Debug, Subcommand)]
enum WalkCommand {
    /// Simulate block excitations and report distance, speed, metabolic rate and cost of
    /// transport.
    Simulate(SimulateArgs),
    /// Check a muscle set against normal gait: each muscle's active LCE/LCEOPT inside its
    /// EMG window over Winter's gait (band 0.70-1.05), the maximal isometric joint
    /// moments against reference bands, and the whole-cycle operating ranges. Exit status
    /// 0 either way; the JSON's `pass` fields say what was met.
    Calibrate(ModelArgs),
    /// Search the minimum cost-of-transport step at a target speed (CMA-ES or PSO).
    Optimise(super::optimise::OptimiseArgs),
    /// The staged search of the shipped gait at a prescribed step time: track Winter's
    /// angles (step time in [T, T + 0.12]), track again at T, then minimum cost of
    /// transport at T, each stage a fresh CMA-ES from the previous stage's best step.
    Search(super::search::SearchArgs),
    /// Sweep speeds x seeds: one `walk search` task each (the step time from people's
    /// cadence or --step-time), on this machine's cores or as a Slurm job array; gathers
    /// sweep.json, cot-vs-speed.svg and the best gait per speed.
    Sweep(Box<super::sweep::SweepArgs>),
    /// Closed-loop reflex walking: optimise a reflex controller over many steps, or walk
    /// one (with pushes).
    Reflex(super::reflex::ReflexArgs),
    /// One task of a sweep (what each Slurm array task runs).
    #[command(hide = true)]
    SweepTask(super::sweep::SweepTaskArgs),
}

#[derive(Debug, Args)]
struct ModelArgs {
    /// MJCF model (default: the body the step file names in `model`, else the
    /// repository's models/gait2d.xml).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Muscle parameters: a named set (`shipped` = models/muscles.json, the default;
    /// `calibrated` = models/muscles-calibrated.json) or a muscle file.
    #[arg(long, value_name = "NAME|FILE")]
    muscles: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct SimulateArgs {
    /// Step parameters: initial state and 16 block excitations (JSON, see
    /// models/walk-example.json).
    #[arg(long, value_name = "FILE")]
    excitations: PathBuf,
    /// Simulated time, s (default: one step, the file's step_duration_s). Later steps
    /// repeat the pattern with the sides swapped.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Timestep, s (default: the model file's).
    #[arg(long, value_name = "S")]
    timestep: Option<f64>,
    /// Keep simulating after a fall (default: stop at the fall).
    #[arg(long)]
    no_stop_on_fall: bool,
    /// Allow a run of more than 10^7 steps (--duration / --timestep), which is refused
    /// otherwise; its step count is printed first.
    #[arg(long)]
    long: bool,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    log: super::walk_log::LogArgs,
}

/// Runs `metab walk …`.
///
/// # Errors
/// Unreadable or invalid files, a model the gait layer cannot use, a failed simulation.
pub fn run(args: WalkArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        WalkCommand::Simulate(a) => run_simulate(a),
        WalkCommand::Calibrate(a) => run_calibrate(a),
        WalkCommand::Optimise(a) => super::optimise::run(a),
        WalkCommand::Search(a) => super::search::run(a),
        WalkCommand::Sweep(a) => super::sweep::run(*a),
        WalkCommand::SweepTask(a) => super::sweep::run_task_command(a),
        WalkCommand::Reflex(a) => super::reflex::run(a),
    }
}

fn load_model(a: &ModelArgs, timestep: Option<f64>) -> anyhow::Result<(GaitModel, PathBuf)> {
    let source = muscle_source(a.muscles.as_deref());
    let muscles = source
        .load()
        .with_context(|| format!("loading muscles {source}"))?;
    let path = a.model.clone().unwrap_or_else(default_model_path);
    let model =
        GaitModel::load_matching_contact(&path, &muscles, GaitOptions::default(), timestep)?;
    let shown = std::fs::canonicalize(&path).unwrap_or(path);
    Ok((model, shown))
}

/// Machine-readable summary of `walk simulate`.
#[derive(Debug, Serialize)]
struct SimulateSummary<'a> {
    excitations: String,
    model: String,
    timestep_s: f64,
    duration_s: f64,
    distance_m: f64,
    mean_speed_m_per_s: f64,
    metabolic_rate_w_per_kg: f64,
    metabolic_energy_j: f64,
    cost_of_transport_j_per_kg_m: Option<f64>,
    non_foot_ground_contact: bool,
    non_foot_contact: &'a Option<metab_gait::GroundTouch>,
    fell_at_s: Option<f64>,
    foot_events: metab_gait::FootEvents,
    foot_slip_m: f64,
    contact_work_j: f64,
    muscle_work_j: f64,
    /// Work of the passive joint moments (soft limits, damping, Riener & Edrich), J.
    passive_work_j: f64,
    /// Start and end of the stores a step can borrow from, J: skeleton kinetic +
    /// gravitational, joint limits + tendons, the ground under the feet.
    mechanical_energy_j: [f64; 2],
    elastic_energy_j: [f64; 2],
    ground_energy_j: [f64; 2],
    muscles: &'a [metab_gait::MuscleEnergyReport],
    final_state: &'a metab_gait::GaitState,
    /// Gait metrics of the first step against human walking (`null` if the run did not
    /// complete its first step; the reason goes to stderr).
    gait: Option<GaitMetrics>,
}

fn run_simulate(mut a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let mut out = std::io::stdout().lock();
    let params = StepParams::from_path(&a.excitations)?;
    // a step made for a named muscle set runs on it unless --muscles says otherwise
    if a.model.muscles.is_none() {
        a.model.muscles = params.muscles.as_ref().map(PathBuf::from);
    }
    // and on the body it names (`model`: a file of models/) unless --model says otherwise
    if a.model.model.is_none() {
        if let Some(name) = &params.model {
            a.model.model = Some(metab_gait::body_models::repository_model(name)?);
        }
    }
    let (model, path) = load_model(&a.model, a.timestep)?;
    // runs long by request say so, or are refused (issue #17, item 3)
    let duration = a.duration.unwrap_or(params.step_duration_s);
    let steps = duration / model.timestep();
    if steps > MAX_STEPS {
        anyhow::ensure!(
            a.long,
            "{duration} s at a {} s timestep is {steps:.3e} steps, more than the {MAX_STEPS:e} \
             walk simulate runs unasked (minutes to days of CPU): shorten --duration, lengthen \
             --timestep, or pass --long",
            model.timestep()
        );
        eprintln!(
            "walk simulate: {steps:.3e} steps ({duration} s at {} s); Ctrl-C stops it",
            model.timestep()
        );
    }
    let opts = SimOptions {
        duration_s: a.duration,
        stop_on_fall: !a.no_stop_on_fall,
        // the gait metrics need a trajectory (a run log records its own)
        record: Some(RecordOptions::default()),
        ..SimOptions::default()
    };
    let source = super::walk_log::ModelSource {
        model_path: a.model.model.clone().unwrap_or_else(default_model_path),
        muscles_path: muscles_file(a.model.muscles.as_deref()),
        timestep_s: a.timestep,
    };
    let log = super::walk_log::start_walk_simulate(
        &a.log,
        &a.excitations,
        &source,
        &model,
        &params,
        &opts,
    )?;
    let context = || format!("simulating {}", a.excitations.display());
    let o = match log {
        Some(log) => {
            let (o, written) = log.simulate(&model, &params, &opts).with_context(context)?;
            eprintln!("{}", super::walk_log::describe(&written));
            o
        }
        None => simulate(&model, &params, &opts).with_context(context)?,
    };
    let cot = o.cost_of_transport_j_per_kg_m;
    let gait = match gait_metrics(&model, params.step_duration_s, &o) {
        Ok(g) => Some(g),
        Err(e) => {
            eprintln!("metab: no gait metrics: {e}");
            None
        }
    };
    if a.model.json {
        let s = SimulateSummary {
            excitations: a.excitations.display().to_string(),
            model: path.display().to_string(),
            timestep_s: model.timestep(),
            duration_s: o.duration_s,
            distance_m: o.distance_m,
            mean_speed_m_per_s: o.mean_speed_m_per_s,
            metabolic_rate_w_per_kg: o.metabolic_rate_w_per_kg,
            metabolic_energy_j: o.metabolic_energy_j,
            cost_of_transport_j_per_kg_m: cot.is_finite().then_some(cot),
            non_foot_ground_contact: o.non_foot_contact.is_some(),
            non_foot_contact: &o.non_foot_contact,
            fell_at_s: o.fell_at_s,
            foot_events: o.foot_events,
            foot_slip_m: o.foot_slip_m,
            contact_work_j: o.contact_work_j,
            passive_work_j: o.passive_work_j,
            muscle_work_j: o.muscle_work_j,
            mechanical_energy_j: o.mechanical_energy_j,
            elastic_energy_j: o.elastic_energy_j,
            ground_energy_j: o.ground_energy_j,
            muscles: &o.muscles,
            final_state: &o.final_state,
            gait,
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&s)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        out,
        "walk simulate: {} on {} ({:.3} s simulated, dt {} ms, {} steps)",
        a.excitations.display(),
        path.display(),
        o.duration_s,
        model.timestep() * 1e3,
        o.steps
    )?;
    writeln!(out, "  distance (COM)           {:.3} m", o.distance_m)?;
    writeln!(
        out,
        "  mean speed               {:.3} m/s",
        o.mean_speed_m_per_s
    )?;
    writeln!(
            out,
        "  metabolic rate           {:.2} W/kg (whole body: 16 muscles + 1.2 W/kg non-muscle tissue, S = 1.5)",
        o.metabolic_rate_w_per_kg
    )?;
    if cot.is_finite() {
        writeln!(out, "  cost of transport        {cot:.2} J/(kg·m)")?;
    } else {
        writeln!(
            out,
            "  cost of transport        undefined (no forward distance)"
        )?;
    }
    match &o.non_foot_contact {
        Some(t) => writeln!(
            out,
            "  non-foot ground contact  yes: {} at {:.3} s",
            t.site, t.time_s
        )?,
        None => writeln!(out, "  non-foot ground contact  no")?,
    }
    match o.fell_at_s {
        Some(t) => writeln!(
            out,
            "  fell                     at {t:.3} s (hip below {:.2} m)",
            opts.fall_hip_height_m
        )?,
        None => writeln!(out, "  fell                     no")?,
    }
    let at = |t: Option<f64>| t.map_or("none".to_string(), |t| format!("{t:.3} s"));
    writeln!(
        out,
        "  foot events              right heel strike {}, left toe-off {}, left touchdown {} (first step)",
        at(o.foot_events.heel_strike_s),
        at(o.foot_events.liftoff_s),
        at(o.foot_events.touchdown_s)
    )?;
    writeln!(
        out,
        "  foot slip                {:.1} mm (loaded heel/toe points, summed)",
        o.foot_slip_m * 1e3
    )?;
    writeln!(
        out,
        "  work on the skeleton     muscles {:+.2} J, ground contact {:+.2} J",
        o.muscle_work_j, o.contact_work_j
    )?;
    let [d_kinetic, d_elastic, d_ground] = o.stored_energy_changes_j();
    writeln!(
        out,
        "  change of stores        kinetic + gravity {d_kinetic:+.2} J, joint limits + tendons {d_elastic:+.2} J, ground under the feet {d_ground:+.2} J",
    )?;
    writeln!(out, "  muscle energy (J): ")?;
    for m in &o.muscles {
        writeln!(
            out,
            "    {:<20} {:>8.2} J  ({:.1} W/kg of muscle)",
            m.name, m.energy.total_j, m.mean_rate_w_per_kg
        )?;
    }
    if let Some(g) = &gait {
        write!(out, "{g}")?;
    }
    Ok(ExitCode::SUCCESS)
}

fn run_calibrate(a: ModelArgs) -> anyhow::Result<ExitCode> {
    let mut out = std::io::stdout().lock();
    let (model, path) = load_model(&a, None)?;
    let set = muscle_source(a.muscles.as_deref()).to_string();
    let report = calibration_report(&model, &set)?;
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        writeln!(out, "model {}", path.display())?;
        write!(out, "{}", format_report(&report))?;
        writeln!(out)?;
        write!(out, "{}", format_table(&report.operating_ranges))?;
        let missed = report
            .operating_ranges
            .iter()
            .filter(|r| !r.meets_target())
            .count();
        writeln!(
            out,
            "target FISO >= {} somewhere in the cycle: {}",
            metab_gait::calibration::FISO_TARGET,
            if missed == 0 {
                "met by every muscle".to_string()
            } else {
                format!("missed by {missed}")
            }
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The most steps `metab walk simulate` runs without `--long`.
const MAX_STEPS: f64 = 1e7;
