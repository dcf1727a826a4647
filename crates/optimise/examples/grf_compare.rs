//! Compares the ground reaction force of gaits optimised on each ground-contact model with
//! Winter's normal gait (issue #4, item 1): each run's best step is simulated on the model
//! it was optimised on, the right foot's GRF over a whole stride is built from the one
//! step by the bilateral symmetry of the step (0–50 % of the cycle: the right foot over the
//! step, 50–100 %: the left foot over the step), normalised to body weight and compared
//! with Winter's `grf_y_bw` / `grf_x_bw` (50 samples from right heel strike).
//!
//! Printed per run: Pearson correlation and RMS difference of the vertical and horizontal
//! GRF (with 0 % at the step's start, the optimiser's convention, and with 0 % at the
//! model's own right heel strike, Winter's), the first and second vertical peaks (maximum over the first and second half of
//! the stance phase, BW, and their timing, % cycle), stance duration (% cycle, the foot
//! bearing more than `FOOT_CONTACT_FORCE_N`), the mean vertical force of both feet over the
//! step (a periodic step carries its body weight: ≈ 1 BW), speed, metabolic rate, cost of
//! transport, and µs per simulated step (median and minimum of 21 unrecorded repeats,
//! interleaved between the gaits).
//!
//! ```text
//! cargo run --release -p metab-optimise --example grf_compare -- RUN_DIR|STEP.json=MODEL.xml ...
//! cargo run --release -p metab-optimise --example grf_compare -- runs/grf-explicit runs/grf-mjcontact
//! ```
//! `--csv FILE` also writes the curves at Winter's percentages. A run directory gives its `best.json` and the model recorded in its `run.json` (runs
//! written before `run.json` recorded the model: the shipped `models/gait2d.xml`).
use std::path::{Path, PathBuf};
use std::time::Instant;

use metab_gait::metrics::{mean_squared_difference, pearson, vertical_grf_peaks, GrfPeaks};
use metab_gait::params::RecordOptions;
use metab_gait::winter::WinterGait;
use metab_gait::{
    simulate, ContactKind, GaitModel, GaitOptions, Outcome, SimOptions, StepParams,
    DEFAULT_MODEL_PATH, FOOT_CONTACT_FORCE_N,
};
use metab_optimise::driver::Manifest;

const G: f64 = 9.81;
/// Timed repeats of each step, interleaved between the gaits (a burst of load on the
/// shared machine then hits all of them).
const REPEATS: usize = 21;

/// A step, the files it came from, and the model it was optimised on.
struct Case {
    label: String,
    step: PathBuf,
    mjcf: PathBuf,
    muscles: Option<PathBuf>,
}

fn parse_case(arg: &str) -> Result<Case, Box<dyn std::error::Error>> {
    if let Some((step, mjcf)) = arg.split_once('=') {
        return Ok(Case {
            label: step.to_string(),
            step: step.into(),
            mjcf: mjcf.into(),
            muscles: None,
        });
    }
    let dir = Path::new(arg);
    let manifest: Manifest = serde_json::from_str(
        &std::fs::read_to_string(dir.join("run.json"))
            .map_err(|e| format!("{}: {e}", dir.join("run.json").display()))?,
    )?;
    Ok(Case {
        label: arg.trim_end_matches('/').to_string(),
        step: dir.join("best.json"),
        mjcf: manifest
            .spec
            .model
            .mjcf
            .unwrap_or_else(|| DEFAULT_MODEL_PATH.into()),
        muscles: manifest.spec.model.muscles,
    })
}

/// The GRF comparison of one gait.
struct Row {
    label: String,
    contact: &'static str,
    step_s: f64,
    speed: f64,
    rate_w_per_kg: f64,
    cot: f64,
    clean: bool,
    foot_slip_m: f64,
    /// µs per simulated step: median and minimum of [`REPEATS`] unrecorded runs.
    us_per_step: [f64; 2],
    model: GaitModel,
    params: StepParams,
    shape: Shape,
    mean_fz_both_bw: f64,
    /// Vertical and horizontal GRF at Winter's percentages, BW: as stepped, and from the
    /// model's heel strike.
    curve: [[Vec<f64>; 2]; 2],
}

/// Shape numbers of a right-foot GRF cycle against Winter's.
#[derive(Clone, Copy)]
struct Shape {
    /// With the step's start at 0 % (the optimiser's convention).
    as_stepped: Fit,
    /// With the model's own right heel strike at 0 % (Winter's convention).
    at_heel_strike: Fit,
    peaks: GrfPeaks,
}

#[derive(Clone, Copy)]
struct Fit {
    corr_y: f64,
    rms_y_bw: f64,
    corr_x: f64,
    rms_x_bw: f64,
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    mean_squared_difference(a, b).sqrt()
}

/// Linear interpolation of a cycle `c` (sample `k` at `100 k / len` %) at `pct` % (cyclic).
fn at_cycle(c: &[f64], pct: f64) -> f64 {
    let n = c.len();
    let x = (pct / 100.0 * n as f64).rem_euclid(n as f64);
    let k = (x.floor() as usize).min(n - 1);
    let f = x - k as f64;
    c[k] * (1.0 - f) + c[(k + 1) % n] * f
}

/// Correlation and RMS difference (BW) of the vertical and horizontal GRF of `cycle`
/// (`[z, x]`, evenly sampled over the stride) against Winter, with the cycle's `shift_pct` %
/// placed at Winter's 0 %. Compared at every model sample, Winter's smooth 2 % data
/// interpolated linearly (sampling the model at Winter's 2 % would alias a heel-strike
/// transient ~1 % of the cycle wide). Also returns the two curves at Winter's percentages.
fn compare(w: &WinterGait, cycle: &[Vec<f64>; 2], shift_pct: f64) -> (Fit, [Vec<f64>; 2]) {
    let n = cycle[0].len();
    let shifted = |c: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|k| at_cycle(c, 100.0 * k as f64 / n as f64 + shift_pct))
            .collect()
    };
    let winter = |c: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|k| at_cycle(c, 100.0 * k as f64 / n as f64))
            .collect()
    };
    let (y, x) = (shifted(&cycle[0]), shifted(&cycle[1]));
    let (wy, wx) = (winter(&w.grf_y_bw), winter(&w.grf_x_bw));
    let fit = Fit {
        corr_y: pearson(&y, &wy),
        rms_y_bw: rms(&y, &wy),
        corr_x: pearson(&x, &wx),
        rms_x_bw: rms(&x, &wx),
    };
    let at_winter = |c: &[f64]| -> Vec<f64> {
        w.percent
            .iter()
            .map(|&p| at_cycle(c, p + shift_pct))
            .collect()
    };
    (fit, [at_winter(&cycle[0]), at_winter(&cycle[1])])
}

fn analyse(case: &Case, winter: &WinterGait) -> Result<Row, Box<dyn std::error::Error>> {
    // (metab-muscle, which reads muscle files, is not a dependency of this crate)
    if let Some(m) = &case.muscles {
        return Err(format!(
            "{}: runs with their own muscle file ({}) are not supported here",
            case.label,
            m.display()
        )
        .into());
    }
    let muscles = GaitModel::shipped_muscles()?;
    let model =
        GaitModel::load_matching_contact(&case.mjcf, &muscles, GaitOptions::default(), None)?;
    let p = StepParams::from_path(&case.step)?;
    let opts = SimOptions {
        record: Some(RecordOptions::default()),
        ..SimOptions::default()
    };
    let o: Outcome = simulate(&model, &p, &opts)?;
    let tr = o.trajectory.as_ref().ok_or("no trajectory recorded")?;
    let bw = model.body_mass_kg() * G;
    let t_step = p.step_duration_s;
    // foot forces over the step, BW: [right z, right x, left z, left x]
    let foot = |side: usize, axis: usize| -> Vec<f64> {
        tr.contact_force_n
            .iter()
            .map(|f| (f[2 * side][axis] + f[2 * side + 1][axis]) / bw)
            .collect()
    };
    let (rz, rx, lz, lx) = (foot(0, 1), foot(0, 0), foot(1, 1), foot(1, 0));
    if rz.len() + 1 < (t_step / model.timestep()).round() as usize {
        return Err(format!("{}: the step stopped early (a fall?)", case.label).into());
    }
    // the right foot over the stride: right over the step, then left over the step
    let cycle: [Vec<f64>; 2] = [
        rz.iter().chain(&lz).copied().collect(),
        rx.iter().chain(&lx).copied().collect(),
    ];
    let mean_fz_both_bw = rz.iter().zip(&lz).map(|(a, b)| a + b).sum::<f64>() / rz.len() as f64;
    let pk = vertical_grf_peaks(&cycle[0], FOOT_CONTACT_FORCE_N / bw)
        .ok_or_else(|| format!("{}: the right foot has no stance", case.label))?;
    let (as_stepped, curve) = compare(winter, &cycle, 0.0);
    let (at_heel_strike, curve_hs) = compare(winter, &cycle, pk.stance_start_pct);
    Ok(Row {
        label: case.label.clone(),
        contact: match model.options().contact_kind {
            ContactKind::Explicit => "explicit",
            ContactKind::Mujoco => "mujoco",
        },
        step_s: t_step,
        speed: o.mean_speed_m_per_s,
        rate_w_per_kg: o.metabolic_rate_w_per_kg,
        cot: o.cost_of_transport_j_per_kg_m,
        clean: o.clean(),
        foot_slip_m: o.foot_slip_m,
        us_per_step: [f64::NAN; 2],
        model,
        params: p,
        shape: Shape {
            as_stepped,
            at_heel_strike,
            peaks: pk,
        },
        mean_fz_both_bw,
        curve: [curve, curve_hs],
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let csv = match args.iter().position(|a| a == "--csv") {
        Some(i) if i + 1 < args.len() => {
            let path = args.remove(i + 1);
            args.remove(i);
            Some(PathBuf::from(path))
        }
        Some(_) => return Err("--csv needs a file".into()),
        None => None,
    };
    if args.is_empty() {
        return Err(
            "usage: grf_compare [--csv FILE] RUN_DIR|STEP.json=MODEL.xml ...  (e.g. runs/grf-explicit runs/grf-mjcontact)"
                .into(),
        );
    }
    let winter = WinterGait::shipped()?;
    let mut rows = vec![];
    for a in &args {
        let case = parse_case(a)?;
        println!(
            "{}: step {} on {}",
            case.label,
            case.step.display(),
            case.mjcf.display()
        );
        rows.push(analyse(&case, &winter)?);
    }
    // speed: unrecorded repeats, interleaved
    let mut us = vec![vec![]; rows.len()];
    for _ in 0..REPEATS {
        for (r, u) in rows.iter().zip(&mut us) {
            let t0 = Instant::now();
            let o = simulate(&r.model, &r.params, &SimOptions::default())?;
            u.push(t0.elapsed().as_secs_f64() * 1e6 / o.steps.max(1) as f64);
        }
    }
    for (r, mut u) in rows.iter_mut().zip(us) {
        u.sort_by(f64::total_cmp);
        r.us_per_step = [u[REPEATS / 2], u[0]];
    }
    // Winter against itself: its peaks and stance (threshold 10 N at 75 kg)
    let wp = vertical_grf_peaks(&winter.grf_y_bw, FOOT_CONTACT_FORCE_N / (75.0 * G))
        .ok_or("Winter's GRF has no stance")?;
    println!(
        "load average {:.2}; right-foot GRF over the stride from one step (bilateral symmetry), BW",
        metab_optimise::driver::load_average().unwrap_or(f64::NAN)
    );
    let line = |name: &str, f: &dyn Fn(&Row) -> String, w: String| {
        let mut s = format!("{name:<36}");
        for r in &rows {
            s += &format!(" {:>18}", f(r));
        }
        println!("{s} {w:>18}");
    };
    line(
        "",
        &|r| r.label.rsplit('/').next().unwrap_or("").to_string(),
        "Winter".into(),
    );
    line("contact", &|r| r.contact.into(), "".into());
    for (title, fit) in [
        (
            "0 % = step start (optimiser's):",
            (|r: &Row| r.shape.as_stepped) as fn(&Row) -> Fit,
        ),
        ("0 % = the model's heel strike:", |r: &Row| {
            r.shape.at_heel_strike
        }),
    ] {
        println!("{title}");
        line(
            "  corr vertical GRF",
            &|r| format!("{:.3}", fit(r).corr_y),
            "1".into(),
        );
        line(
            "  RMS diff vertical (BW)",
            &|r| format!("{:.3}", fit(r).rms_y_bw),
            "0".into(),
        );
        line(
            "  corr horizontal GRF",
            &|r| format!("{:.3}", fit(r).corr_x),
            "1".into(),
        );
        line(
            "  RMS diff horizontal (BW)",
            &|r| format!("{:.3}", fit(r).rms_x_bw),
            "0".into(),
        );
    }
    let pk = |f: fn(&GrfPeaks) -> f64| move |r: &Row| format!("{:.2}", f(&r.shape.peaks));
    line(
        "1st vertical peak (BW)",
        &pk(|p| p.first_peak_bw),
        format!("{:.2}", wp.first_peak_bw),
    );
    line(
        "  at (% cycle after heel strike)",
        &pk(|p| p.first_peak_after_strike_pct),
        format!("{:.0}", wp.first_peak_after_strike_pct),
    );
    line(
        "2nd vertical peak (BW)",
        &pk(|p| p.second_peak_bw),
        format!("{:.2}", wp.second_peak_bw),
    );
    line(
        "  at (% cycle after heel strike)",
        &pk(|p| p.second_peak_after_strike_pct),
        format!("{:.0}", wp.second_peak_after_strike_pct),
    );
    line(
        "stance, heel strike to toe-off (% cycle)",
        &pk(|p| p.stance_pct),
        format!("{:.0}", wp.stance_pct),
    );
    line(
        "  heel strike (% cycle from 0 %)",
        &pk(|p| p.stance_start_pct),
        format!("{:.0}", wp.stance_start_pct),
    );
    line(
        "mean Fz both feet over step (BW)",
        &|r| format!("{:.3}", r.mean_fz_both_bw),
        "".into(),
    );
    line(
        "step duration (s)",
        &|r| format!("{:.3}", r.step_s),
        "".into(),
    );
    line("speed (m/s)", &|r| format!("{:.3}", r.speed), "".into());
    line(
        "metabolic rate (W/kg)",
        &|r| format!("{:.2}", r.rate_w_per_kg),
        "".into(),
    );
    line("CoT (J/(kg m))", &|r| format!("{:.2}", r.cot), "".into());
    line(
        "clean (feet only, no fall)",
        &|r| r.clean.to_string(),
        "".into(),
    );
    line(
        "foot slip (m)",
        &|r| format!("{:.3}", r.foot_slip_m),
        "".into(),
    );
    line(
        &format!("µs per step (median of {REPEATS})"),
        &|r| format!("{:.1}", r.us_per_step[0]),
        "".into(),
    );
    line(
        &format!("µs per step (min of {REPEATS})"),
        &|r| format!("{:.1}", r.us_per_step[1]),
        "".into(),
    );
    if let Some(path) = csv {
        let mut text = String::from("percent,winter_y_bw,winter_x_bw");
        for r in &rows {
            text += &format!(
                ",{0}_y_bw,{0}_x_bw,{0}_y_hs_bw,{0}_x_hs_bw",
                r.label.rsplit('/').next().unwrap_or("")
            );
        }
        for (k, pct) in winter.percent.iter().enumerate() {
            text += &format!("\n{pct},{},{}", winter.grf_y_bw[k], winter.grf_x_bw[k]);
            for r in &rows {
                for c in r.curve.iter().flatten() {
                    text += &format!(",{:.4}", c[k]);
                }
            }
        }
        text.push('\n');
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
