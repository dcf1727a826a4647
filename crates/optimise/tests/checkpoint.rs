//! Checkpoints: a run that crashes and is resumed from its checkpoint ends exactly where an
//! uninterrupted run ends; fresh runs refuse old checkpoints; resume without one is an error.

mod common;

use std::sync::atomic::{AtomicU64, Ordering};

use argmin::core::checkpointing::CheckpointingFrequency;
use argmin::core::{CostFunction, Error, Executor, State};
use common::{Rastrigin, Rosenbrock};
use metab_optimise::{CmaEs, CmaesConfig, CmaesState, OptimiseError, RunCheckpoint};

/// A test function that fails (like a crash) after a given number of evaluations.
struct Crashing<F> {
    f: F,
    after: u64,
    count: AtomicU64,
}

impl<F: CostFunction<Param = Vec<f64>, Output = f64>> CostFunction for Crashing<F> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        if self.count.fetch_add(1, Ordering::SeqCst) >= self.after {
            return Err(Error::msg("simulated crash"));
        }
        self.f.cost(x)
    }
}

fn config() -> CmaesConfig {
    CmaesConfig {
        sigma0: 0.5,
        seed: 123,
        max_evals: Some(2_000),
        ..Default::default()
    }
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metab-optimise-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `f` from `x0` with `cfg` uninterrupted, and again crashing after `crash_after`
/// evaluations and resuming from the checkpoint; both must end bit for bit alike. Returns
/// the uninterrupted solver and the one loaded from the checkpoint.
fn assert_resume_matches<F>(
    name: &str,
    f: impl Fn() -> F,
    x0: Vec<f64>,
    cfg: CmaesConfig,
    crash_after: u64,
) -> (CmaEs, CmaEs)
where
    F: CostFunction<Param = Vec<f64>, Output = f64> + Sync,
{
    let full = Executor::new(f(), CmaEs::new(x0.clone(), cfg.clone()).unwrap())
        .ctrlc(false)
        .run()
        .unwrap();

    let dir = tmpdir(name);
    let cp = RunCheckpoint::fresh(&dir, "run-a", CheckpointingFrequency::Always).unwrap();
    let crashing = Crashing {
        f: f(),
        after: crash_after,
        count: AtomicU64::new(0),
    };
    let crashed = Executor::new(crashing, CmaEs::new(x0, cfg).unwrap())
        .ctrlc(false)
        .checkpointing(cp.clone())
        .run();
    assert!(crashed.is_err(), "the crashing run should fail");
    assert!(cp.exists());

    // A fresh run into the same directory must refuse.
    assert!(matches!(
        RunCheckpoint::fresh(&dir, "run-b", CheckpointingFrequency::Always),
        Err(OptimiseError::Checkpoint(_))
    ));

    let cp2 = RunCheckpoint::resume(&dir, CheckpointingFrequency::Always).unwrap();
    assert_eq!(cp2.run_id(), "run-a");
    let (solver, state): (CmaEs, CmaesState) = cp2.load_for_resume().unwrap();
    assert!(solver.evaluations() > 1 && solver.evaluations() <= crash_after);
    let loaded = solver.clone();
    let resumed = Executor::new(f(), solver)
        .configure(|_| state)
        .ctrlc(false)
        .checkpointing(cp2)
        .run()
        .unwrap();

    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(resumed.solver.evaluations(), full.solver.evaluations());
    assert_eq!(
        resumed.state.get_best_cost().to_bits(),
        full.state.get_best_cost().to_bits()
    );
    assert_eq!(
        bits(resumed.state.get_best_param().unwrap()),
        bits(full.state.get_best_param().unwrap())
    );
    assert_eq!(bits(&resumed.solver.mean()), bits(&full.solver.mean()));
    assert_eq!(
        resumed.solver.sigma().to_bits(),
        full.solver.sigma().to_bits()
    );
    assert_eq!(resumed.solver.restarts_done(), full.solver.restarts_done());
    let _ = std::fs::remove_dir_all(&dir);
    (full.solver, loaded)
}

#[test]
fn resumed_run_matches_uninterrupted_run() {
    assert_resume_matches("roundtrip", || Rosenbrock, vec![0.0; 10], config(), 777);
}

#[test]
fn a_run_resumed_after_an_ipop_restart_matches_the_uninterrupted_run() {
    // Rastrigin stops by itself after 3621 evaluations at this seed (see the convergence
    // tests); crashing at 8000 leaves a checkpoint taken after the first restart.
    let cfg = CmaesConfig {
        sigma0: 2.0,
        seed: 5,
        max_evals: Some(20_000),
        restarts: 4,
        ..Default::default()
    };
    let (_, loaded) =
        assert_resume_matches("ipop-roundtrip", || Rastrigin, vec![3.0; 10], cfg, 8_000);
    assert!(loaded.restarts_done() >= 1, "checkpoint before any restart");
}

#[test]
fn resume_without_checkpoint_is_an_error() {
    let dir = tmpdir("none");
    assert!(matches!(
        RunCheckpoint::resume(&dir, CheckpointingFrequency::Always),
        Err(OptimiseError::Checkpoint(_))
    ));
    std::fs::create_dir_all(&dir).unwrap();
    assert!(RunCheckpoint::resume(&dir, CheckpointingFrequency::Always).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_run_ids_are_rejected() {
    let dir = tmpdir("ids");
    for id in ["", "a/b", "x.partial", "sp ace"] {
        assert!(RunCheckpoint::fresh(&dir, id, CheckpointingFrequency::Always).is_err());
    }
}

#[test]
fn interrupted_state_resumes_instead_of_stopping() {
    // A state saved after Ctrl-C is marked terminated; load_for_resume clears that.
    let dir = tmpdir("interrupt");
    let cp = RunCheckpoint::fresh(&dir, "int", CheckpointingFrequency::Never).unwrap();
    let cfg = CmaesConfig {
        max_evals: Some(200),
        ..config()
    };
    let res = Executor::new(Rosenbrock, CmaEs::new(vec![0.0; 5], cfg).unwrap())
        .ctrlc(false)
        .run()
        .unwrap();
    let state = res
        .state
        .terminate_with(argmin::core::TerminationReason::Interrupt);
    argmin::core::checkpointing::Checkpoint::save(&cp, &res.solver, &state).unwrap();
    let (_, loaded): (CmaEs, CmaesState) = cp.load_for_resume().unwrap();
    assert!(!loaded.terminated());
    let _ = std::fs::remove_dir_all(&dir);
}
