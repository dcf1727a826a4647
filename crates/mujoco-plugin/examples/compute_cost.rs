//! Cost of `Instance::compute` alone (no MuJoCo): 50 muscles, terms and energy on.
//! `cargo run --release --example compute_cost` (with scripts/plugin-env's variables).

use std::hint::black_box;
use std::time::Instant;

use metab_mujoco_map::ActuatorParams;
use metab_mujoco_plugin::{ActuatorView, Config, Instance};

fn main() {
    let n = 50;
    let prm = [0.75, 1.05, 100.0, 1.0, 0.5, 1.6, 1.5, 1.3, 1.2, 0.0];
    let actuators: Vec<ActuatorView> = (0..n)
        .map(|i| ActuatorView {
            name: format!("m{i}"),
            muscle: true,
            muscle_bias: Some(true),
            act_adr: Some(i),
            ctrl_adr: i,
            out_adr: i,
            params: ActuatorParams {
                gainprm: prm,
                biasprm: prm,
                lengthrange: [0.1, 0.13],
                acc0: 10.0,
            },
        })
        .collect();
    let get = |k: &str| match k {
        "terms" | "energy" => Some("true".to_string()),
        _ => None,
    };
    let inst = Instance::new(&Config::parse(get).unwrap(), &actuators).unwrap();
    let ctrl: Vec<f64> = (0..n).map(|i| 0.2 + 0.6 * (i as f64 / n as f64)).collect();
    let act = ctrl.clone();
    let length: Vec<f64> = (0..n).map(|i| 0.1 + 0.03 * (i as f64 / n as f64)).collect();
    let velocity: Vec<f64> = (0..n)
        .map(|i| -0.05 + 0.1 * (i as f64 / n as f64))
        .collect();
    let force: Vec<f64> = (0..n).map(|i| -20.0 - (i as f64)).collect();
    let mut out = vec![0.0; inst.dim()];
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(200_000);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(inst.compute(
                black_box(&ctrl),
                &act,
                &length,
                &velocity,
                &force,
                0.0,
                &mut out,
            ));
        }
        best = best.min(t.elapsed().as_nanos() as f64 / reps as f64);
    }
    println!(
        "Instance::compute: {best:.0} ns per call, {:.1} ns per muscle",
        best / n as f64
    );
    println!(
        "MuscleEnergy::rates alone: {:.1} ns per muscle",
        rates_only()
    );
}

/// `MuscleEnergy::rates` alone on the same kind of states, ns per muscle.
fn rates_only() -> f64 {
    use metab_energy::{EnergyOptions, EnergyParams, MuscleEnergy, MuscleMass, MuscleState};
    let p = EnergyParams::new(50.0, MuscleMass::Kg(0.1)).unwrap();
    let e = MuscleEnergy::new(&p, &EnergyOptions::default()).unwrap();
    let states: Vec<MuscleState> = (0..50)
        .map(|i| {
            let x = i as f64 / 50.0;
            MuscleState {
                stim: 0.2 + 0.6 * x,
                act: 0.2 + 0.6 * x,
                lce: 0.09 + 0.03 * x,
                lce_opt: 0.1,
                vce: -0.05 + 0.1 * x,
                fce: 20.0 + 50.0 * x,
                fiso: 0.9,
                fpe: 0.0,
            }
        })
        .collect();
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(200_000);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            let mut s = 0.0;
            for st in black_box(&states) {
                s += e.rates(st).total;
            }
            black_box(s);
        }
        best = best.min(t.elapsed().as_nanos() as f64 / reps as f64 / 50.0);
    }
    best
}
