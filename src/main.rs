//! `metab`: metabolic cost of human movement on MuJoCo.
//!
//! The CLI only parses arguments, reports progress and prints; the physics lives in the
//! library crates under `crates/`.

// The doc comments of the clap arguments are the CLI's help text, written for a
// terminal (`<muscle>`, `[default: …]`), not for rustdoc.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;

/// Metabolic cost of human movement on MuJoCo: the UMB03 muscle energy model, Hill
/// muscles, a planar walking model and gait optimisation.
#[derive(Debug, Parser)]
#[command(name = "metab", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Stream calculator: JSON Lines of muscle states in, JSON Lines of energy rates out (UMB03, UMB10, UCHIDA16, BHARGAVA04).
    Energy(cmd::energy::EnergyArgs),
    /// The planar 16-muscle walking model: simulate, optimise the gait, check calibration.
    Walk(cmd::walk::WalkArgs),
    /// Every paper experiment (Figs. 1-4, knee, walking) beside the paper's numbers, with a report.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// The paper's single-joint test: knee extension/flexion on an ergometer (S = 1.0/1.5).
    Knee(cmd::knee::KneeArgs),
    /// Re-simulate a run log (MCAP) and check it bit for bit; export CSV or OpenSim .mot.
    Replay(cmd::replay::ReplayArgs),
    /// Draw a run log: joint angles vs Winter, activations, energy rate, stick figures (SVG).
    Plot(cmd::plot::PlotArgs),
    /// Metabolic energy of a model's MuJoCo <muscle> actuators under a control schedule.
    MujocoMuscles(cmd::mujoco_muscles::MujocoMusclesArgs),
}

// (not inlined into `main`, so that nothing of it runs before the CPU check)
#[inline(never)]
fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Energy(args) => cmd::energy::run(args),
        Command::Walk(args) => cmd::walk::run(args),
        Command::Reproduce(args) => cmd::reproduce::run(args),
        Command::Knee(args) => cmd::knee::run(args),
        Command::Replay(args) => cmd::replay::run(args),
        Command::Plot(args) => cmd::plot::run(args),
        Command::MujocoMuscles(args) => cmd::mujoco_muscles::run(args),
    }
}

/// A vector extension this binary was compiled to use that the CPU it runs on lacks
/// (checked before anything uses one).
fn missing_cpu_feature() -> Option<&'static str> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return Some("AVX2");
        }
        if !std::arch::is_x86_feature_detected!("fma") {
            return Some("FMA");
        }
    }
    None
}

fn main() -> ExitCode {
    if let Some(missing) = missing_cpu_feature() {
        eprintln!(
            "metab: error: this build targets x86-64-v3 (.cargo/config.toml) but this CPU has no {missing}; \
             rebuild for the x86-64 baseline: RUSTFLAGS=\"-C target-cpu=x86-64\" cargo build --release"
        );
        return ExitCode::from(2);
    }
    match run() {
        Ok(code) => code,
        Err(err) => {
            if err.chain().any(|e| {
                e.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("metab: error: {}", error_chain(&err));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes, `: `-separated as anyhow's `{:#}`, without a cause whose text
/// an earlier message already holds (issue #26, item 13: typed errors that print their
/// source in their own message made `Is a directory (os error 21): Is a directory (os
/// error 21)`).
fn error_chain(err: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if text.is_empty() || parts.iter().any(|p| p.contains(&text)) {
            continue;
        }
        parts.push(text);
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::error_chain;

    #[test]
    fn repeated_causes_are_printed_once() {
        let io = std::io::Error::new(std::io::ErrorKind::IsADirectory, "Is a directory");
        let e = anyhow::Error::new(io).context("cannot read x: Is a directory");
        assert_eq!(error_chain(&e), "cannot read x: Is a directory");
        let e = anyhow::anyhow!("inner").context("outer");
        assert_eq!(error_chain(&e), "outer: inner");
    }
}
