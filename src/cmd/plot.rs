//! `metab plot FILE --out DIR`: SVG figures of a logged walking run, drawn with
//! `metab_reproduce::plot`.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::Args;
use metab_gait::names::MUSCLE_GROUPS;
use metab_reproduce::plot::{Figure, Plot, Style};
use metab_runlog::export::write_to_file;
use metab_runlog::{RunLog, Topic};

use super::walk_log;

/// What `metab plot --help` says after the options.
const PLOT_HELP: &str = "\
Draws a logged walking run (a log of `metab walk simulate` or `metab reproduce`) as SVG
files in DIR:
  joint-angles.svg   hip, knee, ankle over the gait cycle against Winter's normal gait
                     (mean ± 1 SD, natural cadence; gait2d signs: knee + = hyperextension)
  activations.svg    STIM and ACT of the eight muscle groups over the gait cycle with
                     Perry's EMG on-times (as UMB03 Fig. 5A)
  energy-rate.svg    whole-body metabolic rate over the run, with its mean and the paper's
                     4.4 W/kg
  stick-figure.svg   stick figures of the step (as UMB03 Fig. 5B)
The first step (right heel strike to left heel strike) is 0-50 % of the right leg's
gait cycle and 50-100 % of the left leg's, so the right-leg curves of the first step and
the left-leg curves mapped by +50 % make one full cycle, as the paper assumes bilateral
symmetry. An earlier file in DIR is replaced only once its new version is complete.";

/// Arguments of `metab plot` (the long help, [`PLOT_HELP`], explains the output).
#[derive(Debug, Args)]
#[command(after_long_help = PLOT_HELP)]
pub struct PlotArgs {
    /// The run log (.mcap).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// The files `metab plot` writes.
pub const FILES: [&str; 4] = [
    "joint-angles.svg",
    "activations.svg",
    "energy-rate.svg",
    "stick-figure.svg",
];

/// Runs `metab plot`.
///
/// # Errors
/// An unwritable output folder (before reading anything), an unreadable log or one that is
/// not of a walking simulation, missing channels.
pub fn run(a: PlotArgs) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create output folder {}", a.out.display()))?;
    super::replay::check_writable_dir(&a.out)?;
    let log = RunLog::open(&a.file).with_context(|| format!("cannot plot {}", a.file.display()))?;
    if !log.recovery.complete {
        eprintln!(
            "metab: warning: {} is incomplete ({}); plotting what was recovered",
            a.file.display(),
            log.recovery
        );
    }
    let written = write_plots(&log, &a.out)?;
    let mut out = std::io::stdout().lock();
    for p in written {
        writeln!(out, "wrote {}", p.display())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes the four figures of `log` into `dir` (which must exist); returns their paths.
///
/// # Errors
/// A log without a walking simulation or without the channels the figures need, or a
/// file that cannot be written.
pub fn write_plots(log: &RunLog, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    // none of them may be the log itself (refused before any is written)
    for name in FILES {
        metab_runlog::check_output(&dir.join(name), &[&log.path])?;
    }
    let config = walk_log::walk_config(log)?;
    log.require(&[
        Topic::JointState,
        Topic::Muscles,
        Topic::Energy,
        Topic::Scene,
    ])?;
    let step_s = config.step_params.step_duration_s;
    let partial = if log.recovery.complete {
        ""
    } else {
        " (incomplete log)"
    };
    let figures = [
        joint_angles(log, step_s, partial)?,
        activations(log, step_s, partial)?,
        energy_rate(log, step_s, partial),
        stick_figures(log, step_s, partial)?,
    ];
    let mut written = Vec::new();
    for (name, svg) in FILES.iter().zip(figures) {
        let path = dir.join(name);
        write_to_file(&path, &[&log.path], |w| Ok(w.write_all(svg.as_bytes())?))
            .with_context(|| format!("cannot write {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Percent of its own gait cycle of the right (`side` 0) or left (1) leg at time `t` of the
/// first step of length `step_s`.
fn cycle_pct(t: f64, step_s: f64, side: usize) -> f64 {
    50.0 * t / step_s + 50.0 * side as f64
}

/// The first-step samples of a per-side value as one gait cycle: the right side's values
/// at 0-50 %, then the left side's at 50-100 % (a break between them if they do not meet).
fn one_cycle(
    times: &[f64],
    step_s: f64,
    value: impl Fn(usize, usize) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for side in 0..2 {
        if side == 1 {
            xs.push(f64::NAN);
            ys.push(f64::NAN);
        }
        for (k, &t) in times.iter().enumerate().filter(|(_, &t)| t <= step_s) {
            xs.push(cycle_pct(t, step_s, side));
            ys.push(value(k, side));
        }
    }
    (xs, ys)
}

/// Winter's normal gait from the CSV shipped with metab-gait: percent, then mean and SD
/// of hip, knee, ankle in degrees, closed at 100 % with the 0 % sample.
struct WinterDeg {
    pct: Vec<f64>,
    mean: [Vec<f64>; 3],
    sd: [Vec<f64>; 3],
}

fn winter() -> anyhow::Result<WinterDeg> {
    let text = metab_gait::winter::WINTER_CSV;
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines
        .next()
        .context("Winter CSV: no header")?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .with_context(|| format!("Winter CSV: no column {n}"))
    };
    let pc = col("percent_gait_cycle")?;
    let means = [
        col("hip_flexion_deg")?,
        col("knee_angle_deg")?,
        col("ankle_angle_deg")?,
    ];
    let sds = [
        col("hip_flexion_sd_deg")?,
        col("knee_angle_sd_deg")?,
        col("ankle_angle_sd_deg")?,
    ];
    let mut w = WinterDeg {
        pct: Vec::new(),
        mean: Default::default(),
        sd: Default::default(),
    };
    for line in lines {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("Winter CSV: bad line {line:?}"))?;
        w.pct.push(v[pc]);
        for j in 0..3 {
            w.mean[j].push(v[means[j]]);
            w.sd[j].push(v[sds[j]]);
        }
    }
    if w.pct.is_empty() {
        bail!("Winter CSV: no data");
    }
    w.pct.push(100.0);
    for j in 0..3 {
        let (m0, s0) = (w.mean[j][0], w.sd[j][0]);
        w.mean[j].push(m0);
        w.sd[j].push(s0);
    }
    Ok(w)
}

fn joint_angles(log: &RunLog, step_s: f64, partial: &str) -> anyhow::Result<String> {
    let w = winter()?;
    let times: Vec<f64> = log.joint_states.iter().map(|s| s.t).collect();
    let names = &log.joint_states[0].names;
    let index = |n: &str| {
        names
            .iter()
            .position(|x| x == n)
            .with_context(|| format!("{}: /joint_state has no joint {n}", log.path.display()))
    };
    let titles = [
        "Hip (+ flexion)",
        "Knee (+ hyperextension)",
        "Ankle (+ dorsiflexion)",
    ];
    let mut fig = Figure::new(
        format!("Joint angles over the gait cycle: first step vs Winter (1991){partial}"),
        3,
    );
    for (j, joint) in ["hip", "knee", "ankle"].iter().enumerate() {
        let cols = [index(&format!("{joint}_r"))?, index(&format!("{joint}_l"))?];
        let (xs, ys) = one_cycle(&times, step_s, |k, side| {
            log.joint_states[k].qpos[cols[side]].to_degrees()
        });
        let hi: Vec<f64> = (0..w.pct.len())
            .map(|i| w.mean[j][i] + w.sd[j][i])
            .collect();
        let lo: Vec<f64> = (0..w.pct.len())
            .map(|i| w.mean[j][i] - w.sd[j][i])
            .collect();
        let p = Plot::new(
            titles[j],
            "% of gait cycle (right heel strike = 0)",
            "angle (deg)",
        )
        .x_range(0.0, 100.0)
        .series("model (R 0-50 %, L 50-100 %)", &xs, &ys)
        .colour(0)
        .series("Winter mean", &w.pct, &w.mean[j])
        .colour(7)
        .styled("Winter + 1 SD", &w.pct, &hi, Style::Dashed)
        .colour(7)
        .styled("Winter − 1 SD", &w.pct, &lo, Style::Dashed)
        .colour(7);
        fig = fig.plot(p);
    }
    Ok(fig.to_svg())
}

/// Perry's EMG bursts of each muscle group, % of the gait cycle of the same leg
/// ([`metab_gait::emg::cycle_bursts`]).
fn emg_bursts() -> anyhow::Result<Vec<Vec<[f64; 2]>>> {
    Ok(metab_gait::emg::cycle_bursts()?.to_vec())
}

fn activations(log: &RunLog, step_s: f64, partial: &str) -> anyhow::Result<String> {
    let bursts = emg_bursts()?;
    let times: Vec<f64> = log.muscles.iter().map(|m| m.t).collect();
    let names = &log.muscles[0].names;
    let mut fig = Figure::new(
        format!(
            "Excitation (STIM) and active state (ACT) over the gait cycle, first step, \
             bilateral symmetry (cf. UMB03 Fig. 5A){partial}"
        ),
        4,
    );
    for g in MUSCLE_GROUPS {
        let cols = [
            names
                .iter()
                .position(|n| *n == format!("{g}_r"))
                .with_context(|| format!("/muscles has no {g}_r"))?,
            names
                .iter()
                .position(|n| *n == format!("{g}_l"))
                .with_context(|| format!("/muscles has no {g}_l"))?,
        ];
        let (xs, act) = one_cycle(&times, step_s, |k, s| log.muscles[k].act[cols[s]]);
        let (_, stim) = one_cycle(&times, step_s, |k, s| log.muscles[k].stim[cols[s]]);
        let mut ex = Vec::new();
        let mut ey = Vec::new();
        for b in &bursts[MUSCLE_GROUPS.iter().position(|x| *x == g).unwrap_or(0)] {
            ex.extend([b[0], b[1], f64::NAN]);
            ey.extend([-0.1, -0.1, f64::NAN]);
        }
        let p = Plot::new(g.replace('_', " "), "% of gait cycle", "STIM, ACT")
            .size(360.0, 260.0)
            .x_range(0.0, 100.0)
            .y_range(-0.2, 1.0)
            .series("ACT", &xs, &act)
            .colour(1)
            .styled("STIM", &xs, &stim, Style::Dashed)
            .colour(0)
            .series("EMG on (Perry)", &ex, &ey)
            .colour(7);
        fig = fig.plot(p);
    }
    Ok(fig.to_svg())
}

fn energy_rate(log: &RunLog, step_s: f64, partial: &str) -> String {
    let xs: Vec<f64> = log.energy.iter().map(|e| 100.0 * e.t / step_s).collect();
    let ys: Vec<f64> = log.energy.iter().map(|e| e.rate_w_per_kg).collect();
    let (x0, x1) = (
        xs.first().copied().unwrap_or(0.0),
        xs.last().copied().unwrap_or(100.0),
    );
    let mean = log.energy.last().map_or(f64::NAN, |e| {
        let t = e.t.max(f64::MIN_POSITIVE);
        e.cumulative_j_per_kg / t
    });
    Plot::new(
        format!("Whole-body metabolic rate (16 muscles + 1.2 W/kg non-muscle){partial}"),
        "% of the step (right heel strike = 0, left heel strike = 100)",
        "W per kg body mass",
    )
    .size(720.0, 400.0)
    .series("model", &xs, &ys)
    .colour(0)
    .styled(
        format!("model mean {mean:.2} W/kg"),
        &[x0, x1],
        &[mean, mean],
        Style::Dashed,
    )
    .colour(0)
    .styled("UMB03 mean 4.4 W/kg", &[x0, x1], &[4.4, 4.4], Style::Dashed)
    .colour(1)
    .to_svg()
}

/// Widens `[lo, hi]` to whole ticks until the tick rule leaves it unchanged.
fn tick_range(mut lo: f64, mut hi: f64) -> (f64, f64) {
    for _ in 0..8 {
        let step = metab_reproduce::plot::nice_step(hi - lo);
        let (l, h) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        if l == lo && h == hi {
            break;
        }
        (lo, hi) = (l, h);
    }
    (lo, hi)
}

/// Horizontal shift between consecutive stick figures, m.
const STICK_SPREAD_M: f64 = 0.3;
/// Stick figures per step.
const STICKS_PER_STEP: usize = 10;

fn stick_figures(log: &RunLog, step_s: f64, partial: &str) -> anyhow::Result<String> {
    // Frames of the first step, evenly spaced in time.
    let scenes: Vec<&metab_runlog::foxglove::SceneUpdate> = log
        .scenes
        .iter()
        .filter(|s| s.time_s().is_some_and(|t| t <= step_s + 1e-9))
        .collect();
    use metab_runlog::LogRecord as _;
    let mut picked = Vec::new();
    for j in 0..=STICKS_PER_STEP {
        let want = step_s * j as f64 / STICKS_PER_STEP as f64;
        if let Some(s) = scenes.iter().min_by(|a, b| {
            let da = (a.time_s().unwrap_or(0.0) - want).abs();
            let db = (b.time_s().unwrap_or(0.0) - want).abs();
            da.total_cmp(&db)
        }) {
            if picked
                .last()
                .is_none_or(|p: &&metab_runlog::foxglove::SceneUpdate| p.time_s() != s.time_s())
            {
                picked.push(*s);
            }
        }
    }
    let mut series: [(Vec<f64>, Vec<f64>); 3] = Default::default(); // trunk, right, left
    let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for (j, scene) in picked.iter().enumerate() {
        let seg = scene
            .entities
            .iter()
            .find(|e| e.id == "segments")
            .with_context(|| format!("{}: a /scene has no segments", log.path.display()))?;
        let shift = STICK_SPREAD_M * j as f64;
        for (i, line) in seg.lines.iter().enumerate() {
            let name = seg
                .metadata
                .iter()
                .find(|kv| kv.key == format!("line{i}"))
                .map_or("", |kv| kv.value.as_str());
            let k = if name.ends_with("_r") {
                1
            } else if name.ends_with("_l") {
                2
            } else {
                0
            };
            for p in &line.points {
                series[k].0.push(p.x + shift);
                series[k].1.push(p.z);
                xmin = xmin.min(p.x + shift);
                xmax = xmax.max(p.x + shift);
            }
            series[k].0.push(f64::NAN);
            series[k].1.push(f64::NAN);
        }
    }
    if !xmin.is_finite() {
        bail!("{}: no /scene frame in the first step", log.path.display());
    }
    let (ylo, yhi) = tick_range(0.0, 2.0);
    let (xlo, xhi) = tick_range(xmin - 0.1, xmax + 0.1);
    // Plot area = size − margins (70 + 20 px across, 36 + 52 px down); equal m per px.
    let height = 420.0;
    let width = 90.0 + (xhi - xlo) / (yhi - ylo) * (height - 88.0);
    let plot = Plot::new(
        format!("Stick figures, first step (cf. UMB03 Fig. 5B){partial}"),
        format!(
            "forward (m); a figure every {:.0} ms, each shifted {STICK_SPREAD_M} m right",
            1e3 * step_s / STICKS_PER_STEP as f64
        ),
        "up (m)",
    )
    .size(width, height)
    .x_range(xlo, xhi)
    .y_range(ylo, yhi)
    .series("trunk", &series[0].0, &series[0].1)
    .colour(7)
    .series("right leg", &series[1].0, &series[1].1)
    .colour(1)
    .series("left leg", &series[2].0, &series[2].1)
    .colour(0);
    Ok(plot.to_svg())
}
