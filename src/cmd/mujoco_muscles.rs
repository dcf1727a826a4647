//! `metab mujoco-muscles`: run a model whose actuators are MuJoCo `<muscle>`s under an
//! excitation schedule and print each muscle's metabolic energy.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use clap::{Args, ValueEnum};
use metab_energy::{Bhargava04Shortening, EnergyModel, Smoothing};
use metab_mujoco_muscles::{ControlSchedule, EnergyMeter, MuscleFile, MuscleSet, VmaxBasis};
use mujoco22::{Data, Model};

/// Simulates MODEL.xml with the controls of a CSV file and prints the energy summary of its
/// MuJoCo `<muscle>` actuators (UMB03 by default): per muscle the activation, maintenance,
/// shortening/lengthening heat and work in J, total energy and mean power.
///
/// The controls file has a header `t,<actuator>,...` and one row per time (s); values are
/// interpolated linearly and held after the last row, which ends the run unless
/// --duration says otherwise. Fibre types and masses come from --muscles (TOML: see
/// crates/mujoco-muscles); without it every muscle gets 50 % FT and a mass from
/// σ = 0.25 MPa, with a warning.
///
/// Example:
///   metab mujoco-muscles crates/mujoco-muscles/models/arm.xml \
///       --ctrl crates/mujoco-muscles/models/arm-ctrl.csv \
///       --muscles crates/mujoco-muscles/models/arm-muscles.toml
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct MujocoMusclesArgs {
    /// MJCF model with MuJoCo <muscle> actuators.
    model: PathBuf,
    /// Controls: CSV with a `t` column and one column per actuator.
    #[arg(long, value_name = "FILE")]
    ctrl: PathBuf,
    /// Per-actuator fibre types and masses (TOML).
    #[arg(long, value_name = "FILE")]
    muscles: Option<PathBuf>,
    /// Energy model (default: the file's [energy] model, else umb03).
    #[arg(long, value_enum)]
    energy_model: Option<ModelArg>,
    /// How MuJoCo's vmax relates to the energy model's ṼMAX (default: the file's, else
    /// muscle-model).
    #[arg(long, value_enum)]
    vmax_basis: Option<BasisArg>,
    /// Aerobic factor S (default: the file's, else 1.5).
    #[arg(long)]
    aerobic_factor: Option<f64>,
    /// Evaluate the model's C¹ smooth form with tanh sharpness B.
    #[arg(long, value_name = "B")]
    smooth: Option<f64>,
    /// Simulated time, s (default: the last row of the controls).
    #[arg(long)]
    duration: Option<f64>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Allow a run of more than 10^6 steps (refused otherwise; at most 10^9); its step count
    /// is printed first.
    #[arg(long)]
    long: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModelArg {
    Umb03,
    Umb10,
    Uchida16,
    Bhargava04,
    /// BHARGAVA04 with force-dependent shortening heat.
    Bhargava04ForceDependent,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum BasisArg {
    /// ṼMAX_FT = each muscle's MuJoCo vmax.
    MuscleModel,
    /// ṼMAX_FT = 12 LCEOPT/s (UMB03's), MuJoCo's vmax ignored.
    Umb03,
}

/// Runs `metab mujoco-muscles`.
pub fn run(args: MujocoMusclesArgs) -> anyhow::Result<ExitCode> {
    let model = Arc::new(
        Model::from_xml_file(&args.model)
            .with_context(|| format!("cannot load {}", args.model.display()))?,
    );
    let mut file = match &args.muscles {
        Some(path) => MuscleFile::from_path(path)?,
        None => MuscleFile::defaults(),
    };
    if let Some(m) = args.energy_model {
        file.energy.model = match m {
            ModelArg::Umb03 => EnergyModel::Umb03,
            ModelArg::Umb10 => EnergyModel::Umb10,
            ModelArg::Uchida16 => EnergyModel::Uchida16,
            ModelArg::Bhargava04 => EnergyModel::BHARGAVA04,
            ModelArg::Bhargava04ForceDependent => EnergyModel::Bhargava04 {
                shortening: Bhargava04Shortening::ForceDependent,
            },
        };
    }
    if let Some(b) = args.vmax_basis {
        file.adapter.vmax_basis = match b {
            BasisArg::MuscleModel => VmaxBasis::MuscleModel,
            BasisArg::Umb03 => VmaxBasis::Umb03,
        };
    }
    if let Some(s) = args.aerobic_factor {
        file.energy.aerobic_factor = s;
    }
    if let Some(b) = args.smooth {
        file.energy.smoothing = Some(Smoothing::new(b));
    }
    file.energy
        .validate()
        .context("invalid command-line option")?;
    let set = MuscleSet::new(&model, &file)?;
    for w in set.warnings() {
        eprintln!("metab mujoco-muscles: warning: {w}");
    }
    let schedule = ControlSchedule::from_path(&args.ctrl, &model)?;
    let duration = match args.duration {
        Some(d) => {
            anyhow::ensure!(
                d.is_finite() && d > 0.0,
                "--duration must be > 0 s, got {d}"
            );
            d
        }
        None => {
            let end = schedule.end_time();
            anyhow::ensure!(
                end.is_finite() && end > 0.0,
                "the control CSV {} ends at {end} s: its last time must be > 0 s (or give \
                 --duration)",
                args.ctrl.display()
            );
            end
        }
    };
    let dt = model.timestep();
    anyhow::ensure!(
        dt.is_finite() && dt > 0.0,
        "the model's timestep must be > 0 s, got {dt}"
    );
    let steps = (duration / dt).round().max(1.0);
    anyhow::ensure!(
        steps <= MAX_STEPS,
        "{duration} s at a {dt} s timestep is {steps:.3e} steps, more than the {MAX_STEPS:e} \
         this command runs: shorten --duration (or the control CSV)"
    );
    if steps > MAX_UNASKED_STEPS {
        anyhow::ensure!(
            args.long,
            "{duration} s at a {dt} s timestep is {steps:.3e} steps, more than the \
             {MAX_UNASKED_STEPS:e} mujoco-muscles runs unasked: shorten --duration (or the \
             control CSV), or pass --long"
        );
        eprintln!("mujoco-muscles: {steps:.3e} steps ({duration} s at {dt} s); Ctrl-C stops it");
    }
    let steps = steps as u64;
    let mut meter = EnergyMeter::new(set);
    let mut data = Data::new(&model)?;
    for _ in 0..steps {
        schedule.apply(data.time(), data.ctrl_mut());
        meter.step(&mut data)?;
    }
    let summary = meter.summary();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("{summary}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The most steps one `metab mujoco-muscles` run takes (10^9: hours of CPU); more is refused
/// rather than left running (issue #17, item 3).
const MAX_STEPS: f64 = 1e9;

/// The most steps a run takes without `--long` (10^6: seconds on the shipped arm model; a
/// mutated control CSV ending at a huge time ran past the fuzz harness's 10 s limit).
const MAX_UNASKED_STEPS: f64 = 1e6;
