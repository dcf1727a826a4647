//! `metab reproduce`: the isolated-muscle experiments of UMB03 (Figs. 1–4) beside the
//! paper's numbers.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use metab_muscle::MuscleSet;
use metab_reproduce::{full_report, walk, Settings, WalkInputs};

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

/// Runs `metab reproduce`: the library's [`full_report`], printed, written and with the
/// walking step's run log drawn.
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
    let inputs = WalkInputs {
        gait: args.gait.clone().unwrap_or_else(walk::shipped_gait),
        muscles: args.muscles.clone(),
        sweep: args.sweep.clone(),
        log_dir: args.out.clone(),
        git_commit: super::walk_log::git_commit(),
        ..WalkInputs::default()
    };
    if let Some(dir) = &args.sweep {
        let sweep_file = dir.join("sweep.json");
        anyhow::ensure!(
            sweep_file.exists(),
            "--sweep: {} does not exist (gather the sweep first: metab walk sweep ... --out DIR)",
            sweep_file.display()
        );
    }
    let mut full = full_report(&set, &settings, &inputs).context("reproducing the paper")?;
    if let (Some(dir), Some(written)) = (&args.out, &full.walking.log_written) {
        eprintln!("wrote {}", super::walk_log::describe(written));
        let log = metab_runlog::RunLog::open(&written.path)?;
        let stem = inputs
            .gait
            .file_stem()
            .map_or_else(|| "walk".into(), |s| s.to_string_lossy().into_owned());
        let plot_dir = dir.join(stem);
        std::fs::create_dir_all(&plot_dir)
            .with_context(|| format!("cannot create {}", plot_dir.display()))?;
        for p in super::plot::write_plots(&log, &plot_dir)? {
            eprintln!("wrote {}", p.display());
            full.walking.plots.push(p.display().to_string());
        }
    }

    let stdout = io::stdout();
    let mut out = stdout.lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &full.json()?).context("writing JSON")?;
        writeln!(out)?;
    } else {
        write!(out, "{}", full.reproduction.report.table())?;
    }
    out.flush()?;

    if let Some(dir) = &args.out {
        for p in full.write(dir)? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
