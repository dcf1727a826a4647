//! `metab reproduce`: the isolated-muscle experiments of UMB03 (Figs. 1–4) beside the
//! paper's numbers.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use metab_muscle::MuscleSet;
use metab_reproduce::{reproduce, Settings};

/// Runs the isolated-muscle experiments of Umberger, Gerritsen & Martin (2003) and prints
/// each result beside the paper's number and the experimental band, with pass/fail
/// against the project's targets:
///   Fig. 1  isovelocity shortening from a tetanus, SEE removed (initial efficiency)
///   Fig. 2  isovelocity lengthening (work done on the CE vs heat)
///   Fig. 3  cyclic contractions with the SEE, timing optimised for power (net efficiency)
///   Fig. 4  vasti cyclic concentric vs eccentric (energy rate vs force slopes)
///   Walking one step of the shipped optimised gait (models/walk-1.2.json, if shipped):
///           whole-body metabolic rate, speed, cost of transport, periodicity, contact
///   CoT vs speed from a gathered speed sweep (models/sweep-1/sweep.json, if shipped, or
///           --sweep DIR): cheapest speed, the rise at 0.8 and 1.6 m/s, step length ~ v^beta,
///           periodicity and speed of every best gait, beside people's curve
///
/// With --out DIR: report.md (the report as markdown), reproduce.json (every result), the
/// plots fig1.svg ... fig4.svg, cot-vs-speed.svg (with a sweep), and for the walking step
/// its run log walk-1.2.mcap (`metab replay` re-checks it) and its plots in walk-1.2/.
///
/// The exit status is 0 when the experiments ran, whether or not every target was met
/// (the report says which were missed); it is non-zero only on errors.
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct ReproduceArgs {
    /// Print the results as JSON on standard output instead of the table.
    #[arg(long)]
    json: bool,
    /// Write report.md, reproduce.json, the plots fig1.svg … fig4.svg and the walking
    /// step's run log and plots into DIR (created if missing).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Step parameters of the walking rows [default: the shipped models/walk-1.2.json].
    #[arg(long, value_name = "FILE")]
    gait: Option<PathBuf>,
    /// Muscle parameter file (default: the shipped models/muscles.json). The walking step
    /// runs on its own set (`muscles` in the gait file) unless this is given.
    #[arg(long, value_name = "FILE")]
    muscles: Option<PathBuf>,
    /// A gathered speed sweep folder (`metab walk sweep --out DIR`) for the CoT-vs-speed
    /// section [default: the shipped models/sweep-1; without it the section says so].
    #[arg(long, value_name = "DIR")]
    sweep: Option<PathBuf>,
    /// Skip the Fig. 3 power-versus-cycle-rate sweep (about half the run time).
    #[arg(long)]
    quick: bool,
}

/// The shipped speed sweep folder (`models/sweep-1`, where the program finds its data:
/// [`metab_gait::data::models_dir`]).
pub fn shipped_sweep() -> PathBuf {
    metab_gait::data::model_file("sweep-1")
}

/// Creates `dir` if needed and checks a file can be written in it, before any computing.
fn prepare_out_dir(dir: &Path) -> anyhow::Result<()> {
    fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let probe = dir.join(".metab-reproduce-write-check");
    fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    fs::remove_file(&probe).with_context(|| format!("cannot clean up {}", probe.display()))?;
    Ok(())
}

/// Runs `metab reproduce`.
pub fn run(args: ReproduceArgs) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &args.out {
        prepare_out_dir(dir)?;
    }
    let set = match &args.muscles {
        Some(path) => MuscleSet::from_path(path)
            .with_context(|| format!("loading muscles from {}", path.display()))?,
        None => metab_muscle::umb03_eight().context("loading the shipped muscle set")?,
    };
    let settings = Settings {
        skip_fig3_sweep: args.quick,
        ..Settings::default()
    };
    let mut result = reproduce(&set, &settings).context("running the experiments")?;
    let gait = args
        .gait
        .clone()
        .unwrap_or_else(super::reproduce_walk::shipped_gait);
    let (walk_section, walking) =
        super::reproduce_walk::run(&gait, args.muscles.as_deref(), args.out.as_deref())
            .context("running the walking step")?;
    result.report.sections.push(walk_section);
    if let Some(g) = &walking.gait_metrics {
        result
            .report
            .sections
            .push(super::reproduce_walk::gait_section(g));
    }
    let curve =
        super::reproduce_walk::step_time_curve(&super::reproduce_walk::step_time_curve_path())?;
    let curve_fig = curve.map(|(section, fig)| {
        result.report.sections.push(section);
        fig
    });
    let sweep_file = args
        .sweep
        .clone()
        .unwrap_or_else(shipped_sweep)
        .join("sweep.json");
    anyhow::ensure!(
        args.sweep.is_none() || sweep_file.exists(),
        "--sweep: {} does not exist (gather the sweep first: metab walk sweep ... --out DIR)",
        sweep_file.display()
    );
    let sweep = metab_reproduce::cot_speed::read_sweep(&sweep_file).map_err(anyhow::Error::msg)?;
    let (sweep_section, sweep_plot) =
        metab_reproduce::cot_speed::section(&sweep_file, sweep.as_ref());
    result.report.sections.push(sweep_section);
    let mut json = serde_json::to_value(&result).context("serialising the results")?;
    json["walking"] = serde_json::to_value(&walking).context("serialising the walking step")?;

    let stdout = io::stdout();
    let mut out = stdout.lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &json).context("writing JSON")?;
        writeln!(out)?;
    } else {
        write!(out, "{}", result.report.table())?;
    }
    out.flush()?;

    if let Some(dir) = &args.out {
        let json_path = dir.join("reproduce.json");
        let text = serde_json::to_string_pretty(&json).context("serialising the results")? + "\n";
        metab_runlog::export::write_to_file(&json_path, &[], |w| Ok(w.write_all(text.as_bytes())?))
            .with_context(|| format!("cannot write {}", json_path.display()))?;
        let md_path = dir.join("report.md");
        let md = super::reproduce_walk::markdown(&result.report);
        metab_runlog::export::write_to_file(&md_path, &[], |w| Ok(w.write_all(md.as_bytes())?))
            .with_context(|| format!("cannot write {}", md_path.display()))?;
        let mut plots = result.write_plots(dir).context("writing plots")?;
        if let Some(fig) = &curve_fig {
            let path = dir.join("step-time-curve.svg");
            fig.write_svg(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            plots.push(path);
        }
        if let Some(plot) = &sweep_plot {
            let path = dir.join("cot-vs-speed.svg");
            plot.write_svg(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            plots.push(path);
        }
        eprintln!("wrote {}", md_path.display());
        eprintln!("wrote {}", json_path.display());
        for p in plots {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
