//! CSV and OpenSim `.mot` exports of the joint states.

mod common;

use common::*;
use metab_runlog::export::{write_joint_csv, write_mot, write_to_file, MotColumn};
use metab_runlog::{ExportError, JointState, RunLog, WriterOptions};

fn sample_log(steps: usize) -> RunLog {
    let dir = TempDir::new("export");
    let path = dir.join("run.mcap");
    write_sample(&path, &sample(steps, 8), WriterOptions::default())
        .finish()
        .expect("finish");
    RunLog::open(&path).expect("open")
}

#[test]
fn csv_has_a_header_of_names_and_reads_back_exactly() {
    let log = sample_log(25);
    let mut out = Vec::new();
    write_joint_csv(&log, &mut out).expect("csv");
    let text = String::from_utf8(out).expect("utf8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header.len(), 1 + 2 * JOINTS.len());
    assert_eq!(header[0], "t");
    assert_eq!(header[1], "qpos:rootx");
    assert_eq!(header[1 + JOINTS.len()], "qvel:rootx");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), log.joint_states.len());
    for (row, s) in rows.iter().zip(&log.joint_states) {
        assert_eq!(row[0].to_bits(), s.t.to_bits());
        for (i, (&q, &v)) in s.qpos.iter().zip(&s.qvel).enumerate() {
            assert_eq!(row[1 + i].to_bits(), q.to_bits());
            assert_eq!(row[1 + JOINTS.len() + i].to_bits(), v.to_bits());
        }
    }
}

#[test]
fn csv_quotes_awkward_names_and_refuses_changing_names() {
    let mut log = sample_log(3);
    for s in &mut log.joint_states {
        s.names[0] = "root,x \"slide\"".into();
    }
    let mut out = Vec::new();
    write_joint_csv(&log, &mut out).expect("csv");
    let text = String::from_utf8(out).expect("utf8");
    assert!(
        text.starts_with("t,\"qpos:root,x \"\"slide\"\"\","),
        "{text:.80}"
    );

    log.joint_states[2].names[1] = "other".into();
    let err = write_joint_csv(&log, Vec::new()).expect_err("names change");
    assert!(
        matches!(err, ExportError::InconsistentNames { row: 2 }),
        "{err}"
    );
    log.joint_states.clear();
    assert!(matches!(
        write_joint_csv(&log, Vec::new()),
        Err(ExportError::NoJointStates)
    ));
}

#[test]
fn mot_is_an_opensim_storage_file_in_degrees() {
    let log = sample_log(30);
    let columns = [
        MotColumn::translation("rootx", "pelvis_tx"),
        MotColumn::angle("rooty", "pelvis_tilt"),
        MotColumn::angle("hip_r", "hip_flexion_r"),
        MotColumn::angle("knee_r", "knee_angle_r").scaled(-1.0),
    ];
    let mut out = Vec::new();
    write_mot(&log, "walk", &columns, &mut out).expect("mot");
    let text = String::from_utf8(out).expect("utf8");
    let lines: Vec<&str> = text.lines().collect();
    let n = log.joint_states.len();
    assert_eq!(
        &lines[..7],
        &[
            "walk",
            "version=1",
            &format!("nRows={n}"),
            "nColumns=5",
            "inDegrees=yes",
            "endheader",
            "time\tpelvis_tx\tpelvis_tilt\thip_flexion_r\tknee_angle_r",
        ]
    );
    assert_eq!(lines.len(), 7 + n, "nRows matches the data rows");
    let j = |name: &str| JOINTS.iter().position(|&x| x == name).expect("joint");
    for (line, s) in lines[7..].iter().zip(&log.joint_states) {
        let v: Vec<f64> = line
            .split('\t')
            .map(|x| x.parse().expect("number"))
            .collect();
        assert_eq!(v.len(), 5);
        assert_eq!(v[0], s.t);
        assert_eq!(v[1], s.qpos[j("rootx")], "translations stay in metres");
        assert_eq!(v[2], s.qpos[j("rooty")].to_degrees());
        assert_eq!(v[3], s.qpos[j("hip_r")].to_degrees());
        assert_eq!(v[4], (-s.qpos[j("knee_r")]).to_degrees());
        // The conversion factor is 180/π.
        assert!((v[3] / s.qpos[j("hip_r")] - 180.0 / std::f64::consts::PI).abs() < 1e-9);
    }
}

#[test]
fn mot_errors_leave_no_partial_output() {
    let mut log = sample_log(5);
    let err = write_mot(
        &log,
        "w",
        &[MotColumn::angle("elbow", "elbow_flex")],
        Vec::new(),
    )
    .expect_err("unknown joint");
    match &err {
        ExportError::UnknownJoint { joint, available } => {
            assert_eq!(joint, "elbow");
            assert!(available.contains("knee_r"));
        }
        other => panic!("wrong error {other}"),
    }
    let err =
        write_mot(&log, "w", &[MotColumn::angle("hip_r", "a\tb")], Vec::new()).expect_err("tab");
    assert!(matches!(err, ExportError::BadColumnName { .. }));

    log.joint_states[3] = JointState {
        qpos: vec![f64::NAN; JOINTS.len()],
        ..log.joint_states[3].clone()
    };
    let mut out = Vec::new();
    let err = write_mot(&log, "w", &[MotColumn::angle("hip_r", "hip")], &mut out).expect_err("NaN");
    assert!(matches!(err, ExportError::NonFinite { .. }), "{err}");
    assert!(out.is_empty(), "nothing written before the error");
}

/// A failed export leaves an earlier file whole and no `.partial` behind; a good one
/// replaces it.
#[test]
fn file_exports_are_atomic() {
    let dir = TempDir::new("atomic-export");
    let path = dir.join("walk.mot");
    std::fs::write(&path, "earlier").expect("write");
    let mut log = sample_log(4);
    log.joint_states[1].qpos[3] = f64::INFINITY;
    let columns = [MotColumn::angle("hip_r", "hip_flexion_r")];
    let err = write_to_file(&path, &[], |w| write_mot(&log, "walk", &columns, w)).expect_err("inf");
    assert!(matches!(err, ExportError::NonFinite { .. }), "{err}");
    assert_eq!(std::fs::read_to_string(&path).expect("read"), "earlier");
    assert!(!metab_runlog::partial_path(&path).exists());

    log.joint_states[1].qpos[3] = 0.5;
    write_to_file(&path, &[], |w| write_mot(&log, "walk", &columns, w)).expect("export");
    let text = std::fs::read_to_string(&path).expect("read");
    assert!(text.starts_with("walk\nversion=1\nnRows=4\n"), "{text}");
    assert!(!metab_runlog::partial_path(&path).exists());

    let err = write_to_file(dir.join("no/such/dir.csv"), &[], |w| {
        write_joint_csv(&log, w)
    })
    .expect_err("no folder");
    assert!(err.to_string().contains("no/such/dir.csv.partial"), "{err}");
}

/// An export onto one of its inputs, or onto a device, is refused and touches neither
/// (issue #26, items 1 and 2).
#[test]
fn exports_refuse_inputs_and_devices() {
    let dir = TempDir::new("export-refusals");
    let input = dir.join("walk.mcap");
    std::fs::write(&input, "the run").expect("write");
    let log = sample_log(2);
    let err = write_to_file(&input, &[&input], |w| write_joint_csv(&log, w)).expect_err("input");
    assert!(matches!(err, ExportError::Output(_)), "{err}");
    assert_eq!(std::fs::read_to_string(&input).expect("read"), "the run");
    let null = std::path::Path::new("/dev/null");
    let err = write_to_file(null, &[], |w| write_joint_csv(&log, w)).expect_err("device");
    assert!(err.to_string().contains("a device"), "{err}");
    assert!(!metab_runlog::partial_path(null).exists());
    let meta = std::fs::metadata(null).expect("stat");
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &meta.file_type()
    ));
}
