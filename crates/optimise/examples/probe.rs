// throwaway gait probe (not committed)
use metab_gait::metrics::pearson;
use metab_gait::params::RecordOptions;
use metab_gait::winter::WinterGait;
use metab_gait::{simulate, GaitModel, SimOptions, StepParams};
fn main() {
    let model = GaitModel::load_default().unwrap();
    let w = WinterGait::shipped().unwrap();
    let bw = model.body_mass_kg() * 9.81;
    for path in std::env::args().skip(1) {
        let p = StepParams::from_path(&path).unwrap();
        let opts = SimOptions {
            record: Some(RecordOptions {
                every: 1,
                detail: true,
            }),
            ..SimOptions::default()
        };
        let o = simulate(&model, &p, &opts).unwrap();
        let tr = o.trajectory.as_ref().unwrap();
        let t = p.step_duration_s;
        let n = tr.time.len();
        let dt = tr.time[1] - tr.time[0];
        // double support: both feet > 5% BW
        let (mut ds, mut fr, mut fl) = (0.0, vec![], vec![]);
        for k in 0..n {
            let c = tr.contact_force_n[k];
            let r = c[0][1] + c[1][1];
            let l = c[2][1] + c[3][1];
            if r > 0.05 * bw && l > 0.05 * bw {
                ds += dt;
            }
            fr.push(r / bw);
            fl.push(l / bw);
        }
        // full cycle of the right leg: step (right) then mirror (left leg over the step)
        let mut hip = vec![];
        let mut knee = vec![];
        let mut ank = vec![];
        let mut grf = vec![];
        for k in 0..n {
            hip.push(tr.qpos[k][3]);
            knee.push(tr.qpos[k][4]);
            ank.push(tr.qpos[k][5]);
            grf.push(fr[k]);
        }
        for k in 0..n {
            hip.push(tr.qpos[k][6]);
            knee.push(tr.qpos[k][7]);
            ank.push(tr.qpos[k][8]);
            grf.push(fl[k]);
        }
        let pct: Vec<f64> = (0..2 * n)
            .map(|k| {
                if k < n {
                    50.0 * tr.time[k] / t
                } else {
                    50.0 + 50.0 * tr.time[k - n] / t
                }
            })
            .collect();
        let mut rs = [0.0; 3];
        let mut rms = [0.0; 3];
        for (j, s) in [&hip, &knee, &ank].iter().enumerate() {
            let wv: Vec<f64> = pct.iter().map(|&x| w.right_leg(x)[j]).collect();
            rs[j] = pearson(s, &wv);
            rms[j] = (s.iter().zip(&wv).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
                / s.len() as f64)
                .sqrt()
                .to_degrees();
        }
        let d = |v: &Vec<f64>, f: fn(f64, f64) -> f64, init: f64| {
            v.iter().fold(init, |a, &b| f(a, b)).to_degrees()
        };
        let last = tr.sites.last().unwrap();
        let step_len = last[2][0] - last[0][0];
        // stance of right foot over the cycle
        let stance: Vec<usize> = (0..2 * n).filter(|&k| grf[k] > 0.05).collect();
        let (s0, s1) = (stance[0], *stance.last().unwrap());
        let mid = (s0 + s1) / 2;
        let p1 = grf[s0..mid].iter().cloned().fold(0.0, f64::max);
        let p2 = grf[mid..=s1].iter().cloned().fold(0.0, f64::max);
        let i1 = s0 + grf[s0..mid].iter().position(|&x| x == p1).unwrap();
        let i2 = mid + grf[mid..=s1].iter().position(|&x| x == p2).unwrap();
        let mn = grf[i1..=i2].iter().cloned().fold(9.0, f64::min);
        let acts: Vec<String> = (0..8)
            .map(|m| {
                let a = (0..n)
                    .map(|k| tr.act[k][m].max(tr.act[k][m + 8]))
                    .fold(0.0, f64::max);
                format!("{:.2}", a)
            })
            .collect();
        for k in 0..30.min(n) {
            if k % 2 == 0 {
                let c = tr.contact_force_n[k];
                print!(
                    "t{:.0}ms hz{:.3} vz{:.2} vx{:.2} Fh{:.2} Ft{:.2} L{:.2} | ",
                    tr.time[k] * 1e3,
                    tr.sites[k][0][1],
                    if k + 1 < n {
                        (tr.sites[k + 1][0][1] - tr.sites[k][0][1]) / dt
                    } else {
                        0.0
                    },
                    if k + 1 < n {
                        (tr.sites[k + 1][0][0] - tr.sites[k][0][0]) / dt
                    } else {
                        0.0
                    },
                    c[0][1] / bw,
                    c[1][1] / bw,
                    (c[2][1] + c[3][1]) / bw
                );
            }
        }
        println!();
        println!("{path}\n  T {:.3} s  v {:.3}  W/kg {:.2} CoT {:.2}  steplen {:.3}  DS {:.0} ms  stance {:.0}%\n  knee swing {:.0}  hip flex {:.0} ext {:.0}  ankle pf {:.0} df {:.0}\n  r hip/knee/ank {:.2}/{:.2}/{:.2}  rms {:.1}/{:.1}/{:.1}\n  grf peaks {:.2} {:.2} min {:.2}  acts {}",
            t, o.mean_speed_m_per_s, o.metabolic_rate_w_per_kg, o.cost_of_transport_j_per_kg_m, step_len, ds*1000.0, 100.0*stance.len() as f64/(2*n) as f64,
            -d(&knee, f64::min, 0.0), d(&hip, f64::max, -9.0), d(&hip, f64::min, 9.0), d(&ank, f64::min, 9.0), d(&ank, f64::max, -9.0),
            rs[0], rs[1], rs[2], rms[0], rms[1], rms[2], p1, p2, mn, acts.join(" "));
    }
}
