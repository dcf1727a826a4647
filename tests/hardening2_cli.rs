//! Issue #26 (hardening, round 2): outputs that are inputs or devices, XML escapes and
//! includes, `--timestep`, sweep options and `--threads`, end to end through `metab`.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::{run, temp_dir};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/gait2d.xml");
const STEP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-example.json");

fn metab_in(cwd: &Path, args: &[&str]) -> (i32, String, String) {
    run(Command::new(env!("CARGO_BIN_EXE_metab"))
        .current_dir(cwd)
        .args(args))
}

fn fresh(tag: &str) -> PathBuf {
    let d = temp_dir("hardening2", tag);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn simulate_args<'a>(model: &'a str, step: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["walk", "simulate", "--model", model, "--excitations", step];
    v.extend_from_slice(extra);
    v
}

/// Item 1: `--log` naming the step file, the model or the muscle file is refused with exit
/// 2 and the file is left byte for byte.
#[test]
fn a_log_onto_an_input_is_refused() {
    let dir = fresh("log-input");
    let step = dir.join("step.json");
    let model = dir.join("m.xml");
    std::fs::copy(STEP, &step).unwrap();
    std::fs::copy(MODEL, &model).unwrap();
    let (s, m) = (step.to_str().unwrap(), model.to_str().unwrap());
    let dotted = format!("{}/./step.json", dir.display());
    for target in [s, m, dotted.as_str()] {
        let before = (
            std::fs::read(&step).unwrap(),
            std::fs::read(&model).unwrap(),
        );
        let (code, _, err) = metab_in(&dir, &simulate_args(m, s, &["--log", target]));
        assert_eq!(code, 2, "{target}: {err}");
        assert!(err.contains("is the input"), "{err}");
        assert_eq!(
            before,
            (
                std::fs::read(&step).unwrap(),
                std::fs::read(&model).unwrap()
            )
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 1: `metab plot LOG --out DIR` where an output of DIR would be LOG itself.
#[test]
fn plot_never_replaces_its_log() {
    let dir = fresh("plot-input");
    let log = dir.join("walk.mcap");
    let (code, _, err) = metab_in(
        &dir,
        &simulate_args(MODEL, STEP, &["--log", log.to_str().unwrap()]),
    );
    assert_eq!(code, 0, "{err}");
    let (_, _, err) = metab_in(
        &dir,
        &[
            "plot",
            log.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
    );
    let names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    assert!(!names.is_empty(), "plot wrote no figure: {err}");
    // the log renamed as the first figure: plotting it into its own folder is refused
    let named = names[0].clone();
    std::fs::rename(&log, &named).unwrap();
    let before = std::fs::read(&named).unwrap();
    let (code, _, err) = metab_in(
        &dir,
        &[
            "plot",
            named.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is the input"), "{err}");
    assert_eq!(before, std::fs::read(&named).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 2: a device as `--log` is refused and stays a device.
#[test]
fn device_logs_are_refused_and_the_device_kept() {
    use std::os::unix::fs::FileTypeExt;
    let dir = fresh("device");
    for dev in ["/dev/null", "/dev/full"] {
        if !Path::new(dev).exists() {
            continue;
        }
        let (code, _, err) = metab_in(&dir, &simulate_args(MODEL, STEP, &["--log", dev]));
        assert_eq!(code, 2, "{dev}: {err}");
        assert!(err.contains("not a regular file"), "{err}");
        let meta = std::fs::metadata(dev).unwrap();
        assert!(
            meta.file_type().is_char_device(),
            "{dev} is no longer a device"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn model_with(dir: &Path, name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, edit(&std::fs::read_to_string(MODEL).unwrap())).unwrap();
    p
}

/// Item 3: a character reference, a stray apostrophe in text, a NaN in an include: each
/// is exit 2 within seconds, naming the file, element and attribute.
#[test]
fn hidden_nans_are_refused_quickly() {
    let dir = fresh("hidden-nan");
    let head = r#"<geom name="head" type="sphere" pos="0 0 0.68" size="0.1"/>"#;
    assert!(std::fs::read_to_string(MODEL).unwrap().contains(head));
    let reference = model_with(&dir, "ref.xml", |t| {
        t.replace(
            head,
            r#"<geom name="head" type="sphere" pos="0 &#110;an 0.68" size="0.1"/>"#,
        )
    });
    let apostrophe = model_with(&dir, "apos.xml", |t| {
        t.replace(
            head,
            r#"<!-- x --><geom name="head" type="sphere" pos="nan 0 0.68" size="0.1"/>"#,
        )
        .replacen("<custom>", "<custom>it's", 1)
    });
    std::fs::write(
        dir.join("head.xml"),
        "<mujoco>\n<geom name=\"head\" type=\"sphere\" pos=\"0 0 nan\" size=\"0.1\"/>\n</mujoco>",
    )
    .unwrap();
    let included = model_with(&dir, "inc.xml", |t| {
        t.replace(head, r#"<include file="head.xml"/>"#)
    });
    for (model, file, attr) in [
        (&reference, "ref.xml", "<geom pos=\"0 nan 0.68\">"),
        (&apostrophe, "apos.xml", "<geom pos=\"nan 0 0.68\">"),
        (&included, "head.xml", "<geom pos=\"0 0 nan\">"),
    ] {
        let t0 = Instant::now();
        let (code, _, err) = metab_in(
            &dir,
            &simulate_args(model.to_str().unwrap(), STEP, &["--no-log"]),
        );
        assert!(t0.elapsed() < Duration::from_secs(20));
        assert_eq!(code, 2, "{file}: {err}");
        assert!(err.contains(file) && err.contains(attr), "{file}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Items 4 and 6: an include resolves against the including file's folder (a same-named
/// file in the working directory changes nothing), and `--timestep` sets the compiled
/// model's step wherever the file sets it, even only in an include, past a comment.
#[test]
fn includes_ignore_the_working_directory_and_timestep_overrides() {
    let dir = fresh("include-cwd");
    let (mdir, other) = (dir.join("model"), dir.join("elsewhere"));
    std::fs::create_dir_all(&mdir).unwrap();
    std::fs::create_dir_all(&other).unwrap();
    let option = r#"<option timestep="0.002" integrator="Euler" gravity="0 0 -9.81">"#;
    let text = std::fs::read_to_string(MODEL).unwrap();
    let start = text.find(option).unwrap();
    let end = text[start..].find("</option>").unwrap() + start + "</option>".len();
    let main = format!(
        "{}<!-- timestep=\"0.003\" --><include file=\"opt.xml\"/>{}",
        &text[..start],
        &text[end..]
    );
    std::fs::write(mdir.join("main.xml"), main).unwrap();
    std::fs::write(
        mdir.join("opt.xml"),
        format!("<mujoco>{}</mujoco>", &text[start..end]),
    )
    .unwrap();
    std::fs::write(
        other.join("opt.xml"),
        format!(
            "<mujoco>{}</mujoco>",
            text[start..end].replace("0.002", "0.004")
        ),
    )
    .unwrap();
    let model = mdir.join("main.xml");
    let m = model.to_str().unwrap();
    let json = |cwd: &Path, extra: &[&str]| {
        let mut args = simulate_args(m, STEP, &["--no-log", "--json"]);
        args.extend_from_slice(extra);
        let (code, out, err) = metab_in(cwd, &args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    let here = json(&mdir, &[]);
    let there = json(&other, &[]);
    assert_eq!(here["timestep_s"], 0.002);
    assert_eq!(here["distance_m"], there["distance_m"]);
    assert_eq!(here["metabolic_energy_j"], there["metabolic_energy_j"]);
    let short = json(&other, &["--timestep", "0.001"]);
    assert_eq!(short["timestep_s"], 0.001);
    assert_ne!(short["distance_m"], here["distance_m"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 6: a timestep no walking simulation survives is exit 2, never a printed number.
#[test]
fn huge_timesteps_are_refused() {
    let dir = fresh("timestep");
    for dt in ["1000", "0.3", "10", "0.0101", "0", "nan", "inf"] {
        let (code, out, err) = metab_in(
            &dir,
            &simulate_args(MODEL, STEP, &["--no-log", "--timestep", dt]),
        );
        assert_eq!(code, 2, "--timestep {dt}: {out} {err}");
        assert!(err.contains("timestep"), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 7: huge `--seeds` are exit 2 naming `--seeds`, and nothing is written.
#[test]
fn huge_seed_counts_are_refused() {
    let dir = fresh("seeds");
    let out = dir.join("sweep");
    for n in ["18446744073709551615", "1000000", "1001"] {
        let (code, _, err) = metab_in(
            &dir,
            &[
                "walk",
                "sweep",
                "--speeds",
                "1.2",
                "--seeds",
                n,
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(code, 2, "--seeds {n}: {err}");
        assert!(
            err.contains("--seeds") && !err.contains("panicked"),
            "{err}"
        );
        assert!(!out.join("tasks").exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 10: `--threads` beyond the cores is capped (and said), not thousands of threads.
#[test]
fn threads_beyond_the_cores_are_capped() {
    let dir = fresh("threads");
    let out = dir.join("run");
    let t0 = Instant::now();
    let (code, _, err) = metab_in(
        &dir,
        &[
            "walk",
            "optimise",
            "--budget",
            "18",
            "--quiet",
            "--threads",
            "5000",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("--threads 5000 is more than"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(60));
    std::fs::remove_dir_all(&dir).ok();
}

/// Item 12: a copy of the binary whose source tree is out of reach (its `models/` hidden
/// under an empty mount in a private mount namespace, or, where that is not permitted,
/// `METAB_IGNORE_BUILD_TREE=1`) still runs its defaults from the data built into it.
#[test]
fn a_copied_binary_runs_without_its_build_tree() {
    let dir = fresh("copied-binary");
    let bin = dir.join("metab");
    std::fs::copy(env!("CARGO_BIN_EXE_metab"), &bin).unwrap();
    let cache = dir.join("cache");
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/models");
    let hidden = Command::new("unshare")
        .args(["-m", "--propagation", "private", "sh", "-c"])
        .arg(format!(
            "mount -t tmpfs tmpfs {models} && test ! -e {models}/gait2d.xml"
        ))
        .status()
        .is_ok_and(|s| s.success());
    let runs = |args: &[&str]| {
        let mut c = if hidden {
            let mut c = Command::new("unshare");
            c.args(["-m", "--propagation", "private", "sh", "-c"])
                .arg(format!(
                    "mount -t tmpfs tmpfs {models} && exec \"$0\" \"$@\""
                ))
                .arg(&bin);
            c
        } else {
            let mut c = Command::new(&bin);
            c.env("METAB_IGNORE_BUILD_TREE", "1");
            c
        };
        c.args(args)
            .current_dir(&dir)
            .env("XDG_CACHE_HOME", &cache)
            .env_remove("METAB_MODELS");
        run(&mut c)
    };
    let step = dir.join("step.json");
    std::fs::copy(STEP, &step).unwrap();
    let (code, out, err) = runs(&[
        "walk",
        "simulate",
        "--no-log",
        "--excitations",
        step.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "walk simulate (hidden tree: {hidden}): {err}");
    assert!(
        out.contains("models-"),
        "the model came from the cache: {out}"
    );
    let (code, _, err) = runs(&["reproduce", "--quick"]);
    assert_eq!(code, 0, "reproduce --quick (hidden tree: {hidden}): {err}");
    assert!(std::fs::read_dir(&cache).unwrap().next().is_some());
    std::fs::remove_dir_all(&dir).ok();
}
