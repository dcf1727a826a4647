//! The muscle paths' tendon coefficients `coef_ij = ∂L_i/∂q_j` (constant moment arms) in
//! sparse form: each muscle spans two or three of the nine coordinates, so per-step sums
//! over the non-zero coefficients only (dofs ascending, which gives the same floating-point
//! sums as the dense rows).

use crate::names::{NQ, N_MUSCLES, Q_RIGHT};

/// The non-zero tendon coefficients of each muscle (`∂L/∂q_j`, dofs ascending).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SparsePaths {
    n: [usize; N_MUSCLES],
    dof: [[usize; NQ]; N_MUSCLES],
    coef: [[f64; NQ]; N_MUSCLES],
    /// The dense coefficients by coordinate, `by_dof[j][i] = coef_ij` (for sums over all
    /// muscles at once, which vectorise).
    by_dof: [[f64; N_MUSCLES]; NQ],
    /// Whether some muscle's length depends on a root coordinate (x, z, trunk angle): not
    /// in a model whose muscles attach only to its segments.
    spans_root: bool,
}

impl SparsePaths {
    /// The non-zero entries of the dense coefficients `coef` (muscle × coordinate).
    pub(crate) fn from_dense(coef: &[[f64; NQ]; N_MUSCLES]) -> Self {
        let mut p = SparsePaths {
            n: [0; N_MUSCLES],
            dof: [[0; NQ]; N_MUSCLES],
            coef: [[0.0; NQ]; N_MUSCLES],
            by_dof: [[0.0; N_MUSCLES]; NQ],
            spans_root: false,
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
        p.spans_root = p.by_dof[..Q_RIGHT].iter().flatten().any(|&c| c != 0.0);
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
    /// coefficients (from the first joint on where no muscle spans a root coordinate): for
    /// finite `x` the same bits as [`SparsePaths::dot`] (the same terms in the same order;
    /// a zero coefficient adds ±0, which leaves a sum unchanged).
    #[inline(always)]
    pub(crate) fn dot_all(&self, x: &[f64; NQ], out: &mut [f64; N_MUSCLES]) {
        if self.spans_root {
            self.dense_sums::<0>(x, out);
        } else {
            self.dense_sums::<Q_RIGHT>(x, out);
        }
    }

    /// `out_i = Σ_{j ≥ J0} coef_ij·x_j`, by coordinate (constant bounds: unrolled, and
    /// each coordinate's 16 products in vector lanes).
    #[inline(always)]
    fn dense_sums<const J0: usize>(&self, x: &[f64; NQ], out: &mut [f64; N_MUSCLES]) {
        *out = [0.0; N_MUSCLES];
        for j in J0..NQ {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Coefficients like the gait model's: each muscle spans one to three joints; with
    /// `root`, muscle 5 also depends on the trunk angle.
    fn coef(root: bool) -> [[f64; NQ]; N_MUSCLES] {
        let mut c = [[0.0; NQ]; N_MUSCLES];
        for (i, row) in c.iter_mut().enumerate() {
            let j0 = Q_RIGHT + (i % 6);
            row[j0] = 0.01 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
            if i % 3 == 0 && j0 + 1 < NQ {
                row[j0 + 1] = -0.0137 * (i as f64 + 0.5);
            }
        }
        if root {
            c[5][2] = 0.021;
        }
        c
    }

    /// The sums over all muscles at once give each muscle's sparse sum bit for bit, with
    /// and without a muscle that spans a root coordinate.
    #[test]
    fn dense_sums_equal_the_sparse_sums() {
        let x: [f64; NQ] = std::array::from_fn(|j| 0.3 + 0.77 * j as f64 - 0.05 * (j * j) as f64);
        for root in [false, true] {
            let p = SparsePaths::from_dense(&coef(root));
            assert_eq!(p.spans_root, root);
            let mut all = [0.0; N_MUSCLES];
            p.dot_all(&x, &mut all);
            for (i, &s) in all.iter().enumerate() {
                assert_eq!(
                    s.to_bits(),
                    p.dot(i, &x).to_bits(),
                    "muscle {i}, root {root}"
                );
            }
            assert_ne!(all[5], 0.0);
        }
        // the root term counts where a muscle spans it
        let (a, b) = (
            SparsePaths::from_dense(&coef(false)),
            SparsePaths::from_dense(&coef(true)),
        );
        let (mut sa, mut sb) = ([0.0; N_MUSCLES], [0.0; N_MUSCLES]);
        a.dot_all(&x, &mut sa);
        b.dot_all(&x, &mut sb);
        assert!((sb[5] - sa[5] - 0.021 * x[2]).abs() < 1e-15);
    }
}
