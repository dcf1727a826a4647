//! End-to-end tests of `metab walk optimise`'s problem options: `--settings`, `--objective`
//! and `--init` (a Winter-tracking start stage feeding a cost-of-transport run), and their
//! errors.

mod common;

use common::{metab, temp_dir};

/// A 36-evaluation `metab walk optimise` into `out` with `extra` arguments; its run.json.
fn short_run(out: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["optimise", "--budget", "36", "--quiet", "--out"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    let (code, stdout, err) = metab("walk", &args);
    assert_eq!(code, 0, "{stdout}\n{err}");
    serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap()
}

#[test]
fn a_tracking_stage_feeds_a_cot_run_through_init() {
    let dir = temp_dir("optimise-cli", "stages");
    let track = dir.join("track");
    let run = short_run(
        &track,
        &[
            "--objective",
            "track-winter",
            "--diagonal-generations",
            "1",
            "--restarts",
            "3",
        ],
    );
    assert_eq!(run["spec"]["restarts"], 3);
    assert_eq!(run["spec"]["diagonal_generations"], 1);
    assert_eq!(run["spec"]["settings"]["objective"], "track_winter");
    let best = track.join("best.json");
    let run = short_run(&dir.join("cot"), &["--init", best.to_str().unwrap()]);
    assert_eq!(run["spec"]["settings"]["objective"], "cot");
    assert_eq!(run["spec"]["diagonal_generations"], u64::MAX);
    assert_eq!(run["spec"]["restarts"], 0);
    // the start is recorded in the run, so --resume needs nothing else
    let init: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&best).unwrap()).unwrap();
    assert_eq!(
        run["spec"]["init"]["step_duration_s"],
        init["step_duration_s"]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_problem_options_are_clear_errors() {
    let dir = temp_dir("optimise-cli", "errors");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let reversed = dir.join("reversed.json");
    std::fs::write(&reversed, r#"{"step_duration_range_s": [0.7, 0.4]}"#).unwrap();
    let unknown = dir.join("unknown.json");
    std::fs::write(&unknown, r#"{"step_duration": [0.4, 0.7]}"#).unwrap();
    // (an --init step outside the step-duration range starts inside it:
    // the_default_start_adapts_to_the_ranges_and_errors_name_the_setting)
    let cases: [(&[&str], &str); 7] = [
        (&["--settings", "/nonexistent.json"], "--settings"),
        (
            &["--settings", reversed.to_str().unwrap()],
            "step duration range",
        ),
        (&["--settings", unknown.to_str().unwrap()], "step_duration"),
        (&["--objective", "fastest"], "expected cot or track-winter"),
        (&["--init", "/nonexistent.json"], "--init"),
        (
            &["--solver", "pso", "--restarts", "2"],
            "--restarts applies to --solver cmaes",
        ),
        (
            &["--diagonal-generations", "some"],
            "expected a number of generations or \"all\"",
        ),
    ];
    for (args, needle) in cases {
        let mut all = vec!["optimise", "--budget", "36", "--quiet", "--out", out_s];
        all.extend_from_slice(args);
        let (code, stdout, err) = metab("walk", &all);
        assert_ne!(code, 0, "{args:?}: {stdout}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // --resume keeps the run's own settings
    let (code, _, err) = metab(
        "walk",
        &["optimise", "--resume", "--objective", "cot", "--out", out_s],
    );
    assert_ne!(code, 0);
    assert!(err.contains("own settings"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_model_file_is_recorded_and_resume_reloads_it() {
    let dir = temp_dir("optimise-cli", "model");
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/models/gait2d-mjcontact.xml");
    // a copy, so the test can change it under the run
    let mjcf = dir.join("mjcontact.xml");
    std::fs::copy(shipped, &mjcf).unwrap();
    let mjcf_s = mjcf.to_str().unwrap();
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let (code, stdout, err) = metab(
        "walk",
        &[
            "optimise", "--model", mjcf_s, "--budget", "36", "--quiet", "--out", out_s,
        ],
    );
    assert_eq!(code, 0, "{stdout}\n{err}");
    assert!(stdout.contains("(MuJoCo contact)"), "{stdout}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let model = &run["spec"]["model"];
    assert_eq!(
        model["mjcf"].as_str().unwrap(),
        std::fs::canonicalize(&mjcf).unwrap().to_str().unwrap()
    );
    assert_eq!(model["mjcf_sha256"].as_str().unwrap().len(), 64);
    // the best step's log names the same model: replay re-simulates it bit for bit
    let (code, stdout, err) = metab("replay", &[out.join("best.mcap").to_str().unwrap()]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    assert!(stdout.contains("mjcontact.xml"), "{stdout}");
    // --resume reloads the run's model, takes no other, and refuses a changed file
    let (code, stdout, err) = metab("walk", &["optimise", "--resume", "--quiet", "--out", out_s]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    assert!(stdout.contains("(MuJoCo contact)"), "{stdout}");
    let (code, _, err) = metab(
        "walk",
        &["optimise", "--resume", "--model", shipped, "--out", out_s],
    );
    assert_ne!(code, 0);
    assert!(err.contains("own settings"), "{err}");
    let mut text = std::fs::read_to_string(&mjcf).unwrap();
    text.push_str("<!-- changed -->\n");
    std::fs::write(&mjcf, text).unwrap();
    let (code, _, err) = metab("walk", &["optimise", "--resume", "--quiet", "--out", out_s]);
    assert_ne!(code, 0);
    assert!(err.contains("changed since the run started"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // without --model, the shipped explicit-contact model is recorded
    let run = short_run(&dir.join("default"), &[]);
    assert!(run["spec"]["model"]["mjcf"]
        .as_str()
        .unwrap()
        .ends_with("models/gait2d.xml"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_model_is_a_clear_error() {
    let dir = temp_dir("optimise-cli", "bad-model");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run");
    let malformed = dir.join("malformed.xml");
    std::fs::write(&malformed, "<mujoco><worldbody><body").unwrap();
    // a valid MJCF that is not the gait model
    let knee = concat!(env!("CARGO_MANIFEST_DIR"), "/models/knee-ergometer.xml");
    let cases: [(&str, &str); 4] = [
        ("/nonexistent.xml", "--model /nonexistent.xml"),
        (malformed.to_str().unwrap(), "malformed.xml"),
        (knee, "expected nq = nv = 9"),
        ("", "--model"),
    ];
    for (model, needle) in cases {
        let args = [
            "optimise",
            "--model",
            model,
            "--budget",
            "36",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        let (code, stdout, err) = metab("walk", &args);
        assert_ne!(code, 0, "{model}: {stdout}");
        assert!(err.contains(needle), "{model}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.join("run.json").exists(), "{model}: a run was started");
    }
    let (code, _, err) = metab(
        "walk",
        &[
            "optimise",
            "--muscles",
            "/nonexistent.json",
            "--budget",
            "36",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_ne!(code, 0);
    assert!(err.contains("--muscles /nonexistent.json"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue #17, item 2 (and the budget part of item 3): `--solver pso --sigma0 1e308`
/// panicked inside argmin ("cannot sample empty range", exit 101) and `--popsize 100000
/// --budget 40` ran far past its budget; solver settings are checked before any file is
/// written, with an error naming the setting.
#[test]
fn bad_solver_settings_are_refused_before_the_run_starts() {
    let dir = temp_dir("optimise-cli", "solver");
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["--solver", "pso", "--sigma0", "1e308"], "sigma0"),
        (&["--sigma0", "1e308"], "sigma0"),
        (&["--solver", "pso", "--sigma0", "0"], "sigma0"),
        (&["--popsize", "100000"], "popsize"),
        (&["--solver", "pso", "--popsize", "1"], "popsize"),
        (&["--popsize", "50"], "does not fit the budget"),
    ];
    for (args, needle) in cases {
        let mut all = vec![
            "optimise",
            "--budget",
            "40",
            "--threads",
            "1",
            "--quiet",
            "--out",
            out_s,
        ];
        all.extend_from_slice(args);
        let (code, stdout, err) = metab("walk", &all);
        assert_eq!(code, 2, "{args:?}: {stdout}\n{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?} wrote into --out");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue #17, item 10: a step-duration range that excludes the EMG start's 0.55 s failed at
/// once with "coordinate 0 = 7.500000000000015 is outside its bounds [0, 1]"; the default
/// start now moves into the user's ranges, as does an `--init` step's duration; an `--init`
/// step outside them otherwise is an error that names the setting.
#[test]
fn the_default_start_adapts_to_the_ranges_and_errors_name_the_setting() {
    let dir = temp_dir("optimise-cli", "start-range");
    std::fs::create_dir_all(&dir).unwrap();
    let narrow = dir.join("narrow.json");
    std::fs::write(
        &narrow,
        r#"{"step_duration_range_s": [0.40, 0.42], "hip_drop_range_m": [0.03, 0.05]}"#,
    )
    .unwrap();
    let out = dir.join("run");
    let run = short_run(&out, &["--settings", narrow.to_str().unwrap()]);
    assert_eq!(run["spec"]["settings"]["step_duration_range_s"][1], 0.42);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    let t = best["step_duration_s"].as_f64().unwrap();
    assert!((0.40..=0.42).contains(&t), "{t}");
    // an explicit start whose step duration is outside: it starts at the nearer end, its
    // switching times scaled with it; outside in another way, the error names the setting
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-example.json");
    let init = |name: &str, settings: &std::path::Path| {
        metab(
            "walk",
            &[
                "optimise",
                "--budget",
                "36",
                "--quiet",
                "--out",
                dir.join(name).to_str().unwrap(),
                "--settings",
                settings.to_str().unwrap(),
                "--init",
                example,
            ],
        )
    };
    let step_only = dir.join("step-only.json");
    std::fs::write(&step_only, r#"{"step_duration_range_s": [0.40, 0.42]}"#).unwrap();
    let (code, stdout, err) = init("init-step", &step_only);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("init-step/best.json")).unwrap())
            .unwrap();
    let t = best["step_duration_s"].as_f64().unwrap();
    assert!((0.40..=0.42).contains(&t), "{t}");
    let (code, stdout, err) = init("init-drop", &narrow);
    assert_eq!(code, 2, "{stdout}\n{err}");
    assert!(err.contains("hip_drop_range_m"), "{err}");
    assert!(!err.contains("coordinate "), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
