//! Issue #17 (hardening): what killed, interrupted, concurrent and tampered-with
//! `metab walk optimise` runs do.

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};

use common::{metab, temp_dir};

fn optimise(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_metab"));
    c.args(["walk", "optimise", "--quiet", "--threads", "1", "--out"])
        .arg(out)
        .args(extra);
    c
}

/// Polls (no timing assertion) until `progress.jsonl` in `out` holds `n` whole lines; panics
/// if the child ends first.
fn wait_for_generations(child: &mut Child, out: &Path, n: usize) {
    loop {
        let lines = std::fs::read_to_string(out.join("progress.jsonl"))
            .map(|t| t.matches('\n').count())
            .unwrap_or(0);
        if lines >= n {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before {n} generations");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {signal}");
}

/// Item 7: a half-written progress line (kill -9 while writing) is removed on --resume.
#[test]
fn resume_truncates_a_half_written_progress_line() {
    let dir = temp_dir("failure", "halfline");
    let out = dir.join("run");
    let (code, _, err) = metab(
        "walk",
        &[
            "optimise",
            "--budget",
            "36",
            "--quiet",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    let log = out.join("progress.jsonl");
    let mut text = std::fs::read_to_string(&log).unwrap();
    let whole = text.clone();
    text.push_str("{\"generation\":3,\"evalua");
    std::fs::write(&log, &text).unwrap();
    let res = optimise(&out, &["--resume"]).output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(0), "{err}");
    let after = std::fs::read_to_string(&log).unwrap();
    assert!(after.starts_with(&whole), "{after}");
    for line in after.lines() {
        serde_json::from_str::<serde_json::Value>(line)
            .unwrap_or_else(|e| panic!("broken line {line:?}: {e}"));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 7: an interrupted optimise (SIGINT or SIGTERM) exits 130, not 0, and says how to
/// resume.
#[test]
fn an_interrupted_optimise_exits_130() {
    for signal in ["-INT", "-TERM"] {
        let dir = temp_dir("failure", "interrupt");
        let out = dir.join("run");
        let mut child = optimise(&out, &["--budget", "2000"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_generations(&mut child, &out, 1);
        kill(&child, signal);
        let res = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(130), "{signal}: {err}");
        assert!(err.contains("--resume"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// Item 6: a second optimiser into a folder in use is refused at once, with --resume too
/// (where run.json exists, so only the lock can refuse it).
#[test]
fn a_second_optimiser_into_a_folder_in_use_is_refused() {
    let dir = temp_dir("failure", "lock");
    let out = dir.join("run");
    let mut first = optimise(&out, &["--budget", "2000"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_generations(&mut first, &out, 1);
    for extra in [&["--resume"][..], &["--budget", "36"][..]] {
        let second = optimise(&out, extra).output().unwrap();
        let err = String::from_utf8_lossy(&second.stderr);
        assert_eq!(second.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains("in use by another optimiser"), "{err}");
        assert!(err.contains(&format!("pid {}", first.id())), "{err}");
    }
    kill(&first, "-INT");
    let res = first.wait_with_output().unwrap();
    assert_eq!(res.status.code(), Some(130));
    // the lock went with its process: the run resumes
    let resumed = optimise(&out, &["--resume"]).output().unwrap();
    assert_eq!(
        resumed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 6: two optimisers started at the same instant into one folder: one runs, the other
/// is refused, and the folder holds one consistent run (5 tries).
#[test]
fn of_two_optimisers_started_together_one_is_refused() {
    for _ in 0..5 {
        let dir = temp_dir("failure", "race");
        let out = dir.join("run");
        let spawn = |seed: &str| {
            optimise(&out, &["--budget", "36", "--seed", seed])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("1"), spawn("2"));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        let mut codes = [a.status.code(), b.status.code()];
        codes.sort();
        let errs = format!(
            "{}\n{}",
            String::from_utf8_lossy(&a.stderr),
            String::from_utf8_lossy(&b.stderr)
        );
        assert_eq!(codes, [Some(0), Some(2)], "{errs}");
        assert!(
            errs.contains("in use by another optimiser") || errs.contains("already holds a run"),
            "{errs}"
        );
        let run: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
        let best = std::fs::read_to_string(out.join("best.json")).unwrap();
        assert!(best.contains(run["run_id"].as_str().unwrap()), "{best}");
        for line in std::fs::read_to_string(out.join("progress.jsonl"))
            .unwrap()
            .lines()
        {
            serde_json::from_str::<serde_json::Value>(line).unwrap();
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// An interrupted 2000-evaluation run in `out` (seed `seed`), ready to resume.
fn interrupted_run(out: &Path, seed: &str) {
    let mut child = optimise(out, &["--budget", "2000", "--seed", seed])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_generations(&mut child, out, 2);
    kill(&child, "-INT");
    assert_eq!(child.wait().unwrap().code(), Some(130));
}

fn checkpoint_of(out: &Path) -> std::path::PathBuf {
    let dir = out.join("checkpoint");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "arg"))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    files.pop().unwrap()
}

fn resume_refused(out: &Path, needle: &str, what: &str) {
    let res = optimise(out, &["--resume"]).output().unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{what}: resumed\n{err}");
    assert!(err.contains(needle), "{what}: {err}");
}

/// Item 5: a checkpoint is bound to its run: a flipped byte, a zeroed block, another run's
/// checkpoint renamed into place, or an edited seed/budget in run.json are refused on
/// --resume with a message (they resumed silently to a different result).
#[test]
fn a_damaged_foreign_or_rebound_checkpoint_is_refused() {
    let dir = temp_dir("failure", "seal");
    let (a, b) = (dir.join("a"), dir.join("b"));
    interrupted_run(&a, "1");
    interrupted_run(&b, "2");
    let cp = checkpoint_of(&a);
    let good = std::fs::read(&cp).unwrap();
    let n = good.len();
    assert!(n > 8192, "{n}");
    // one byte flipped, in the header and in the body
    for at in [10, n / 3, n - 1] {
        let mut bad = good.clone();
        bad[at] ^= 0x01;
        std::fs::write(&cp, &bad).unwrap();
        resume_refused(&a, "checkpoint", &format!("byte {at} flipped"));
    }
    // 4 KB zeroed
    let mut bad = good.clone();
    bad[n / 2..n / 2 + 4096].fill(0);
    std::fs::write(&cp, &bad).unwrap();
    resume_refused(&a, "damaged", "4 KB zeroed");
    // another run's checkpoint under this run's name
    std::fs::write(&cp, std::fs::read(checkpoint_of(&b)).unwrap()).unwrap();
    resume_refused(&a, "another run", "foreign checkpoint");
    std::fs::write(&cp, &good).unwrap();
    // run.json edited: seed, then budget
    let manifest = a.join("run.json");
    let original = std::fs::read_to_string(&manifest).unwrap();
    for (from, to) in [("\"seed\": 1", "\"seed\": 7"), ("2000", "20000")] {
        assert!(original.contains(from), "{original}");
        std::fs::write(&manifest, original.replacen(from, to, 1)).unwrap();
        resume_refused(&a, "run.json", &format!("run.json {to}"));
    }
    // untouched, it resumes
    std::fs::write(&manifest, &original).unwrap();
    let res = optimise(&a, &["--resume"]).output().unwrap();
    assert_eq!(
        res.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 4: initial joint velocity 1000 rad/s or initial speed 50 m/s gave a negative
/// metabolic rate (−21 to −3966 W/kg) with exit 0; a diverged run is a clear verdict.
#[test]
fn a_diverged_walk_is_a_verdict_not_a_negative_rate() {
    let dir = temp_dir("failure", "diverged");
    std::fs::create_dir_all(&dir).unwrap();
    let example: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/walk-example.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let mut fast = example.clone();
    fast["initial"]["speed_m_per_s"] = 50.0.into();
    let mut spin = example.clone();
    spin["initial"]["qvel"] = serde_json::json!([1.2, 0, 0, 1000, 0, 0, 0, 0, 0]);
    for (name, params) in [("fast", fast), ("spin", spin)] {
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, params.to_string()).unwrap();
        for json in [false, true] {
            let mut args = vec![
                "simulate",
                "--no-log",
                "--excitations",
                path.to_str().unwrap(),
            ];
            if json {
                args.push("--json");
            }
            let (code, out, err) = metab("walk", &args);
            assert_ne!(code, 0, "{name}: {out}");
            assert!(err.contains("not physical"), "{name}: {err}");
            assert!(!out.contains("metabolic"), "{name}: {out}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Item 3: SIGTERM inside a long generation stops it (argmin looked only between
/// generations: ~90 s with 100,000 particles). 600-particle generations, budget 1800: a
/// SIGTERM once the first generation is logged stops the next part-way (without the fix the run ends its
/// budget and exits 0), and --resume then ends where the uninterrupted run ends.
#[test]
fn sigterm_stops_a_generation_part_way_and_the_run_resumes_exactly() {
    for solver in ["cmaes", "pso"] {
        let dir = temp_dir("failure", "sigterm");
        let (a, b) = (dir.join("a"), dir.join("b"));
        let args = ["--budget", "1800", "--popsize", "600", "--solver", solver];
        let mut child = optimise(&a, &args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_generations(&mut child, &a, 1);
        kill(&child, "-TERM");
        let res = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(130), "{solver}: {err}");
        let s = summary(&a);
        assert_eq!(s["interrupted"], true, "{s}");
        // the generation under way when the signal came was dropped, not finished: the
        // run stopped at the one logged before it (the signal follows that line by one
        // poll, a generation takes seconds)
        let logged = std::fs::read_to_string(a.join("progress.jsonl")).unwrap();
        assert_eq!(logged.lines().count(), 1, "{solver}: {logged}");
        let last: serde_json::Value = serde_json::from_str(logged.lines().next().unwrap()).unwrap();
        assert_eq!(s["evaluations"], last["evaluations"], "{solver}: {s}");
        let resumed = optimise(&a, &["--resume"]).output().unwrap();
        assert_eq!(
            resumed.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        let straight = optimise(&b, &args).output().unwrap();
        assert_eq!(straight.status.code(), Some(0));
        let (ra, rb) = (summary(&a), summary(&b));
        assert_eq!(ra["best_cost"], rb["best_cost"], "{solver}");
        assert_eq!(ra["evaluations"], rb["evaluations"], "{solver}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// Items 3 and 11 under `metab mujoco-muscles`: a `timestep="0.000"` MJCF stepped forever
/// and a nan site position hung in mj_loadXML (now refused at load, naming the attribute);
/// a control CSV with negative times gave "--duration must be > 0 s, got -1" though no
/// --duration was given; a duration beyond the step cap is refused saying how many steps.
#[test]
fn mujoco_muscles_refuses_what_would_hang_and_names_the_real_cause() {
    let dir = temp_dir("failure", "mm");
    std::fs::create_dir_all(&dir).unwrap();
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/mujoco-muscles/models");
    let arm = std::fs::read_to_string(models.join("arm.xml")).unwrap();
    let ctrl = models.join("arm-ctrl.csv");
    let toml = models.join("arm-muscles.toml");
    let run = |xml: &Path, ctrl: &Path, extra: &[&str]| {
        let mut args = vec![
            xml.to_str().unwrap(),
            "--ctrl",
            ctrl.to_str().unwrap(),
            "--muscles",
            toml.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        metab("mujoco-muscles", &args)
    };
    let zero_dt = dir.join("zero-dt.xml");
    assert!(arm.contains("timestep=\"0.002\""));
    std::fs::write(
        &zero_dt,
        arm.replace("timestep=\"0.002\"", "timestep=\"0.000\""),
    )
    .unwrap();
    let (code, _, err) = run(&zero_dt, &ctrl, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("timestep=\"0.000\""), "{err}");
    let nan_site = dir.join("nan-site.xml");
    let with_nan = regex_free_replace_first_site_pos(&arm, "nan 0 0");
    std::fs::write(&nan_site, with_nan).unwrap();
    let (code, _, err) = run(&nan_site, &ctrl, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("pos=\"nan 0 0\""), "{err}");
    // negative times in the CSV, no --duration
    let csv = std::fs::read_to_string(&ctrl).unwrap();
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    let width = header.split(',').count();
    let negative = dir.join("negative.csv");
    let row = |t: &str| {
        std::iter::once(t.to_string())
            .chain((1..width).map(|_| "0".to_string()))
            .collect::<Vec<_>>()
            .join(",")
    };
    std::fs::write(
        &negative,
        format!("{header}\n{}\n{}\n", row("-2"), row("-1")),
    )
    .unwrap();
    let (code, _, err) = run(&models.join("arm.xml"), &negative, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("control CSV"), "{err}");
    assert!(!err.contains("--duration must"), "{err}");
    // a run long by request beyond the cap
    let (code, _, err) = run(&models.join("arm.xml"), &ctrl, &["--duration", "1e9"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("steps"), "{err}");
    // above 10^6 steps (a CSV ending at a huge time ran past the fuzz's 10 s): refused
    // unless asked for with --long (not run here: minutes of CPU)
    let (code, _, err) = run(&models.join("arm.xml"), &ctrl, &["--duration", "4000"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("2.000e6 steps") && err.contains("--long"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `xml` with the `pos` of its first `<site` replaced by `pos`.
fn regex_free_replace_first_site_pos(xml: &str, pos: &str) -> String {
    let at = xml.find("<site").expect("a site");
    let p = at + xml[at..].find("pos=\"").expect("a site pos") + 5;
    let end = p + xml[p..].find('"').unwrap();
    format!("{}{pos}{}", &xml[..p], &xml[end..])
}

/// Item 11: settings with speed_tolerance_m_per_s 1e-308 or a weight of 1e308 were accepted
/// and returned a fallen step with exit 0; they are refused naming the field.
#[test]
fn settings_that_overflow_the_cost_are_refused_naming_the_field() {
    let dir = temp_dir("failure", "settings");
    std::fs::create_dir_all(&dir).unwrap();
    for (json, needle) in [
        (
            r#"{"speed_tolerance_m_per_s": 1e-308}"#,
            "speed_tolerance_m_per_s",
        ),
        (
            r#"{"weights": {"periodicity": 1e308, "speed": 1, "cot": 1, "borrowed": 1, "touchdown": 1, "slip": 1, "grf": 100}}"#,
            "weights.periodicity",
        ),
        (
            r#"{"weights": {"periodicity": 1, "speed": 1, "cot": 1, "borrowed": 1, "touchdown": 1, "slip": 1, "grf": 1e308}}"#,
            "weights.grf",
        ),
    ] {
        let path = dir.join("settings.json");
        std::fs::write(&path, json).unwrap();
        let res = optimise(
            &dir.join("run"),
            &["--budget", "36", "--settings", path.to_str().unwrap()],
        )
        .output()
        .unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{json}: {err}");
        assert!(err.contains(needle), "{json}: {err}");
        assert!(!dir.join("run").join("run.json").exists(), "{json}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 3: `walk simulate --duration 1e9` or `--timestep 1e-9` ran for hours or days
/// without a word; above 10^7 steps it is refused saying how many, unless --long.
#[test]
fn a_walk_long_by_request_is_refused_without_long() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-example.json");
    for extra in [&["--duration", "1e9"][..], &["--timestep", "1e-9"][..]] {
        let mut args = vec!["simulate", "--no-log", "--excitations", example];
        args.extend_from_slice(extra);
        let (code, _, err) = metab("walk", &args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains("steps") && err.contains("--long"), "{err}");
    }
}

/// scripts/fuzz finding (seed 1): a best step that went backwards printed "CoT inf
/// J/(kg·m)"; an undefined cost of transport is said in words.
#[test]
fn an_undefined_cost_of_transport_is_not_printed_as_inf() {
    let dir = temp_dir("failure", "cot");
    let res = optimise(&dir.join("run"), &["--budget", "18", "--speed", "1e-308"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&res.stdout);
    assert_eq!(
        res.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(!out.contains("inf"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}
