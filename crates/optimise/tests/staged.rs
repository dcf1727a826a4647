//! The staged search with tiny budgets: a search stopped in its second stage and run again
//! ends bit-identical to one run straight through (finished stages kept, the stopped one
//! resumed from its checkpoint); another spec in the same folder is refused.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use metab_gait::{GaitModel, StepParams};
use metab_optimise::driver::{Budget, ProgressLine, ProgressSink, Quiet, RunSpec, SolverKind};
use metab_optimise::staged::{run_staged, stage_dir, StageEvent, StagedSpec};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metab-staged-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Sets the stop flag after `after` generations of the stage it is given to.
struct StopAfter {
    stop: Arc<AtomicBool>,
    after: u64,
}
impl ProgressSink for StopAfter {
    fn generation(&mut self, l: &ProgressLine) {
        if l.generation >= self.after {
            self.stop.store(true, Ordering::SeqCst);
        }
    }
    fn message(&mut self, _: &str) {}
}

fn best(dir: &std::path::Path) -> StepParams {
    let mut p = StepParams::from_path(dir.join("best.json")).unwrap();
    p.notes = None;
    p
}

#[test]
fn a_stopped_staged_search_resumes_to_the_same_gait() {
    let model = Arc::new(GaitModel::load_default().unwrap());
    let base = RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(1), 5);
    let spec = StagedSpec::walk(base, 0.5, [60, 120, 60]).unwrap();
    let (a, b) = (tmpdir("straight"), tmpdir("stopped"));
    let straight = run_staged(model.clone(), &spec, &a, Some(2), None, |_, _| Quiet)
        .unwrap()
        .expect("finished");
    assert_eq!(straight.stages.len(), 3);
    assert!(!straight.resumed);

    let stop = Arc::new(AtomicBool::new(false));
    let events = std::sync::Mutex::new(Vec::new());
    let first = run_staged(
        model.clone(),
        &spec,
        &b,
        Some(1),
        Some(stop.clone()),
        |k, ev| {
            events.lock().unwrap().push((k, ev));
            StopAfter {
                stop: stop.clone(),
                after: if k == 1 { 3 } else { u64::MAX },
            }
        },
    )
    .unwrap();
    assert!(first.is_none(), "stopped in stage 2");
    assert!(!stage_dir(&b, 2).exists(), "stage 3 never started");
    let again = run_staged(model.clone(), &spec, &b, Some(2), None, |k, ev| {
        events.lock().unwrap().push((k, ev));
        Quiet
    })
    .unwrap()
    .expect("finished");
    assert!(again.resumed);
    assert_eq!(
        *events.lock().unwrap(),
        vec![
            (0, StageEvent::Starting),
            (1, StageEvent::Starting),
            (0, StageEvent::Kept),
            (1, StageEvent::Resuming),
            (2, StageEvent::Starting),
        ]
    );
    for k in 0..3 {
        assert_eq!(
            best(&stage_dir(&a, k)),
            best(&stage_dir(&b, k)),
            "stage {}",
            k + 1
        );
    }
    assert_eq!(best(&a), best(&stage_dir(&a, 2)));
    assert_eq!(straight.last().best_cost, again.last().best_cost);
    // stage 2 started from stage 1's best, at the held step time
    assert!(best(&stage_dir(&a, 1)).step_duration_s <= 0.502);

    // another search in the same folder is refused
    let other = StagedSpec::walk(
        RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(1), 6),
        0.5,
        [60, 120, 60],
    )
    .unwrap();
    let e = run_staged(model, &other, &a, Some(1), None, |_, _| Quiet).unwrap_err();
    assert!(e.to_string().contains("different staged search"), "{e}");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A stage whose first checkpoint could not be written (a full disk leaves only its
/// `.partial.arg`) starts again on the next run instead of failing with "no checkpoint to
/// resume" forever (issue #26, item 9).
#[test]
fn a_stage_without_a_complete_checkpoint_starts_again() {
    let model = Arc::new(GaitModel::load_default().unwrap());
    let base = RunSpec::new(1.2, SolverKind::Cmaes, Budget::Evaluations(1), 5);
    let spec = StagedSpec::walk(base, 0.5, [30, 30, 30]).unwrap();
    let dir = tmpdir("stuck");
    run_staged(model.clone(), &spec, &dir, Some(1), None, |_, _| Quiet)
        .unwrap()
        .expect("finished");
    // stage 3 as a full disk leaves it: run.json and a half-written first checkpoint
    let stage3 = stage_dir(&dir, 2);
    for entry in std::fs::read_dir(&stage3).unwrap() {
        let p = entry.unwrap().path();
        if p.file_name().unwrap() != "run.json" && p.is_file() {
            std::fs::remove_file(&p).unwrap();
        }
    }
    let cp = stage3.join("checkpoint");
    let _ = std::fs::remove_dir_all(&cp);
    std::fs::create_dir_all(&cp).unwrap();
    std::fs::write(cp.join("run.partial.arg"), b"half").unwrap();
    let events = std::sync::Mutex::new(Vec::new());
    let again = run_staged(model, &spec, &dir, Some(1), None, |k, ev| {
        events.lock().unwrap().push((k, ev));
        Quiet
    })
    .expect("the stage starts again")
    .expect("finished");
    assert_eq!(again.stages.len(), 3);
    assert_eq!(events.lock().unwrap()[2], (2, StageEvent::Starting));
    let _ = std::fs::remove_dir_all(dir);
}
