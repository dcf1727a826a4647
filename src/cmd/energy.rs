//! `metab energy`: the energy models (UMB03 by default) as a JSON Lines stream calculator.

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, ValueEnum};
use metab_energy::{
    Bhargava04Shortening, EnergyModel, EnergyOptions, EnergyParams, HeatFloor, MuscleEnergy,
    MuscleMass, MuscleState, SlowTwitchCap, Smoothing,
};
use serde::{Deserialize, Serialize};

/// Reads one JSON object per line (muscle states) and writes one JSON object per line
/// (energy rates, W/kg of muscle, plus `total_w` in W and `mass_kg`).
///
/// Input fields: `ft_percent`, `stim`, `act`, `lce_m`, `lce_opt_m`, `vce_m_per_s`
/// (negative = shortening), `fce_n`, optional `fiso` (default 1; used only when
/// `lce_m > lce_opt_m`, and at every length by bhargava04 force-dependent), optional
/// `fpe_n` (passive fibre force, N, default 0; only bhargava04 reads it: its α then takes
/// `fce_n + fpe_n`, as OpenSim's Bhargava2004 probes do), and `mass_kg`
/// or `fmax_n` or both (with `fmax_n` alone the mass is from σ = 0.25 MPa, ρ = 1059.7
/// kg/m³; `fmax_n` is FMAX, which bhargava04 force-dependent needs). Optional per line:
/// `aerobic_factor`, `heat_floor`, `heat_floor_w_per_kg`, `slow_twitch_cap`, `vmax_ft`,
/// `ft_st_vmax_ratio`, `model` ("umb10", ... or {"bhargava04": {"shortening":
/// "force_dependent"}}), `smoothing` ({"b": 100, "epsilon": 0.01}) (they override the
/// command-line defaults). Each output line names its `model`.
///
/// A bad line produces `{"line": N, "error": "..."}` in its place; the other lines still
/// run, and the exit status is 1 if any line failed.
///
/// Example:
///   echo '{"ft_percent":20,"stim":1,"act":1,"lce_m":0.055,"lce_opt_m":0.055,
///          "vce_m_per_s":-0.66,"fce_n":0,"fmax_n":3000,"aerobic_factor":1}' | metab energy
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct EnergyArgs {
    /// JSON Lines file of muscle states (default: standard input).
    input: Option<PathBuf>,
    /// Default aerobic factor S (1.0 anaerobic, 1.5 aerobic).
    #[arg(long, default_value_t = 1.5)]
    aerobic_factor: f64,
    /// Default reading of the resting heat floor.
    #[arg(long, value_enum, default_value_t = FloorArg::TotalHeatAfterS)]
    heat_floor: FloorArg,
    /// Default reading of the slow-twitch shortening-heat cap.
    #[arg(long, value_enum, default_value_t = CapArg::BeforeWeighting)]
    slow_twitch_cap: CapArg,
    /// Default energy model.
    #[arg(long, value_enum, default_value_t = ModelArg::Umb03)]
    model: ModelArg,
    /// BHARGAVA04's shortening-heat coefficient (with --model bhargava04).
    #[arg(long, value_enum, default_value_t = ShorteningArg::Constant)]
    bhargava_shortening: ShorteningArg,
    /// Evaluate the model's C¹ smooth form with tanh sharpness B (soft-max width 1/B).
    #[arg(long, value_name = "B")]
    smooth: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ModelArg {
    /// Umberger, Gerritsen & Martin 2003 (default).
    Umb03,
    /// Umberger 2010.
    Umb10,
    /// OpenSim's Umberger2010 probe at its defaults (Uchida et al. 2016).
    Uchida16,
    /// Bhargava, Pandy & Anderson 2004.
    Bhargava04,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ShorteningArg {
    /// α = 0.25·F shortening, 0 lengthening (default); F = fce_n + fpe_n.
    Constant,
    /// α = 0.16·FISO·FMAX·ACT + 0.18·F shortening, 0.157·F lengthening; F = fce_n + fpe_n.
    ForceDependent,
}

fn model_of(model: ModelArg, shortening: ShorteningArg) -> anyhow::Result<EnergyModel> {
    Ok(match (model, shortening) {
        (ModelArg::Umb03, ShorteningArg::Constant) => EnergyModel::Umb03,
        (ModelArg::Umb10, ShorteningArg::Constant) => EnergyModel::Umb10,
        (ModelArg::Uchida16, ShorteningArg::Constant) => EnergyModel::Uchida16,
        (ModelArg::Bhargava04, s) => EnergyModel::Bhargava04 {
            shortening: match s {
                ShorteningArg::Constant => Bhargava04Shortening::Constant,
                ShorteningArg::ForceDependent => Bhargava04Shortening::ForceDependent,
            },
        },
        (_, ShorteningArg::ForceDependent) => {
            anyhow::bail!("--bhargava-shortening force-dependent needs --model bhargava04")
        }
    })
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FloorArg {
    /// Total heat after S is at least 1 W/kg (the paper's text; default).
    TotalHeatAfterS,
    /// Activation+maintenance heat floored before S (the authors' code).
    ActivationMaintenanceBeforeS,
    /// No floor.
    None,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum CapArg {
    /// Cap ST heat before weighting by (1 − FT) (reproduces Fig. 1; default).
    BeforeWeighting,
    /// Cap the weighted ST term.
    AfterWeighting,
    /// No cap.
    None,
}

impl From<FloorArg> for HeatFloor {
    fn from(f: FloorArg) -> Self {
        match f {
            FloorArg::TotalHeatAfterS => HeatFloor::TotalHeatAfterS,
            FloorArg::ActivationMaintenanceBeforeS => HeatFloor::ActivationMaintenanceBeforeS,
            FloorArg::None => HeatFloor::None,
        }
    }
}

impl From<CapArg> for SlowTwitchCap {
    fn from(c: CapArg) -> Self {
        match c {
            CapArg::BeforeWeighting => SlowTwitchCap::BeforeWeighting,
            CapArg::AfterWeighting => SlowTwitchCap::AfterWeighting,
            CapArg::None => SlowTwitchCap::None,
        }
    }
}

/// One input line.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InputLine {
    ft_percent: f64,
    stim: f64,
    act: f64,
    lce_m: f64,
    lce_opt_m: f64,
    vce_m_per_s: f64,
    fce_n: f64,
    #[serde(default = "one")]
    fiso: f64,
    #[serde(default)]
    fpe_n: f64,
    mass_kg: Option<f64>,
    fmax_n: Option<f64>,
    aerobic_factor: Option<f64>,
    heat_floor: Option<HeatFloor>,
    heat_floor_w_per_kg: Option<f64>,
    slow_twitch_cap: Option<SlowTwitchCap>,
    vmax_ft: Option<f64>,
    ft_st_vmax_ratio: Option<f64>,
    model: Option<EnergyModel>,
    smoothing: Option<Smoothing>,
}

fn one() -> f64 {
    1.0
}

/// One output line.
#[derive(Debug, Serialize)]
struct OutputLine {
    model: &'static str,
    activation_heat: f64,
    maintenance_heat: f64,
    sl_heat: f64,
    work_rate: f64,
    total: f64,
    total_w: f64,
    mass_kg: f64,
}

#[derive(Debug, Serialize)]
struct ErrorLine<'a> {
    line: usize,
    error: &'a str,
}

fn evaluate(text: &str, defaults: &EnergyOptions) -> anyhow::Result<OutputLine> {
    let input: InputLine = serde_json::from_str(text)?;
    let mass = match (input.mass_kg, input.fmax_n) {
        (Some(m), None) => MuscleMass::Kg(m),
        (None, Some(f)) => MuscleMass::from_fmax(f, input.lce_opt_m),
        (Some(m), Some(_)) => MuscleMass::Kg(m),
        (None, None) => anyhow::bail!("missing field `mass_kg` (or `fmax_n`)"),
    };
    let mut params = EnergyParams::new(input.ft_percent, mass)?;
    if let (Some(_), Some(f)) = (input.mass_kg, input.fmax_n) {
        params = params.with_fmax_n(f)?;
    }
    let opts = EnergyOptions {
        aerobic_factor: input.aerobic_factor.unwrap_or(defaults.aerobic_factor),
        heat_floor: input.heat_floor.unwrap_or(defaults.heat_floor),
        heat_floor_w_per_kg: input
            .heat_floor_w_per_kg
            .unwrap_or(defaults.heat_floor_w_per_kg),
        slow_twitch_cap: input.slow_twitch_cap.unwrap_or(defaults.slow_twitch_cap),
        vmax_ft: input.vmax_ft.unwrap_or(defaults.vmax_ft),
        ft_st_vmax_ratio: input.ft_st_vmax_ratio.unwrap_or(defaults.ft_st_vmax_ratio),
        model: input.model.unwrap_or(defaults.model),
        smoothing: input.smoothing.or(defaults.smoothing),
    };
    let state = MuscleState {
        stim: input.stim,
        act: input.act,
        lce: input.lce_m,
        lce_opt: input.lce_opt_m,
        vce: input.vce_m_per_s,
        fce: input.fce_n,
        fiso: input.fiso,
        fpe: input.fpe_n,
    };
    let r = MuscleEnergy::new(&params, &opts)?.checked_rates(&state)?;
    Ok(OutputLine {
        model: opts.model.name(),
        activation_heat: r.activation_heat,
        maintenance_heat: r.maintenance_heat,
        sl_heat: r.sl_heat,
        work_rate: r.work_rate,
        total: r.total,
        total_w: r.total_w(params.mass_kg()),
        mass_kg: params.mass_kg(),
    })
}

/// Runs `metab energy`.
pub fn run(args: EnergyArgs) -> anyhow::Result<ExitCode> {
    let defaults = EnergyOptions {
        aerobic_factor: args.aerobic_factor,
        heat_floor: args.heat_floor.into(),
        slow_twitch_cap: args.slow_twitch_cap.into(),
        model: model_of(args.model, args.bhargava_shortening)?,
        smoothing: args.smooth.map(Smoothing::new),
        ..EnergyOptions::default()
    };
    defaults.validate().context("invalid command-line option")?;
    let reader: Box<dyn BufRead> = match &args.input {
        Some(path) => Box::new(BufReader::new(
            File::open(path).with_context(|| format!("cannot open {}", path.display()))?,
        )),
        None => Box::new(BufReader::new(io::stdin().lock())),
    };
    let mut out = BufWriter::new(io::stdout().lock());
    let mut failed = 0usize;
    // split on bytes, not `lines()`: a line that is not UTF-8 is that line's error, and
    // the stream goes on (issue #17, item 8)
    for (i, line) in reader.split(b'\n').enumerate() {
        let number = i + 1;
        let mut bytes = line.with_context(|| format!("cannot read line {number}"))?;
        if bytes.last() == Some(&b'\r') {
            bytes.pop();
        }
        let evaluated = match String::from_utf8(bytes) {
            Ok(line) if line.trim().is_empty() => continue,
            Ok(line) => evaluate(&line, &defaults),
            Err(e) => Err(anyhow::anyhow!(
                "the line is not UTF-8 text (invalid byte at column {})",
                e.utf8_error().valid_up_to() + 1
            )),
        };
        match evaluated {
            Ok(rates) => serde_json::to_writer(&mut out, &rates)?,
            Err(err) => {
                failed += 1;
                let message = format!("{err:#}");
                eprintln!("metab energy: line {number}: {message}");
                serde_json::to_writer(
                    &mut out,
                    &ErrorLine {
                        line: number,
                        error: &message,
                    },
                )?;
            }
        }
        out.write_all(b"\n")?;
    }
    out.flush()?;
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
