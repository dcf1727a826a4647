//! `metab replay FILE`: re-simulate a logged walking run and check it bit for bit; export
//! its joint state as CSV or an OpenSim motion file.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use metab_runlog::compare::{first_divergence, Divergence, Fields};
use metab_runlog::export::{write_joint_csv, write_mot, write_to_file, MotColumn};
use metab_runlog::{LogRecord, RunLog, Topic};

use super::walk_log::{self, ModelSource, Records};

/// What `metab replay --help` says after the options.
const REPLAY_HELP: &str = "\
Re-simulates a run log of `metab walk simulate` (or `metab reproduce`) from its logged
model, step parameters and options, and compares every logged record with the replay
bit for bit: /joint_state, /muscles, /energy, /grf, /tf and /scene.

Prints the log's summary, what was recovered if the file is incomplete, the first
divergence (channel, record, time, field, both values) or \"bit-identical: N records\",
and the replayed run's numbers.

The model file must be the one the run used (its SHA-256 is in the log); the muscle
file too. `--allow-model-change` replays anyway.

Exit status: 0 bit-identical and complete; 1 a divergence, or an incomplete log (a
killed run: the recovered records are still compared and exported); 2 an error (not an
MCAP file, a log of another tool, missing channels, a changed model, unwritable --out).

--export mot writes the joint angles as an OpenSim motion file (degrees): pelvis_tx,
pelvis_ty (m) from root_x and the hip height root_z; pelvis_tilt from the trunk angle
(both + = backward lean; gait2d's trunk is pelvis and trunk in one); hip_flexion_r/l
(+ = flexion), knee_angle_r/l, ankle_angle_r/l (+ = dorsiflexion) unchanged, because
gait2d's signs are those of OpenSim's gait2392 / gait10dof18musc (knee flexion
negative). `--mot-convention rajagopal` flips the knee angles for models whose knee
flexion is positive (Rajagopal et al. 2016). pelvis_ty is gait2d's hip height (its pelvis
origin is the hip joint centre, about 7 cm below an OpenSim model's pelvis origin), so in
OpenSim the model sits that much low, feet below the floor; offset pelvis_ty to taste.";

/// Arguments of `metab replay` (the long help, [`REPLAY_HELP`], explains the output).
#[derive(Debug, Args)]
#[command(after_long_help = REPLAY_HELP)]
pub struct ReplayArgs {
    /// The run log (.mcap, or the .mcap.partial of a killed run).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Export the logged joint state: csv (t, qpos, qvel in SI units) or mot (OpenSim
    /// motion file of the joint angles). Repeatable.
    #[arg(long, value_enum, value_name = "FORMAT")]
    export: Vec<ExportFormat>,
    /// Folder for the exports [default: the log's folder]; files are named after the log.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// OpenSim model family of the .mot knee sign: gait2392 (knee flexion negative, as
    /// gait2d) or rajagopal (flexion positive).
    #[arg(long, value_enum, default_value_t = MotConvention::Gait2392)]
    mot_convention: MotConvention,
    /// Export only; do not re-simulate.
    #[arg(long)]
    no_replay: bool,
    /// Use this MJCF instead of the logged path (its hash is still checked).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Use this muscle file instead of the logged one (its hash is still checked).
    #[arg(long, value_name = "FILE")]
    muscles: Option<PathBuf>,
    /// Replay even if the model or muscle file differs from the one logged.
    #[arg(long)]
    allow_model_change: bool,
}

/// Export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExportFormat {
    /// CSV of t, qpos and qvel.
    Csv,
    /// OpenSim motion file of the joint angles.
    Mot,
}

/// Sign convention of the OpenSim knee angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MotConvention {
    /// gait2392, gait2354, gait10dof18musc: knee flexion negative (as gait2d).
    Gait2392,
    /// Rajagopal et al. 2016: knee flexion positive.
    Rajagopal,
}

/// The `.mot` columns for the gait2d joints (see [`ReplayArgs`]).
pub fn mot_columns(convention: MotConvention) -> Vec<MotColumn> {
    let knee = match convention {
        MotConvention::Gait2392 => 1.0,
        MotConvention::Rajagopal => -1.0,
    };
    let mut cols = vec![
        MotColumn::translation("root_x", "pelvis_tx"),
        MotColumn::translation("root_z", "pelvis_ty"),
        MotColumn::angle("trunk", "pelvis_tilt"),
    ];
    for s in ["r", "l"] {
        cols.push(MotColumn::angle(
            &format!("hip_{s}"),
            &format!("hip_flexion_{s}"),
        ));
        cols.push(MotColumn::angle(&format!("knee_{s}"), &format!("knee_angle_{s}")).scaled(knee));
        cols.push(MotColumn::angle(
            &format!("ankle_{s}"),
            &format!("ankle_angle_{s}"),
        ));
    }
    cols
}

/// Checks that `dir` is a folder a file can be created in.
///
/// # Errors
/// A missing or unwritable folder.
pub fn check_writable_dir(dir: &Path) -> anyhow::Result<()> {
    if !dir.is_dir() {
        bail!(
            "output folder {} does not exist or is not a folder",
            dir.display()
        );
    }
    let probe = dir.join(format!(".metab-write-check-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The log's file name without `.mcap` (and `.partial`).
pub fn log_stem(path: &Path) -> String {
    let name = path
        .file_name()
        .map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    let name = name.strip_suffix(".partial").unwrap_or(&name);
    name.strip_suffix(".mcap").unwrap_or(name).to_owned()
}

/// Runs `metab replay`.
///
/// # Errors
/// See the exit statuses in [`ReplayArgs`].
pub fn run(a: ReplayArgs) -> anyhow::Result<ExitCode> {
    let out_dir = match &a.out {
        Some(d) => d.clone(),
        None => match a.file.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        },
    };
    if !a.export.is_empty() {
        check_writable_dir(&out_dir)?;
    }
    let log =
        RunLog::open(&a.file).with_context(|| format!("cannot replay {}", a.file.display()))?;
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{log}")?;
    if !log.recovery.complete {
        let r = &log.recovery;
        writeln!(
            stdout,
            "recovered: the log is incomplete ({}); its {} messages in the first {} of {} \
             bytes are used, the rest of the run is lost",
            r.reason.as_deref().unwrap_or("reason unknown"),
            r.messages_recovered,
            r.bytes_read,
            r.file_len
        )?;
    }
    log.require(&[Topic::JointState]).with_context(|| {
        format!(
            "{} holds no simulated state to replay or export",
            a.file.display()
        )
    })?;

    let stem = log_stem(&a.file);
    for f in &a.export {
        let path = match f {
            ExportFormat::Csv => out_dir.join(format!("{stem}.csv")),
            ExportFormat::Mot => out_dir.join(format!("{stem}.mot")),
        };
        match f {
            ExportFormat::Csv => write_to_file(&path, &[&log.path], |w| write_joint_csv(&log, w)),
            ExportFormat::Mot => write_to_file(&path, &[&log.path], |w| {
                write_mot(&log, &stem, &mot_columns(a.mot_convention), w)
            }),
        }
        .with_context(|| format!("cannot export {}", path.display()))?;
        writeln!(stdout, "wrote {}", path.display())?;
    }
    if a.no_replay {
        return Ok(if log.recovery.complete {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        });
    }

    let config = walk_log::walk_config(&log)?;
    let source = ModelSource {
        model_path: a
            .model
            .clone()
            .unwrap_or_else(|| PathBuf::from(&config.model_path)),
        muscles_path: a
            .muscles
            .clone()
            .or_else(|| config.muscles_path.as_ref().map(PathBuf::from)),
        timestep_s: config.timestep_override.then_some(config.timestep_s),
    };
    check_inputs(&log, &config, &source, a.allow_model_change)?;
    let model = source.load()?;
    if model.timestep().to_bits() != config.timestep_s.to_bits() && !a.allow_model_change {
        bail!(
            "the model's time step is {} s but the run used {} s; pass --allow-model-change \
             to replay anyway",
            model.timestep(),
            config.timestep_s
        );
    }
    let sampling = log.metadata.sampling;
    let opts = walk_log::recording(&config.sim_options, &sampling);
    let outcome = metab_gait::simulate(&model, &config.step_params, &opts)
        .context("re-simulating the logged run")?;
    let replayed = Records::of_outcome(&model, &outcome, &sampling)?;
    let logged = Records::of_log(&log);
    let report = compare(&logged, &replayed, log.recovery.complete);
    write!(stdout, "{}", report.text)?;
    writeln!(
        stdout,
        "replayed run: {:.3} s, distance {:.3} m, speed {:.3} m/s, metabolic rate {:.3} W/kg, \
         cost of transport {}, non-foot contact {}, fell {}",
        outcome.duration_s,
        outcome.distance_m,
        outcome.mean_speed_m_per_s,
        outcome.metabolic_rate_w_per_kg,
        if outcome.cost_of_transport_j_per_kg_m.is_finite() {
            format!("{:.3} J/(kg·m)", outcome.cost_of_transport_j_per_kg_m)
        } else {
            "undefined".into()
        },
        outcome
            .non_foot_contact
            .as_ref()
            .map_or("no".into(), |c| format!("{} at {:.3} s", c.site, c.time_s)),
        outcome
            .fell_at_s
            .map_or("no".into(), |t| format!("at {t:.3} s")),
    )?;
    Ok(if report.identical && log.recovery.complete {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Refuses a replay whose model or muscle file is not the logged one.
fn check_inputs(
    log: &RunLog,
    config: &walk_log::WalkConfig,
    source: &ModelSource,
    allow: bool,
) -> anyhow::Result<()> {
    let (model_sha, muscles_sha) = source.hashes().with_context(|| {
        format!(
            "cannot read the model files of {} (moved? give --model / --muscles)",
            log.path.display()
        )
    })?;
    let mut changed = Vec::new();
    if model_sha != log.metadata.model_sha256 {
        changed.push(format!(
            "model {} has sha256 {model_sha}, the log {}",
            source.model_path.display(),
            log.metadata.model_sha256
        ));
    }
    if muscles_sha != config.muscles_sha256 {
        changed.push(format!(
            "muscles {} have sha256 {muscles_sha}, the log {}",
            source
                .muscles_path
                .as_ref()
                .map_or("(shipped)".into(), |p| p.display().to_string()),
            config.muscles_sha256
        ));
    }
    if changed.is_empty() {
        return Ok(());
    }
    if allow {
        eprintln!(
            "metab: warning: replaying with changed inputs ({}); a divergence is expected",
            changed.join("; ")
        );
        return Ok(());
    }
    bail!(
        "the run's inputs have changed since it was logged: {}. Pass --allow-model-change to \
         replay anyway",
        changed.join("; ")
    )
}

/// The outcome of comparing a log with its replay.
pub struct Comparison {
    /// No divergence on any channel (over the compared records).
    pub identical: bool,
    /// The report lines.
    pub text: String,
}

/// Compares every channel; for an incomplete log only the recovered records (the replay
/// is cut to the logged length).
pub fn compare(logged: &Records, replayed: &Records, complete: bool) -> Comparison {
    /// One channel's record count and first divergence with its time (for ordering).
    type Line = (Topic, usize, Option<(f64, String)>);
    fn channel<R: Fields>(logged: &[R], replayed: &[R], complete: bool, lines: &mut Vec<Line>) {
        let replayed = if complete {
            replayed
        } else {
            &replayed[..replayed.len().min(logged.len())]
        };
        let d = first_divergence(logged, replayed).map(|d| {
            let t = match &d {
                Divergence::Value { t, .. } => *t,
                Divergence::Names { index, .. } => logged[*index].time_s().unwrap_or(f64::NAN),
                Divergence::Length { .. } => f64::INFINITY,
            };
            (t, d.to_string())
        });
        lines.push((R::TOPIC, logged.len(), d));
    }
    let mut lines = Vec::new();
    channel(
        &logged.joint_states,
        &replayed.joint_states,
        complete,
        &mut lines,
    );
    channel(&logged.muscles, &replayed.muscles, complete, &mut lines);
    channel(&logged.energy, &replayed.energy, complete, &mut lines);
    channel(&logged.grf, &replayed.grf, complete, &mut lines);
    channel(
        &logged.transforms,
        &replayed.transforms,
        complete,
        &mut lines,
    );
    // Scenes are compared as the JSON they are logged as (non-finite numbers are written
    // as 0 on the Foxglove channels).
    let n = if complete {
        replayed.scenes.len()
    } else {
        replayed.scenes.len().min(logged.scenes.len())
    };
    let json = |s: &metab_runlog::foxglove::SceneUpdate| serde_json::to_string(s).ok();
    let scene_d = logged
        .scenes
        .iter()
        .zip(&replayed.scenes[..n])
        .position(|(a, b)| json(a) != json(b))
        .map(|k| {
            let t = logged.scenes[k].time_s().unwrap_or(f64::NAN);
            (
                t,
                format!("{} record {k} (t = {t} s): the scene differs", Topic::Scene),
            )
        })
        .or_else(|| {
            (logged.scenes.len() != n).then(|| {
                let msg = format!(
                    "{}: the log has {} records but the replay has {n}",
                    Topic::Scene,
                    logged.scenes.len()
                );
                (f64::INFINITY, msg)
            })
        });
    lines.push((Topic::Scene, logged.scenes.len(), scene_d));

    let records: usize = lines.iter().map(|l| l.1).sum();
    // The earliest divergence in simulated time (NaN times last).
    let first = lines
        .iter()
        .filter_map(|l| l.2.clone())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, d)| d);
    let mut text = String::new();
    for (topic, n, d) in &lines {
        let _ = writeln!(
            text,
            "  {:<13} {:>7} records  {}",
            topic.name(),
            n,
            if d.is_some() { "DIFFER" } else { "identical" }
        );
    }
    match &first {
        Some(d) => {
            let _ = writeln!(text, "replay diverges: first divergence {d}");
        }
        None if complete => {
            let _ = writeln!(text, "bit-identical: {records} records");
        }
        None => {
            let _ = writeln!(
                text,
                "bit-identical: {records} recovered records (the log is incomplete, so the \
                 rest of the run is not checked)"
            );
        }
    }
    Comparison {
        identical: first.is_none(),
        text,
    }
}
