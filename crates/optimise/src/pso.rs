//! Particle-swarm baseline: argmin's `ParticleSwarm` with a seeded, local initial swarm.
//!
//! argmin's SPSO-2011 draws particles uniformly over the whole box and velocities up to the
//! full range unless a population is supplied; for a 121-dimensional gait that scatters every
//! particle far from any walking pattern (walking-optimisation notes, §2). Here the swarm is
//! instead drawn around a starting point, `x0 + σ·N(0, 1)` folded into the box by the same
//! smooth transform CMA-ES uses, with velocities uniform in `±σ`. All random numbers come
//! from a seeded xoshiro256++ generator (ours and the solver's), so runs are reproducible.

use argmin::core::{CostFunction, Error, PopulationState};
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::bounds::BoxTransform;
use crate::error::OptimiseError;

/// The argmin PSO solver type used here (`Vec<f64>` params, `f64` costs, seeded RNG).
pub type Pso = ParticleSwarm<Vec<f64>, f64, Xoshiro256PlusPlus>;
/// A particle of [`Pso`].
pub type PsoParticle = Particle<Vec<f64>, f64>;
/// The argmin state type of [`Pso`].
pub type PsoState = PopulationState<PsoParticle, f64>;

/// A PSO solver on `bounds` and its initial swarm around `x0` (costs evaluated through
/// `bulk_cost`, i.e. in parallel; `num_particles` evaluations).
///
/// Pass the swarm to the executor with `configure(|s| s.population(swarm))`.
pub fn seeded_swarm<O>(
    problem: &O,
    bounds: &BoxTransform,
    x0: &[f64],
    sigma: f64,
    num_particles: usize,
    seed: u64,
) -> Result<(Pso, Vec<PsoParticle>), OptimiseError>
where
    O: CostFunction<Param = Vec<f64>, Output = f64> + Sync,
{
    let n = bounds.dim();
    if x0.len() != n {
        return Err(OptimiseError::DimensionMismatch {
            what: "starting point",
            expected: n,
            got: x0.len(),
        });
    }
    if num_particles < 2 {
        return Err(OptimiseError::InvalidConfig(
            "a swarm needs at least 2 particles".into(),
        ));
    }
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(OptimiseError::InvalidConfig(format!(
            "swarm spread must be positive, got {sigma}"
        )));
    }
    let u0 = bounds.from_box(x0)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut normal = || {
        // Box–Muller (one of the pair is enough here).
        let u1 = 1.0 - unit(rng.next_u64());
        let u2 = unit(rng.next_u64());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut positions = Vec::with_capacity(num_particles);
    let mut velocities = Vec::with_capacity(num_particles);
    positions.push(x0.to_vec()); // the start itself is one particle
    while positions.len() < num_particles {
        let u: Vec<f64> = (0..n)
            .map(|i| u0[i] + sigma * (bounds.upper()[i] - bounds.lower()[i]) * normal())
            .collect();
        positions.push(bounds.to_box(&u));
    }
    for _ in 0..num_particles {
        let v: Vec<f64> = (0..n)
            .map(|i| {
                let w = bounds.upper()[i] - bounds.lower()[i];
                sigma * w * (2.0 * unit(rng.next_u64()) - 1.0)
            })
            .collect();
        velocities.push(v);
    }
    let costs = {
        use rayon::prelude::*;
        positions
            .par_iter()
            .map(|x| problem.cost(x))
            .collect::<Result<Vec<f64>, Error>>()
            .map_err(|e| {
                if crate::interrupt::requested() {
                    OptimiseError::Interrupted(
                        "before the initial swarm was evaluated: nothing was saved".into(),
                    )
                } else {
                    OptimiseError::Run(e.to_string())
                }
            })?
    };
    let swarm = positions
        .into_iter()
        .zip(velocities)
        .zip(costs)
        .map(|((p, v), c)| Particle::new(p, if c.is_nan() { f64::INFINITY } else { c }, v))
        .collect();
    let solver = ParticleSwarm::new(
        (bounds.lower().to_vec(), bounds.upper().to_vec()),
        num_particles,
    )
    .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(
        seed ^ 0x9E37_79B9_7F4A_7C15,
    ));
    Ok((solver, swarm))
}

fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}
