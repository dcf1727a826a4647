//! Plain-text table of [`GaitMetrics`] (its `Display`), for `metab walk simulate` and
//! the reproduction report.

use std::fmt;

use super::{GaitMetrics, JointFit, LOADED_FOOT_BW, NEAR_WINDOW_PCT};

/// `r` with two decimals, `-` if undefined (a constant curve).
fn r(j: &JointFit) -> String {
    if j.r.is_finite() {
        format!("{:.2}", j.r)
    } else {
        "-".into()
    }
}

impl fmt::Display for GaitMetrics {
    /// Indented lines, one quantity each, then one line per muscle group.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "  gait (first step as one right-leg cycle, bilateral symmetry):"
        )?;
        writeln!(
            f,
            "    step                   {:.3} s, {:.3} m (heel to heel), cadence {:.1} steps/min",
            self.step_duration_s, self.step_length_m, self.cadence_steps_per_min
        )?;
        writeln!(
            f,
            "    double support         {:.3} s (both feet ≥ {:.0} % BW)",
            self.double_support_s,
            LOADED_FOOT_BW * 100.0
        )?;
        writeln!(
            f,
            "    peaks                  swing knee flexion {:.1}°, hip flexion {:+.1}°, hip extension {:+.1}°, ankle plantarflexion {:+.1}°",
            self.swing_knee_peak_deg,
            self.hip_flexion_peak_deg,
            self.hip_extension_peak_deg,
            self.ankle_plantarflexion_peak_deg
        )?;
        let w = &self.winter;
        writeln!(
            f,
            "    vs Winter's mean       r hip {} / knee {} / ankle {}; RMS {:.1} / {:.1} / {:.1}°",
            r(&w.hip),
            r(&w.knee),
            r(&w.ankle),
            w.hip.rms_deg,
            w.knee.rms_deg,
            w.ankle.rms_deg
        )?;
        match &self.grf {
            Some(g) => writeln!(
                f,
                "    vertical GRF (right)   first peak {:.2} BW, mid-stance minimum {:.2} BW, second peak {:.2} BW",
                g.first_peak_bw, g.midstance_min_bw, g.second_peak_bw
            )?,
            None => writeln!(f, "    vertical GRF (right)   no stance")?,
        }
        writeln!(
            f,
            "    muscle group           peak ACT at % cycle, share of ACT inside Perry's EMG window (peak within {NEAR_WINDOW_PCT:.0} % of it)"
        )?;
        for g in &self.muscle_groups {
            writeln!(
                f,
                "      {:<20} {:.3} at {:>4.0} %, {} inside ({})",
                g.group,
                g.peak_act,
                g.peak_at_pct,
                g.share_in_emg_window
                    .map_or("-".into(), |s| format!("{:.0} %", 100.0 * s)),
                if g.peak_in_window {
                    "peak inside"
                } else if g.peak_near_window {
                    "peak near"
                } else {
                    "peak outside"
                }
            )?;
        }
        Ok(())
    }
}
