//! Ctrl-C: SIGINT stops a run after its current generation, keeps its checkpoint and
//! best-so-far; `--resume` then ends exactly where an uninterrupted run ends.
//! One test in its own binary: the Ctrl-C handler is process-wide and set once.

use std::path::PathBuf;
use std::sync::Arc;

use metab_gait::GaitModel;
use metab_optimise::driver::{
    run_search, Budget, Invocation, ProgressLine, ProgressSink, Quiet, RunSpec, SolverKind,
};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metab-ctrlc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Sends SIGINT to this process after generation 2.
struct Interrupter;
impl ProgressSink for Interrupter {
    fn generation(&mut self, l: &ProgressLine) {
        if l.generation == 2 {
            let ok = std::process::Command::new("kill")
                .args(["-INT", &std::process::id().to_string()])
                .status()
                .map(|s| s.success())
                .unwrap_or(false);
            assert!(ok, "could not send SIGINT");
            // give the signal time to arrive before the next generation starts
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
    }
    fn message(&mut self, _: &str) {}
}

#[test]
fn interrupted_run_resumes_to_the_uninterrupted_result() {
    let model = Arc::new(GaitModel::load_default().expect("model"));
    let spec = RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(120), 5);

    let out_a = tmpdir("a");
    let inv_a = Invocation {
        out: out_a.clone(),
        resume: false,
        threads: Some(2),
        stop: None,
    };
    let first = run_search(model.clone(), Some(spec.clone()), &inv_a, Interrupter).unwrap();
    assert!(first.interrupted, "stop: {}", first.stop);
    assert!(first.evaluations < 120);
    assert!(out_a.join("best.json").is_file());
    let resume = Invocation {
        resume: true,
        ..inv_a.clone()
    };
    let resumed = run_search(model.clone(), None, &resume, Quiet).unwrap();
    assert!(!resumed.interrupted);

    let out_b = tmpdir("b");
    let inv_b = Invocation {
        out: out_b.clone(),
        resume: false,
        threads: Some(1),
        stop: None,
    };
    let straight = run_search(model, Some(spec), &inv_b, Quiet).unwrap();
    assert_eq!(resumed.evaluations, straight.evaluations);
    assert_eq!(resumed.best_cost.to_bits(), straight.best_cost.to_bits());
    assert_eq!(
        std::fs::read_to_string(out_a.join("best.json"))
            .unwrap()
            .lines()
            .filter(|l| !l.contains("\"notes\""))
            .collect::<Vec<_>>(),
        std::fs::read_to_string(out_b.join("best.json"))
            .unwrap()
            .lines()
            .filter(|l| !l.contains("\"notes\""))
            .collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&out_a);
    let _ = std::fs::remove_dir_all(&out_b);
}
