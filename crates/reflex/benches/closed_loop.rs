//! Closed-loop speed (`cargo bench -p metab-reflex`): a walk of the shipped controller
//! with its sensors, delays and laws, against the same steps driven by the STIMs it
//! produced (recorded, then replayed open loop), measured in one run, alternating, median
//! of rounds. Prints the real-time factor of the closed loop (simulated s per wall s, on
//! one core) and the controller's share of a step.

use std::time::Instant;

use metab_gait::names::N_MUSCLES;
use metab_gait::GaitSim;
use metab_reflex::walk::initial_state;
use metab_reflex::{model_for, BodySensors, ReflexController, ReflexRuntime};

const SECONDS: f64 = 10.0;
const ROUNDS: usize = 7;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/reflex-1.2.json");
    let c = ReflexController::from_path(path).expect("shipped controller");
    let model = model_for(&c).expect("its model");
    let h = model.timestep();
    let n = (SECONDS / h).round() as usize;
    let init = initial_state(&model, &c).expect("initial state");
    // record the closed loop's STIMs once
    let mut stims: Vec<[f64; N_MUSCLES]> = Vec::with_capacity(n);
    {
        let mut sim = GaitSim::new(&model, &init).unwrap();
        let mut rt = ReflexRuntime::new(&c, h);
        for k in 0..n {
            let s = rt.step(&BodySensors::of(&sim, k == 0));
            sim.step(&s).unwrap();
            stims.push(s);
        }
    }
    let (mut closed, mut open, mut ctrl) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        let mut sim = GaitSim::new(&model, &init).unwrap();
        let mut rt = ReflexRuntime::new(&c, h);
        let t = Instant::now();
        for k in 0..n {
            let s = rt.step(&BodySensors::of(&sim, k == 0));
            sim.step(&s).unwrap();
        }
        closed.push(t.elapsed().as_secs_f64());

        let mut sim = GaitSim::new(&model, &init).unwrap();
        let t = Instant::now();
        for s in &stims {
            sim.step(s).unwrap();
        }
        open.push(t.elapsed().as_secs_f64());

        // the controller alone on the recorded run's sensors of its initial state
        let sim = GaitSim::new(&model, &init).unwrap();
        let sensors = BodySensors::of(&sim, true);
        let mut rt = ReflexRuntime::new(&c, h);
        let t = Instant::now();
        let mut acc = 0.0;
        for _ in 0..n {
            acc += rt.step(std::hint::black_box(&sensors))[0];
        }
        std::hint::black_box(acc);
        ctrl.push(t.elapsed().as_secs_f64());
    }
    let (tc, to, tk) = (median(closed), median(open), median(ctrl));
    let per = |t: f64| t / n as f64 * 1e6;
    println!(
        "closed-loop walk of {SECONDS} s ({n} steps of {} ms), median of {ROUNDS} rounds:",
        h * 1e3
    );
    println!(
        "  closed loop (sensors + delays + laws + gait step)  {:.2} µs/step",
        per(tc)
    );
    println!(
        "  open loop (gait step with the recorded STIMs)      {:.2} µs/step",
        per(to)
    );
    println!(
        "  controller alone (runtime step)                    {:.3} µs/step",
        per(tk)
    );
    println!(
        "  real-time factor, closed loop, one core            {:.0}×  (target ≥ 500×)",
        SECONDS / tc
    );
    println!(
        "  controller share of a closed-loop step             {:.1} % by difference, {:.1} % alone  (target ≤ 5 %)",
        100.0 * (tc - to) / tc,
        100.0 * tk / tc
    );
}
