//! Benchmark: one UMB03 energy-rate evaluation per muscle (target ≤ 20 ns).
//!
//! `cargo bench -p metab-energy`. Two workloads, best of several rounds each:
//! - *simulation*: 8 muscles along a smooth 1 kHz trajectory (each muscle cycling
//!   through shortening, lengthening, beyond-optimum and low activation), the way a
//!   simulation calls the model step after step;
//! - *scattered*: the same states in a pseudo-random order, so every branch of the
//!   model is unpredictable (a worst case).
//!
//! Then the other models and the smooth forms in simulation order (no target; for
//! comparison with the default path).

use std::hint::black_box;
use std::time::Instant;

use metab_energy::{
    Bhargava04Shortening, EnergyModel, EnergyOptions, EnergyParams, MuscleEnergy, MuscleMass,
    MuscleState,
};

const MUSCLES: usize = 8;

fn trajectory(steps: usize) -> Vec<[MuscleState; MUSCLES]> {
    (0..steps)
        .map(|k| {
            let t = k as f64 * 1e-3;
            std::array::from_fn(|j| {
                let phase = 2.0 * std::f64::consts::PI * (1.0 * t + j as f64 / MUSCLES as f64);
                let stim = 0.5 + 0.5 * phase.sin();
                MuscleState {
                    stim,
                    act: (0.5 + 0.5 * (phase - 0.3).sin()).max(0.01),
                    lce: 0.08 * (1.0 + 0.3 * phase.cos()),
                    lce_opt: 0.08,
                    vce: -0.08 * 0.3 * 2.0 * std::f64::consts::PI * phase.sin(),
                    fce: 1500.0 * stim,
                    fiso: 1.0 - (0.3 * phase.cos() / 0.56).powi(2),
                    fpe: 0.0,
                }
            })
        })
        .collect()
}

fn time_ns(rounds: usize, per_round: usize, mut f: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..7 {
        let t0 = Instant::now();
        for _ in 0..rounds {
            sink += f();
        }
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / (rounds * per_round) as f64);
    }
    black_box(sink);
    best
}

fn main() {
    let compile = |opts: &EnergyOptions| -> Vec<MuscleEnergy> {
        [20.0, 50.0, 50.0, 65.0, 45.0, 35.0, 50.0, 25.0]
            .iter()
            .map(|&ft| {
                let p = EnergyParams::new(ft, MuscleMass::from_fmax(2000.0, 0.08)).unwrap();
                MuscleEnergy::new(&p, opts).unwrap()
            })
            .collect()
    };
    let models = compile(&EnergyOptions::default());
    let steps = 2000;
    let traj = trajectory(steps);
    let simulate = |models: &[MuscleEnergy]| {
        time_ns(100, steps * MUSCLES, || {
            let mut s = 0.0;
            for states in &traj {
                for (m, st) in models.iter().zip(states) {
                    s += black_box(m).rates(black_box(st)).total;
                }
            }
            s
        })
    };
    let sim = simulate(&models);

    let flat: Vec<(usize, MuscleState)> = traj
        .iter()
        .flat_map(|states| states.iter().copied().enumerate())
        .collect();
    let mut order: Vec<usize> = (0..flat.len()).collect();
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    for i in (1..order.len()).rev() {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        order.swap(i, (x % (i as u64 + 1)) as usize);
    }
    let scattered = time_ns(100, flat.len(), || {
        let mut s = 0.0;
        for &i in &order {
            let (j, st) = &flat[i];
            s += black_box(&models[*j]).rates(black_box(st)).total;
        }
        s
    });
    println!("energy rate (UMB03), one muscle, simulation order: {sim:.2} ns/evaluation (target <= 20 ns)");
    println!("energy rate (UMB03), one muscle, scattered order:  {scattered:.2} ns/evaluation (worst case)");

    let variants = [
        EnergyModel::Umb10,
        EnergyModel::Uchida16,
        EnergyModel::BHARGAVA04,
        EnergyModel::Bhargava04 {
            shortening: Bhargava04Shortening::ForceDependent,
        },
    ];
    for (name, model) in [("umb03", EnergyModel::Umb03)]
        .into_iter()
        .chain(variants.iter().map(|m| (m.name(), *m)))
    {
        let exact = EnergyOptions::default().with_model(model);
        let t_exact = simulate(&compile(&exact));
        let t_smooth = simulate(&compile(&exact.with_smoothing(100.0)));
        let detail = match model {
            EnergyModel::Bhargava04 {
                shortening: Bhargava04Shortening::ForceDependent,
            } => ", force-dependent",
            _ => "",
        };
        println!(
            "energy rate ({name}{detail}), simulation order: exact {t_exact:.2} ns, smooth {t_smooth:.2} ns"
        );
    }
}
