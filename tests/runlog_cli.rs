//! End-to-end tests of the run logs as a user meets them: `metab walk simulate --log`,
//! `metab replay` (bit-exact re-simulation, exports), `metab plot`, and bad input.
//! With `METAB_PY_VALIDATE=1` (set by `scripts/test`) the walk-simulate log is also read
//! by the Python `mcap` reader and checked by `pymcap-cli doctor` (scripts/validate-mcap).

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use metab_runlog::{RunLog, Topic};

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/walk-example.json");
const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/gait2d.xml");

fn metab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metab"))
        .args(args)
        .output()
        .expect("metab runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A temporary folder removed on drop.
struct Temp(PathBuf);

impl Temp {
    fn new(tag: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos();
        let p = std::env::temp_dir().join(format!(
            "metab-runlog-cli-{tag}-{}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&p).unwrap();
        Temp(p)
    }
    fn join(&self, s: &str) -> PathBuf {
        self.0.join(s)
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `walk simulate --log PATH` for `duration` s, asserting success.
fn simulate(log: &Path, duration: &str, extra: &[&str]) {
    let mut args = vec![
        "walk",
        "simulate",
        "--excitations",
        EXAMPLE,
        "--duration",
        duration,
        "--log",
        s(log),
    ];
    args.extend_from_slice(extra);
    let out = metab(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("run log"),
        "{}",
        text(&out.stderr)
    );
}

fn assert_no_panic(out: &Output) {
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn simulate_replay_export_and_plot() {
    let dir = Temp::new("round");
    let log = dir.join("walk.mcap");
    simulate(&log, "0.2", &[]);
    assert!(
        !metab_runlog::partial_path(&log).exists(),
        "the .partial is renamed"
    );

    // The log holds every step on the state channels, the 3D view every 5th.
    let run = RunLog::open(&log).expect("our own log reads");
    assert!(run.recovery.complete);
    let n = run.joint_states.len();
    assert_eq!(n, 100, "0.2 s at 2 ms");
    for t in [Topic::Muscles, Topic::Energy, Topic::Grf] {
        assert_eq!(run.message_count(t), n, "{t}");
    }
    assert_eq!(run.message_count(Topic::Tf), 20);
    assert_eq!(run.message_count(Topic::Scene), 20);
    assert_eq!(run.metadata.sampling.state_every, 1);
    assert_eq!(run.metadata.sampling.viz_every, 5);
    assert_eq!(
        run.metadata.model_sha256,
        metab_runlog::sha256_file(MODEL).unwrap()
    );
    assert_eq!(run.metadata.config["kind"], "walk simulate");
    assert_eq!(run.metadata.params.len(), 3 + 16 * 7);
    // Physics in the log: energy so far grows by rate × h; the whole-body rate minus the 16
    // muscles is the constant non-muscle term (1.2 W/kg × non-muscle mass, > 0); heat and
    // work terms add up to each muscle's total.
    let (h, mass) = (0.002, run.metadata.config["body_mass_kg"].as_f64().unwrap());
    let mut non_muscle = Vec::new();
    for k in 0..n {
        let (e, m) = (&run.energy[k], &run.muscles[k]);
        if k + 1 < n {
            let de = run.energy[k + 1].cumulative_j - e.cumulative_j;
            let want = e.rate_w_per_kg * mass * h;
            assert!((de - want).abs() < 1e-9 * want, "{k}: {de} vs {want}");
        }
        let muscles_w: f64 = m.total_w.iter().sum();
        non_muscle.push(e.rate_w_per_kg * mass - muscles_w);
        for i in 0..16 {
            let sum = m.activation_heat[i] + m.maintenance_heat[i] + m.sl_heat[i] + m.work_rate[i];
            assert!((sum - m.total[i]).abs() < 1e-9 * m.total[i].abs().max(1.0));
        }
    }
    assert!(non_muscle.iter().all(|w| (w - non_muscle[0]).abs() < 1e-9));
    // Muscle masses from W / (W/kg): the non-muscle term is 1.2 W/kg of the rest.
    let m = &run.muscles[n / 2];
    let muscle_kg: f64 = (0..16).map(|i| m.total_w[i] / m.total[i]).sum();
    assert!(muscle_kg > 5.0 && muscle_kg < 30.0, "{muscle_kg}");
    let expected = 1.2 * (mass - muscle_kg);
    assert!(
        (non_muscle[0] - expected).abs() < 1e-9 * expected,
        "{non_muscle:?} {expected}"
    );

    // Replay is bit-identical, and the exports are written.
    let out = metab(&["replay", s(&log), "--export", "csv", "--export", "mot"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("bit-identical: 440 records"), "{stdout}");
    assert!(stdout.contains("replayed run:"), "{stdout}");

    let csv = std::fs::read_to_string(dir.join("walk.csv")).expect("csv written");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 2 * 9);
    assert_eq!(header[0], "t");
    let knee = header.iter().position(|h| *h == "qpos:knee_r").unwrap();
    let root_z = header.iter().position(|h| *h == "qpos:root_z").unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len());
        // Exact: the CSV holds the logged numbers.
        assert_eq!(r[knee].to_bits(), run.joint_states[k].qpos[4].to_bits());
    }

    let mot = std::fs::read_to_string(dir.join("walk.mot")).expect("mot written");
    let (head, body) = mot.split_once("endheader\n").expect("OpenSim header");
    assert!(
        head.contains("nRows=100") && head.contains("nColumns=10"),
        "{head}"
    );
    assert!(head.contains("inDegrees=yes"));
    let mut body = body.lines();
    let cols: Vec<&str> = body.next().unwrap().split('\t').collect();
    for c in [
        "time",
        "pelvis_tx",
        "pelvis_ty",
        "pelvis_tilt",
        "hip_flexion_r",
        "knee_angle_r",
        "ankle_angle_r",
        "hip_flexion_l",
        "knee_angle_l",
        "ankle_angle_l",
    ] {
        assert!(cols.contains(&c), "{c} in {cols:?}");
    }
    let col = |c: &str| cols.iter().position(|x| *x == c).unwrap();
    for (k, line) in body.enumerate() {
        let v: Vec<f64> = line.split('\t').map(|x| x.parse().unwrap()).collect();
        // Degrees, same sign as gait2d (gait2392 convention); translations in m.
        assert!((v[col("knee_angle_r")] - rows[k][knee].to_degrees()).abs() < 1e-9);
        assert!((v[col("pelvis_ty")] - rows[k][root_z]).abs() < 1e-12);
    }
    // The Rajagopal convention flips the knee.
    let out = metab(&[
        "replay",
        s(&log),
        "--no-replay",
        "--export",
        "mot",
        "--mot-convention",
        "rajagopal",
        "--out",
        s(&dir.join("")),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let raj = std::fs::read_to_string(dir.join("walk.mot")).unwrap();
    let first = |m: &str, c: &str| -> f64 {
        let (_, b) = m.split_once("endheader\n").unwrap();
        let mut l = b.lines();
        let cols: Vec<&str> = l.next().unwrap().split('\t').collect();
        let i = cols.iter().position(|x| *x == c).unwrap();
        l.nth(10)
            .unwrap()
            .split('\t')
            .nth(i)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(
        first(&raj, "knee_angle_r"),
        -first(&mot, "knee_angle_r"),
        "rajagopal flips the knee"
    );

    // Plots.
    let plots = dir.join("plots");
    let out = metab(&["plot", s(&log), "--out", s(&plots)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for f in [
        "joint-angles.svg",
        "activations.svg",
        "energy-rate.svg",
        "stick-figure.svg",
    ] {
        let svg = std::fs::read_to_string(plots.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}"
        );
        assert!(svg.contains("<path"), "{f} has curves");
        assert!(text(&out.stdout).contains(f));
    }
    let joints = std::fs::read_to_string(plots.join("joint-angles.svg")).unwrap();
    assert!(joints.contains("Winter mean"));

    if std::env::var("METAB_PY_VALIDATE").as_deref() == Ok("1") {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/validate-mcap");
        let out = Command::new("bash").arg(script).arg(&log).output().unwrap();
        let t = format!("{}{}", text(&out.stdout), text(&out.stderr));
        println!("{t}");
        assert!(out.status.success(), "validate-mcap failed:\n{t}");
        assert!(t.contains("python mcap: ok, 440 messages"), "{t}");
        assert!(t.contains("pymcap-cli doctor: ok"), "{t}");
    }
}

#[test]
fn a_truncated_log_is_recovered_and_replay_exits_non_zero() {
    let dir = Temp::new("cut");
    let log = dir.join("long.mcap");
    // 400 steps: a few 1 MiB chunks, so a cut leaves complete ones.
    simulate(&log, "0.8", &[]);
    let bytes = std::fs::read(&log).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();

    let run = RunLog::open(&cut).expect("a cut log still opens");
    assert!(!run.recovery.complete);
    let n = run.joint_states.len();
    assert!(n > 0 && n < 400, "complete chunks recovered: {n}");

    let out = metab(&["replay", s(&cut), "--export", "csv"]);
    assert_no_panic(&out);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("incomplete: recovered"), "{stdout}");
    assert!(
        stdout.contains("recovered: the log is incomplete"),
        "{stdout}"
    );
    assert!(stdout.contains("recovered records"), "{stdout}");
    assert!(
        stdout.contains("bit-identical"),
        "the recovered part matches: {stdout}"
    );
    // The recovered joint states are exported.
    let csv = std::fs::read_to_string(dir.join("cut.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + n);

    // A log cut inside its first chunk has nothing but its metadata.
    let tiny = dir.join("tiny.mcap");
    std::fs::write(&tiny, &bytes[..bytes.len().min(20_000)]).unwrap();
    let out = metab(&["replay", s(&tiny)]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    assert!(
        text(&out.stderr).contains("no /joint_state messages"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_diverging_replay_names_the_first_difference() {
    let dir = Temp::new("diverge");
    let model = dir.join("gait2d.xml");
    std::fs::copy(MODEL, &model).unwrap();
    let log = dir.join("walk.mcap");
    simulate(&log, "0.1", &["--model", s(&model)]);
    // Change the model after the run: a heavier trunk.
    let xml = std::fs::read_to_string(&model).unwrap();
    let changed = xml.replacen(r#"mass="50.85""#, r#"mass="51.85""#, 1);
    assert_ne!(xml, changed);
    std::fs::write(&model, changed).unwrap();

    let out = metab(&["replay", s(&log)]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("changed since it was logged") && err.contains("--allow-model-change"),
        "{err}"
    );

    let out = metab(&["replay", s(&log), "--allow-model-change"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("replay diverges: first divergence"),
        "{stdout}"
    );
    assert!(
        stdout.contains("in the replay but"),
        "both values: {stdout}"
    );
    assert!(stdout.contains("(t = "), "time: {stdout}");
}

#[test]
fn bad_files_and_folders_are_clear_errors() {
    let dir = Temp::new("bad");
    // Not an MCAP file.
    let csv = dir.join("angles.mcap");
    std::fs::write(&csv, "t,hip\n0,0.1\n").unwrap();
    for cmd in ["replay", "plot"] {
        let mut args = vec![cmd, s(&csv)];
        let plots = dir.join("p");
        if cmd == "plot" {
            args.extend(["--out", s(&plots)]);
        }
        let out = metab(&args);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        let err = text(&out.stderr);
        assert!(
            err.contains("is not an MCAP file") && err.contains("angles.mcap"),
            "{err}"
        );
    }
    // A missing file.
    let out = metab(&["replay", s(&dir.join("nope.mcap"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("nope.mcap"));

    // An MCAP file written by another tool (no metab.run metadata).
    let foreign = dir.join("rosbag.mcap");
    std::fs::write(
        &foreign,
        foreign_mcap(
            None,
            &[("/chatter", "std_msgs/String", r#"{"data":"hello"}"#)],
        ),
    )
    .unwrap();
    let out = metab(&["replay", s(&foreign)]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("not a metab run log"), "{err}");

    // Our metadata but channels missing.
    let log = dir.join("walk.mcap");
    simulate(&log, "0.02", &[]);
    let meta = metadata_of(&std::fs::read(&log).unwrap());
    let partial = dir.join("partial-channels.mcap");
    std::fs::write(
        &partial,
        foreign_mcap(
            Some(meta),
            &[(
                "/joint_state",
                "metab.JointState",
                r#"{"t":0,"names":["hip_r"],"qpos":[0.1],"qvel":[0]}"#,
            )],
        ),
    )
    .unwrap();
    let out = metab(&["replay", s(&partial)]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("lacks the run-log channels") && err.contains("/muscles"),
        "{err}"
    );

    // Unwritable output folders fail before any work.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = metab(&["plot", s(&log), "--out", s(&file.join("sub"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("a-file"),
        "{}",
        text(&out.stderr)
    );
    let out = metab(&["replay", s(&log), "--export", "csv", "--out", s(&file)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stdout).is_empty(),
        "nothing done: {}",
        text(&out.stdout)
    );
    assert!(text(&out.stderr).contains("a-file"));
    let out = metab(&[
        "walk",
        "simulate",
        "--excitations",
        EXAMPLE,
        "--log",
        s(&file.join("walk.mcap")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stdout).is_empty(), "no simulation ran");
    assert!(
        text(&out.stderr).contains("a-file"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_killed_run_leaves_the_earlier_log_whole() {
    let dir = Temp::new("keep");
    let log = dir.join("walk.mcap");
    simulate(&log, "0.05", &[]);
    let before = std::fs::read(&log).unwrap();
    // A long run into the same log, killed once it has started its .partial file.
    let mut child = Command::new(env!("CARGO_BIN_EXE_metab"))
        .args([
            "walk",
            "simulate",
            "--excitations",
            EXAMPLE,
            "--duration",
            "60",
            "--no-stop-on-fall",
            "--log",
            s(&log),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = metab_runlog::partial_path(&log);
    let t0 = std::time::Instant::now();
    while !partial.exists() && t0.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let ended = child.try_wait().unwrap();
    let _ = child.kill();
    child.wait().unwrap();
    if let Some(status) = ended {
        // The run ended on its own before the kill (the example falls and then diverges
        // after ~3.5 simulated s, which takes a few ms). A failed run must remove its
        // .partial and leave the earlier log as it was; a finished one replaced it whole.
        assert!(!partial.exists(), "an ended run leaves no .partial");
        if status.success() {
            assert_eq!(metab(&["replay", s(&log)]).status.code(), Some(0));
        } else {
            assert_eq!(
                std::fs::read(&log).unwrap(),
                before,
                "the earlier log is untouched"
            );
        }
        return;
    }
    assert!(partial.exists(), "the killed run left its .partial");
    assert_eq!(
        std::fs::read(&log).unwrap(),
        before,
        "the earlier log is untouched"
    );
    // The earlier log still replays; the killed run's file says what it holds.
    let out = metab(&["replay", s(&log)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let out = metab(&["replay", s(&partial)]);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(2));
    // Killed at once, the file may not even hold the MCAP header yet (seen on a loaded
    // CI machine); killed later, it holds the metadata but no state messages. Either way
    // the error says which.
    let err = text(&out.stderr);
    assert!(
        err.contains("no /joint_state messages") || err.contains("not an MCAP file"),
        "{err}"
    );
}

#[test]
fn decimated_logs_replay_the_steps_they_hold() {
    let dir = Temp::new("decimated");
    let log = dir.join("walk.mcap");
    simulate(&log, "0.1", &["--log-every", "4"]);
    let run = RunLog::open(&log).unwrap();
    assert_eq!(run.metadata.sampling.state_every, 4);
    assert_eq!(
        run.metadata.sampling.viz_every, 8,
        "the next multiple of 4 from 5"
    );
    assert_eq!(run.joint_states.len(), 13, "steps 0, 4, .., 48");
    assert_eq!(run.transforms.len(), 7);
    let out = metab(&["replay", s(&log)]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("bit-identical: 66 records"), "{stdout}");
    let out = metab(&[
        "walk",
        "simulate",
        "--excitations",
        EXAMPLE,
        "--log-every",
        "4",
        "--viz-every",
        "6",
        "--log",
        s(&log),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("multiple of --log-every"));
}

#[test]
fn reproduce_walks_a_given_gait_logs_it_and_reports_it() {
    let dir = Temp::new("reproduce");
    let out = metab(&[
        "reproduce",
        "--quick",
        "--json",
        "--out",
        s(&dir.0),
        "--gait",
        EXAMPLE,
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let walk = v["report"]["sections"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["id"] == "walk")
        .expect("walking section");
    let rows = walk["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 7);
    // the periodicity bar is a target row, with the scaled error the optimiser reports
    let per = &rows[3];
    assert_eq!(
        (per["target"]["lo"].as_f64(), per["target"]["hi"].as_f64()),
        (Some(0.0), Some(1.0))
    );
    assert!(per["ours"].as_f64().is_some_and(|x| x >= 0.0));
    let rate = &rows[0];
    assert_eq!(rate["paper"], "4.4");
    assert_eq!(
        (rate["target"]["lo"].as_f64(), rate["target"]["hi"].as_f64()),
        (Some(4.0), Some(4.6))
    );
    let outcome = &v["walking"]["outcome"];
    assert_eq!(rate["ours"], outcome["metabolic_rate_w_per_kg"]);
    assert_eq!(rows[1]["ours"], outcome["mean_speed_m_per_s"]);
    // One step of the file, as the paper walked.
    assert!((outcome["duration_s"].as_f64().unwrap() - 0.58).abs() < 1e-9);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("| Walking, one step | whole-body metabolic rate, S = 1.5 | 4.4 |"),
        "{md}"
    );
    // The walking step's log replays bit for bit; its plots are there.
    let log = dir.join("walk-example.mcap");
    let out = metab(&["replay", s(&log)]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    for f in [
        "joint-angles.svg",
        "activations.svg",
        "energy-rate.svg",
        "stick-figure.svg",
    ] {
        assert!(dir.join("walk-example").join(f).exists(), "{f}");
    }
}

/// An MCAP written with the mcap crate: optional `metab.run` metadata, one JSON message on
/// each `(topic, schema name, message)` channel.
fn foreign_mcap(
    meta: Option<BTreeMap<String, String>>,
    channels: &[(&str, &str, &str)],
) -> Vec<u8> {
    let mut buf = Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .create(&mut buf)
            .unwrap();
        if let Some(m) = meta {
            w.write_metadata(&mcap::records::Metadata {
                name: "metab.run".into(),
                metadata: m,
            })
            .unwrap();
        }
        for &(topic, schema, data) in channels {
            let sid = w.add_schema(schema, "jsonschema", b"{}").unwrap();
            let cid = w.add_channel(sid, topic, "json", &BTreeMap::new()).unwrap();
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: cid,
                    sequence: 0,
                    log_time: 0,
                    publish_time: 0,
                },
                data.as_bytes(),
            )
            .unwrap();
        }
        w.finish().unwrap();
    }
    buf.into_inner()
}

/// The `metab.run` metadata of a log, read with the mcap crate.
fn metadata_of(bytes: &[u8]) -> BTreeMap<String, String> {
    mcap::read::LinearReader::new(bytes)
        .unwrap()
        .filter_map(Result::ok)
        .find_map(|r| match r {
            mcap::records::Record::Metadata(m) if m.name == "metab.run" => Some(m.metadata),
            _ => None,
        })
        .expect("metab.run metadata")
}
