//! The sweep's guarantees with tiny budgets: a task's result depends only on its speed,
//! seed and settings (any order, any thread count, either entry point, after a stop and
//! resume); finished tasks are skipped; a second sweep or task runner on the same folder
//! is refused; a different plan in the same folder is refused.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use metab_optimise::driver::{Budget, ModelFiles, RunSpec, SolverKind};
use metab_sweep::files::FolderLock;
use metab_sweep::local::run_local;
use metab_sweep::{
    gather, prepare, run_task, task_dir, task_states, SweepError, SweepPlan, TaskProgress,
    TaskResult, TaskRun, TaskState, SWEEP_LOCK, TASK_LOCK,
};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metab-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn plan(budget: u64) -> SweepPlan {
    let mut base = RunSpec::new(1.0, SolverKind::Cmaes, Budget::Evaluations(budget), 1);
    base.model = ModelFiles {
        mjcf: Some(PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/gait2d.xml"
        ))),
        ..ModelFiles::default()
    };
    SweepPlan::new(vec![1.0, 1.3], 2, base).unwrap()
}

/// What must be bit-identical: the found part, as JSON text (shortest round-trip floats).
fn found(r: &TaskResult) -> String {
    serde_json::to_string(&r.found).unwrap()
}

fn result(run: TaskRun) -> TaskResult {
    match run {
        TaskRun::Finished(r) | TaskRun::AlreadyDone(r) => *r,
        TaskRun::Stopped => panic!("stopped"),
    }
}

fn run_all(dir: &Path, order: &[usize], threads: usize) -> Vec<String> {
    let mut out = vec![String::new(); order.len()];
    for &k in order {
        out[k] = found(&result(run_task(&task_dir(dir, k), threads, None).unwrap()));
    }
    out
}

#[test]
fn results_do_not_depend_on_order_threads_or_backend() {
    let p = plan(40);
    let (a, b, c) = (tmpdir("order-a"), tmpdir("order-b"), tmpdir("order-c"));
    for d in [&a, &b, &c] {
        assert_eq!(prepare(d, &p).unwrap().len(), 4);
    }
    let forward = run_all(&a, &[0, 1, 2, 3], 1);
    let backward = run_all(&b, &[3, 2, 1, 0], 2);
    assert_eq!(forward, backward);
    // the local backend, two tasks at a time
    let stop = Arc::new(AtomicBool::new(false));
    let rep = run_local(&c, &p.tasks(), 2, &stop, &|_| {});
    assert_eq!((rep.finished, rep.failed.len(), rep.jobs), (4, 0, 2));
    let local: Vec<String> = (0..4)
        .map(|k| {
            found(
                &metab_sweep::task::read_result(&task_dir(&c, k))
                    .unwrap()
                    .unwrap(),
            )
        })
        .collect();
    assert_eq!(forward, local);
    // different seeds and speeds give different searches
    assert_ne!(forward[0], forward[1]);
    assert_ne!(forward[0], forward[2]);
    // gathering: every task done, one best per speed, the curve and the run logs
    let report = gather(&c, true, None).unwrap();
    assert_eq!(
        (report.done, report.tasks_total, report.best.len()),
        (4, 4, 2)
    );
    for b in &report.best {
        assert!(b.mcap.as_ref().unwrap().exists());
        assert!(b.params_file.exists());
    }
    assert!(c.join("cot-vs-speed.svg").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["tasks"].as_array().unwrap().len(), 4);
    assert!(json["tasks"][0]["cost_of_transport_j_per_kg_m"].is_number());
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn finished_tasks_are_skipped_and_stopped_ones_resume_to_the_same_result() {
    let p = plan(600);
    let (a, b) = (tmpdir("resume-a"), tmpdir("resume-b"));
    prepare(&a, &p).unwrap();
    prepare(&b, &p).unwrap();
    let straight = found(&result(run_task(&task_dir(&a, 0), 1, None).unwrap()));
    // a finished task is not run again
    assert!(matches!(
        run_task(&task_dir(&a, 0), 1, None).unwrap(),
        TaskRun::AlreadyDone(_)
    ));
    // stop the same task once it has checkpointed a few generations (the watcher only
    // reads the progress file; no timing is asserted)
    let dir = task_dir(&b, 0);
    let stop = Arc::new(AtomicBool::new(false));
    let watcher = {
        let (stop, progress) = (stop.clone(), dir.join("run/progress.jsonl"));
        std::thread::spawn(move || loop {
            let lines = std::fs::read_to_string(&progress).map_or(0, |t| t.lines().count());
            if lines >= 3 {
                stop.store(true, Ordering::SeqCst);
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        })
    };
    let first = run_task(&dir, 1, Some(stop)).unwrap();
    watcher.join().unwrap();
    assert_eq!(
        first,
        TaskRun::Stopped,
        "the watcher stops the search before its end"
    );
    let (_, rows) = task_states(&b).unwrap();
    assert_eq!(rows[0].0.status, TaskProgress::Interrupted);
    assert_eq!(rows[1].0.status, TaskProgress::Pending);
    let resumed = result(run_task(&dir, 2, None).unwrap());
    assert!(resumed.timing.resumed);
    assert_eq!(found(&resumed), straight);
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_second_sweep_or_runner_is_refused() {
    let p = plan(40);
    let d = tmpdir("lock");
    prepare(&d, &p).unwrap();
    let held = FolderLock::acquire(&d, SWEEP_LOCK, "first sweep, pid 1 on here").unwrap();
    let e = FolderLock::acquire(&d, SWEEP_LOCK, "second").unwrap_err();
    assert!(matches!(e, SweepError::Locked { .. }));
    assert!(e.to_string().contains("first sweep, pid 1 on here"), "{e}");
    drop(held);
    FolderLock::acquire(&d, SWEEP_LOCK, "third").unwrap();
    // a task another process runs
    let t = task_dir(&d, 1);
    let _busy = FolderLock::acquire(&t, TASK_LOCK, "other runner").unwrap();
    let e = run_task(&t, 1, None).unwrap_err();
    assert!(matches!(e, SweepError::Locked { .. }), "{e}");
    assert!(
        !t.join("status.json").exists(),
        "the refused runner leaves the task alone"
    );
    // a "running" status is running while its runner holds the task's lock, lost after
    metab_sweep::task::write_status(&t, TaskState::Running, None).unwrap();
    let t2 = task_dir(&d, 2);
    metab_sweep::task::write_status(&t2, TaskState::Running, None).unwrap();
    let (_, rows) = task_states(&d).unwrap();
    assert_eq!(rows[1].0.status, TaskProgress::Running);
    assert_eq!(rows[2].0.status, TaskProgress::Lost);
    // another plan in the same folder
    let mut other = plan(40);
    other.speeds = vec![1.1];
    let e = prepare(&d, &other).unwrap_err();
    assert!(e.to_string().contains("holds a different sweep"), "{e}");
    let _ = std::fs::remove_dir_all(d);
}
