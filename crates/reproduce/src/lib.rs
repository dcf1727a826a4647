//! # metab-reproduce: the experiments of Umberger, Gerritsen & Martin (2003)
//!
//! The isolated-muscle actions of UMB03 ("Model Evaluation — Isolated Muscle Actions",
//! Figs. 1–4), run on `metab-muscle` (Hill CE + SEE) and `metab-energy` (UMB03 rates),
//! each printed beside the paper's number and the experimental band of the project spec,
//! with SVG plots:
//!
//! * [`fig1`]: isovelocity shortening from a tetanus, SEE removed: force, power, energy
//!   rate, initial efficiency against speed;
//! * [`fig2`]: isovelocity lengthening: work done on the CE, heat, total;
//! * [`fig3`]: cyclic contractions with the SEE, stimulus timing optimised (argmin
//!   Nelder–Mead) for mean power, net efficiency;
//! * [`fig4`]: vasti cyclic concentric vs eccentric, energy rate against force;
//! * [`knee`]: the single-joint test, knee extension/flexion on an ergometer (MuJoCo
//!   four-bar linkage), quadriceps energy rate with S = 1.0 and 1.5.
//!
//! Each module's doc states its protocol. [`report`] holds the rows (paper, experiment,
//! ours, target, pass/fail) and [`plot`] a tiny dependency-free SVG plotter.
//!
//! ```
//! use metab_reproduce::fig1::{isovelocity_shortening, Fig1Protocol};
//!
//! let set = metab_muscle::umb03_eight()?;
//! let soleus = isovelocity_shortening(set.get("soleus")?, &Fig1Protocol::default())?;
//! // Efficiency is zero isometric and at vmax, with a peak in between.
//! assert_eq!(soleus.efficiency[0], 0.0);
//! assert!(soleus.efficiency.last().unwrap().abs() < 1e-12);
//! assert!(soleus.peak_efficiency_anaerobic > soleus.peak_efficiency_aerobic);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The isolated-muscle experiments at once: [`reproduce`] returns a [`Reproduction`]
//! (serialisable; its [`Reproduction::report`] prints as a table) and
//! [`Reproduction::write_plots`] writes the figures. The whole report as `metab
//! reproduce` writes it, with the walking step ([`walk`]), the step-time curve and the
//! speed sweep: [`full_report`] and [`FullReport::write`].

#![warn(missing_docs)]

pub mod closed_loop;
pub mod cot_speed;
pub mod cyclic;
mod error;
pub mod fig1;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod isovelocity;
pub mod knee;
pub mod numeric;
pub mod plot;
pub mod report;
pub mod walk;

/// The Rust blocks of the README and of the guide (`docs/`), run as this crate's doctests
/// (`cargo test -p metab-reproduce --doc`); the other blocks are checked by the root
/// package's `tests/docs.rs`.
#[cfg(doctest)]
mod guide {
    #[doc = include_str!("../../../README.md")]
    struct Readme;
    #[doc = include_str!("../../../docs/energy-models.md")]
    struct EnergyModels;
    #[doc = include_str!("../../../docs/reproducing-the-paper.md")]
    struct ReproducingThePaper;
}

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use metab_muscle::MuscleSet;
use serde::Serialize;

pub use error::ReproduceError;

/// Protocol settings of every experiment; `Default` is the documented protocol.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Settings {
    /// Fig. 1 settings.
    pub fig1: fig1::Fig1Protocol,
    /// Fig. 2 settings.
    pub fig2: fig2::Fig2Protocol,
    /// Fig. 3 settings.
    pub fig3: fig3::Fig3Protocol,
    /// Fig. 4 settings.
    pub fig4: fig4::Fig4Protocol,
    /// Knee-ergometer settings.
    pub knee: knee::KneeProtocol,
    /// Skip the Fig. 3 power-versus-rate sweep (the slowest part, about 1 s).
    pub skip_fig3_sweep: bool,
}

/// The results of all experiments and the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reproduction {
    /// Fig. 1 per muscle.
    pub fig1: BTreeMap<String, fig1::Fig1Muscle>,
    /// Fig. 2 per muscle.
    pub fig2: BTreeMap<String, fig2::Fig2Muscle>,
    /// Fig. 3 per muscle.
    pub fig3: BTreeMap<String, fig3::Fig3Muscle>,
    /// Fig. 4.
    pub fig4: fig4::Fig4Result,
    /// The knee ergometer.
    pub knee: knee::KneeResult,
    /// The rows against the paper, per experiment.
    pub report: report::Report,
    /// The settings used.
    pub settings: Settings,
}

/// Runs every experiment on the muscles of `set` (which must contain soleus, rectus
/// femoris and vasti for Figs. 3–4) and builds the report.
///
/// # Errors
/// [`ReproduceError`] from the first experiment that fails.
pub fn reproduce(set: &MuscleSet, settings: &Settings) -> Result<Reproduction, ReproduceError> {
    let f1 = fig1::run(set, &settings.fig1)?;
    let f2 = fig2::run(set, &settings.fig2)?;
    let f3 = fig3::run(set, &settings.fig3, !settings.skip_fig3_sweep)?;
    let f4 = fig4::run(set, &settings.fig4)?;
    let knee_model = knee::KneeModel::from_xml_str(
        knee::model::KNEE_ERGOMETER_XML,
        "models/knee-ergometer.xml",
        set,
    )?;
    let kn = knee::run(&knee_model, &settings.knee)?;
    let report = report::Report {
        sections: vec![
            fig1::section(&f1, &settings.fig1),
            fig2::section(&f2, &settings.fig2),
            fig3::section(&f3, &settings.fig3),
            fig4::section(&f4, &settings.fig4),
            knee::section(&kn, &settings.knee),
        ],
    };
    Ok(Reproduction {
        fig1: f1,
        fig2: f2,
        fig3: f3,
        fig4: f4,
        knee: kn,
        report,
        settings: settings.clone(),
    })
}

impl Reproduction {
    /// The figures with their file names (`fig1.svg` … `fig4.svg`, `knee.svg`).
    pub fn figures(&self) -> Vec<(&'static str, plot::Figure)> {
        let mut figs = vec![
            ("fig1.svg", fig1::figure(&self.fig1)),
            ("fig2.svg", fig2::figure(&self.fig2)),
            ("fig3.svg", fig3::figure(&self.fig3)),
            ("fig4.svg", fig4::figure(&self.fig4)),
        ];
        figs.extend(knee::figure(&self.knee).map(|f| ("knee.svg", f)));
        figs
    }

    /// Writes every figure into `dir` (which must exist); returns the paths written.
    ///
    /// # Errors
    /// [`ReproduceError::Io`] naming the file that could not be written.
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, ReproduceError> {
        self.figures()
            .into_iter()
            .map(|(name, fig)| {
                let path = dir.join(name);
                fig.write_svg(&path).map_err(|source| ReproduceError::Io {
                    path: path.clone(),
                    source,
                })?;
                Ok(path)
            })
            .collect()
    }
}

/// Where the walking parts of the full report come from; `Default` reads the shipped
/// files and writes no run log.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkInputs {
    /// The step-parameter file of the walking rows ([`walk::shipped_gait`]).
    pub gait: PathBuf,
    /// Muscles for the walking step (`None`: the gait file's own set).
    pub muscles: Option<PathBuf>,
    /// The cost-of-transport-vs-step-time table ([`walk::shipped_step_time_curve`]; its
    /// section is left out when the file is absent).
    pub step_time_curve: PathBuf,
    /// A gathered speed sweep folder (`None`: the shipped one, or a section saying there
    /// is none). A folder given here must hold a `sweep.json`.
    pub sweep: Option<PathBuf>,
    /// Write the walking step's run log `<gait stem>.mcap` into this folder.
    pub log_dir: Option<PathBuf>,
    /// The git commit to record in the run log and the markdown report.
    pub git_commit: Option<String>,
}

impl Default for WalkInputs {
    fn default() -> Self {
        WalkInputs {
            gait: walk::shipped_gait(),
            muscles: None,
            step_time_curve: walk::shipped_step_time_curve(),
            sweep: None,
            log_dir: None,
            git_commit: None,
        }
    }
}

/// The full report of `metab reproduce`: every experiment, the walking step, the
/// step-time curve and the speed sweep.
#[derive(Debug, Clone)]
pub struct FullReport {
    /// The isolated-muscle experiments and the knee, with every section of the report
    /// (walking, gait, step-time curve and sweep sections appended).
    pub reproduction: Reproduction,
    /// The walking step.
    pub walking: walk::Walking,
    /// The step-time curve's figure, when the curve file exists.
    pub step_time_figure: Option<plot::Figure>,
    /// The CoT-vs-speed plot, when there is a sweep.
    pub sweep_plot: Option<plot::Plot>,
    /// The git commit the markdown names.
    pub git_commit: Option<String>,
}

/// Runs every experiment on `set` with `settings`, then the walking parts of `inputs`.
///
/// # Errors
/// [`ReproduceError`] from the first experiment that fails; [`ReproduceError::Data`] for
/// a `sweep` folder without `sweep.json` (checked before anything runs), or a curve or
/// sweep file that does not parse.
pub fn full_report(
    set: &MuscleSet,
    settings: &Settings,
    inputs: &WalkInputs,
) -> Result<FullReport, ReproduceError> {
    let sweep_file = inputs
        .sweep
        .clone()
        .unwrap_or_else(walk::shipped_sweep)
        .join("sweep.json");
    if inputs.sweep.is_some() && !sweep_file.exists() {
        return Err(ReproduceError::Data {
            path: sweep_file,
            message: "does not exist (gather the sweep first: metab walk sweep ... --out DIR)"
                .into(),
        });
    }
    let mut reproduction = reproduce(set, settings)?;
    let sections = &mut reproduction.report.sections;
    let (walk_section, walking) = walk::walking_step(
        &inputs.gait,
        inputs.muscles.as_deref(),
        inputs.log_dir.as_deref(),
        inputs.git_commit.clone(),
    )?;
    sections.push(walk_section);
    if let Some(g) = &walking.gait_metrics {
        sections.push(walk::gait_section(g));
    }
    let step_time_figure = walk::step_time_curve(&inputs.step_time_curve)?.map(|(s, fig)| {
        sections.push(s);
        fig
    });
    let sweep = cot_speed::read_sweep(&sweep_file).map_err(|message| ReproduceError::Data {
        path: sweep_file.clone(),
        message,
    })?;
    let (sweep_section, sweep_plot) = cot_speed::section(&sweep_file, sweep.as_ref());
    sections.push(sweep_section);
    let (reflex_1_2, reflex_free) = closed_loop::shipped();
    sections.push(closed_loop::section(&reflex_1_2, &reflex_free)?);
    Ok(FullReport {
        reproduction,
        walking,
        step_time_figure,
        sweep_plot,
        git_commit: inputs.git_commit.clone(),
    })
}

impl FullReport {
    /// Every result as `reproduce.json` holds it (the experiments, with `walking`).
    ///
    /// # Errors
    /// [`ReproduceError::Data`] if a result does not serialise.
    pub fn json(&self) -> Result<serde_json::Value, ReproduceError> {
        let data = |e: serde_json::Error| ReproduceError::Data {
            path: PathBuf::from("reproduce.json"),
            message: e.to_string(),
        };
        let mut json = serde_json::to_value(&self.reproduction).map_err(data)?;
        json["walking"] = serde_json::to_value(&self.walking).map_err(data)?;
        Ok(json)
    }

    /// The report as markdown (`report.md`).
    pub fn markdown(&self) -> String {
        self.reproduction
            .report
            .markdown(self.git_commit.as_deref())
    }

    /// Writes `report.md`, `reproduce.json` and every figure (`fig1.svg` …,
    /// `step-time-curve.svg`, `cot-vs-speed.svg`) into `dir` (which must exist), each
    /// file complete or not at all; returns the paths written, the two documents first.
    ///
    /// # Errors
    /// [`ReproduceError::Io`] or [`ReproduceError::Export`] naming the file that could not
    /// be written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ReproduceError> {
        let write_text = |name: &str, text: String| -> Result<PathBuf, ReproduceError> {
            let path = dir.join(name);
            metab_runlog::export::write_to_file(&path, &[], |w| {
                std::io::Write::write_all(w, text.as_bytes()).map_err(Into::into)
            })?;
            Ok(path)
        };
        let json =
            serde_json::to_string_pretty(&self.json()?).map_err(|e| ReproduceError::Data {
                path: dir.join("reproduce.json"),
                message: e.to_string(),
            })? + "\n";
        let mut written = vec![
            write_text("report.md", self.markdown())?,
            write_text("reproduce.json", json)?,
        ];
        written.extend(self.reproduction.write_plots(dir)?);
        let svg = |name: &str, write: &dyn Fn(&Path) -> std::io::Result<()>| {
            let path = dir.join(name);
            write(&path).map_err(|source| ReproduceError::Io {
                path: path.clone(),
                source,
            })?;
            Ok::<_, ReproduceError>(path)
        };
        if let Some(fig) = &self.step_time_figure {
            written.push(svg("step-time-curve.svg", &|p| fig.write_svg(p))?);
        }
        if let Some(plot) = &self.sweep_plot {
            written.push(svg("cot-vs-speed.svg", &|p| plot.write_svg(p))?);
        }
        Ok(written)
    }
}
