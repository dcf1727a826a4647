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
