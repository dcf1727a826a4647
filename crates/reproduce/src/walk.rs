//! The walking rows of the report: one step simulated from the shipped optimised gait
//! (`models/walk-1.2.json`) beside UMB03's "Locomotion" numbers, optionally with its run
//! log ([`walking_step`]); that step's gait against people's ([`gait_section`]); and the
//! shipped cost-of-transport-vs-step-time curve ([`step_time_curve`]).
//!
//! ```no_run
//! let (section, walking) =
//!     metab_reproduce::walk::walking_step(&metab_reproduce::walk::shipped_gait(), None, None, None)?;
//! println!("{} rows; {:?} W/kg", section.rows.len(),
//!     walking.outcome.map(|o| o.metabolic_rate_w_per_kg));
//! # Ok::<(), metab_reproduce::ReproduceError>(())
//! ```

use std::path::{Path, PathBuf};

use metab_gait::{simulate, Outcome, SimOptions, StepParams};
use metab_optimise::problem::Periodicity;
use metab_runlog::WriteSummary;
use metab_walk_log::ModelSource;
use serde::Serialize;

use crate::plot::{Figure, Plot, Style};
use crate::report::{Band, Row, Section};
use crate::ReproduceError;

/// The default gait file, as a path.
pub fn shipped_gait() -> PathBuf {
    metab_gait::data::model_file("walk-1.2.json")
}

/// The shipped step-time curve file, as a path.
pub fn shipped_step_time_curve() -> PathBuf {
    metab_gait::data::model_file("step-time-curve.json")
}

/// The shipped speed sweep folder, as a path.
pub fn shipped_sweep() -> PathBuf {
    metab_gait::data::model_file("sweep-1")
}

/// Section id of the walking rows.
pub const SECTION_ID: &str = "walk";

/// What the walking experiment found (the `walking` object of `reproduce.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Walking {
    /// The step-parameter file.
    pub gait: String,
    /// Whether the file exists (`false`: no optimised gait is shipped yet, no rows).
    pub shipped: bool,
    /// SHA-256 of the file.
    pub sha256: Option<String>,
    /// The simulation's summary (without the trajectory).
    pub outcome: Option<Outcome>,
    /// Periodicity of the step (end state against the mirrored start, the optimiser's
    /// measure).
    pub periodicity: Option<Periodicity>,
    /// The run log, if one was written.
    pub log: Option<String>,
    /// The plots drawn from the run log (the library draws none; the CLI adds its own).
    pub plots: Vec<String>,
    /// The step's gait metrics (against people in the `walk-gait` section).
    pub gait_metrics: Option<metab_gait::metrics::GaitMetrics>,
    /// What the run log writer wrote, if a log was written.
    #[serde(skip)]
    pub log_written: Option<WriteSummary>,
}

/// The muscle file of a `--muscles NAME|FILE`-style name (`None`: the shipped set).
fn muscles_file(name: Option<&str>) -> Option<PathBuf> {
    name.map_or_else(
        || metab_gait::muscle_sets::MuscleSource::Named(Default::default()),
        metab_gait::muscle_sets::MuscleSource::parse,
    )
    .file()
}

/// Runs the walking experiment: simulates one step of `gait` (if it exists) on the body
/// the gait file names with the muscles of `muscles` (default: the gait file's own set),
/// writing its run log to `log_dir/<gait stem>.mcap` if `log_dir` is given (recording
/// `git_commit`).
///
/// # Errors
/// An unreadable gait file, a failed simulation, a log that cannot be written.
pub fn walking_step(
    gait: &Path,
    muscles: Option<&Path>,
    log_dir: Option<&Path>,
    git_commit: Option<String>,
) -> Result<(Section, Walking), ReproduceError> {
    let mut walking = Walking {
        gait: gait.display().to_string(),
        shipped: gait.exists(),
        sha256: None,
        outcome: None,
        periodicity: None,
        log: None,
        plots: Vec::new(),
        gait_metrics: None,
        log_written: None,
    };
    if !walking.shipped {
        let section = Section {
            id: SECTION_ID.into(),
            title: "Locomotion: one walking step at 1.2 m/s (UMB03 \"Locomotion\")".into(),
            protocol: format!(
                "No optimised gait is shipped yet ({} does not exist; `metab walk optimise` \
                 writes one), so there is nothing to report: whole-body metabolic rate \
                 (paper 4.4 W/kg, humans 4.0-4.3 W/kg), speed, cost of transport, \
                 periodicity and non-foot contact are not measured.",
                gait.display()
            ),
            rows: Vec::new(),
            notes: Vec::new(),
        };
        return Ok((section, walking));
    }
    let walk_err = |source| ReproduceError::Walk {
        gait: gait.to_owned(),
        source,
    };
    walking.sha256 = Some(metab_runlog::sha256_file(gait)?);
    let params = StepParams::from_path(gait).map_err(walk_err)?;
    // the gait's own muscle set (`muscles` in the file) unless the caller gives one
    let muscles_path = match muscles {
        Some(m) => Some(m.to_owned()),
        None => muscles_file(params.muscles.as_deref()),
    };
    // and its own body (`model` in the file: a file of models/)
    let model_path =
        metab_gait::body_models::step_body(params.model.as_deref()).map_err(walk_err)?;
    let source = ModelSource {
        model_path,
        muscles_path,
        ..ModelSource::shipped()
    };
    let model = source.load()?;
    // One step, the paper's protocol; a fall stops it (and is reported). Recorded: the gait
    // metrics need the trajectory (a run log records its own).
    let opts = SimOptions {
        record: Some(metab_gait::params::RecordOptions::default()),
        ..SimOptions::default()
    };
    let outcome = match log_dir {
        Some(dir) => {
            let stem = gait
                .file_stem()
                .map_or_else(|| "walk".into(), |s| s.to_string_lossy().into_owned());
            let path = dir.join(format!("{stem}.mcap"));
            let (o, written) = metab_walk_log::simulate_and_log(
                &path,
                &source,
                &model,
                &params,
                &opts,
                Some(gait),
                git_commit,
            )?;
            walking.log = Some(written.path.display().to_string());
            walking.log_written = Some(written);
            o
        }
        None => simulate(&model, &params, &opts).map_err(walk_err)?,
    };
    let periodicity =
        metab_optimise::problem::periodicity(&outcome.initial_state, &outcome.final_state);
    walking.gait_metrics =
        metab_gait::metrics::gait_metrics(&model, params.step_duration_s, &outcome).ok();
    let muscles_name = match muscles {
        Some(m) => m.display().to_string(),
        None => params.muscles.clone().unwrap_or_else(|| "shipped".into()),
    };
    // where the step time came from, when the gait's provenance says (ship example)
    let step_time_source = std::fs::read_to_string(gait.with_extension("provenance.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["step_time"]["source"].as_str().map(str::to_string));
    let section = section(
        gait,
        walking.sha256.as_deref(),
        &model,
        &muscles_name,
        step_time_source.as_deref(),
        &outcome,
        &periodicity,
    );
    walking.periodicity = Some(periodicity);
    walking.outcome = Some(Outcome {
        trajectory: None,
        ..outcome
    });
    Ok((section, walking))
}

fn section(
    gait: &Path,
    sha: Option<&str>,
    model: &metab_gait::GaitModel,
    muscles: &str,
    step_time_source: Option<&str>,
    o: &Outcome,
    p: &Periodicity,
) -> Section {
    let e = "Walking, one step";
    let cot = o.cost_of_transport_j_per_kg_m;
    use metab_gait::physics::PhysicsModel as _;
    let body = std::path::Path::new(model.physics().origin())
        .file_name()
        .map_or_else(|| "?".into(), |f| f.to_string_lossy().into_owned());
    let coupled = model.options().passive.coupled;
    let passive = if coupled == [false; 3] {
        "soft range limits only".to_string()
    } else {
        let joints: Vec<&str> = ["hip", "knee", "ankle"]
            .iter()
            .zip(coupled)
            .filter_map(|(j, on)| on.then_some(*j))
            .collect();
        format!(
            "soft range limits + Riener & Edrich (1999) at the {}",
            joints.join(", ")
        )
    };
    let rows = vec![
        Row::info(
            e,
            "whole-body metabolic rate, S = 1.5",
            "4.4",
            "4.0 to 4.3 (humans at 1.2 m/s)",
            o.metabolic_rate_w_per_kg,
            "W/kg",
        )
        .target(Band::new(4.0, 4.6)),
        Row::info(
            e,
            "mean speed (centre of mass)",
            "1.2",
            "1.2",
            o.mean_speed_m_per_s,
            "m/s",
        )
        .target(Band::around(1.2, 0.05)),
        Row::info(
            e,
            "cost of transport",
            "3.7 (4.4 W/kg at 1.2 m/s)",
            "3.3 to 3.6 (4.0-4.3 W/kg at 1.2 m/s)",
            if cot.is_finite() { cot } else { f64::NAN },
            "J/(kg·m)",
        ),
        Row::info(
            e,
            "periodicity error, scaled (metab-optimise's bar: at most 1)",
            "periodic (bilateral symmetry)",
            "-",
            p.scaled_ms,
            "",
        )
        .target(Band::new(0.0, 1.0)),
        Row::info(
            e,
            "periodicity: trunk and joint angles, end vs mirrored start (RMS)",
            "periodic (bilateral symmetry)",
            "-",
            p.angle_rms_deg,
            "deg",
        ),
        Row::info(
            e,
            "periodicity: angular velocities, end vs mirrored start (RMS)",
            "periodic (bilateral symmetry)",
            "-",
            p.angular_velocity_rms_deg_s,
            "deg/s",
        ),
        Row::info(
            e,
            "non-foot ground contact or fall (1 = yes)",
            "none",
            "none",
            if o.clean() { 0.0 } else { 1.0 },
            "",
        )
        .target(Band::new(0.0, 0.0)),
    ];
    Section {
        id: SECTION_ID.into(),
        title: "Locomotion: one walking step at 1.2 m/s (UMB03 \"Locomotion\")".into(),
        protocol: format!(
            "One step (right heel strike to left heel strike, {:.3} s) of the gait {} \
             (sha256 {}) on the gait2d model {} (MuJoCo 2.2.2, dt {} ms, explicit heel/toe \
             contact; passive joint moments: {}; muscles: {}); whole body = 16 muscles (UMB03, S = 1.5) + 1.2 W/kg of non-muscle \
             tissue, over {:.1} kg of body mass; speed and cost of transport per metre of \
             centre-of-mass travel.{}{}{}",
            o.duration_s,
            gait.display(),
            sha.unwrap_or("?"),
            body,
            model.timestep() * 1e3,
            passive,
            muscles,
            model.body_mass_kg(),
            o.fell_at_s
                .map_or(String::new(), |t| format!(" The model fell at {t:.3} s.")),
            o.non_foot_contact
                .as_ref()
                .map_or(String::new(), |c| format!(
                    " Non-foot contact: {} at {:.3} s.",
                    c.site, c.time_s
                )),
            step_time_source.map_or(String::new(), |s| format!(" Step time: {s}.")),
        ),
        rows,
        notes: Vec::new(),
    }
}

/// Section id of the gait-against-people rows.
pub const GAIT_SECTION_ID: &str = "walk-gait";

/// The shipped step, measured as a biomechanist would: its gait metrics
/// ([`metab_gait::metrics`]) against people's bands at 1.2 m/s (the targets of issue 14,
/// from `shared/reference/human-gait/` and Winter 1991).
pub fn gait_section(g: &metab_gait::metrics::GaitMetrics) -> Section {
    let e = "Walking, gait vs people";
    let mut rows = vec![
        Row::info(e, "step time", "-", "0.50-0.62 s", g.step_duration_s, "s")
            .target(Band::new(0.50, 0.62)),
        Row::info(
            e,
            "step length (heel to heel)",
            "-",
            "0.60-0.75 m",
            g.step_length_m,
            "m",
        )
        .target(Band::new(0.60, 0.75)),
        Row::info(
            e,
            "double support per step",
            "-",
            "0.06-0.15 s",
            g.double_support_s,
            "s",
        )
        .target(Band::new(0.06, 0.15)),
        Row::info(
            e,
            "swing knee flexion peak",
            "-",
            "55-72 deg (Winter 65)",
            g.swing_knee_peak_deg,
            "deg",
        )
        .target(Band::new(55.0, 72.0)),
        Row::info(
            e,
            "hip flexion peak",
            "-",
            "15-30 deg (Winter 22)",
            g.hip_flexion_peak_deg,
            "deg",
        )
        .target(Band::new(15.0, 30.0)),
        Row::info(
            e,
            "hip extension peak",
            "-",
            "-18 to -5 deg",
            g.hip_extension_peak_deg,
            "deg",
        )
        .target(Band::new(-18.0, -5.0)),
        Row::info(
            e,
            "ankle plantarflexion peak",
            "-",
            "about -20 deg (Winter)",
            g.ankle_plantarflexion_peak_deg,
            "deg",
        ),
    ];
    for (name, fit, rms_max) in [
        ("hip", &g.winter.hip, 8.0),
        ("knee", &g.winter.knee, 10.0),
        ("ankle", &g.winter.ankle, 8.0),
    ] {
        let r_min = if name == "ankle" { 0.70 } else { 0.90 };
        rows.push(
            Row::info(
                e,
                format!("{name} angle vs Winter's mean: r"),
                "-",
                format!(">= {r_min:.2}"),
                fit.r,
                "",
            )
            .target(Band::new(r_min, 1.0)),
        );
        rows.push(
            Row::info(
                e,
                format!("{name} angle vs Winter's mean: RMS"),
                "-",
                format!("<= {rms_max:.0} deg"),
                fit.rms_deg,
                "deg",
            )
            .target(Band::new(0.0, rms_max)),
        );
    }
    if let Some(grf) = &g.grf {
        rows.push(
            Row::info(
                e,
                "vertical GRF, first peak",
                "-",
                "1.0-1.3 BW",
                grf.first_peak_bw,
                "BW",
            )
            .target(Band::new(1.0, 1.3)),
        );
        rows.push(
            Row::info(
                e,
                "vertical GRF, mid-stance minimum",
                "-",
                "<= 0.9 BW",
                grf.midstance_min_bw,
                "BW",
            )
            .target(Band::new(0.0, 0.9)),
        );
        rows.push(Row::info(
            e,
            "vertical GRF, second peak",
            "-",
            "1.0-1.3 BW",
            grf.second_peak_bw,
            "BW",
        ));
    }
    let active = g
        .muscle_groups
        .iter()
        .filter(|m| m.peak_act >= 0.05 && m.peak_near_window)
        .count();
    rows.push(
        Row::info(
            e,
            "muscle groups active (peak ACT >= 0.05) near their EMG window",
            "-",
            "8 of 8 (Perry)",
            active as f64,
            "of 8",
        )
        .target(Band::new(7.0, 8.0)),
    );
    Section {
        id: GAIT_SECTION_ID.into(),
        title: "Walking: the shipped step against people's gait at 1.2 m/s".into(),
        protocol: format!(
            "The first step of the shipped gait as one right-leg cycle (bilateral symmetry), \
             {} samples; definitions in metab_gait::metrics. Bands: shared/reference/human-gait \
             (gait-temporal, normal-gait-peaks), Winter (1991), Perry (1992).",
            g.samples
        ),
        rows,
        notes: Vec::new(),
    }
}

/// One point of the shipped curve (the fields the report reads).
#[derive(Debug, Clone, serde::Deserialize)]
pub struct CurvePoint {
    /// Prescribed step time, s.
    pub step_time_s: f64,
    /// Cost of transport of the best step found at it, J/(kg·m).
    pub cost_of_transport_j_per_kg_m: f64,
    /// Whether it fell.
    pub fell: bool,
}

/// The shipped curve file.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct Curve {
    /// The points, by step time.
    pub points: Vec<CurvePoint>,
}

/// People's step time at 1.2 m/s used for the curve's target band, s.
pub const HUMAN_STEP_TIME_BAND_S: [f64; 2] = [0.50, 0.62];

/// The cost-of-transport-vs-step-time rows and figure from `path` (none if it is absent).
///
/// # Errors
/// [`ReproduceError::Data`]: a file that exists but does not parse, or holds no point
/// that walked.
pub fn step_time_curve(path: &Path) -> Result<Option<(Section, Figure)>, ReproduceError> {
    if !path.exists() {
        return Ok(None);
    }
    let data_err = |message: String| ReproduceError::Data {
        path: path.to_owned(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| data_err(e.to_string()))?;
    let curve: Curve = serde_json::from_str(&text).map_err(|e| data_err(e.to_string()))?;
    let walked: Vec<&CurvePoint> = curve
        .points
        .iter()
        .filter(|p| !p.fell && p.cost_of_transport_j_per_kg_m.is_finite())
        .collect();
    let best = walked
        .iter()
        .min_by(|a, b| {
            a.cost_of_transport_j_per_kg_m
                .total_cmp(&b.cost_of_transport_j_per_kg_m)
        })
        .ok_or_else(|| data_err("no point that walked".into()))?;
    let e = "CoT vs prescribed step time";
    let mut rows: Vec<Row> = walked
        .iter()
        .map(|p| {
            Row::info(
                e,
                format!("cost of transport at a {:.2} s step", p.step_time_s),
                "-",
                "-",
                p.cost_of_transport_j_per_kg_m,
                "J/(kg·m)",
            )
        })
        .collect();
    let [lo, hi] = HUMAN_STEP_TIME_BAND_S;
    rows.push(
        Row::info(
            e,
            "step time of the lowest cost of transport",
            "people walk at their cheapest cadence",
            format!("{lo:.2}-{hi:.2} s (people at 1.2 m/s)"),
            best.step_time_s,
            "s",
        )
        .target(Band::new(lo, hi)),
    );
    let (xs, ys): (Vec<f64>, Vec<f64>) = walked
        .iter()
        .map(|p| (p.step_time_s, p.cost_of_transport_j_per_kg_m))
        .unzip();
    let ymax = ys.iter().copied().fold(0.0, f64::max) * 1.05;
    let plot = Plot::new(
        "cost of transport against prescribed step time, 1.2 m/s",
        "step time (s)",
        "cost of transport (J/(kg·m))",
    )
    .series("best step found at each step time", &xs, &ys)
    .styled(
        "people's step time at 1.2 m/s",
        &[lo, lo, hi, hi],
        &[0.0, ymax, ymax, 0.0],
        Style::Dashed,
    )
    .size(640.0, 420.0);
    let fig = Figure::new("Cost of transport vs step time", 1).plot(plot);
    let section = Section {
        id: "walk-step-time".into(),
        title: "Walking: cost of transport against prescribed step time".into(),
        protocol: format!(
            "One scripts/search-walk per step time (seed, budgets and muscles the same; stages 2 and 3 \
             holds the step time to [T, T + 0.002] s), read from {}. One seed per step time: \
             the curve is each search's best, not a proven minimum.",
            path.display()
        ),
        rows,
        notes: Vec::new(),
    };
    Ok(Some((section, fig)))
}
