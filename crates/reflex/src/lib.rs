//! # metab-reflex: closed-loop reflex walking of the planar gait model
//!
//! A controller with no feed-forward pattern: spinal-like reflexes (Geyer & Herr 2010)
//! turn what the body senses into the 16 STIMs of [`metab_gait::GaitSim::step`] every
//! step, switched by each leg's gait state (after SCONE's `GaitStateController`).
//!
//! * [`params`] — the controller as plain data ([`ReflexController`], JSON, validated, every
//!   field named as in Geyer & Herr); [`geyer_herr_2010`] gives their published gains.
//! * [`phase`] — the per-leg state machine: early stance, late stance, lift-off, swing,
//!   landing.
//! * [`laws`] — one function per muscle group's reflex law.
//! * [`delay`] — neural delays (5/10/20 ms hip/knee/ankle) as FIFOs.
//! * [`controller`] — the runtime: sensors → delays → laws → STIMs ([`ReflexRuntime`]).
//! * [`mod@walk`] — a closed-loop run with pushes, falls, heel strikes and windows
//!   ([`walk()`], [`WalkOutcome`]).
//! * [`objective`] — the SCONE-like objective with named terms ([`score`]).
//! * [`gait`] — stride-averaged gait metrics of a walk against people's.
//! * [`mod@report`] — the summary of a walk: speed, cost, step times, gait, pushes.
//!
//! Parameters are shared between the legs: the left leg runs the same laws on its own
//! sensors.

#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

pub mod controller;
pub mod delay;
mod error;
pub mod gait;
pub mod laws;
pub mod objective;
pub mod params;
pub mod phase;
pub mod report;
pub mod walk;

pub use controller::{BodySensors, ReflexRuntime};
pub use error::ReflexError;
pub use objective::{score, SpeedGoal, Terms, Weights};
pub use params::{geyer_herr_2010, InitialPose, ReflexController};
pub use phase::GaitPhase;
pub use report::{report, PushOutcome, WalkReport};
pub use walk::{model_for, walk, Push, WalkOptions, WalkOutcome};
