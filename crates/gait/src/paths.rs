//! The muscle paths' tendon coefficients `coef_ij = ∂L_i/∂q_j` (constant moment arms) in
//! sparse form: each muscle spans two or three of the nine coordinates, so per-step sums
//! over the non-zero coefficients only (dofs ascending, which gives the same floating-point
//! sums as the dense rows).

use crate::names::{NQ, N_MUSCLES};

/// The non-zero tendon coefficients of each muscle (`∂L/∂q_j`, dofs ascending).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SparsePaths {
    n: [usize; N_MUSCLES],
    dof: [[usize; NQ]; N_MUSCLES],
    coef: [[f64; NQ]; N_MUSCLES],
    /// The dense coefficients by coordinate, `by_dof[j][i] = coef_ij` (for sums over all
    /// muscles at once, which vectorise).
    by_dof: [[f64; N_MUSCLES]; NQ],
}

impl SparsePaths {
    /// The non-zero entries of the dense coefficients `coef` (muscle × coordinate).
    pub(crate) fn from_dense(coef: &[[f64; NQ]; N_MUSCLES]) -> Self {
        let mut p = SparsePaths {
            n: [0; N_MUSCLES],
            dof: [[0; NQ]; N_MUSCLES],
            coef: [[0.0; NQ]; N_MUSCLES],
            by_dof: [[0.0; N_MUSCLES]; NQ],
        };
        for i in 0..N_MUSCLES {
            for j in 0..NQ {
                if coef[i][j] != 0.0 {
                    p.dof[i][p.n[i]] = j;
                    p.coef[i][p.n[i]] = coef[i][j];
                    p.n[i] += 1;
                }
                p.by_dof[j][i] = coef[i][j];
            }
        }
        p
    }

    /// `Σ_j coef_ij·x_j`.
    #[inline(always)]
    pub(crate) fn dot(&self, i: usize, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for k in 0..self.n[i] {
            s += self.coef[i][k] * x[self.dof[i][k]];
        }
        s
    }

    /// `out_i = Σ_j coef_ij·x_j` for every muscle, by coordinate over the dense
    /// coefficients: for finite `x` the same bits as [`SparsePaths::dot`] (the same
    /// terms in the same order; a zero coefficient adds ±0, which leaves a sum unchanged).
    #[inline(always)]
    pub(crate) fn dot_all(&self, x: &[f64; NQ], out: &mut [f64; N_MUSCLES]) {
        *out = [0.0; N_MUSCLES];
        for j in 0..NQ {
            let c = &self.by_dof[j];
            for i in 0..N_MUSCLES {
                out[i] += c[i] * x[j];
            }
        }
    }

    /// `Σ_j coef_ij·(x1_j − x0_j)`.
    #[inline(always)]
    pub(crate) fn dot_diff(&self, i: usize, x1: &[f64], x0: &[f64]) -> f64 {
        let mut s = 0.0;
        for k in 0..self.n[i] {
            let j = self.dof[i][k];
            s += self.coef[i][k] * (x1[j] - x0[j]);
        }
        s
    }

    /// `out_j −= coef_ij·force` for every coordinate j: the generalised forces of a pull
    /// `force` (N) of muscle i.
    #[inline(always)]
    pub(crate) fn sub_force(&self, i: usize, force: f64, out: &mut [f64; NQ]) {
        for k in 0..self.n[i] {
            out[self.dof[i][k]] -= self.coef[i][k] * force;
        }
    }
}
