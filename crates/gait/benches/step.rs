#![allow(clippy::needless_range_loop)]
//! Speed of the gait model (issue 4: "steps the gait model bare and with all sixteen
//! muscles and the energy model on, and prints simulated seconds per wall-clock second per
//! core for both and their ratio"), in one run, at dt = 1 and 2 ms:
//!
//! * **MuJoCo only**: `mj_step1` + `mj_step2`, nothing applied (for reference; the body
//!   falls, no contact law), of the model the gait layer steps (`models/gait2d.xml` compiled
//!   without its tendons and actuators, see `metab_gait::mj`) and of the MJCF as written.
//! * **bare**: the gait model without muscles and energy — MuJoCo + the velocity-implicit
//!   contact law + passive joint moments ([`GaitSim::step_skeleton`]) — driven by the
//!   musculotendon forces *recorded from the full run*, so it walks exactly the full run's
//!   trajectory (checked: same final state) and does the same contact work.
//! * **full**: bare + 16 Hill muscles (implicit CE length) + UMB03 energy ledger
//!   ([`GaitSim::step`]) on the shipped example excitations.
//!
//! Every run starts from Winter's heel-strike state and restarts every 0.5 s simulated.
//! The three variants are timed in interleaved rounds (so a burst of load on the shared
//! machine hits all three alike); each figure is the quietest (fastest) round, and the
//! ratio is also given as the median of the per-round ratios.
//!
//! Instruction counts (repeatable under load): `step -- --steps N MODE [DT]` runs one
//! variant (`mujoco`, `mujoco-mjcf`, `bare`, `full`) for N steps inside `measured_run` only, e.g.
//!
//! ```text
//! valgrind --tool=callgrind --toggle-collect='*measured_run*' \
//!     target/release/deps/step-<hash> --steps 2000 full 0.002
//! ```
//!
//! (Callgrind counts include only `measured_run`; per step = total / N.) Measured that way
//! at dt = 2 ms, with the excitations worked out before the timed run:
//!
//! | build | bare | full | overhead |
//! |---|---|---|---|
//! | x86-64-v3 (`.cargo/config.toml`) | 40.8k | 45.2k | +10.8 % |
//! | x86-64 baseline (`RUSTFLAGS="-C target-cpu=x86-64"`) | 42.2k | 50.4k | +19.4 % |
//!
//! (Earlier, all at the baseline: 50.4k, +19.7 %, with this bench's excitation lookup,
//! 0.4k, inside the timed run; 52.2k after issue 4's first speed pass; 56.4k before it.)
//! The x86-64-v3 build runs the first residual of all sixteen solves in vectors of four
//! (`metab_muscle::SELECT_FIRST`: every force-velocity branch evaluated and the right one
//! picked, with the muscles' constants by lane in `MuscleLanes`), and the energy rates
//! (`EnergyLanes::rates`, a loop without branches) four muscles at a time; vector
//! instructions do more per instruction, so the wall-clock overhead (about +14 to +17 %
//! in the quietest round) is above the instruction ratio. At the baseline the first
//! residuals stay scalar with branches (two lanes do not pay for the extra arithmetic)
//! and the overhead is about +20 %. Both builds give the same bits.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use metab_gait::initial::initial_state;
use metab_gait::names::N_MUSCLES;
use metab_gait::params::stim_at;
use metab_gait::{
    BlockExcitation, GaitModel, GaitOptions, GaitSim, GaitState, StepParams, DEFAULT_MODEL_PATH,
};

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/walk-example.json"
);
/// Simulated time between restarts, s.
const RUN_S: f64 = 0.5;
/// Interleaved timing rounds.
const ROUNDS: usize = 15;
/// Wall time per variant per round, s (about).
const ROUND_S: f64 = 0.12;

#[derive(Clone, Copy, PartialEq, Debug)]
enum Mode {
    Mujoco,
    MujocoMjcf,
    Bare,
    Full,
}

/// Everything one dt needs, built outside the timed region.
struct Setup {
    model: GaitModel,
    init: GaitState,
    params: StepParams,
    patterns: [BlockExcitation; N_MUSCLES],
    /// Excitations of each step of the full run (worked out beforehand, as the bare run's
    /// forces are: the excitation pattern is the input, not the muscles' work).
    stims: Vec<[f64; N_MUSCLES]>,
    /// Musculotendon forces of each step of the full run, N.
    forces: Vec<[f64; N_MUSCLES]>,
    mj_template: mujoco22::Data,
    /// The MJCF as written (with tendons and actuators).
    mj_full_template: mujoco22::Data,
    per_run: usize,
    dt: f64,
}

impl Setup {
    fn new(dt: f64) -> Setup {
        let params = StepParams::from_path(EXAMPLE).expect("example");
        let patterns = params.patterns().unwrap();
        let set = GaitModel::shipped_muscles().unwrap();
        let model =
            GaitModel::load_with_timestep(DEFAULT_MODEL_PATH, &set, GaitOptions::default(), dt)
                .unwrap();
        let init = initial_state(&model, &params.initial, &patterns, params.stim_floor).unwrap();
        let per_run = (RUN_S / dt).round() as usize;

        let xml = std::fs::read_to_string(DEFAULT_MODEL_PATH).unwrap();
        let at = xml.find("timestep=\"").expect("timestep attribute") + "timestep=\"".len();
        let end = at + xml[at..].find('"').unwrap();
        let xml = format!("{}{dt}{}", &xml[..at], &xml[end..]);
        let mj = Arc::new(mujoco22::Model::from_xml_str(&xml).unwrap());
        let template = |m: &Arc<mujoco22::Model>| {
            let mut d = mujoco22::Data::new(m).unwrap();
            d.qpos_mut().copy_from_slice(&init.qpos);
            d.qvel_mut().copy_from_slice(&init.qvel);
            d.forward().unwrap();
            d
        };
        let mj_template = template(model.physics().stepped_model());
        let mj_full_template = template(&mj);

        let mut s = Setup {
            model,
            init,
            params,
            patterns,
            stims: Vec::new(),
            forces: Vec::new(),
            mj_template,
            mj_full_template,
            per_run,
            dt,
        };
        // record the full run's forces, and check the bare run replays its trajectory
        let mut sim = GaitSim::new(&s.model, &s.init).unwrap();
        let mut stim = [0.0; N_MUSCLES];
        for k in 0..per_run {
            s.stim(k, &mut stim);
            s.stims.push(stim);
            sim.step(&stim).expect("the full run does not fail");
            s.forces.push(sim.last_step().force_n);
        }
        let full_end = sim.state();
        let mut bare = GaitSim::new(&s.model, &s.init).unwrap();
        for f in &s.forces {
            bare.step_skeleton(f).unwrap();
        }
        let bare_end = bare.state();
        assert_eq!(
            (full_end.qpos, full_end.qvel),
            (bare_end.qpos, bare_end.qvel),
            "the bare run must replay the full run's trajectory"
        );
        s
    }

    fn stim(&self, k: usize, out: &mut [f64; N_MUSCLES]) {
        stim_at(
            &self.patterns,
            self.params.step_duration_s,
            self.params.stim_floor,
            k as f64 * self.dt,
            out,
        );
    }
}

/// Runs `steps` steps of `mode` (restarting every `per_run`); returns a checksum so that
/// nothing is optimised away.
#[inline(never)]
fn measured_run(s: &Setup, mode: Mode, steps: usize) -> f64 {
    let mut done = 0;
    let mut check = 0.0;
    let mut d = s.mj_template.clone();
    let mut d_full = s.mj_full_template.clone();
    while done < steps {
        let n_run = s.per_run.min(steps - done);
        match mode {
            Mode::Mujoco | Mode::MujocoMjcf => {
                let (d, t) = if mode == Mode::Mujoco {
                    (&mut d, &s.mj_template)
                } else {
                    (&mut d_full, &s.mj_full_template)
                };
                d.copy_from(t).unwrap();
                for _ in 0..n_run {
                    d.step1().unwrap();
                    d.step2().unwrap();
                }
                check += d.qpos()[0];
            }
            Mode::Bare => {
                let mut sim = GaitSim::new(&s.model, &s.init).unwrap();
                for k in 0..n_run {
                    sim.step_skeleton(&s.forces[k]).unwrap();
                }
                check += sim.body_frames().origin[0][0];
            }
            Mode::Full => {
                let mut sim = GaitSim::new(&s.model, &s.init).unwrap();
                for k in 0..n_run {
                    sim.step(&s.stims[k]).unwrap();
                }
                check += sim.body_frames().origin[0][0] + sim.ledger().whole_body_j();
            }
        }
        done += n_run;
    }
    black_box(check)
}

/// µs per step of one timed block of about `ROUND_S`.
fn time_block(s: &Setup, mode: Mode, steps: usize) -> f64 {
    let start = Instant::now();
    measured_run(s, mode, steps);
    start.elapsed().as_secs_f64() * 1e6 / steps as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == "--steps") {
        let steps: usize = args[at + 1].parse().expect("--steps N");
        let mode = match args.get(at + 2).map(String::as_str) {
            Some("mujoco") => Mode::Mujoco,
            Some("mujoco-mjcf") => Mode::MujocoMjcf,
            Some("bare") => Mode::Bare,
            Some("full") | None => Mode::Full,
            Some(m) => panic!("unknown mode {m}: mujoco | mujoco-mjcf | bare | full"),
        };
        let dt: f64 = args.get(at + 3).map_or(2e-3, |v| v.parse().expect("dt"));
        let s = Setup::new(dt);
        let start = Instant::now();
        let check = measured_run(&s, mode, steps);
        let us = start.elapsed().as_secs_f64() * 1e6 / steps as f64;
        println!("{mode:?}: {steps} steps at dt = {dt} s, {us:.3} µs/step (checksum {check:.6e})");
        return;
    }

    println!(
        "gait model step speed, one core; restart every {RUN_S} s simulated; quietest of {ROUNDS} interleaved rounds"
    );
    println!(
        "build: first residuals of the 16 solves {} (metab_muscle::SELECT_FIRST = {})",
        if metab_muscle::SELECT_FIRST {
            "in vector lanes, every force-velocity branch then a pick"
        } else {
            "scalar, the muscle's branch only"
        },
        metab_muscle::SELECT_FIRST
    );
    for dt in [1e-3, 2e-3] {
        let s = Setup::new(dt);
        let modes = [Mode::Mujoco, Mode::MujocoMjcf, Mode::Bare, Mode::Full];
        // calibrate the steps per block from one warm-up pass
        let steps: Vec<usize> = modes
            .iter()
            .map(|&m| {
                let us = time_block(&s, m, s.per_run);
                ((ROUND_S / (us * 1e-6)) as usize).max(s.per_run)
            })
            .collect();
        let mut t = vec![Vec::new(); modes.len()];
        for _ in 0..ROUNDS {
            for (k, &m) in modes.iter().enumerate() {
                t[k].push(time_block(&s, m, steps[k]));
            }
        }
        let best = |k: usize| t[k].iter().cloned().fold(f64::INFINITY, f64::min);
        let (mj, mj_mjcf, bare, full) = (best(0), best(1), best(2), best(3));
        let mut ratios: Vec<f64> = (0..ROUNDS).map(|r| t[3][r] / t[2][r]).collect();
        ratios.sort_by(|a, b| a.total_cmp(b));
        let median_ratio = ratios[ROUNDS / 2];
        let rt = |us: f64| dt / (us * 1e-6);
        println!("dt = {:.0} ms", dt * 1e3);
        println!(
            "  MuJoCo step1+step2 only, stepped model      {mj:7.3} µs/step  {:6.0}x real time",
            rt(mj)
        );
        println!(
            "  MuJoCo step1+step2 only, MJCF as written    {mj_mjcf:7.3} µs/step  {:6.0}x real time   (with its 16 tendons and actuators)",
            rt(mj_mjcf)
        );
        println!(
            "  bare: MuJoCo + contact + passive moments    {bare:7.3} µs/step  {:6.0}x real time",
            rt(bare)
        );
        println!(
            "  full: bare + 16 muscles + energy            {full:7.3} µs/step  {:6.0}x real time   target >= 300x: {}",
            rt(full),
            if dt == 2e-3 {
                if rt(full) >= 300.0 { "met" } else { "NOT MET" }
            } else {
                "(at 2 ms)"
            }
        );
        println!(
            "  full/bare {:.3} (muscle + energy overhead {:+.1} %; median of per-round ratios {:+.1} %)   target <= 20 %: {}",
            full / bare,
            100.0 * (full / bare - 1.0),
            100.0 * (median_ratio - 1.0),
            if full / bare <= 1.2 { "met" } else { "NOT MET" }
        );
        println!(
            "  full/MuJoCo {:.3}, bare/MuJoCo {:.3}",
            full / mj,
            bare / mj
        );
    }
}
