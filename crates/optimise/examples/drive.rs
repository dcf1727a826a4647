//! Runs `driver::run_search` exactly as `metab walk optimise` does (for use while the CLI
//! binary cannot be built). usage: drive OUT BUDGET SEED [SOLVER] [THREADS] [SIGMA0] [LOW,HIGH]
use std::sync::Arc;

use metab_gait::GaitModel;
use metab_optimise::driver::{run_search, Invocation, ProgressLine, ProgressSink, RunSpec};

struct Lines;
impl ProgressSink for Lines {
    fn generation(&mut self, l: &ProgressLine) {
        if l.generation.is_multiple_of(100) {
            if let Some(b) = &l.best {
                eprintln!(
                    "{:7.1} s gen {} evals {} best {:.4} CoT {:.3} v {:.3} rate {:.3} P {:.3} ang {:.2} dE {:.1} J",
                    l.wall_s,
                    l.generation,
                    l.evaluations,
                    l.best_cost,
                    b.cost_of_transport_j_per_kg_m,
                    b.mean_speed_m_per_s,
                    b.metabolic_rate_w_per_kg,
                    b.periodicity.scaled_ms,
                    b.periodicity.angle_rms_deg,
                    b.mechanical_energy_change_j
                );
            }
        }
    }
    fn message(&mut self, t: &str) {
        eprintln!("{t}");
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(&a[1]);
    if a[2] == "resume" {
        let model = Arc::new(GaitModel::load_default()?);
        let threads = a.get(3).map(|s| s.parse()).transpose()?;
        let inv = Invocation {
            out,
            resume: true,
            threads,
            stop: None,
        };
        let s = run_search(model, None, &inv, Lines)?;
        println!("{}", serde_json::to_string_pretty(&s)?);
        return Ok(());
    }
    let budget = a[2].parse()?;
    let seed = a[3].parse()?;
    let solver = a.get(4).map_or("cmaes", |s| s.as_str()).parse()?;
    let threads = a.get(5).map(|s| s.parse()).transpose()?;
    let mut spec = RunSpec::new(1.2, solver, budget, seed);
    if let Some(s) = a.get(6) {
        spec.sigma0 = s.parse()?;
    }
    if let Some(s) = a.get(7) {
        let v: Vec<f64> = s.split(',').map(|x| x.parse()).collect::<Result<_, _>>()?;
        spec.start_amplitudes = [v[0], v[1]];
    }
    if let Ok(v) = std::env::var("METAB_DIAG") {
        spec.diagonal_generations = v.parse()?;
    }
    if let Ok(v) = std::env::var("METAB_TLO") {
        spec.settings.step_duration_range_s[0] = v.parse()?;
    }
    if let Ok(v) = std::env::var("METAB_WP") {
        spec.settings.weights.periodicity = v.parse()?;
    }
    spec.command = format!(
        "metab walk optimise --speed 1.2 --budget {} --seed {} --solver {} --out {}",
        a[2],
        a[3],
        a.get(4).map_or("cmaes", |s| s.as_str()),
        a[1]
    );
    let model = Arc::new(GaitModel::load_default()?);
    let inv = Invocation {
        out,
        resume: false,
        threads,
        stop: None,
    };
    let s = run_search(model, Some(spec), &inv, Lines)?;
    println!("{}", serde_json::to_string_pretty(&s)?);
    Ok(())
}
