//! Ground contact: the explicit heel/toe force law of Ackermann & van den Bogert (2010)
//! (gait2de; `csu-hmc/gait2d` `contact.a`, constants in `example_constants.yml`), and its
//! velocity-implicit application for a fixed-step simulation.
//!
//! With `y` the height of a contact point above the ground, `d = max(0, −y)`:
//!
//! * normal: `Fy = (kc·d³ − k_lin·y)·(1 − cc·ẏ)`
//! * friction: `Fx = −μ·Fy·(2/(1 + exp(−ẋ/vs)) − 1) = −μ·Fy·tanh(ẋ/(2·vs))`
//!
//! **Why implicit.** With vs = 0.01 m/s the friction law is a damper of
//! `μ·Fy/(2·vs)` ≈ 4·10⁴ N·s/m at a few hundred newtons of normal force. Applied
//! explicitly at a heel point whose effective horizontal mass is ≈ 1.6 kg (measured in the
//! standing model), it needs dt < 0.1 ms; at dt = 1–2 ms it chatters (the friction force
//! changes sign every step). The law itself is kept, but the forces of one step are those
//! of the point velocities *at the end of the step*: with `A = J·M⁻¹·Jᵀ` (the inverse
//! apparent mass of the contact points) and `u_free` their end-of-step velocities without
//! contact forces, the step solves `f = F(y, u_free + h·A·f)` by Newton's method
//! (positions stay explicit: the cubic normal spring is stable well beyond 2 ms). This
//! is backward Euler in the contact velocities, consistent with MuJoCo's semi-implicit
//! Euler for everything else; see [`solve_implicit`].

use serde::{Deserialize, Serialize};

/// Constants of the contact law, per contact point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Cubic ground stiffness kc, N/m³ (Ackermann & van den Bogert 2010: 5·10⁷).
    pub kc: f64,
    /// Damping cc, s/m (0.85).
    pub cc: f64,
    /// Friction coefficient μ (1).
    pub mu: f64,
    /// Friction transition velocity vs, m/s (0.01).
    pub vs: f64,
    /// Linear term k_lin, N/m, active on both sides of the ground (gait2de's `−y`: 1 N/m,
    /// there to keep the law smooth for optimal control).
    pub k_linear: f64,
    /// Solve the forces implicitly in the point velocities (default `true`); `false`
    /// applies the law explicitly at the start-of-step velocities (kept for comparison).
    pub implicit: bool,
    /// Newton iterations at most per step (default 20).
    pub max_newton: usize,
    /// Convergence tolerance on the largest residual `|f − F(u)|`, N (default 1e-4).
    pub tol_n: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            kc: 5.0e7,
            cc: 0.85,
            mu: 1.0,
            vs: 0.01,
            k_linear: 1.0,
            implicit: true,
            max_newton: 20,
            tol_n: 1e-4,
        }
    }
}

/// Force on one contact point and its derivative with respect to the point velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Horizontal force Fx, N (+ forward).
    pub fx: f64,
    /// Vertical force Fy, N (+ up).
    pub fy: f64,
    /// ∂(Fx, Fy)/∂(ẋ, ẏ), row-major: `[dFx/dẋ, dFx/dẏ, dFy/dẋ, dFy/dẏ]`.
    pub jac: [f64; 4],
}

impl ContactParams {
    /// Ackermann & van den Bogert (2010) heel/toe contact force at height `y` (m, + above
    /// the ground) and velocity `(xd, yd)` (m/s), with its velocity derivative.
    #[inline]
    pub fn point_force(&self, y: f64, xd: f64, yd: f64) -> PointForce {
        let d = if y < 0.0 { -y } else { 0.0 };
        let g = self.kc * d * d * d - self.k_linear * y;
        let fy = g * (1.0 - self.cc * yd);
        let th = (xd / (2.0 * self.vs)).tanh();
        let fx = -self.mu * fy * th;
        let dfy_dyd = -self.cc * g;
        PointForce {
            fx,
            fy,
            jac: [
                -self.mu * fy * (1.0 - th * th) / (2.0 * self.vs),
                -self.mu * th * dfy_dyd,
                0.0,
                dfy_dyd,
            ],
        }
    }

    /// Elastic energy stored in the ground under one contact point at height `y` (m, + above
    /// the ground), J: the potential of the normal law's spring part `kc·d³ − k_lin·y`,
    /// `U = kc·d⁴/4 + k_lin·y²/2` (so `−dU/dy` is that force; the damping factor
    /// `1 − cc·ẏ` and the friction only dissipate). With the default constants a point
    /// 2 cm deep (half the body weight on it, 370 N) stores 2 J, one 3 cm deep 10 J.
    #[inline]
    pub fn potential(&self, y: f64) -> f64 {
        let d = if y < 0.0 { -y } else { 0.0 };
        0.25 * self.kc * d * d * d * d + 0.5 * self.k_linear * y * y
    }
}

/// Largest number of contact points handled by [`solve_implicit`] (two per foot).
pub const MAX_POINTS: usize = 4;
const MAXN: usize = 2 * MAX_POINTS;

/// Outcome of one implicit contact solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// Newton iterations used.
    pub iterations: usize,
    /// Whether the last update was below the tolerance.
    pub converged: bool,
}

/// Solves `f = F(y, u_free + h·A·f)` for the forces `f` (2 per point: x then y) of `n`
/// points at heights `y[k]`, by Newton's method with a backtracking line search on the
/// residual, from the start value in `f`.
///
/// `a` is `A = J·M⁻¹·Jᵀ` (row-major, `2n × 2n`), `u_free` the end-of-step point
/// velocities without contact forces, `h` the timestep. On return `f` holds the forces
/// and `u` the end-of-step point velocities they imply. Converged means the largest
/// residual component `|f − F(u)|` is at most [`ContactParams::tol_n`].
///
/// # Panics
/// If `n > MAX_POINTS` or a slice is shorter than `n`, `2n` or `4n²`.
#[allow(clippy::too_many_arguments)]
pub fn solve_implicit(
    p: &ContactParams,
    n: usize,
    y: &[f64],
    u_free: &[f64],
    a: &[f64],
    h: f64,
    f: &mut [f64],
    u: &mut [f64],
) -> SolveInfo {
    assert!(n <= MAX_POINTS, "at most {MAX_POINTS} contact points");
    let m = 2 * n;
    // fixed-size copies (A with row stride MAXN), so that the solver for each point count
    // is unrolled
    let mut yy = [0.0; MAX_POINTS];
    yy[..n].copy_from_slice(&y[..n]);
    let mut uf = [0.0; MAXN];
    uf[..m].copy_from_slice(&u_free[..m]);
    let mut aa = [0.0; MAXN * MAXN];
    for i in 0..m {
        aa[i * MAXN..i * MAXN + m].copy_from_slice(&a[i * m..(i + 1) * m]);
    }
    let mut ff = [0.0; MAXN];
    ff[..m].copy_from_slice(&f[..m]);
    let mut uu = [0.0; MAXN];
    let info = match n {
        1 => solve_n::<1>(p, &yy, &uf, &aa, h, &mut ff, &mut uu),
        2 => solve_n::<2>(p, &yy, &uf, &aa, h, &mut ff, &mut uu),
        3 => solve_n::<3>(p, &yy, &uf, &aa, h, &mut ff, &mut uu),
        4 => solve_n::<4>(p, &yy, &uf, &aa, h, &mut ff, &mut uu),
        _ => SolveInfo {
            iterations: 0,
            converged: true,
        },
    };
    f[..m].copy_from_slice(&ff[..m]);
    u[..m].copy_from_slice(&uu[..m]);
    info
}

/// [`solve_implicit`] for `N` points (A with row stride [`MAXN`]).
#[inline(never)]
fn solve_n<const N: usize>(
    p: &ContactParams,
    y: &[f64; MAX_POINTS],
    u_free: &[f64; MAXN],
    a: &[f64; MAXN * MAXN],
    h: f64,
    f: &mut [f64; MAXN],
    u: &mut [f64; MAXN],
) -> SolveInfo {
    let m = 2 * N;
    let mut info = SolveInfo {
        iterations: 0,
        converged: false,
    };
    // residual r = f − F(u(f)) and the law's velocity Jacobians; returns max |r|
    let residual = |f: &[f64; MAXN],
                    u: &mut [f64; MAXN],
                    r: &mut [f64; MAXN],
                    jac: &mut [[f64; 4]; MAX_POINTS]|
     -> f64 {
        for i in 0..m {
            let mut s = u_free[i];
            for j in 0..m {
                s += h * a[i * MAXN + j] * f[j];
            }
            u[i] = s;
        }
        let mut worst = 0.0f64;
        for k in 0..N {
            let pf = p.point_force(y[k], u[2 * k], u[2 * k + 1]);
            r[2 * k] = f[2 * k] - pf.fx;
            r[2 * k + 1] = f[2 * k + 1] - pf.fy;
            worst = worst.max(r[2 * k].abs()).max(r[2 * k + 1].abs());
            jac[k] = pf.jac;
        }
        if worst.is_finite() {
            worst
        } else {
            f64::INFINITY
        }
    };
    let mut g = [0.0; MAXN * MAXN];
    let mut r = [0.0; MAXN];
    let mut ft = [0.0; MAXN];
    let mut rt = [0.0; MAXN];
    let mut ut = [0.0; MAXN];
    let mut cj = [[0.0; 4]; MAX_POINTS];
    let mut cjt = [[0.0; 4]; MAX_POINTS];
    let mut norm = residual(f, u, &mut r, &mut cj);
    for it in 0..p.max_newton {
        if norm <= p.tol_n {
            info.converged = true;
            break;
        }
        info.iterations = it + 1;
        // Newton matrix G = I − h·C(u)·A
        for k in 0..N {
            let c = cj[k];
            for j in 0..m {
                let a0 = a[(2 * k) * MAXN + j];
                let a1 = a[(2 * k + 1) * MAXN + j];
                g[(2 * k) * MAXN + j] = -h * (c[0] * a0 + c[1] * a1);
                g[(2 * k + 1) * MAXN + j] = -h * (c[2] * a0 + c[3] * a1);
            }
        }
        for i in 0..m {
            g[i * MAXN + i] += 1.0;
        }
        let mut dx = r;
        if !gauss_solve::<N>(&mut g, &mut dx) {
            break;
        }
        // backtracking: accept the first step that lowers the residual
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..10 {
            for i in 0..m {
                ft[i] = f[i] - lambda * dx[i];
            }
            let nt = residual(&ft, &mut ut, &mut rt, &mut cjt);
            if nt < norm {
                *f = ft;
                *u = ut;
                r = rt;
                cj = cjt;
                norm = nt;
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    if norm <= p.tol_n {
        info.converged = true;
    }
    info
}

/// Gaussian elimination with partial pivoting on the `2N × 2N` system in the leading
/// block of `a` (row stride [`MAXN`]), in place; `false` if singular.
#[inline(always)]
fn gauss_solve<const N: usize>(a: &mut [f64; MAXN * MAXN], b: &mut [f64; MAXN]) -> bool {
    let n = 2 * N;
    for c in 0..n {
        let mut piv = c;
        for r in c + 1..n {
            if a[r * MAXN + c].abs() > a[piv * MAXN + c].abs() {
                piv = r;
            }
        }
        if a[piv * MAXN + c].abs() < 1e-300 || !a[piv * MAXN + c].is_finite() {
            return false;
        }
        if piv != c {
            for k in 0..n {
                a.swap(c * MAXN + k, piv * MAXN + k);
            }
            b.swap(c, piv);
        }
        let d = a[c * MAXN + c];
        for r in c + 1..n {
            let fct = a[r * MAXN + c] / d;
            if fct != 0.0 {
                for k in c..n {
                    a[r * MAXN + k] -= fct * a[c * MAXN + k];
                }
                b[r] -= fct * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c * MAXN + k] * b[k];
        }
        b[c] = s / a[c * MAXN + c];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn potential_is_the_spring_part_of_the_normal_law() {
        // −dU/dy equals the force at rest (central differences), on both sides of the ground
        let p = ContactParams::default();
        for y in [-0.03, -0.02, -0.005, 0.0005, 0.02] {
            let e = 1e-7;
            let slope = -(p.potential(y + e) - p.potential(y - e)) / (2.0 * e);
            let f = p.point_force(y, 0.0, 0.0).fy;
            assert!(
                (slope - f).abs() <= 1e-6 * f.abs().max(1.0),
                "y {y}: {slope} vs {f}"
            );
        }
        assert_eq!(p.potential(0.0), 0.0);
        // 3 cm deep: kc·d⁴/4 = 10.1 J (+ 0.45 mJ of the linear term)
        assert!(
            (p.potential(-0.03) - (0.25 * 5e7 * 0.03f64.powi(4) + 0.5 * 0.03 * 0.03)).abs() < 1e-12
        );
    }

    #[test]
    fn law_matches_ackermann_form() {
        let p = ContactParams::default();
        // 1 cm penetration at rest: kc·d³ + 1 N/m·0.01 m
        let f = p.point_force(-0.01, 0.0, 0.0);
        assert!((f.fy - (5e7 * 1e-6 + 0.01)).abs() < 1e-9);
        assert_eq!(f.fx, 0.0);
        // friction opposes sliding and saturates at μ·Fy
        let f = p.point_force(-0.01, 0.5, 0.0);
        assert!(f.fx < 0.0 && (f.fx + p.mu * f.fy).abs() < 1e-6 * f.fy);
        // the logistic form equals the tanh form
        let xd = 0.004;
        let logistic = 2.0 / (1.0 + (-xd / p.vs).exp()) - 1.0;
        let f = p.point_force(-0.01, xd, 0.0);
        assert!((f.fx + p.mu * f.fy * logistic).abs() < 1e-9);
        // damping: compressing (ẏ < 0) raises the force
        assert!(p.point_force(-0.01, 0.0, -0.2).fy > p.point_force(-0.01, 0.0, 0.0).fy);
        // above ground only the 1 N/m term remains
        assert!((p.point_force(0.2, 0.0, 0.0).fy + 0.2).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let p = ContactParams::default();
        for &(y, xd, yd) in &[
            (-0.01, 0.003, -0.1),
            (-0.02, -0.02, 0.3),
            (-0.005, 0.0, 0.0),
        ] {
            let f = p.point_force(y, xd, yd);
            let h = 1e-7;
            let fxp = p.point_force(y, xd + h, yd);
            let fxm = p.point_force(y, xd - h, yd);
            let fyp = p.point_force(y, xd, yd + h);
            let fym = p.point_force(y, xd, yd - h);
            let num = [
                (fxp.fx - fxm.fx) / (2.0 * h),
                (fyp.fx - fym.fx) / (2.0 * h),
                (fxp.fy - fxm.fy) / (2.0 * h),
                (fyp.fy - fym.fy) / (2.0 * h),
            ];
            for k in 0..4 {
                assert!(
                    (num[k] - f.jac[k]).abs() <= 1e-5 * (1.0 + f.jac[k].abs()),
                    "{k}: {} vs {}",
                    num[k],
                    f.jac[k]
                );
            }
        }
    }

    #[test]
    fn implicit_solution_satisfies_the_law_at_the_end_of_step() {
        // one point of apparent mass 1.6 kg sliding at 0.3 m/s: stiff friction damper
        let p = ContactParams::default();
        let a = [1.0 / 1.6, 0.0, 0.0, 1.0 / 1.6];
        let (y, h) = ([-0.015], 0.002);
        let u_free = [0.3, 0.0];
        let mut f = [0.0, 0.0];
        let mut u = [0.0, 0.0];
        let info = solve_implicit(&p, 1, &y, &u_free, &a, h, &mut f, &mut u);
        assert!(info.converged, "{info:?}");
        let law = p.point_force(y[0], u[0], u[1]);
        assert!((law.fx - f[0]).abs() < 1e-6 && (law.fy - f[1]).abs() < 1e-6);
        // the foot slows down but does not reverse (no chatter)
        assert!(u[0] > 0.0 && u[0] < 0.3);
    }
}
