//! Parallel efficiency of one CMA-ES population of walking evaluations: the same
//! population evaluated through argmin's `bulk_cost` in a rayon pool of 1 and of 2 threads.
//! Prints ns per evaluation, the speedup and the efficiency (speedup / 2), and the load
//! average (the machine is shared; a busy machine lowers the efficiency).

use std::sync::Arc;
use std::time::Instant;

use argmin::core::{CostFunction, Problem};
use metab_gait::GaitModel;
use metab_optimise::cmaes::default_popsize;
use metab_optimise::driver::load_average;
use metab_optimise::{BoxTransform, WalkProblem, WalkSettings};

fn population(problem: &WalkProblem, lambda: usize) -> Vec<Vec<f64>> {
    let x0 = problem.emg_start(0.55, 0.05, 0.35).expect("start");
    let bounds = BoxTransform::unit(x0.len());
    let u0 = bounds.from_box(&x0).expect("inside");
    // Deterministic spread (a cheap LCG), σ ≈ 0.02 in unit space: clean steps of similar length, like a late generation.
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    (0..lambda)
        .map(|_| {
            let u: Vec<f64> = u0
                .iter()
                .map(|v| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let r = (s >> 11) as f64 / (1u64 << 53) as f64;
                    v + 0.02 * (2.0 * r - 1.0) * 1.7
                })
                .collect();
            bounds.to_box(&u)
        })
        .collect()
}

/// One population's wall time through `bulk_cost` in `pool`, and the costs.
fn time_once(
    pool: &rayon::ThreadPool,
    wrapped: &mut Problem<WalkProblem>,
    pop: &[Vec<f64>],
) -> (f64, Vec<f64>) {
    let t = Instant::now();
    let costs = pool.install(|| wrapped.bulk_cost(pop)).expect("costs");
    (t.elapsed().as_secs_f64(), costs)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let model = Arc::new(GaitModel::load_default().expect("model"));
    let problem = WalkProblem::new(model, WalkSettings::default()).expect("problem");
    let lambda = default_popsize(problem.dim());
    let pop = population(&problem, lambda);
    let rounds = 15;
    let load0 = load_average();
    let pool1 = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let pool2 = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let mut wrapped = Problem::new(problem.clone());
    let (_, c1) = time_once(&pool1, &mut wrapped, &pop); // warm-up
    let (_, c2) = time_once(&pool2, &mut wrapped, &pop);
    assert_eq!(
        c1.iter().map(|c| c.to_bits()).collect::<Vec<_>>(),
        c2.iter().map(|c| c.to_bits()).collect::<Vec<_>>(),
        "costs differ between 1 and 2 threads"
    );
    let single = problem.cost(&pop[0]).expect("cost");
    assert_eq!(single.to_bits(), c1[0].to_bits());
    // Interleaved rounds, so a burst of load from elsewhere hits both alike; the quietest
    // round of each is the measurement, the median is printed beside it.
    let (mut r1, mut r2) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        r1.push(time_once(&pool1, &mut wrapped, &pop).0 / lambda as f64);
        r2.push(time_once(&pool2, &mut wrapped, &pop).0 / lambda as f64);
    }
    let load1 = load_average();
    let t1 = r1.iter().copied().fold(f64::INFINITY, f64::min);
    let t2 = r2.iter().copied().fold(f64::INFINITY, f64::min);
    // each round's own ratio: a burst of load that lasts a round hits both variants
    let mut per_round: Vec<f64> = r1.iter().zip(&r2).map(|(a, b)| a / b / 2.0).collect();
    let per_round_eff = median(&mut per_round);
    let (m1, m2) = (median(&mut r1), median(&mut r2));
    let speedup = t1 / t2;
    println!(
        "population: λ = {lambda}, n = {}, {rounds} interleaved rounds",
        problem.dim()
    );
    println!(
        "1 thread : {:>10.0} ns/evaluation (quietest round; median {:.0})",
        t1 * 1e9,
        m1 * 1e9
    );
    println!(
        "2 threads: {:>10.0} ns/evaluation (quietest round; median {:.0})",
        t2 * 1e9,
        m2 * 1e9
    );
    println!(
        "speedup {speedup:.3}, parallel efficiency {:.1} % (medians: {:.1} %)",
        100.0 * speedup / 2.0,
        100.0 * m1 / m2 / 2.0
    );
    println!(
        "parallel efficiency, median of the {rounds} per-round ratios: {:.1} %",
        100.0 * per_round_eff
    );
    println!(
        "load average (1 min) before/after: {:?} / {:?} on {} cores",
        load0,
        load1,
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
}
