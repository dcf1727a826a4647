//! Test functions shared by the integration tests.
#![allow(dead_code)]

use argmin::core::{CostFunction, Error};

/// f(x) = Σ (xᵢ − c)²
pub struct Sphere {
    pub centre: f64,
}

impl CostFunction for Sphere {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok(x.iter().map(|v| (v - self.centre).powi(2)).sum())
    }
}

/// Ellipsoid f(x) = Σ 10^(6 (i−1)/(n−1)) xᵢ² (condition number 1e6).
pub struct Ellipsoid;

impl CostFunction for Ellipsoid {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let n = x.len();
        Ok(x.iter()
            .enumerate()
            .map(|(i, v)| 10f64.powf(6.0 * i as f64 / (n as f64 - 1.0)) * v * v)
            .sum())
    }
}

/// Rosenbrock f(x) = Σ 100 (xᵢ₊₁ − xᵢ²)² + (1 − xᵢ)²; global minimum 0 at x = 1.
pub struct Rosenbrock;

impl CostFunction for Rosenbrock {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok(x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum())
    }
}

/// Rastrigin, f(x) = Σ xᵢ² − 10·cos(2π·xᵢ) + 10: a local minimum near every integer point,
/// the global one at 0.
pub struct Rastrigin;

impl CostFunction for Rastrigin {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let tau = std::f64::consts::TAU;
        Ok(x.iter()
            .map(|v| v * v - 10.0 * (tau * v).cos() + 10.0)
            .sum())
    }
}
