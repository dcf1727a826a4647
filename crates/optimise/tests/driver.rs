//! The search driver's files and guards: a fresh run writes its files and a best.json that
//! simulates to exactly the reported numbers; a second fresh run into the same directory
//! refuses; resuming where there is no run is an error.

use std::path::PathBuf;
use std::sync::Arc;

use metab_gait::{GaitModel, StepParams};
use metab_optimise::driver::{run_search, Budget, Invocation, Quiet, RunSpec, SolverKind};
use metab_optimise::{OptimiseError, WalkProblem, WalkSettings};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metab-driver-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn model() -> Arc<GaitModel> {
    Arc::new(GaitModel::load_default().expect("model"))
}

#[test]
fn fresh_run_writes_files_and_refuses_reuse() {
    let out = tmpdir("fresh");
    let inv = Invocation {
        out: out.clone(),
        resume: false,
        threads: Some(2),
        stop: None,
    };
    let spec = RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(60), 3);
    let s = run_search(model(), Some(spec.clone()), &inv, Quiet).expect("run");
    assert_eq!(s.evaluations, 1 + 18 * 4); // start + whole generations up to ≥ 60
    for f in ["run.json", "best.json", "summary.json", "progress.jsonl"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let lines = std::fs::read_to_string(out.join("progress.jsonl")).unwrap();
    assert_eq!(lines.lines().count() as u64, s.generations);
    assert!(out
        .join("checkpoint")
        .join(format!("{}.arg", s.run_id))
        .is_file());

    // best.json is a StepParams file that simulates to exactly the reported numbers.
    let best = StepParams::from_path(out.join("best.json")).expect("best.json valid");
    let problem = WalkProblem::new(model(), WalkSettings::default()).unwrap();
    let o = problem.simulate(&best, false).unwrap();
    let reported = s.best.summary.as_ref().expect("summary");
    assert_eq!(o.distance_m.to_bits(), reported.distance_m.to_bits());
    assert_eq!(
        o.metabolic_rate_w_per_kg.to_bits(),
        reported.metabolic_rate_w_per_kg.to_bits()
    );
    let u = problem.encode(&best).unwrap();
    assert_eq!(problem.evaluate(&u).cost.to_bits(), s.best_cost.to_bits());

    // A fresh run into the same directory must refuse (it holds a checkpoint).
    let again = run_search(model(), Some(spec), &inv, Quiet);
    assert!(
        matches!(again, Err(OptimiseError::Checkpoint(_))),
        "{again:?}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn resume_without_a_run_is_an_error() {
    let out = tmpdir("noresume");
    let inv = Invocation {
        out: out.clone(),
        resume: true,
        threads: Some(1),
        stop: None,
    };
    assert!(run_search(model(), None, &inv, Quiet).is_err());
}

#[test]
fn budgets_parse() {
    assert_eq!(
        "20000".parse::<Budget>().unwrap(),
        Budget::Evaluations(20000)
    );
    assert_eq!("10m".parse::<Budget>().unwrap(), Budget::Seconds(600.0));
    assert_eq!("90s".parse::<Budget>().unwrap(), Budget::Seconds(90.0));
    for bad in ["", "0", "-5", "10h", "m", "1e3"] {
        assert!(bad.parse::<Budget>().is_err(), "{bad:?}");
    }
    assert!("cmaes".parse::<SolverKind>().is_ok());
    assert!("nelder".parse::<SolverKind>().is_err());
}

#[test]
fn pso_baseline_runs_and_reports() {
    let out = tmpdir("pso");
    let inv = Invocation {
        out: out.clone(),
        resume: false,
        threads: Some(2),
        stop: None,
    };
    let spec = RunSpec::new(1.2, SolverKind::Pso, Budget::Evaluations(72), 3);
    let s = run_search(model(), Some(spec), &inv, Quiet).expect("pso run");
    assert_eq!(s.evaluations, 72); // 18 seeded particles + 3 iterations of 18
    assert!(s.best_cost.is_finite());
    StepParams::from_path(out.join("best.json")).expect("best.json valid");
    let _ = std::fs::remove_dir_all(&out);
}
