//! End-to-end tests of `metab mujoco-muscles` on the arm of crates/mujoco-muscles.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use metab_mujoco_muscles::{ControlSchedule, EnergyMeter, MuscleFile, MuscleSet};

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/mujoco-muscles/models")
}

fn metab(args: &[&str]) -> (i32, String, String) {
    common::metab("mujoco-muscles", args)
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("metab-mm-cli-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn summary_json_is_the_librarys_run_of_the_same_inputs() {
    let (xml, ctrl, toml) = (
        models().join("arm.xml"),
        models().join("arm-ctrl.csv"),
        models().join("arm-muscles.toml"),
    );
    let (code, out, err) = metab(&[
        path(&xml),
        "--ctrl",
        path(&ctrl),
        "--muscles",
        path(&toml),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "no warnings with a complete file: {err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["model"], "umb03");
    assert_eq!(v["steps"], 1000);

    // The same run in-process.
    let model = Arc::new(mujoco22::Model::from_xml_file(&xml).unwrap());
    let file = MuscleFile::from_path(&toml).unwrap();
    let schedule = ControlSchedule::from_path(&ctrl, &model).unwrap();
    let mut meter = EnergyMeter::new(MuscleSet::new(&model, &file).unwrap());
    let mut data = mujoco22::Data::new(&model).unwrap();
    for _ in 0..1000 {
        schedule.apply(data.time(), data.ctrl_mut());
        meter.step(&mut data).unwrap();
    }
    let expect = meter.summary();
    assert_eq!(v["total_j"].as_f64().unwrap(), expect.total_j);
    let muscles = v["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 6);
    let mut sum = 0.0;
    for (m, e) in muscles.iter().zip(&expect.muscles) {
        assert_eq!(m["name"], e.name.as_str());
        assert_eq!(m["total_j"].as_f64().unwrap(), e.total_j);
        assert_eq!(m["mass_kg"].as_f64().unwrap(), e.mass_kg);
        sum += e.total_j;
    }
    assert!((sum - expect.total_j).abs() < 1e-9 * sum);
    assert_eq!(
        muscles[2]["mass_kg"], 0.12,
        "elbow_flexor's mass from the file"
    );
}

#[test]
fn table_output_defaults_warning_and_model_choice() {
    let (xml, ctrl) = (models().join("arm.xml"), models().join("arm-ctrl.csv"));
    let (code, out, err) = metab(&[path(&xml), "--ctrl", path(&ctrl), "--duration", "0.5"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning") && err.contains("defaults") && err.contains("6 muscle"),
        "{err}"
    );
    assert!(
        out.contains("elbow_flexor") && out.contains("all muscles"),
        "{out}"
    );
    let total = |args: &[&str]| -> f64 {
        let mut a = vec![
            path(&xml),
            "--ctrl",
            path(&ctrl),
            "--json",
            "--duration",
            "1",
        ];
        a.extend_from_slice(args);
        let (code, out, err) = metab(&a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()["total_j"]
            .as_f64()
            .unwrap()
    };
    let umb03 = total(&[]);
    let umb10 = total(&["--energy-model", "umb10"]);
    let basis = total(&["--vmax-basis", "umb03"]);
    assert!(
        umb10 < umb03,
        "UMB10's small lengthening heat: {umb10} vs {umb03}"
    );
    assert!(
        basis < umb03,
        "UMB03 basis: 8x less shortening heat: {basis} vs {umb03}"
    );
}

#[test]
fn bad_inputs_fail_with_the_actuator_or_row_named() {
    let (xml, ctrl) = (models().join("arm.xml"), models().join("arm-ctrl.csv"));
    let bad_toml = scratch("bad.toml", "[actuators.elbow_flexer]\nft_percent = 40\n");
    let (code, _, err) = metab(&[
        path(&xml),
        "--ctrl",
        path(&ctrl),
        "--muscles",
        path(&bad_toml),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("elbow_flexer"), "{err}");
    let nan_toml = scratch("nan.toml", "[actuators.elbow_flexor]\nft_percent = nan\n");
    let (code, _, err) = metab(&[
        path(&xml),
        "--ctrl",
        path(&ctrl),
        "--muscles",
        path(&nan_toml),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("elbow_flexor") && err.contains("ft_percent"),
        "{err}"
    );
    let bad_csv = scratch("bad.csv", "t,elbow_flexor\n0,0.5\n0.5,oops\n");
    let (code, _, err) = metab(&[path(&xml), "--ctrl", path(&bad_csv)]);
    assert_eq!(code, 2);
    assert!(err.contains("line 3") && err.contains("oops"), "{err}");
    let (code, _, err) = metab(&["/nonexistent/arm.xml", "--ctrl", path(&ctrl)]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/arm.xml"), "{err}");
    let (code, _, err) = metab(&[path(&xml), "--ctrl", path(&ctrl), "--duration=-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("duration"), "{err}");
    for p in [bad_toml, nan_toml, bad_csv] {
        let _ = std::fs::remove_file(p);
    }
}

/// Issue #17, item 1: a muscle `mass_kg` of 1e308 or `--aerobic-factor=1e308` passed
/// "finite and positive" and gave exit 0 with NaN/inf rates; now each refuses to start,
/// naming the input.
#[test]
fn magnitudes_whose_rates_overflow_are_refused_naming_the_input() {
    let (xml, ctrl, toml) = (
        models().join("arm.xml"),
        models().join("arm-ctrl.csv"),
        models().join("arm-muscles.toml"),
    );
    let heavy = std::fs::read_to_string(&toml)
        .unwrap()
        .replace("mass_kg = 0.12", "mass_kg = 1e308");
    assert!(heavy.contains("1e308"));
    let heavy = scratch("heavy.toml", &heavy);
    let cases: [(Vec<&str>, &str); 2] = [
        (
            vec![path(&xml), "--ctrl", path(&ctrl), "--muscles", path(&heavy)],
            "mass_kg",
        ),
        (
            vec![
                path(&xml),
                "--ctrl",
                path(&ctrl),
                "--muscles",
                path(&toml),
                "--aerobic-factor=1e308",
            ],
            "aerobic_factor",
        ),
    ];
    for (args, needle) in cases {
        let (code, out, err) = metab(&args);
        assert_eq!(code, 2, "{args:?}: {out}");
        assert!(err.contains(needle), "{err}");
        assert!(err.contains("1e308"), "the value is printed short: {err}");
        assert!(!out.contains("NaN") && !out.contains("null"), "{out}");
    }
    std::fs::remove_file(heavy).ok();
}
