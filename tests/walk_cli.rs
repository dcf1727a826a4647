//! End-to-end tests of `metab walk` as a user runs it.

mod common;

use std::process::Command;

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-example.json");

fn metab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_metab"))
}

#[test]
fn simulate_json_is_consistent() {
    let out = metab()
        .args([
            "walk",
            "simulate",
            "--excitations",
            EXAMPLE,
            "--duration",
            "0.3",
            "--json",
            "--no-log",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = |k: &str| {
        v[k].as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {v}"))
    };
    assert!((f("duration_s") - 0.3).abs() < 1e-9);
    let (d, e, t) = (f("distance_m"), f("metabolic_energy_j"), f("duration_s"));
    assert!(d > 0.0);
    // rate and CoT follow from energy, body mass (75 kg), distance and duration
    assert!((f("metabolic_rate_w_per_kg") - e / (75.0 * t)).abs() < 1e-9);
    assert!((f("cost_of_transport_j_per_kg_m") - e / (75.0 * d)).abs() < 1e-9);
    assert!((f("mean_speed_m_per_s") - d / t).abs() < 1e-9);
    // at least the 1.2 W/kg of non-muscle tissue
    assert!(f("metabolic_rate_w_per_kg") > 1.2 * (75.0 - 15.0) / 75.0);
    assert_eq!(v["muscles"].as_array().unwrap().len(), 16);
    assert!(v["non_foot_ground_contact"].is_boolean());
}

#[test]
fn simulate_text_reports_the_summary() {
    let out = metab()
        .args([
            "walk",
            "simulate",
            "--excitations",
            EXAMPLE,
            "--duration",
            "0.1",
            "--no-log",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for key in [
        "distance",
        "mean speed",
        "metabolic rate",
        "cost of transport",
        "non-foot ground contact",
        "fell",
    ] {
        assert!(s.contains(key), "missing {key:?} in\n{s}");
    }
}

#[test]
fn bad_excitation_file_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("metab-walk-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(EXAMPLE).unwrap()).unwrap();
    v["excitations"].as_object_mut().unwrap().remove("soleus_l");
    std::fs::write(&bad, v.to_string()).unwrap();
    let out = metab()
        .args(["walk", "simulate", "--excitations", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("soleus_l"), "{err}");
    let out = metab()
        .args(["walk", "simulate", "--excitations", "/nonexistent.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn calibrate_prints_every_muscle() {
    let out = metab().args(["walk", "calibrate"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for m in [
        "soleus",
        "gastrocnemius",
        "vasti",
        "rectus_femoris",
        "glutei",
        "hamstrings",
        "iliopsoas",
        "tibialis_anterior",
    ] {
        assert!(s.contains(m), "{m} missing");
    }
    assert!(s.contains("met by every muscle"));
}

/// A step file naming its muscle set runs on that set unless `--muscles` overrides it;
/// an unknown name is a clear error.
#[test]
fn step_file_names_its_muscle_set() {
    let dir = common::temp_dir("walk", "muscles");
    std::fs::create_dir_all(&dir).unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(EXAMPLE).unwrap()).unwrap();
    let run = |v: &serde_json::Value, extra: &[&str]| {
        let f = dir.join("step.json");
        std::fs::write(&f, v.to_string()).unwrap();
        let mut args = vec![
            "walk",
            "simulate",
            "--duration",
            "0.1",
            "--json",
            "--no-log",
        ];
        args.extend_from_slice(extra);
        let out = metab()
            .args(&args)
            .arg("--excitations")
            .arg(&f)
            .output()
            .unwrap();
        let rate = serde_json::from_slice::<serde_json::Value>(&out.stdout)
            .ok()
            .and_then(|j| j["metabolic_rate_w_per_kg"].as_f64());
        (
            out.status.code(),
            rate,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (_, shipped, _) = run(&v, &[]);
    let (_, calibrated, _) = run(&v, &["--muscles", "calibrated"]);
    assert_ne!(shipped, calibrated, "the two sets give different rates");
    v["muscles"] = "calibrated".into();
    assert_eq!(run(&v, &[]).1, calibrated, "the file's set is used");
    assert_eq!(
        run(&v, &["--muscles", "shipped"]).1,
        shipped,
        "--muscles wins"
    );
    v["muscles"] = "strong".into();
    let (code, _, err) = run(&v, &[]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("\"strong\" is not a named muscle set"),
        "{err}"
    );
}

/// Issue #17, item 1: one muscle's `fmax_n` = 1e-308 in the muscle file passed "finite
/// and positive" and gave exit 0 with NaN energy; now it is refused naming the field.
#[test]
fn a_muscle_fmax_whose_rates_overflow_is_refused() {
    let dir = std::env::temp_dir().join(format!("metab-walk-cli-fmax-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/models/muscles.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(shipped).unwrap()).unwrap();
    v["muscles"][0]["params"]["fmax_n"] = serde_json::json!(1e-308);
    let tiny = dir.join("tiny.json");
    std::fs::write(&tiny, v.to_string()).unwrap();
    let out = metab()
        .args([
            "walk",
            "simulate",
            "--excitations",
            EXAMPLE,
            "--no-log",
            "--json",
        ])
        .args(["--muscles", tiny.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("fmax_n"), "{err}");
    assert!(err.contains("1e-308"), "the value is printed short: {err}");
    assert!(out.stdout.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}
