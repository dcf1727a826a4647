//! The single-joint test of UMB03 ("Model Evaluation — Single Joint Motion"): seated knee
//! extension/flexion on a knee-extension ergometer, emulating González-Alonso et al.
//! (2000).
//!
//! Protocol as the paper states it, and as run here:
//! * right leg of the gait model, thigh horizontal and fixed (hip at 90° flexion, a
//!   seated subject), shank free at the knee, ankle locked; a crank and a connecting rod
//!   close a four-bar linkage (`models/knee-ergometer.xml`, [`fourbar`]) that drives the
//!   knee from 80° (flexed) to 170° and back once per crank revolution;
//! * a flywheel with the inertia and friction of a standard (Monark-type) cycle ergometer
//!   on the crank; the friction is a constant brake torque set so that the target power,
//!   30.7 W per kg of quadriceps, is dissipated at 60 rpm;
//! * vasti and rectus femoris excited with one burst per cycle (onset, offset, amplitude:
//!   6 parameters), hamstrings present and relaxed (STIM 0, ACT at its floor);
//! * the excitation optimised with a simplex ([`search`]) for a 1 Hz cycle at the target
//!   power with minimal negative muscle work; three cycles simulated from the flexed dead
//!   point with the crank at 1 Hz, the third analysed;
//! * reported: the quadriceps (vasti + rectus femoris) energy rate per kg of quadriceps
//!   with S = 1.0 and S = 1.5 (the same motion booked twice: S changes the energy, not the
//!   mechanics), the work rate and the negative work rate.
//!
//! The optimised excitation ships in `models/knee-excitation.json`; [`run`] simulates it
//! unless the protocol asks for the search.
//!
//! ```
//! use metab_reproduce::knee::{self, KneeProtocol};
//!
//! let model = knee::KneeModel::load_default()?;
//! let r = knee::run(&model, &KneeProtocol::default())?;
//! // The analysed cycle ran at the protocol's rate and power, with little negative work.
//! assert!((r.cycle_hz - 1.0).abs() < 0.01);
//! assert!((r.work_rate_w_per_kg - 30.7).abs() < 0.5);
//! // S = 1.5 scales heat only: the aerobic rate exceeds the anaerobic one.
//! assert!(r.rate_aerobic_w_per_kg > r.rate_anaerobic_w_per_kg);
//! # Ok::<(), knee::KneeError>(())
//! ```

pub mod error;
pub mod excitation;
pub mod fourbar;
pub mod model;
pub mod search;
pub mod sim;

use std::f64::consts::PI;

use serde::Serialize;

use crate::plot::{Figure, Plot};
use crate::report::{Band, Row, Section};

pub use error::KneeError;
pub use excitation::{Burst, ExcitationFile, KneeExcitation};
pub use model::{KneeModel, HAMSTRINGS, KNEE_MUSCLES, RECTUS_FEMORIS, VASTI};
pub use sim::{simulate, CycleLedger, KneeRun, RunSpec};

/// The paper's quadriceps energy rate with S = 1.0, W/kg.
pub const PAPER_RATE_ANAEROBIC: f64 = 61.5;
/// The paper's quadriceps energy rate with S = 1.5, W/kg.
pub const PAPER_RATE_AEROBIC: f64 = 77.0;
/// The subjects' quadriceps energy rate over the first 30 s (mainly anaerobic), W/kg
/// (González-Alonso et al. 2000, as UMB03 quotes them).
pub const HUMAN_RATE_ANAEROBIC: (f64, f64) = (57.9, 67.4);
/// The subjects' rate from 60 to 150 s (mainly aerobic), W/kg.
pub const HUMAN_RATE_AEROBIC: (f64, f64) = (78.1, 81.8);
/// Tolerance around the paper's energy rates, fraction: a rate passes if it lies within
/// 5 % of the paper's number or inside the subjects' band.
pub const RATE_TOLERANCE: f64 = 0.05;
/// The paper's (and subjects') work rate, W/kg of quadriceps: the subjects' 30.7; the
/// model reached 30.6.
pub const TARGET_POWER_W_PER_KG: f64 = 30.7;
/// Tolerance on the work rate, W/kg.
pub const POWER_TOLERANCE_W_PER_KG: f64 = 0.3;
/// Tolerance on the cycle rate, Hz.
pub const RATE_TOLERANCE_HZ: f64 = 0.01;
/// The paper's bound on the negative muscle work rate, W/kg ("< 1 W/kg").
pub const NEGATIVE_WORK_BOUND_W_PER_KG: f64 = 1.0;

/// The acceptance band of an energy rate: the paper's number ± [`RATE_TOLERANCE`], joined
/// with the subjects' band.
pub fn rate_band(paper: f64, human: (f64, f64)) -> Band {
    Band::new(
        (paper * (1.0 - RATE_TOLERANCE)).min(human.0),
        (paper * (1.0 + RATE_TOLERANCE)).max(human.1),
    )
}

/// The protocol; `Default` is the paper's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KneeProtocol {
    /// Cycle (crank) rate, Hz (1).
    pub cycle_hz: f64,
    /// Target mean power, W per kg of quadriceps (30.7); the brake is set to dissipate it
    /// at `cycle_hz`.
    pub target_power_w_per_kg: f64,
    /// Cycles simulated (3).
    pub cycles: usize,
    /// Cycle analysed, 1-based (3).
    pub analysed_cycle: usize,
    /// The excitation to simulate (`None`: the shipped `models/knee-excitation.json`).
    pub excitation: Option<KneeExcitation>,
    /// Run the excitation search, starting from the excitation above.
    pub optimise: bool,
    /// Search settings.
    pub search: search::SearchSpec,
}

impl Default for KneeProtocol {
    fn default() -> Self {
        KneeProtocol {
            cycle_hz: 1.0,
            target_power_w_per_kg: TARGET_POWER_W_PER_KG,
            cycles: 3,
            analysed_cycle: 3,
            excitation: None,
            optimise: false,
            search: search::SearchSpec::default(),
        }
    }
}

impl KneeProtocol {
    /// Brake torque on the crank that dissipates the target power at the cycle rate for
    /// `model`'s quadriceps mass, N·m: `P*·m_q / (2π·f)`.
    pub fn brake_torque_nm(&self, model: &KneeModel) -> f64 {
        self.target_power_w_per_kg * model.quadriceps_mass_kg() / (2.0 * PI * self.cycle_hz)
    }

    /// The simulation settings of this protocol for `model`.
    pub fn run_spec(&self, model: &KneeModel) -> RunSpec {
        RunSpec {
            cycles: self.cycles,
            start_crank: None,
            start_hz: self.cycle_hz,
            brake_torque_nm: self.brake_torque_nm(model),
            period_s: 1.0 / self.cycle_hz,
            // a mean rate below half the protocol's is a stall
            max_time_s: 2.0 * self.cycles as f64 / self.cycle_hz,
            record: false,
        }
    }
}

/// The protocol's numbers of one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KneeMetrics {
    /// Crank revolutions per second of the cycle, Hz.
    pub cycle_hz: f64,
    /// Net CE work rate of vasti + rectus femoris, W per kg of quadriceps.
    pub work_rate_w_per_kg: f64,
    /// Magnitude of their negative CE work rate (work done on the CEs while they are
    /// stretched), W/kg of quadriceps (≥ 0).
    pub negative_work_w_per_kg: f64,
    /// Quadriceps energy rate (heat + work) with S = 1.0, W/kg of quadriceps.
    pub rate_anaerobic_w_per_kg: f64,
    /// Quadriceps energy rate with S = 1.5, W/kg of quadriceps.
    pub rate_aerobic_w_per_kg: f64,
    /// Work of the quadriceps' musculotendon forces on the leg, W/kg of quadriceps.
    pub mtu_work_rate_w_per_kg: f64,
    /// Power dissipated by the brake, W/kg of quadriceps.
    pub brake_power_w_per_kg: f64,
}

/// The metrics of cycle `c` of a run of `model`.
pub fn metrics(model: &KneeModel, c: &CycleLedger) -> KneeMetrics {
    let per = 1.0 / (model.quadriceps_mass_kg() * c.duration_s);
    let q = [&c.muscles[VASTI], &c.muscles[RECTUS_FEMORIS]];
    let sum = |f: &dyn Fn(&sim::MuscleCycle) -> f64| q.iter().map(|m| f(m)).sum::<f64>() * per;
    KneeMetrics {
        cycle_hz: 1.0 / c.duration_s,
        work_rate_w_per_kg: sum(&|m| m.ce_work_j),
        negative_work_w_per_kg: -sum(&|m| m.ce_negative_work_j),
        rate_anaerobic_w_per_kg: sum(&|m| m.anaerobic.total_j),
        rate_aerobic_w_per_kg: sum(&|m| m.aerobic.total_j),
        mtu_work_rate_w_per_kg: sum(&|m| m.mtu_work_j),
        brake_power_w_per_kg: -c.brake_work_j * per,
    }
}

/// One muscle in the analysed cycle, per kg of its own mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KneeMuscleReport {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Energy rate with S = 1.0, W/kg.
    pub rate_anaerobic_w_per_kg: f64,
    /// Energy rate with S = 1.5, W/kg.
    pub rate_aerobic_w_per_kg: f64,
    /// Net CE work rate, W/kg.
    pub work_rate_w_per_kg: f64,
    /// Negative CE work rate magnitude, W/kg.
    pub negative_work_w_per_kg: f64,
    /// Mean ACT over the cycle.
    pub mean_act: f64,
    /// Peak force, N.
    pub peak_force_n: f64,
}

/// The result of the knee experiment (the `knee` object of `metab knee --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KneeResult {
    /// Rate of the analysed cycle, Hz.
    pub cycle_hz: f64,
    /// Quadriceps net CE work rate, W/kg of quadriceps.
    pub work_rate_w_per_kg: f64,
    /// Quadriceps negative CE work rate (magnitude), W/kg of quadriceps.
    pub negative_work_w_per_kg: f64,
    /// Quadriceps energy rate, S = 1.0, W/kg of quadriceps.
    pub rate_anaerobic_w_per_kg: f64,
    /// Quadriceps energy rate, S = 1.5, W/kg of quadriceps.
    pub rate_aerobic_w_per_kg: f64,
    /// Quadriceps musculotendon work rate on the leg, W/kg of quadriceps.
    pub mtu_work_rate_w_per_kg: f64,
    /// Brake power, W/kg of quadriceps.
    pub brake_power_w_per_kg: f64,
    /// Net efficiency of the quadriceps (work / energy) with S = 1.0 and 1.5.
    pub efficiency: [f64; 2],
    /// Mass of vasti + rectus femoris, kg.
    pub quadriceps_mass_kg: f64,
    /// Brake torque, N·m.
    pub brake_torque_nm: f64,
    /// Knee range over the analysed cycle, protocol degrees (180 = extended).
    pub knee_range_deg: [f64; 2],
    /// Largest rod–shank constraint violation over the run, mm.
    pub constraint_max_mm: f64,
    /// Rate of every simulated cycle, Hz.
    pub cycle_rates_hz: Vec<f64>,
    /// The analysed cycle (1-based).
    pub analysed_cycle: usize,
    /// Per muscle (vasti, rectus femoris, hamstrings).
    pub muscles: Vec<KneeMuscleReport>,
    /// The excitation simulated.
    pub excitation: KneeExcitation,
    /// Whether it came from a search in this run (else from the file or the protocol).
    pub optimised: bool,
    /// Where the excitation (or the search's start) came from.
    pub excitation_source: String,
    /// Objective value of the analysed cycle ([`search::objective`]).
    pub objective: f64,
    /// Simulations the search ran (0 without a search).
    pub simulations: u64,
    /// Time courses of the analysed cycle (for the figure; not serialised).
    #[serde(skip)]
    pub trace: Option<KneeTrace>,
}

/// Time courses over the analysed cycle, sampled every [`TRACE_EVERY`] steps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KneeTrace {
    /// Time from the start of the cycle, s.
    pub t_s: Vec<f64>,
    /// Knee angle, protocol degrees.
    pub knee_deg: Vec<f64>,
    /// STIM of vasti and rectus femoris.
    pub stim: [Vec<f64>; 2],
    /// ACT of vasti and rectus femoris.
    pub act: [Vec<f64>; 2],
    /// Force of vasti, rectus femoris and hamstrings, N.
    pub force_n: [Vec<f64>; 3],
    /// CE power of vasti and rectus femoris, W.
    pub ce_power_w: [Vec<f64>; 2],
}

/// Sampling of [`KneeTrace`], steps.
pub const TRACE_EVERY: usize = 5;

fn trace_of(run: &KneeRun, c: &CycleLedger) -> Option<KneeTrace> {
    let steps = run.trace.as_ref()?;
    let mut tr = KneeTrace::default();
    let end = c.start_s + c.duration_s;
    for r in steps
        .iter()
        .filter(|r| r.t[0] >= c.start_s && r.t[1] <= end)
        .step_by(TRACE_EVERY)
    {
        tr.t_s.push(r.t[0] - c.start_s);
        tr.knee_deg.push(fourbar::protocol_knee_deg(r.qpos[0]));
        for i in 0..2 {
            tr.stim[i].push(r.stim[i]);
            tr.act[i].push(r.act[i]);
            tr.ce_power_w[i].push(r.ce_work_j[i] / (r.t[1] - r.t[0]));
        }
        for i in 0..3 {
            tr.force_n[i].push(r.force_n[i]);
        }
    }
    Some(tr)
}

/// The figure of a result with a trace: knee angle, STIM/ACT, forces and CE power over
/// the analysed cycle (`None` without a trace).
pub fn figure(r: &KneeResult) -> Option<Figure> {
    let tr = r.trace.as_ref()?;
    let t = &tr.t_s;
    let x = "time in the analysed cycle (s)";
    let title = format!(
        "knee ergometer: {:.3} Hz, work {:.1} W/kg, energy {:.1} / {:.1} W/kg (S = 1.0 / 1.5)",
        r.cycle_hz, r.work_rate_w_per_kg, r.rate_anaerobic_w_per_kg, r.rate_aerobic_w_per_kg
    );
    Some(
        Figure::new(title, 2)
            .plot(
                Plot::new("knee angle", x, "knee angle (deg, 180 = extended)").series(
                    "knee",
                    t,
                    &tr.knee_deg,
                ),
            )
            .plot(
                Plot::new("excitation and active state", x, "STIM, ACT")
                    .series("vasti STIM", t, &tr.stim[0])
                    .styled("vasti ACT", t, &tr.act[0], crate::plot::Style::Dashed)
                    .colour(0)
                    .series("rectus femoris STIM", t, &tr.stim[1])
                    .colour(1)
                    .styled(
                        "rectus femoris ACT",
                        t,
                        &tr.act[1],
                        crate::plot::Style::Dashed,
                    )
                    .colour(1),
            )
            .plot(
                Plot::new("musculotendon force", x, "force (N)")
                    .series("vasti", t, &tr.force_n[0])
                    .series("rectus femoris", t, &tr.force_n[1])
                    .series("hamstrings", t, &tr.force_n[2]),
            )
            .plot(
                Plot::new("CE power", x, "power (W)")
                    .series("vasti", t, &tr.ce_power_w[0])
                    .series("rectus femoris", t, &tr.ce_power_w[1]),
            ),
    )
}

/// Runs the experiment on `model`: the protocol's (or the shipped) excitation, searched
/// from if the protocol says so, simulated and analysed.
///
/// # Errors
/// [`KneeError`] from loading the shipped excitation, the search or the simulation.
pub fn run(model: &KneeModel, protocol: &KneeProtocol) -> Result<KneeResult, KneeError> {
    if protocol.analysed_cycle == 0 || protocol.analysed_cycle > protocol.cycles {
        return Err(KneeError::Protocol {
            field: "analysed_cycle",
            value: protocol.analysed_cycle as f64,
            expected: "1 ..= cycles",
        });
    }
    let start = match protocol.excitation {
        Some(e) => e,
        None => ExcitationFile::shipped()?.excitation,
    };
    let spec = protocol.run_spec(model);
    let (excitation, simulations) = if protocol.optimise {
        let s = search::search(
            model,
            &start,
            &spec,
            protocol.analysed_cycle,
            protocol.cycle_hz,
            protocol.target_power_w_per_kg,
            &protocol.search,
        )?;
        (s.excitation, s.simulations)
    } else {
        (start, 0)
    };
    let mut spec = spec;
    spec.record = true;
    let run = simulate(model, &excitation, &spec)?;
    Ok(analyse(
        model,
        protocol,
        &run,
        excitation,
        protocol.optimise,
        simulations,
    ))
}

/// The result of a finished run.
pub fn analyse(
    model: &KneeModel,
    protocol: &KneeProtocol,
    run: &KneeRun,
    excitation: KneeExcitation,
    optimised: bool,
    simulations: u64,
) -> KneeResult {
    let c = &run.cycles[protocol.analysed_cycle - 1];
    let m = metrics(model, c);
    let muscles = model
        .muscles()
        .iter()
        .zip(&c.muscles)
        .map(|(mu, mc)| {
            let per = 1.0 / (mu.params.mass_kg() * c.duration_s);
            KneeMuscleReport {
                name: mu.name.to_string(),
                mass_kg: mu.params.mass_kg(),
                rate_anaerobic_w_per_kg: mc.anaerobic.total_j * per,
                rate_aerobic_w_per_kg: mc.aerobic.total_j * per,
                work_rate_w_per_kg: mc.ce_work_j * per,
                negative_work_w_per_kg: -mc.ce_negative_work_j * per,
                mean_act: mc.act_integral_s / c.duration_s,
                peak_force_n: mc.peak_force_n,
            }
        })
        .collect();
    KneeResult {
        cycle_hz: m.cycle_hz,
        work_rate_w_per_kg: m.work_rate_w_per_kg,
        negative_work_w_per_kg: m.negative_work_w_per_kg,
        rate_anaerobic_w_per_kg: m.rate_anaerobic_w_per_kg,
        rate_aerobic_w_per_kg: m.rate_aerobic_w_per_kg,
        mtu_work_rate_w_per_kg: m.mtu_work_rate_w_per_kg,
        brake_power_w_per_kg: m.brake_power_w_per_kg,
        efficiency: [
            m.work_rate_w_per_kg / m.rate_anaerobic_w_per_kg,
            m.work_rate_w_per_kg / m.rate_aerobic_w_per_kg,
        ],
        quadriceps_mass_kg: model.quadriceps_mass_kg(),
        brake_torque_nm: protocol.brake_torque_nm(model),
        knee_range_deg: [
            fourbar::protocol_knee_deg(c.knee_min),
            fourbar::protocol_knee_deg(c.knee_max),
        ],
        constraint_max_mm: 1e3
            * run
                .cycles
                .iter()
                .map(|c| c.constraint_max_m)
                .fold(0.0, f64::max),
        cycle_rates_hz: run.cycles.iter().map(|c| 1.0 / c.duration_s).collect(),
        analysed_cycle: protocol.analysed_cycle,
        muscles,
        excitation,
        optimised,
        excitation_source: if protocol.excitation.is_some() {
            "given by the protocol".into()
        } else {
            "models/knee-excitation.json".into()
        },
        objective: search::objective(&m, protocol.cycle_hz, protocol.target_power_w_per_kg),
        simulations,
        trace: trace_of(run, c),
    }
}

/// The report section of a result.
pub fn section(r: &KneeResult, p: &KneeProtocol) -> Section {
    let e = "Knee ergometer";
    let rows = vec![
        Row::info(e, "cycle rate", "1 Hz", "1 Hz", r.cycle_hz, "Hz")
            .target(Band::around(p.cycle_hz, RATE_TOLERANCE_HZ)),
        Row::info(
            e,
            "quadriceps work rate",
            "30.6 W/kg",
            "30.7 W/kg",
            r.work_rate_w_per_kg,
            "W/kg",
        )
        .target(Band::around(
            p.target_power_w_per_kg,
            POWER_TOLERANCE_W_PER_KG,
        )),
        Row::info(
            e,
            "negative muscle work rate",
            "< 1 W/kg",
            "-",
            r.negative_work_w_per_kg,
            "W/kg",
        )
        .target(Band::new(0.0, NEGATIVE_WORK_BOUND_W_PER_KG)),
        Row::info(
            e,
            "quadriceps energy rate, S = 1.0",
            "61.5 W/kg",
            "57.9-67.4 W/kg",
            r.rate_anaerobic_w_per_kg,
            "W/kg",
        )
        .target(rate_band(PAPER_RATE_ANAEROBIC, HUMAN_RATE_ANAEROBIC)),
        Row::info(
            e,
            "quadriceps energy rate, S = 1.5",
            "77.0 W/kg",
            "78.1-81.8 W/kg",
            r.rate_aerobic_w_per_kg,
            "W/kg",
        )
        .target(rate_band(PAPER_RATE_AEROBIC, HUMAN_RATE_AEROBIC)),
        Row::info(
            e,
            "net efficiency, S = 1.0",
            "0.50",
            "-",
            r.efficiency[0],
            "",
        ),
        Row::info(
            e,
            "knee range (min)",
            "80 deg",
            "80 deg",
            r.knee_range_deg[0],
            "deg",
        ),
        Row::info(
            e,
            "knee range (max)",
            "170 deg",
            "170 deg",
            r.knee_range_deg[1],
            "deg",
        ),
    ];
    Section {
        id: "knee".into(),
        title: "Single joint: knee extension/flexion on an ergometer (Gonzalez-Alonso et al. 2000)"
            .into(),
        protocol: format!(
            "thigh fixed horizontal, four-bar crank-rod linkage 80-170 deg, flywheel 13.7 kg m^2 at the \
             crank, brake {:.2} N m (30.7 W/kg of quadriceps at 60 rpm); vasti and rectus femoris one \
             burst each ({}), hamstrings relaxed; {} cycles from the flexed dead point at 1 Hz, cycle \
             {} analysed; rates per kg of quadriceps ({:.3} kg)",
            r.brake_torque_nm,
            if r.optimised {
                format!("optimised in this run from {}", r.excitation_source)
            } else {
                format!("from {}", r.excitation_source)
            },
            p.cycles,
            p.analysed_cycle,
            r.quadriceps_mass_kg
        ),
        rows,
        notes: Vec::new(),
    }
}
