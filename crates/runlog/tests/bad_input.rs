//! Bad input gets a clear typed error, and an earlier run is never partly overwritten.

mod common;

use std::collections::BTreeMap;
use std::io::Cursor;

use common::*;
use metab_runlog::{
    partial_path, RunLog, RunLogError, RunLogWriter, Topic, WriterOptions, METADATA_NAME,
};

#[test]
fn files_that_are_not_mcap_are_refused() {
    let dir = TempDir::new("notmcap");
    for (name, bytes) in [
        ("empty.mcap", &b""[..]),
        ("text.mcap", &b"time,hip\n0,0.1\n"[..]),
        ("short.mcap", &mcap::MAGIC[..5]),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write");
        let err = RunLog::open(&path).expect_err(name);
        assert!(matches!(err, RunLogError::NotMcap { .. }), "{name}: {err}");
        assert!(err.to_string().contains(name), "path in message: {err}");
    }
    let missing = dir.join("missing.mcap");
    let err = RunLog::open(&missing).expect_err("missing");
    assert!(matches!(err, RunLogError::Io { .. }), "{err}");
    assert!(err.to_string().contains("missing.mcap"), "{err}");
}

/// Writes an MCAP with the mcap crate directly: optional metadata, and channels given as
/// (topic, schema name, schema data), one message each.
fn foreign_mcap(
    metadata: Option<BTreeMap<String, String>>,
    channels: &[(&str, &str, &str)],
) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .create(&mut out)
            .expect("writer");
        if let Some(m) = metadata {
            w.write_metadata(&mcap::records::Metadata {
                name: METADATA_NAME.into(),
                metadata: m,
            })
            .expect("metadata");
        }
        for &(topic, schema_name, schema) in channels {
            let sid = w
                .add_schema(schema_name, "jsonschema", schema.as_bytes())
                .expect("schema");
            let cid = w
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .expect("channel");
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: cid,
                    sequence: 0,
                    log_time: 0,
                    publish_time: 0,
                },
                br#"{"t":0,"rate_w_per_kg":1,"cumulative_j_per_kg":0,"cumulative_j":0,"distance_m":0}"#,
            )
            .expect("message");
        }
        w.finish().expect("finish");
    }
    out.into_inner()
}

/// The `metab.run` metadata of a real log, as strings.
fn real_metadata() -> BTreeMap<String, String> {
    let dir = TempDir::new("realmeta");
    let path = dir.join("m.mcap");
    RunLogWriter::create(&path, &metadata())
        .expect("create")
        .finish()
        .expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("present");
    mcap::read::metadata(&bytes, &summary.metadata_indexes[0])
        .expect("metadata")
        .metadata
}

#[test]
fn mcap_from_another_tool_is_not_a_run_log() {
    let bytes = foreign_mcap(None, &[("/camera", "sensor_msgs/Image", "{}")]);
    let err = RunLog::from_bytes(&bytes, "other.mcap").expect_err("foreign");
    assert!(
        matches!(err, RunLogError::NotARunLog { stopped: None, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("another tool"), "{err}");
}

#[test]
fn complete_file_missing_channels_is_an_error() {
    let energy = Topic::Energy;
    let bytes = foreign_mcap(
        Some(real_metadata()),
        &[(energy.name(), energy.schema_name(), energy.schema())],
    );
    let err = RunLog::from_bytes(&bytes, "few.mcap").expect_err("missing channels");
    match &err {
        RunLogError::MissingChannels { missing, .. } => {
            assert_eq!(missing.len(), 6);
            assert!(!missing.contains(&Topic::Energy));
        }
        other => panic!("wrong error: {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("/joint_state") && text.contains("/scene"),
        "{text}"
    );
}

#[test]
fn our_topic_with_a_foreign_schema_is_an_error() {
    let bytes = foreign_mcap(
        Some(real_metadata()),
        &[("/joint_state", "sensor_msgs/JointState", "{}")],
    );
    let err = RunLog::from_bytes(&bytes, "ros.mcap").expect_err("mismatch");
    assert!(matches!(err, RunLogError::ChannelMismatch { .. }), "{err}");
    assert!(err.to_string().contains("sensor_msgs/JointState"), "{err}");
}

#[test]
fn bad_or_newer_metadata_is_an_error() {
    let mut newer = real_metadata();
    newer.insert("format_version".into(), "2".into());
    let err = RunLog::from_bytes(&foreign_mcap(Some(newer), &[]), "new.mcap").expect_err("v2");
    assert!(
        matches!(err, RunLogError::UnsupportedVersion { .. }),
        "{err}"
    );

    let mut bad = real_metadata();
    bad.insert("params".into(), "[0.1, oops]".into());
    let err = RunLog::from_bytes(&foreign_mcap(Some(bad), &[]), "bad.mcap").expect_err("params");
    match err {
        RunLogError::BadMetadata { key, .. } => assert_eq!(key, "params"),
        other => panic!("wrong error: {other}"),
    }

    let mut missing = real_metadata();
    missing.remove("model_sha256");
    let err = RunLog::from_bytes(&foreign_mcap(Some(missing), &[]), "m.mcap").expect_err("missing");
    assert!(err.to_string().contains("model_sha256"), "{err}");
}

#[test]
fn unwritable_output_fails_before_any_work() {
    let dir = TempDir::new("unwritable");
    let nowhere = dir.join("no/such/folder/run.mcap");
    let err = RunLogWriter::create(&nowhere, &metadata()).expect_err("no folder");
    assert!(matches!(err, RunLogError::NoFolder { .. }), "{err}");
    assert!(err.to_string().contains("no/such/folder"), "{err}");
    assert!(!dir.join("no").exists(), "nothing created");

    let err = RunLogWriter::create(&dir.0, &metadata()).expect_err("a folder");
    assert!(matches!(err, RunLogError::NotAFilePath { .. }), "{err}");

    // /proc refuses new files even to root, so this checks a real permission failure.
    #[cfg(target_os = "linux")]
    {
        let err = RunLogWriter::create("/proc/metab-run.mcap", &metadata()).expect_err("proc");
        assert!(matches!(err, RunLogError::Io { .. }), "{err}");
        assert!(err.to_string().contains("metab-run.mcap.partial"), "{err}");
    }
}

/// A device (or a link to one) is never the target of the finishing rename: `--log
/// /dev/null` once turned /dev/null into a regular file (issue #26, item 2).
#[test]
fn devices_are_refused_and_left_alone() {
    for dev in ["/dev/null", "/dev/full", "/dev/stdout"] {
        let path = std::path::Path::new(dev);
        // (/dev/stdout is a regular file when the tests' output goes to one)
        if !path.exists() || std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
            continue;
        }
        let err = RunLogWriter::create(path, &metadata()).expect_err(dev);
        assert!(matches!(err, RunLogError::Output(_)), "{dev}: {err}");
        assert!(err.to_string().contains("not a regular file"), "{err}");
        assert!(!metab_runlog::partial_path(path).exists(), "{dev}");
    }
    let meta = std::fs::metadata("/dev/null").expect("stat");
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &meta.file_type()
    ));
}

/// An earlier log at the target stays byte for byte intact while a new run writes, and
/// after a writer is dropped without finishing; `finish` replaces it whole.
#[test]
fn earlier_run_is_never_partly_overwritten() {
    let dir = TempDir::new("atomic");
    let path = dir.join("walk.mcap");
    write_sample(&path, &sample(30, 1), WriterOptions::default())
        .finish()
        .expect("first run");
    let earlier = std::fs::read(&path).expect("read");
    let partial = partial_path(&path);
    assert!(!partial.exists(), "finish removes the partial file");

    // A second run that fails midway (writer dropped, e.g. on an error or panic).
    {
        let mut w = write_sample(
            &path,
            &sample(80, 2),
            WriterOptions {
                chunk_size: 8 * 1024,
            },
        );
        w.flush_chunk().expect("flush");
        assert_eq!(std::fs::read(&path).expect("read"), earlier);
        assert!(partial.exists());
    }
    assert_eq!(
        std::fs::read(&path).expect("read"),
        earlier,
        "target untouched"
    );
    // The dropped writer closed its partial file as a readable MCAP.
    let dropped = RunLog::open(&partial).expect("partial readable");
    assert_eq!(dropped.joint_states.len(), 80);
    assert!(dropped.recovery.complete, "{}", dropped.recovery);

    // A third run that finishes replaces the earlier file whole.
    let third = sample(50, 3);
    let w = write_sample(&path, &third, WriterOptions::default());
    assert_eq!(std::fs::read(&path).expect("read"), earlier);
    w.finish().expect("finish");
    assert!(!partial.exists());
    let log = RunLog::open(&path).expect("open");
    assert!(log.recovery.complete);
    assert_eq!(log.joint_states, third.joint_states);
}
