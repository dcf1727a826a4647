//! End-to-end tests of `metab walk reflex` as a user runs it: simulate with pushes and
//! its JSON keys, bad controller files and pushes (exit 2 naming the field), and a tiny
//! search that resumes to the same bits and gives the same result at 1 and 2 threads.

use std::path::Path;
use std::process::{Command, Output};

const SHIPPED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/reflex-1.2.json");

fn metab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metab"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn simulate_json_has_the_documented_keys_and_reports_pushes() {
    let o = metab(&[
        "walk",
        "reflex",
        "simulate",
        "--controller",
        SHIPPED,
        "--duration",
        "5",
        "--push",
        "3.5:5",
        "--push",
        "4:500",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "fell_at_s",
        "steps",
        "mean_speed_m_per_s",
        "cost_of_transport_j_per_kg_m",
        "metabolic_rate_w_per_kg",
        "step_time_s",
        "step_time_cv",
        "left_right_step_time_ratio",
        "gait",
        "pushes",
    ] {
        assert!(v.get(k).is_some(), "{k} missing in {v}");
    }
    // 500 N·s at 4 s is a fall, reported with its time; the first push is then unknown
    let fell = v["fell_at_s"].as_f64().expect("a fall");
    assert!((4.0..5.0).contains(&fell), "{fell}");
    assert_eq!(v["pushes"][1]["recovered"], serde_json::Value::Bool(false));
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn bad_controllers_and_pushes_exit_2_naming_the_field() {
    let dir = tempdir("bad");
    let good = std::fs::read_to_string(SHIPPED).unwrap();
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let mut negative = v.clone();
    negative["delays"]["knee_s"] = (-0.01).into();
    let mut missing = v.clone();
    missing["vasti"]
        .as_object_mut()
        .unwrap()
        .remove("knee_gain");
    let nan = good.replacen("\"force_gain\": ", "\"force_gain\": NaN, \"x\": ", 1);
    for (name, text, expect) in [
        ("negative.json", negative.to_string(), "delays.knee_s"),
        ("missing.json", missing.to_string(), "knee_gain"),
        ("nan.json", nan, "NaN"),
        ("truncated.json", good[..good.len() / 2].to_string(), "EOF"),
    ] {
        let f = write(&dir, name, &text);
        let o = metab(&["walk", "reflex", "simulate", "--controller", &f]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{name}: {}", stderr(&o));
    }
    for push in ["4", "a:1", "1:inf"] {
        let o = metab(&[
            "walk",
            "reflex",
            "simulate",
            "--controller",
            SHIPPED,
            "--push",
            push,
        ]);
        assert_eq!(o.status.code(), Some(2), "{push}: {}", stderr(&o));
        assert!(stderr(&o).contains("push"), "{push}: {}", stderr(&o));
    }
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("metab-reflex-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn search(out: &Path, threads: &str, evals: &str, resume: bool) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "walk",
        "reflex",
        "optimise",
        "--out",
        &out,
        "--threads",
        threads,
        "--quiet",
    ];
    if resume {
        args.push("--resume");
    } else {
        args.extend([
            "--speed",
            "1.2",
            "--evals",
            evals,
            "--duration",
            "1.5",
            "--seed",
            "5",
        ]);
    }
    metab(&args)
}

#[test]
fn a_tiny_search_is_the_same_at_any_thread_count_and_refuses_a_second_start() {
    let dir = tempdir("search");
    let (a, b) = (dir.join("t1"), dir.join("t2"));
    let o = search(&a, "1", "64", false);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = search(&b, "2", "64", false);
    assert!(o.status.success(), "{}", stderr(&o));
    let best = |d: &Path| std::fs::read_to_string(d.join("best.json")).unwrap();
    assert_eq!(best(&a), best(&b));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    let t = &summary["best"]["terms"];
    let sum: f64 = [
        "fall",
        "speed",
        "cost_of_transport",
        "grf",
        "joint_limit",
        "winter_shape",
    ]
    .iter()
    .map(|k| t[k].as_f64().unwrap())
    .sum();
    assert!((t["total"].as_f64().unwrap() - sum).abs() < 1e-9, "{t}");
    // the best controller is a valid controller file
    let o = metab(&[
        "walk",
        "reflex",
        "simulate",
        "--controller",
        &a.join("best.json").display().to_string(),
        "--duration",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // a second start in the same folder is refused and leaves the run as it was
    let before = best(&a);
    let o = search(&a, "1", "64", false);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert_eq!(best(&a), before);
}
