//! The closed-loop section of the report: the shipped reflex controllers
//! (`models/reflex-1.2.json`, `models/reflex-free.json`) walked for 60 s and each push-
//! tested at ±10 N·s, beside people's numbers. The rows are informational (people's band
//! in the "experiment / human" column): the paper has no closed-loop walking, and the
//! controllers' own targets are judged in `docs/reflex-walking.md`.

use std::path::Path;

use metab_reflex::report::push_test;
use metab_reflex::{model_for, report, walk, ReflexController, WalkOptions};

use crate::report::{Row, Section};
use crate::ReproduceError;

/// Section id.
pub const SECTION_ID: &str = "closed-loop";

/// Simulated time of each walk, s.
pub const DURATION_S: f64 = 60.0;

fn data(path: &Path, e: impl std::fmt::Display) -> ReproduceError {
    ReproduceError::Data {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The rows of one controller file.
fn rows(path: &Path, label: &str, speed_band: &str) -> Result<Vec<Row>, ReproduceError> {
    let c = ReflexController::from_path(path).map_err(|e| data(path, e))?;
    let model = model_for(&c).map_err(|e| data(path, e))?;
    let opts = WalkOptions {
        duration_s: DURATION_S,
        record: Some(metab_gait::params::RecordOptions::default()),
        ..WalkOptions::default()
    };
    let o = walk(&model, &c, &opts).map_err(|e| data(path, e))?;
    let r = report(&o, &[]).map_err(|e| data(path, e))?;
    let pushes = push_test(&model, &c, 10.0, 5.0).map_err(|e| data(path, e))?;
    let recovered = pushes
        .iter()
        .filter(|t| t.push.recovered == Some(true))
        .count();
    let nan = f64::NAN;
    let mut v = vec![
        Row::info(
            label,
            "time walked of 60 s",
            "—",
            "60",
            r.fell_at_s.unwrap_or(r.duration_s),
            "s",
        ),
        Row::info(
            label,
            "mean speed after 3 s",
            "—",
            speed_band,
            r.mean_speed_m_per_s.unwrap_or(nan),
            "m/s",
        ),
        Row::info(
            label,
            "step time (emerges)",
            "—",
            "0.50–0.62",
            r.step_time_s.unwrap_or(nan),
            "s",
        ),
        Row::info(
            label,
            "whole-body metabolic rate",
            "—",
            "4.0–4.3 at 1.2 m/s",
            r.metabolic_rate_w_per_kg.unwrap_or(nan),
            "W/kg",
        ),
        Row::info(
            label,
            "gross cost of transport",
            "—",
            "≈ 3.3–3.6 near 1.3 m/s",
            r.cost_of_transport_j_per_kg_m.unwrap_or(nan),
            "J/(kg·m)",
        ),
        Row::info(
            label,
            "left/right step time ratio",
            "—",
            "0.95–1.05",
            r.left_right_step_time_ratio.unwrap_or(nan),
            "",
        ),
        Row::info(
            label,
            "±10 N·s trunk pushes recovered (of 8)",
            "—",
            "8",
            recovered as f64,
            "",
        ),
    ];
    if let Some(g) = &r.gait {
        v.push(Row::info(
            label,
            "double support per step",
            "—",
            "0.06–0.15",
            g.double_support_s,
            "s",
        ));
        v.push(Row::info(
            label,
            "Winter r: hip",
            "—",
            "≥ 0.90",
            g.winter.hip.r,
            "",
        ));
        v.push(Row::info(
            label,
            "Winter r: knee",
            "—",
            "≥ 0.90",
            g.winter.knee.r,
            "",
        ));
        v.push(Row::info(
            label,
            "Winter r: ankle",
            "—",
            "≥ 0.70",
            g.winter.ankle.r,
            "",
        ));
        if let Some(grf) = &g.grf {
            v.push(Row::info(
                label,
                "vertical GRF first peak",
                "—",
                "1.0–1.3",
                grf.first_peak_bw,
                "BW",
            ));
            v.push(Row::info(
                label,
                "vertical GRF mid-stance minimum",
                "—",
                "≤ 0.9",
                grf.midstance_min_bw,
                "BW",
            ));
        }
    }
    Ok(v)
}

/// The closed-loop section for the controller files `target_1_2` and `free`.
///
/// # Errors
/// [`ReproduceError::Data`] if a controller does not load or cannot start walking.
pub fn section(target_1_2: &Path, free: &Path) -> Result<Section, ReproduceError> {
    let mut rows_all = rows(target_1_2, "reflex-1.2 (target 1.2 m/s)", "1.15–1.25")?;
    rows_all.extend(rows(
        free,
        "reflex-free (free above 1.0 m/s)",
        "1.2–1.4 preferred",
    )?);
    Ok(Section {
        id: SECTION_ID.into(),
        title: "Closed-loop reflex walking: the shipped controllers against people".into(),
        protocol: format!(
            "Each controller walks {DURATION_S} s from its initial state (metab walk reflex \
             simulate); speed, cost and step times after the first 3 s, gait metrics \
             stride-averaged over the right strides after 3 s; then ±10 N·s on the trunk at \
             heel strike, mid-stance, push-off and mid-swing of the first right stride after \
             5 s, each walk going on 10 s after its push (metab walk reflex push-test)."
        ),
        rows: rows_all,
        notes: Vec::new(),
    })
}

/// The shipped controllers' paths, where the program finds its data.
pub fn shipped() -> (std::path::PathBuf, std::path::PathBuf) {
    (
        metab_gait::data::model_file("reflex-1.2.json"),
        metab_gait::data::model_file("reflex-free.json"),
    )
}
