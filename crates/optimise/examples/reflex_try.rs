//! Experiment: CMA-ES on the reflex controller from Geyer & Herr's gains.
use std::sync::Arc;

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, State, KV};
use metab_gait::muscle_sets::MuscleSetName;
use metab_gait::{GaitModel, GaitOptions, StepParams};
use metab_optimise::reflex::{ReflexProblem, ReflexSettings};
use metab_optimise::{CmaEs, CmaesConfig, CmaesState};
use metab_reflex::{geyer_herr_2010, InitialPose, ReflexController, SpeedGoal};

struct Print(std::time::Instant);
impl Observe<CmaesState> for Print {
    fn observe_iter(&mut self, s: &CmaesState, _kv: &KV) -> Result<(), Error> {
        let it = s.get_iter() + 1;
        if it % 10 == 0 {
            eprintln!(
                "gen {it} best {:.4} cur {:.4} t {:.0}s",
                s.get_best_cost(),
                s.get_cost(),
                self.0.elapsed().as_secs_f64()
            );
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let evals: u64 = args.get(1).map_or(2000, |a| a.parse().unwrap());
    let seed: u64 = args.get(2).map_or(1, |a| a.parse().unwrap());
    let out = args
        .get(3)
        .cloned()
        .unwrap_or("/tmp/reflex-best.json".into());
    let start = args.get(4).cloned();
    let duration: f64 = args.get(5).map_or(10.0, |a| a.parse().unwrap());
    let step = StepParams::from_path("models/walk-1.2.json")?;
    let set = MuscleSetName::Calibrated.load()?;
    let model = Arc::new(GaitModel::load(
        "models/gait2d-re99.xml",
        &set,
        GaitOptions::default(),
    )?);
    let base = match start {
        Some(p) => ReflexController::from_path(p)?,
        None => {
            let mut c = geyer_herr_2010(InitialPose {
                qpos: step.initial.qpos.unwrap(),
                qvel: step.initial.qvel.unwrap(),
            });
            c.model = Some("gait2d-re99.xml".into());
            c.muscles = Some("calibrated".into());
            c
        }
    };
    let settings = ReflexSettings::new(
        SpeedGoal::Target {
            speed: 1.2,
            band: 0.05,
        },
        duration,
    );
    let problem = ReflexProblem::new(model, base, settings)?;
    let e0 = problem.evaluate(&problem.start());
    eprintln!("start: {e0:?}");
    let cfg = CmaesConfig {
        initial_std: Some(problem.initial_std()),
        bounds: Some(problem.bounds()?),
        seed,
        max_evals: Some(evals),
        ..Default::default()
    };
    let solver = CmaEs::new(problem.start(), cfg)?;
    let x0 = problem.start();
    let _ = x0;
    let t = std::time::Instant::now();
    let res = Executor::new(problem, solver)
        .add_observer(Print(t), ObserverMode::Always)
        .run()?;
    let best = res.state.get_best_param().unwrap().clone();
    let p = &res.problem.problem.as_ref().unwrap();
    let e = p.evaluate(&best);
    eprintln!("best: {e:?}");
    p.decode(&best)?.write(&out)?;
    Ok(())
}
