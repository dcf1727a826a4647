//! The walking rows of `metab reproduce`: one step simulated from the shipped optimised
//! gait (`models/walk-1.2.json`) beside UMB03's "Locomotion" numbers, its run log and its
//! plots; and `report.md`, the whole report as markdown.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use metab_gait::{simulate, Outcome, SimOptions, StepParams};
use metab_reproduce::report::{fmt_num, Band, Report, Row, Section};
use serde::Serialize;

use super::walk_log::{self, ModelSource};

/// The shipped optimised gait at 1.2 m/s (written by `metab walk optimise`).
pub const SHIPPED_GAIT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-1.2.json");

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
    pub periodicity: Option<metab_optimise::problem::Periodicity>,
    /// The run log, if one was written.
    pub log: Option<String>,
    /// The plots, if written.
    pub plots: Vec<String>,
}

/// Runs the walking experiment: simulates one step of `gait` (if it exists) on the default
/// model with the muscles of `muscles`, logging it and plotting it into `out` if given.
///
/// # Errors
/// An unreadable gait file, a failed simulation, files that cannot be written.
pub fn run(
    gait: &Path,
    muscles: Option<&Path>,
    out: Option<&Path>,
) -> anyhow::Result<(Section, Walking)> {
    let mut walking = Walking {
        gait: gait.display().to_string(),
        shipped: gait.exists(),
        sha256: None,
        outcome: None,
        periodicity: None,
        log: None,
        plots: Vec::new(),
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
    walking.sha256 = Some(metab_runlog::sha256_file(gait)?);
    let params = StepParams::from_path(gait)
        .with_context(|| format!("reading the gait {}", gait.display()))?;
    // the gait's own muscle set (`muscles` in the file) unless the caller gives one
    let muscles_path = match muscles {
        Some(m) => Some(m.to_owned()),
        None => super::walk::muscles_file(params.muscles.as_deref().map(Path::new)),
    };
    let source = ModelSource {
        muscles_path,
        ..ModelSource::shipped()
    };
    let model = source.load()?;
    // One step, the paper's protocol; a fall stops it (and is reported).
    let opts = SimOptions::default();
    let outcome = match out {
        Some(dir) => {
            let stem = gait
                .file_stem()
                .map_or_else(|| "walk".into(), |s| s.to_string_lossy().into_owned());
            let path = dir.join(format!("{stem}.mcap"));
            let (o, written) =
                walk_log::simulate_and_log(&path, &source, &model, &params, &opts, Some(gait))
                    .with_context(|| format!("simulating {}", gait.display()))?;
            eprintln!("wrote {}", walk_log::describe(&written));
            walking.log = Some(written.path.display().to_string());
            let log = metab_runlog::RunLog::open(&written.path)?;
            let plot_dir = dir.join(&stem);
            std::fs::create_dir_all(&plot_dir)
                .with_context(|| format!("cannot create {}", plot_dir.display()))?;
            for p in super::plot::write_plots(&log, &plot_dir)? {
                eprintln!("wrote {}", p.display());
                walking.plots.push(p.display().to_string());
            }
            o
        }
        None => simulate(&model, &params, &opts)
            .with_context(|| format!("simulating {}", gait.display()))?,
    };
    let periodicity =
        metab_optimise::problem::periodicity(&outcome.initial_state, &outcome.final_state);
    let section = section(
        gait,
        walking.sha256.as_deref(),
        &model,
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
    o: &Outcome,
    p: &metab_optimise::problem::Periodicity,
) -> Section {
    let e = "Walking, one step";
    let cot = o.cost_of_transport_j_per_kg_m;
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
             (sha256 {}) on the gait2d model (MuJoCo 2.2.2, dt {} ms, explicit heel/toe \
             contact); whole body = 16 muscles (UMB03, S = 1.5) + 1.2 W/kg of non-muscle \
             tissue, over {:.1} kg of body mass; speed and cost of transport per metre of \
             centre-of-mass travel.{}{}",
            o.duration_s,
            gait.display(),
            sha.unwrap_or("?"),
            model.timestep() * 1e3,
            model.body_mass_kg(),
            o.fell_at_s
                .map_or(String::new(), |t| format!(" The model fell at {t:.3} s.")),
            o.non_foot_contact
                .as_ref()
                .map_or(String::new(), |c| format!(
                    " Non-foot contact: {} at {:.3} s.",
                    c.site, c.time_s
                )),
        ),
        rows,
        notes: Vec::new(),
    }
}

/// The report as markdown: per experiment its protocol in one line and a table of
/// quantity, paper, experimental/human band, ours, target and pass/fail.
pub fn markdown(report: &Report) -> String {
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    let mut md = String::from("# Reproduction of Umberger, Gerritsen & Martin (2003)\n\n");
    let missed = report.missed();
    let _ = writeln!(
        md,
        "{} of {} targets met. Generated by `metab reproduce` (metab {}{}).\n",
        report.targets() - missed.len(),
        report.targets(),
        env!("CARGO_PKG_VERSION"),
        walk_log::git_commit().map_or(String::new(), |c| format!(", git {c}"))
    );
    for s in &report.sections {
        let _ = writeln!(md, "## {}\n", cell(&s.title));
        let _ = writeln!(md, "Protocol: {}\n", cell(&s.protocol));
        for n in &s.notes {
            let _ = writeln!(md, "Note: {}\n", cell(n));
        }
        if s.rows.is_empty() {
            md.push_str("_No rows._\n\n");
            continue;
        }
        md.push_str(
            "| experiment | quantity | paper | experiment / human | ours | target | result |\n\
             |---|---|---|---|---:|---|---|\n",
        );
        for r in &s.rows {
            let ours = if r.unit.is_empty() {
                fmt_num(r.ours)
            } else {
                format!("{} {}", fmt_num(r.ours), r.unit)
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} |",
                cell(&r.experiment),
                cell(&r.quantity),
                cell(&r.paper),
                cell(&r.experimental),
                cell(&ours),
                r.target.map_or("-".into(), |b| cell(&b.to_string())),
                match r.pass {
                    Some(true) => "pass",
                    Some(false) => "**MISS**",
                    None => "info",
                }
            );
        }
        md.push('\n');
    }
    md
}

/// The default gait file, as a path.
pub fn shipped_gait() -> PathBuf {
    PathBuf::from(SHIPPED_GAIT)
}
