//! CMA-ES converges on the standard test functions (sphere, ellipsoid, Rosenbrock; n = 10..30).

mod common;

use argmin::core::{CostFunction, Error, Executor, State};
use common::{Ellipsoid, Rastrigin, Rosenbrock, Sphere};
use metab_optimise::{BoxTransform, CmaEs, CmaesConfig, CmaesStop};

fn run<O>(problem: O, x0: Vec<f64>, cfg: CmaesConfig) -> (Vec<f64>, f64, CmaEs)
where
    O: CostFunction<Param = Vec<f64>, Output = f64> + Sync,
{
    let solver = CmaEs::new(x0, cfg).unwrap();
    let res = Executor::new(problem, solver).ctrlc(false).run().unwrap();
    let best = res.state.get_best_param().unwrap().clone();
    eprintln!(
        "n = {}: f = {:.3e} after {} evaluations ({} generations, stop {:?})",
        best.len(),
        res.state.get_best_cost(),
        res.solver.evaluations(),
        res.solver.generation(),
        res.solver.stop_reason()
    );
    (best, res.state.get_best_cost(), res.solver)
}

#[test]
fn sphere_converges_n10_to_n30() {
    for n in [10, 20, 30] {
        let cfg = CmaesConfig {
            sigma0: 1.0,
            seed: 11,
            max_evals: Some(200_000),
            tol_fun: 1e-14,
            ..Default::default()
        };
        let (best, f, es) = run(Sphere { centre: 2.0 }, vec![0.0; n], cfg);
        assert!(f < 1e-10, "n = {n}: f = {f}");
        assert!(best.iter().all(|v| (v - 2.0).abs() < 1e-4));
        // A correct CMA-ES needs only a few hundred·n evaluations on the sphere.
        assert!(
            es.evaluations() < 600 * n as u64,
            "n = {n}: {} evaluations",
            es.evaluations()
        );
        assert_ne!(es.stop_reason(), Some(CmaesStop::MaxEvals));
    }
}

#[test]
fn ellipsoid_converges_n10_and_n20() {
    // Condition 1e6 needs the covariance to learn the scaling: without adaptation CMA-ES
    // would stall far above 1e-10 within this budget.
    for n in [10, 20] {
        let cfg = CmaesConfig {
            sigma0: 1.0,
            seed: 5,
            max_evals: Some(100_000),
            tol_fun: 1e-14,
            ..Default::default()
        };
        let (_, f, es) = run(Ellipsoid, vec![1.0; n], cfg);
        assert!(
            f < 1e-10,
            "n = {n}: f = {f} after {} evaluations",
            es.evaluations()
        );
        // The learned C matches the problem's 1e6 condition: axis ratio ~ 1e3.
        assert!(
            es.axis_ratio() > 300.0 && es.axis_ratio() < 3000.0,
            "axis ratio {}",
            es.axis_ratio()
        );
    }
}

#[test]
fn rosenbrock_converges_n10_to_n30() {
    for (n, seed) in [(10, 1), (20, 2), (30, 3)] {
        let cfg = CmaesConfig {
            sigma0: 0.5,
            seed,
            max_evals: Some(400_000),
            tol_fun: 1e-14,
            ..Default::default()
        };
        let (best, f, es) = run(Rosenbrock, vec![0.0; n], cfg);
        assert!(
            f < 1e-10,
            "n = {n}: f = {f} after {} evaluations",
            es.evaluations()
        );
        assert!(best.iter().all(|v| (v - 1.0).abs() < 1e-3));
    }
}

/// Records whether any candidate left the box.
struct BoxedSphere {
    target: Vec<f64>,
}

impl CostFunction for BoxedSphere {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        if x.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(Error::msg(format!("candidate outside the unit box: {x:?}")));
        }
        Ok(x.iter()
            .zip(&self.target)
            .map(|(a, b)| (a - b).powi(2))
            .sum())
    }
}

#[test]
fn bounded_optimum_on_and_inside_the_box() {
    // Half the coordinates want to go to −0.5 (outside): the optimum is on the bound 0.
    let n = 12;
    let target: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { -0.5 } else { 0.7 })
        .collect();
    let cfg = CmaesConfig {
        sigma0: 0.3,
        seed: 9,
        bounds: Some(BoxTransform::unit(n)),
        max_evals: Some(60_000),
        ..Default::default()
    };
    let (best, f, _) = run(
        BoxedSphere {
            target: target.clone(),
        },
        vec![0.5; n],
        cfg,
    );
    let f_opt = (n / 2) as f64 * 0.25;
    assert!(f - f_opt < 1e-8, "f = {f}, optimum {f_opt}");
    for (i, v) in best.iter().enumerate() {
        let want = if i % 2 == 0 { 0.0 } else { 0.7 };
        assert!((v - want).abs() < 1e-4, "x[{i}] = {v}, want {want}");
    }
}

#[test]
fn evaluation_budget_is_respected_and_reported() {
    let cfg = CmaesConfig {
        sigma0: 0.5,
        seed: 4,
        max_evals: Some(1_000),
        ..Default::default()
    };
    let (_, _, es) = run(Rosenbrock, vec![0.0; 20], cfg);
    assert_eq!(es.stop_reason(), Some(CmaesStop::MaxEvals));
    let lambda = es.popsize() as u64;
    // 1 (start) + whole generations; stops at the first generation boundary ≥ budget.
    assert!(es.evaluations() >= 1_000 && es.evaluations() < 1_000 + lambda);
    assert_eq!((es.evaluations() - 1) % lambda, 0);
}

#[test]
fn wall_budget_stops_the_run() {
    struct Slow;
    impl CostFunction for Slow {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
            std::thread::sleep(std::time::Duration::from_millis(2));
            Ok(x.iter().map(|v| v * v).sum())
        }
    }
    let cfg = CmaesConfig {
        seed: 4,
        wall_budget_s: Some(0.3),
        ..Default::default()
    };
    let (_, _, es) = run(Slow, vec![1.0; 4], cfg);
    assert_eq!(es.stop_reason(), Some(CmaesStop::WallBudget));
    assert!(
        es.elapsed_s() >= 0.3 && es.elapsed_s() < 1.5,
        "elapsed {}",
        es.elapsed_s()
    );
}

#[test]
fn nan_costs_rank_last_and_do_not_break_the_run() {
    struct Holes;
    impl CostFunction for Holes {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
            if x[0] > 1.5 {
                return Ok(f64::NAN);
            }
            Ok(x.iter().map(|v| (v - 1.0).powi(2)).sum())
        }
    }
    let cfg = CmaesConfig {
        sigma0: 1.0,
        seed: 3,
        max_evals: Some(20_000),
        ..Default::default()
    };
    let (best, f, _) = run(Holes, vec![0.0; 6], cfg);
    assert!(f < 1e-10, "f = {f}");
    assert!(best.iter().all(|v| (v - 1.0).abs() < 1e-4));
}

#[test]
fn separable_phase_learns_axis_parallel_scales_faster() {
    // Axis-parallel ellipsoid, n = 30: a diagonal phase should need clearly fewer
    // evaluations than full CMA-ES (whose covariance learns at rate ~1/n²).
    let n = 30;
    let run_with = |diag: u64| {
        let cfg = CmaesConfig {
            sigma0: 1.0,
            seed: 8,
            max_evals: Some(300_000),
            tol_fun: 1e-14,
            diagonal_generations: diag,
            ..Default::default()
        };
        let (_, f, es) = run(Ellipsoid, vec![1.0; n], cfg);
        assert!(f < 1e-10, "diag {diag}: f = {f}");
        es.evaluations()
    };
    let full = run_with(0);
    let sep = run_with(u64::MAX);
    assert!(
        (sep as f64) < 0.5 * full as f64,
        "separable {sep} vs full {full} evaluations"
    );
}

#[test]
fn ipop_restarts_keep_the_first_run_and_find_a_better_minimum() {
    // Rastrigin, n = 10: the default population stops in a local minimum; IPOP restarts
    // with 2λ, 4λ, ... from the same start. The first run is the no-restart run (same
    // random stream), so restarting can only improve on it; here it must, clearly.
    let cfg = |restarts: u32| CmaesConfig {
        sigma0: 2.0,
        seed: 5,
        max_evals: Some(60_000),
        restarts,
        ..Default::default()
    };
    let (_, f1, single) = run(Rastrigin, vec![3.0; 10], cfg(0));
    let (_, f_ipop, ipop) = run(Rastrigin, vec![3.0; 10], cfg(6));
    assert_ne!(
        single.stop_reason(),
        Some(CmaesStop::MaxEvals),
        "the single run must stop by itself"
    );
    assert!(ipop.restarts_done() >= 2, "{}", ipop.restarts_done());
    assert_eq!(
        ipop.popsize(),
        single.popsize() << ipop.restarts_done(),
        "each restart doubles λ"
    );
    assert!(f_ipop < 0.5 * f1, "IPOP {f_ipop} vs single {f1}");
}
