//! Winter's normal-gait ensemble averages (right leg, one cycle from right heel strike),
//! as shipped in `data/winter-normal-gait.csv` (a copy of
//! `shared/reference/winter-normal-gait.csv`; source and conventions in its header).

use crate::error::GaitError;

/// The CSV shipped with the crate.
pub const WINTER_CSV: &str = include_str!("../data/winter-normal-gait.csv");

/// Stride duration of Winter's natural-cadence data, s (from the CSV header).
pub const WINTER_STRIDE_S: f64 = 1.1396;
/// Walking speed of Winter's data, m/s (from the CSV header).
pub const WINTER_SPEED_M_PER_S: f64 = 1.325;

/// One gait cycle of Winter's data, sampled every 2 % from right heel strike (0 %) to
/// 98 %; angles in rad with the gait2d signs (hip + flexion, knee + hyperextension,
/// ankle + dorsiflexion), ground reaction forces of the right foot in body weights, each
/// with the between-subject standard deviation of the source.
#[derive(Debug, Clone, PartialEq)]
pub struct WinterGait {
    /// Percent of the gait cycle of each sample.
    pub percent: Vec<f64>,
    /// Hip flexion, rad.
    pub hip: Vec<f64>,
    /// Knee angle, rad.
    pub knee: Vec<f64>,
    /// Ankle angle, rad.
    pub ankle: Vec<f64>,
    /// Horizontal GRF on the right foot, BW (+ forward).
    pub grf_x_bw: Vec<f64>,
    /// Vertical GRF on the right foot, BW (+ up).
    pub grf_y_bw: Vec<f64>,
    /// Standard deviation of [`Self::hip`], [`Self::knee`], [`Self::ankle`], rad.
    pub angle_sd: [Vec<f64>; 3],
    /// Standard deviation of [`Self::grf_y_bw`], BW (floored at 0.05 BW by the source: a
    /// tracking-weight floor, not Winter's data; see the CSV header).
    pub grf_y_sd_bw: Vec<f64>,
}

impl WinterGait {
    /// The data shipped with the crate.
    ///
    /// # Errors
    /// [`GaitError::Data`] if the embedded CSV does not parse (not expected).
    pub fn shipped() -> Result<Self, GaitError> {
        Self::parse(WINTER_CSV)
    }

    /// Parses the CSV format of `winter-normal-gait.csv` (lines starting with `#` are
    /// comments; columns found by header name).
    ///
    /// # Errors
    /// [`GaitError::Data`] naming the missing column or bad line.
    pub fn parse(text: &str) -> Result<Self, GaitError> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header: Vec<&str> = lines
            .next()
            .ok_or_else(|| GaitError::Data("Winter CSV has no header".into()))?
            .split(',')
            .collect();
        let col = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| GaitError::Data(format!("Winter CSV lacks column {name}")))
        };
        let cols = [
            col("percent_gait_cycle")?,
            col("hip_flexion_deg")?,
            col("knee_angle_deg")?,
            col("ankle_angle_deg")?,
            col("grf_x_bw")?,
            col("grf_y_bw")?,
            col("hip_flexion_sd_deg")?,
            col("knee_angle_sd_deg")?,
            col("ankle_angle_sd_deg")?,
            col("grf_y_sd_bw")?,
        ];
        let mut w = WinterGait {
            percent: vec![],
            hip: vec![],
            knee: vec![],
            ankle: vec![],
            grf_x_bw: vec![],
            grf_y_bw: vec![],
            angle_sd: Default::default(),
            grf_y_sd_bw: vec![],
        };
        for (n, line) in lines.enumerate() {
            let f: Vec<&str> = line.split(',').collect();
            let mut v = [0.0; 10];
            for (k, &c) in cols.iter().enumerate() {
                v[k] = f
                    .get(c)
                    .and_then(|s| s.trim().parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        GaitError::Data(format!("Winter CSV data line {}: bad field {c}", n + 1))
                    })?;
            }
            w.percent.push(v[0]);
            w.hip.push(v[1].to_radians());
            w.knee.push(v[2].to_radians());
            w.ankle.push(v[3].to_radians());
            w.grf_x_bw.push(v[4]);
            w.grf_y_bw.push(v[5]);
            for j in 0..3 {
                w.angle_sd[j].push(v[6 + j].to_radians());
            }
            w.grf_y_sd_bw.push(v[9]);
        }
        if w.percent.len() < 10 {
            return Err(GaitError::Data(
                "Winter CSV has fewer than 10 samples".into(),
            ));
        }
        Ok(w)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.percent.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.percent.is_empty()
    }

    /// Right-leg `[hip, knee, ankle]` (rad) at `percent` of the cycle (periodic linear
    /// interpolation; samples are evenly spaced).
    pub fn right_leg(&self, percent: f64) -> [f64; 3] {
        let n = self.len();
        let step = 100.0 / n as f64;
        let x = percent.rem_euclid(100.0) / step;
        let i0 = (x.floor() as usize) % n;
        let i1 = (i0 + 1) % n;
        let t = x - x.floor();
        let lerp = |v: &[f64]| v[i0] + t * (v[i1] - v[i0]);
        [lerp(&self.hip), lerp(&self.knee), lerp(&self.ankle)]
    }

    /// Left-leg angles at `percent` of the right leg's cycle (the left leg is half a cycle
    /// ahead: its angles are the right leg's at `percent + 50`).
    pub fn left_leg(&self, percent: f64) -> [f64; 3] {
        self.right_leg(percent + 50.0)
    }

    /// Angular velocities `[hip, knee, ankle]` of the right leg, rad/s, at `percent`,
    /// by central differences over ±2 % for a stride of `stride_s` seconds.
    pub fn right_leg_rate(&self, percent: f64, stride_s: f64) -> [f64; 3] {
        let dp = 100.0 / self.len() as f64;
        let a = self.right_leg(percent + dp);
        let b = self.right_leg(percent - dp);
        let dt = 2.0 * dp / 100.0 * stride_s;
        [(a[0] - b[0]) / dt, (a[1] - b[1]) / dt, (a[2] - b[2]) / dt]
    }

    /// Left-leg angular velocities at `percent` of the right leg's cycle.
    pub fn left_leg_rate(&self, percent: f64, stride_s: f64) -> [f64; 3] {
        self.right_leg_rate(percent + 50.0, stride_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_data_parse() {
        let w = WinterGait::shipped().unwrap();
        assert_eq!(w.len(), 50);
        assert!((w.hip[0].to_degrees() - 19.33).abs() < 1e-9);
        // knee flexion is negative all cycle, peaking in swing near −65°
        let min_knee = w.knee.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((min_knee.to_degrees() + 64.86).abs() < 1e-9);
        assert!((w.angle_sd[0][0].to_degrees() - 5.64).abs() < 1e-9);
        assert!((w.angle_sd[2][1].to_degrees() - 4.36).abs() < 1e-9);
        assert_eq!(w.grf_y_sd_bw[1], 0.1335);
        // left leg is the right leg half a cycle later
        assert_eq!(w.left_leg(0.0), w.right_leg(50.0));
        // stance impulse of vertical GRF ≈ 1 BW averaged over the stride, both feet
        let mean_y: f64 = w.grf_y_bw.iter().sum::<f64>() / w.len() as f64;
        assert!((2.0 * mean_y - 1.0).abs() < 0.05, "{mean_y}");
    }

    #[test]
    fn bad_csv_is_an_error() {
        assert!(WinterGait::parse("a,b\n1,2\n").is_err());
    }
}
