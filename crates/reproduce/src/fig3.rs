//! UMB03 Fig. 3: cyclic contractions with the SEE, excitation timed for maximal mean
//! power — accumulated work, heat and total energy over three cycles, and the net
//! mechanical efficiency.
//!
//! # Protocol
//! * Musculotendon unit (CE + SEE) driven through a sinusoidal length change
//!   `LMTU(t) = L0 + A·cos(2π(f·t + φ))`, with `L0 = LCEOPT + LSEE(FMAX)`, the length of
//!   maximal isometric force (where isolated-muscle preparations are set).
//! * Cycle rates as in the paper: soleus 2 Hz, rectus femoris 2.5 Hz, "the cycle rate for
//!   which power output was greatest" (UMB03 Fig. 3 caption).
//! * Amplitude: the paper does not state it, and the results depend on it. The
//!   peak-to-peak excursion `2A` is [`Fig3Protocol::amplitude_frac_l0`] = 3 % of L0
//!   (9.3 mm = 0.17 LCEOPT for soleus, 14.9 mm = 0.18 LCEOPT for rectus femoris). It was
//!   chosen from the paper's statement about **power**, not from the efficiency targets:
//!   on a 0.25 Hz grid the rate of greatest power is 2.0 Hz (soleus) and 2.75 Hz (rectus
//!   femoris) at 2.5 %, 1.75 Hz and 2.5 Hz at 3 %, 1.5 Hz and 2.0 Hz at 5 %, and at
//!   most 1.5 Hz for both at a Barclay-style 10 %. 3 % is the round value in the
//!   range 2.5–3 % where both optima sit within one grid step of the paper's rates. The
//!   net efficiencies move with it (soleus 0.45–0.47, rectus femoris 0.40–0.43 over
//!   2.5–3 %): `cargo run -p metab-reproduce --release --example fig3_amplitude` prints
//!   the whole dependence. The protocol's sweep over [`Fig3Protocol::sweep_hz`] reports
//!   the rate of greatest power at the chosen amplitude.
//! * STIM = 1 during the excitation and 0 otherwise, one burst per cycle; t = 0 is the
//!   onset of the first burst. The burst's phase within the length cycle (φ, 0 = longest
//!   length) and its duration (duty, fraction of the cycle) are optimised for maximal
//!   mean power over the run with argmin's Nelder–Mead, started from the best of an
//!   8 × 3 grid of (φ, duty).
//! * [`Fig3Protocol::cycles`] = 3 cycles from rest (ACT = ACT_min, isometric), step
//!   T/[`Fig3Protocol::steps_per_cycle`] with the implicit muscle step, split at every
//!   STIM switch. Mean power = net work delivered to the length driver / time / mass.
//! * Net efficiency (Barclay 1994: net work over the total energy output above resting,
//!   for whole contraction–relaxation cycles): `η = W / (H + W − E_rest)`, with `W` the
//!   net CE work and `H` the heat over the three cycles (so `H + W` is the model's total
//!   energy `∫Ė dt`), and `E_rest` the resting rate (STIM = 0, ACT = ACT_min, isometric
//!   at L0) times the duration. Reported for S = 1.0 and S = 1.5 (the same motion: the
//!   timing that maximises power does not depend on S).

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use metab_energy::EnergyOptions;
use metab_muscle::{MuscleParams, MuscleSet};
use serde::Serialize;

use crate::cyclic::{
    optimal_mtu_length, resting_rate, simulate, CycleRun, LengthCycle, RunSpec, Shape, StimPattern,
};
use crate::error::ReproduceError;
use crate::plot::{Figure, Plot, Style};
use crate::report::{Band, Row, Section};

/// One muscle and cycle rate of the Fig. 3 experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig3Case {
    /// Muscle name in the muscle set.
    pub muscle: String,
    /// Cycle rate, Hz.
    pub cycle_hz: f64,
}

/// Settings of the Fig. 3 experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig3Protocol {
    /// Muscles and rates. Default soleus 2 Hz, rectus femoris 2.5 Hz.
    pub cases: Vec<Fig3Case>,
    /// Peak-to-peak MTU excursion as a fraction of L0. Default 0.03 (see the module docs).
    pub amplitude_frac_l0: f64,
    /// Cycles simulated (all analysed). Default 3.
    pub cycles: usize,
    /// Fixed steps per cycle. Default 1000.
    pub steps_per_cycle: usize,
    /// Bounds of the burst duration, fraction of the cycle. Default (0.05, 0.95).
    pub duty_bounds: (f64, f64),
    /// Nelder–Mead iteration limit. Default 150.
    pub max_iters: u64,
    /// Cycle rates of the power-versus-rate sweep, Hz (empty: no sweep). Default
    /// 1.5 to 3 Hz in steps of 0.25.
    pub sweep_hz: Vec<f64>,
}

impl Default for Fig3Protocol {
    fn default() -> Self {
        Fig3Protocol {
            cases: vec![
                Fig3Case {
                    muscle: "soleus".into(),
                    cycle_hz: 2.0,
                },
                Fig3Case {
                    muscle: "rectus_femoris".into(),
                    cycle_hz: 2.5,
                },
            ],
            amplitude_frac_l0: 0.03,
            cycles: 3,
            steps_per_cycle: 1000,
            duty_bounds: (0.05, 0.95),
            max_iters: 150,
            sweep_hz: vec![1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0],
        }
    }
}

/// Accumulated energies over the run, per kg of muscle, for plotting (decimated).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Fig3Trace {
    /// Time, s.
    pub t_s: Vec<f64>,
    /// Accumulated net CE work, J/kg.
    pub work_j_per_kg: Vec<f64>,
    /// Accumulated heat (S = 1.0), J/kg.
    pub heat_j_per_kg: Vec<f64>,
    /// Accumulated total energy (S = 1.0), J/kg.
    pub total_j_per_kg: Vec<f64>,
    /// Force / FMAX.
    pub force_rel: Vec<f64>,
    /// Active state.
    pub act: Vec<f64>,
    /// Excitation.
    pub stim: Vec<f64>,
    /// (LMTU − L0) / LCEOPT.
    pub lmtu_rel: Vec<f64>,
}

/// Power and efficiency over the rate sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig3Sweep {
    /// Cycle rates, Hz.
    pub cycle_hz: Vec<f64>,
    /// Maximal mean power at each rate, W/kg.
    pub mean_power_w_per_kg: Vec<f64>,
    /// Net efficiency (S = 1.0) at that timing.
    pub net_efficiency_anaerobic: Vec<f64>,
    /// The rate of greatest power, Hz.
    pub best_cycle_hz: f64,
}

/// Fig. 3 results for one muscle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig3Muscle {
    /// Cycle rate, Hz.
    pub cycle_hz: f64,
    /// Mean MTU length L0, m.
    pub l0_m: f64,
    /// Half the peak-to-peak excursion, m.
    pub amplitude_m: f64,
    /// Length-cycle phase at stimulus onset (0 = longest length, 0.5 = shortest).
    pub onset_phase: f64,
    /// Length-cycle phase at stimulus offset.
    pub offset_phase: f64,
    /// Burst duration, fraction of the cycle.
    pub duty: f64,
    /// Mean power delivered to the length driver, W/kg.
    pub mean_power_w_per_kg: f64,
    /// Net efficiency, S = 1.0.
    pub net_efficiency_anaerobic: f64,
    /// Net efficiency, S = 1.5.
    pub net_efficiency_aerobic: f64,
    /// Net CE work over the run, J/kg.
    pub ce_work_j_per_kg: f64,
    /// Net work delivered to the driver, J/kg.
    pub mtu_work_j_per_kg: f64,
    /// SEE energy at the end minus at the start, J/kg.
    pub see_energy_change_j_per_kg: f64,
    /// Heat, S = 1.0, J/kg.
    pub heat_j_per_kg_anaerobic: f64,
    /// Heat, S = 1.5, J/kg.
    pub heat_j_per_kg_aerobic: f64,
    /// Resting energy over the run, S = 1.0, J/kg.
    pub resting_j_per_kg_anaerobic: f64,
    /// Resting energy over the run, S = 1.5, J/kg.
    pub resting_j_per_kg_aerobic: f64,
    /// Simulations run by the timing optimisation.
    pub evaluations: u64,
    /// Accumulated energies and signals over the run.
    pub trace: Fig3Trace,
    /// The rate sweep, if run.
    pub sweep: Option<Fig3Sweep>,
}

/// The imposed length cycle of `p` at `hz` with phase `phase`.
fn length_cycle(p: &MuscleParams, proto: &Fig3Protocol, hz: f64, phase: f64) -> LengthCycle {
    let l0 = optimal_mtu_length(p);
    LengthCycle {
        shape: Shape::Sine,
        mean_m: l0,
        amplitude_m: 0.5 * proto.amplitude_frac_l0 * l0,
        freq_hz: hz,
        phase,
    }
}

/// One burst per cycle starting at t = 0.
fn stim_pattern(hz: f64, duty: f64) -> StimPattern {
    StimPattern {
        period_s: 1.0 / hz,
        onset: 0.0,
        duty,
        level: 1.0,
    }
}

/// Simulates one timing (phase of the length cycle at onset, duty).
fn run_timing(
    p: &MuscleParams,
    proto: &Fig3Protocol,
    hz: f64,
    phase: f64,
    duty: f64,
    energy: &[EnergyOptions],
    record: bool,
) -> Result<CycleRun, ReproduceError> {
    simulate(
        p,
        &length_cycle(p, proto, hz, phase),
        &stim_pattern(hz, duty),
        energy,
        &RunSpec {
            cycles: proto.cycles,
            steps_per_cycle: proto.steps_per_cycle,
            analyse_from_cycle: 0,
            record,
        },
    )
}

/// Mean power delivered to the length driver (W/kg) over the run for one timing: the
/// burst starts at length-cycle phase `phase` (0 = longest length) and lasts `duty` of
/// the cycle.
///
/// # Errors
/// As [`simulate`].
pub fn mean_power(
    p: &MuscleParams,
    proto: &Fig3Protocol,
    hz: f64,
    phase: f64,
    duty: f64,
) -> Result<f64, ReproduceError> {
    let run = run_timing(p, proto, hz, phase, duty, &[], false)?;
    Ok(run.mtu_work_j / (run.duration_s * p.mass_kg()))
}

/// Mean power (W/kg) as an argmin cost: `−power`, with the duty clamped to its bounds and
/// a quadratic penalty for leaving them; the phase is periodic.
struct MeanPowerCost<'a> {
    p: &'a MuscleParams,
    proto: &'a Fig3Protocol,
    hz: f64,
    /// Simulations so far.
    evals: Cell<u64>,
    /// The first simulation error. argmin's Nelder–Mead unwraps cost errors in its
    /// first iteration, so the cost never fails: an error becomes a huge cost and is
    /// returned once the search is over.
    error: RefCell<Option<ReproduceError>>,
}

impl<'a> MeanPowerCost<'a> {
    fn new(p: &'a MuscleParams, proto: &'a Fig3Protocol, hz: f64) -> Self {
        MeanPowerCost {
            p,
            proto,
            hz,
            evals: Cell::new(0),
            error: RefCell::new(None),
        }
    }

    fn clamp(&self, duty: f64) -> f64 {
        duty.clamp(self.proto.duty_bounds.0, self.proto.duty_bounds.1)
    }

    fn power(&self, phase: f64, duty: f64) -> Result<f64, ReproduceError> {
        self.evals.set(self.evals.get() + 1);
        mean_power(self.p, self.proto, self.hz, phase, duty)
    }
}

impl CostFunction for MeanPowerCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        let d = self.clamp(x[1]);
        let penalty = 1e4 * (x[1] - d) * (x[1] - d);
        match self.power(x[0], d) {
            Ok(w) => Ok(-w + penalty),
            Err(e) => {
                self.error.borrow_mut().get_or_insert(e);
                Ok(1e12)
            }
        }
    }
}

/// The timing of greatest mean power at one rate: `(phase, duty, power W/kg,
/// simulations)`.
fn optimise_timing(
    p: &MuscleParams,
    proto: &Fig3Protocol,
    hz: f64,
    name: &str,
) -> Result<(f64, f64, f64, u64), ReproduceError> {
    let cost = MeanPowerCost::new(p, proto, hz);
    let mut best = (0.0, 0.4, f64::NEG_INFINITY);
    for i in 0..8 {
        for duty in [0.25, 0.4, 0.55] {
            let phase = i as f64 / 8.0;
            let w = cost.power(phase, cost.clamp(duty))?;
            if w > best.2 {
                best = (phase, cost.clamp(duty), w);
            }
        }
    }
    let (x0, d0) = (best.0, best.1);
    let simplex = vec![vec![x0, d0], vec![x0 + 0.05, d0], vec![x0, d0 + 0.05]];
    let experiment = format!("fig3 {name} {hz} Hz");
    let fail = |e: argmin::core::Error| ReproduceError::Optimiser {
        experiment: experiment.clone(),
        message: format!("{e:#}"),
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-6)
        .map_err(fail)?;
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(proto.max_iters))
        .run()
        .map_err(fail)?;
    let x = res
        .state()
        .get_best_param()
        .cloned()
        .unwrap_or_else(|| vec![x0, d0]);
    let cost = res
        .problem()
        .problem
        .as_ref()
        .ok_or_else(|| ReproduceError::Optimiser {
            experiment: experiment.clone(),
            message: "the executor did not return the problem".into(),
        })?;
    if let Some(e) = cost.error.borrow_mut().take() {
        return Err(e);
    }
    let (phase, duty) = (x[0].rem_euclid(1.0), cost.clamp(x[1]));
    let power = cost.power(phase, duty)?;
    let evals = cost.evals.get();
    if power >= best.2 {
        Ok((phase, duty, power, evals))
    } else {
        Ok((best.0, best.1, best.2, evals))
    }
}

/// Net efficiency `W / (H + W − E_rest)`.
pub fn net_efficiency(work: f64, heat: f64, rest: f64) -> f64 {
    work / (heat + work - rest)
}

/// Runs the Fig. 3 protocol (module docs) for muscle `p` at `hz`; `sweep` also runs the
/// rate sweep of the protocol.
///
/// # Errors
/// [`ReproduceError::Protocol`] for a bad amplitude or rate; [`ReproduceError::Muscle`]
/// if the simulation fails; [`ReproduceError::Optimiser`] if Nelder–Mead fails.
pub fn cyclic_contractions(
    p: &MuscleParams,
    proto: &Fig3Protocol,
    hz: f64,
    name: &str,
    sweep: bool,
) -> Result<Fig3Muscle, ReproduceError> {
    if !(proto.amplitude_frac_l0 > 0.0 && proto.amplitude_frac_l0 < 0.5) {
        return Err(ReproduceError::Protocol {
            field: "fig3.amplitude_frac_l0",
            value: proto.amplitude_frac_l0,
            expected: "0 < amplitude < 0.5",
        });
    }
    for &f in std::iter::once(&hz).chain(proto.sweep_hz.iter()) {
        if !(f > 0.0 && f.is_finite()) {
            return Err(ReproduceError::Protocol {
                field: "fig3.cycle_hz",
                value: f,
                expected: "> 0",
            });
        }
    }
    let energy = [EnergyOptions::anaerobic(), EnergyOptions::aerobic()];
    let (phase, duty, power, evaluations) = optimise_timing(p, proto, hz, name)?;
    let run = run_timing(p, proto, hz, phase, duty, &energy, true)?;
    let m = p.mass_kg();
    let l0 = optimal_mtu_length(p);
    let rest = resting_rate(p, l0, &energy)?;
    let w = run.ce_work_j / m;
    let (h1, h15) = (run.heat_j[0] / m, run.heat_j[1] / m);
    let (r1, r15) = (rest[0] * run.duration_s, rest[1] * run.duration_s);

    let mut trace = Fig3Trace::default();
    if let Some(tr) = &run.trace {
        let stride = (tr.t_s.len() / 300).max(1);
        for i in (0..tr.t_s.len()).step_by(stride) {
            trace.t_s.push(tr.t_s[i]);
            trace.work_j_per_kg.push(tr.cum_ce_work_j[i] / m);
            trace.heat_j_per_kg.push(tr.cum_heat_j[0][i] / m);
            trace
                .total_j_per_kg
                .push((tr.cum_heat_j[0][i] + tr.cum_ce_work_j[i]) / m);
            trace.force_rel.push(tr.force_n[i] / p.fmax());
            trace.act.push(tr.act[i]);
            trace.stim.push(tr.stim[i]);
            trace.lmtu_rel.push((tr.lmtu_m[i] - l0) / p.lce_opt());
        }
    }

    let sweep = if sweep && !proto.sweep_hz.is_empty() {
        let mut s = Fig3Sweep {
            cycle_hz: Vec::new(),
            mean_power_w_per_kg: Vec::new(),
            net_efficiency_anaerobic: Vec::new(),
            best_cycle_hz: f64::NAN,
        };
        let mut best = f64::NEG_INFINITY;
        for &f in &proto.sweep_hz {
            let (ph, d, pw, _) = optimise_timing(p, proto, f, name)?;
            let r = run_timing(p, proto, f, ph, d, &energy[..1], false)?;
            s.cycle_hz.push(f);
            s.mean_power_w_per_kg.push(pw);
            s.net_efficiency_anaerobic.push(net_efficiency(
                r.ce_work_j / m,
                r.heat_j[0] / m,
                rest[0] * r.duration_s,
            ));
            if pw > best {
                best = pw;
                s.best_cycle_hz = f;
            }
        }
        Some(s)
    } else {
        None
    };

    Ok(Fig3Muscle {
        cycle_hz: hz,
        l0_m: l0,
        amplitude_m: 0.5 * proto.amplitude_frac_l0 * l0,
        onset_phase: phase,
        offset_phase: (phase + duty).rem_euclid(1.0),
        duty,
        mean_power_w_per_kg: power,
        net_efficiency_anaerobic: net_efficiency(w, h1, r1),
        net_efficiency_aerobic: net_efficiency(w, h15, r15),
        ce_work_j_per_kg: w,
        mtu_work_j_per_kg: run.mtu_work_j / m,
        see_energy_change_j_per_kg: run.see_energy_change_j / m,
        heat_j_per_kg_anaerobic: h1,
        heat_j_per_kg_aerobic: h15,
        resting_j_per_kg_anaerobic: r1,
        resting_j_per_kg_aerobic: r15,
        evaluations,
        trace,
        sweep,
    })
}

/// Runs Fig. 3 for every case of `proto`, keyed by muscle name; `sweep` also runs the
/// rate sweep.
///
/// # Errors
/// [`ReproduceError::MissingMuscle`] for a case whose muscle is not in `set`, else as
/// [`cyclic_contractions`].
pub fn run(
    set: &MuscleSet,
    proto: &Fig3Protocol,
    sweep: bool,
) -> Result<BTreeMap<String, Fig3Muscle>, ReproduceError> {
    proto
        .cases
        .iter()
        .map(|c| {
            let p = set
                .get(&c.muscle)
                .map_err(|_| ReproduceError::MissingMuscle(c.muscle.clone()))?;
            Ok((
                c.muscle.clone(),
                cyclic_contractions(p, proto, c.cycle_hz, &c.muscle, sweep)?,
            ))
        })
        .collect()
}

/// Tolerance on the cyclic net efficiencies (spec: ±0.05).
pub const NET_EFFICIENCY_TOL: f64 = 0.05;

/// The paper's net efficiencies `(anaerobic, aerobic)` of a Fig. 3 muscle.
pub fn paper_efficiency(muscle: &str) -> Option<(f64, f64)> {
    match muscle {
        "soleus" => Some((0.50, 0.38)),
        "rectus_femoris" => Some((0.37, 0.27)),
        _ => None,
    }
}

/// Report rows of Fig. 3.
pub fn section(results: &BTreeMap<String, Fig3Muscle>, proto: &Fig3Protocol) -> Section {
    let mut rows = Vec::new();
    for (name, r) in results {
        let exp = format!("Fig. 3 {name} {} Hz", r.cycle_hz);
        let (an, ae) = paper_efficiency(name).unwrap_or((f64::NAN, f64::NAN));
        let mouse = if name == "soleus" {
            "mouse ST (Barclay 1994)"
        } else {
            "mouse FT (Barclay 1994)"
        };
        let row = Row::info(
            &exp,
            "net efficiency, S = 1.0",
            format!("{an:.2}"),
            mouse,
            r.net_efficiency_anaerobic,
            "",
        );
        rows.push(if an.is_finite() {
            row.target(Band::around(an, NET_EFFICIENCY_TOL))
        } else {
            row
        });
        let row = Row::info(
            &exp,
            "net efficiency, S = 1.5",
            format!("~{ae:.2}"),
            "-",
            r.net_efficiency_aerobic,
            "",
        );
        rows.push(if ae.is_finite() {
            row.target(Band::around(ae, NET_EFFICIENCY_TOL))
        } else {
            row
        });
        rows.push(Row::info(
            &exp,
            "max mean power",
            "-",
            "-",
            r.mean_power_w_per_kg,
            "W/kg",
        ));
        rows.push(Row::info(
            &exp,
            "net CE work / heat (S = 1.0)",
            if name == "soleus" { "~1" } else { "< 1" },
            "-",
            r.ce_work_j_per_kg / r.heat_j_per_kg_anaerobic,
            "",
        ));
        rows.push(Row::info(
            &exp,
            "onset phase (0 = longest length)",
            "-",
            "-",
            r.onset_phase,
            "cycle",
        ));
        rows.push(Row::info(&exp, "burst duration", "-", "-", r.duty, "cycle"));
        if let Some(s) = &r.sweep {
            rows.push(Row::info(
                &exp,
                "cycle rate of greatest power (sweep)",
                format!("{} Hz", r.cycle_hz),
                "-",
                s.best_cycle_hz,
                "Hz",
            ));
        }
    }
    Section {
        id: "fig3".into(),
        title: "Fig. 3: cyclic contractions with the SEE, timing optimised for mean power".into(),
        protocol: format!(
            "LMTU = L0 + A cos(2 pi (f t + phase)), L0 = LCEOPT + LSEE(FMAX), 2A = {:.0} % of L0; STIM 1/0, one burst per cycle, \
             phase and duration optimised (grid + Nelder-Mead) for mean power over {} cycles from rest, {} steps/cycle (implicit step); \
             net efficiency = W_CE / (heat + W_CE - resting energy).",
            100.0 * proto.amplitude_frac_l0,
            proto.cycles,
            proto.steps_per_cycle
        ),
        rows,
        notes: Vec::new(),
    }
}

/// Fig. 3 panels: accumulated work, heat and total per muscle, and length, force and
/// activation.
pub fn figure(results: &BTreeMap<String, Fig3Muscle>) -> Figure {
    let mut fig = Figure::new(
        "UMB03 Fig. 3: cyclic contractions (max mean power), S = 1.0",
        2,
    );
    for (name, r) in results {
        let t = &r.trace.t_s;
        fig = fig.plot(
            Plot::new(
                format!("{name} {} Hz: accumulated energy", r.cycle_hz),
                "time (s)",
                "J/kg",
            )
            .series("work", t, &r.trace.work_j_per_kg)
            .styled("heat", t, &r.trace.heat_j_per_kg, Style::Dashed)
            .series("total", t, &r.trace.total_j_per_kg),
        );
        fig = fig.plot(
            Plot::new(format!("{name}: length, force, activation"), "time (s)", "")
                .series("(LMTU - L0)/LCEOPT", t, &r.trace.lmtu_rel)
                .series("F / FMAX", t, &r.trace.force_rel)
                .series("ACT", t, &r.trace.act)
                .styled("STIM", t, &r.trace.stim, Style::Dashed),
        );
    }
    fig
}
