//! Preconditioned conjugate gradients for the static problem `H u = -Xi` (module doc of
//! `linear`), for networks too large for the sparse Cholesky: at N = 1e5 its fill took
//! 16.5 GB and had not finished one state in 16 min (`validation/engine-demo/`), while CG
//! needs a few vectors of length 3N and one product with `H` per iteration.
//!
//! * **No pinned particle.** The direct solver removes the three global translations by
//!   pinning one particle. Pinning would give CG a spurious soft mode (every particle
//!   translating against the pinned one, stiffness of order `k_n / N`), which slows it
//!   down as N grows. CG instead works on the complement of the translations: `Xi` sums to
//!   zero over the kept particles (the caller removes its round-off), `H` maps every vector
//!   into that complement, and each preconditioned residual is projected back onto it
//!   (`P z`, `P` removing the mean over the kept particles). `P M^-1 P` is symmetric and
//!   positive definite on the complement for any SPD `M`, so this is CG on the reduced
//!   problem, and `Xi^T u` does not depend on the translation left in `u`.
//! * **Block-Jacobi preconditioner.** `M` is the 3×3 diagonal block of each kept particle.
//!   Under the default rattler rule (`LinearOpts::local_stability`) every kept block is
//!   positive definite by construction (`network::held`); a block that is not invertible
//!   (a count-only rule) falls back to its largest diagonal entry.
//! * **Convergence.** The recurrence residual is tested against `rtol |Xi|`; at that point
//!   the true residual `|H u + Xi|` is recomputed, and CG restarts from it if it is larger
//!   than the test allows (round-off drift). A solve that does not get there within the
//!   iteration limit is an error, never a number. Where `H` is positive definite the error
//!   of `Xi^T H^+ Xi` is the energy norm of the error of `u`, so it is quadratic in the
//!   residual, `|r|^2 / lambda_min`; on an indefinite `H` it is only linear in it
//!   (`validation/error-vs-runtime/README.md`, "Linear response by conjugate gradients").
//! * **Indefinite or singular `H`.** A search direction with `p^T H p <= 0` means `H` is not
//!   positive definite on the complement (an unstable state, or a floppy mode left after
//!   rattler removal): it is recorded (`positive_definite = false`). CG goes on, as the
//!   LU fallback of the direct solver does, and whether it reaches `rtol` decides whether
//!   the answer is accepted.

use super::network::{BlockMatrix, Mat3};
use super::sparse::SolveError;
use crate::engine::space::Vec3;

/// The outcome of one CG solve of `H u = -Xi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CgSolve {
    /// `Xi^T H^+ Xi`.
    pub xi_h_inv_xi: f64,
    /// Normwise backward error `|H u + Xi| / (|Xi| + max|H_ii| |u|)`, as for the direct solve.
    pub residual: f64,
    /// Products with `H`.
    pub iterations: usize,
    /// No search direction with `p^T H p <= 0` was met.
    pub positive_definite: bool,
}

fn dot(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

/// Remove the mean over the kept particles (the translations); zero the others.
fn project(v: &mut [Vec3], kept: &[bool], m: usize) {
    let mean = v
        .iter()
        .zip(kept)
        .filter(|(_, &k)| k)
        .map(|(x, _)| *x)
        .sum::<Vec3>()
        / m as f64;
    for (x, &k) in v.iter_mut().zip(kept) {
        *x = if k { *x - mean } else { Vec3::zeros() };
    }
}

/// The inverse diagonal blocks of the kept particles (module doc).
fn preconditioner(h: &BlockMatrix, kept: &[bool]) -> Vec<Mat3> {
    h.diag
        .iter()
        .zip(kept)
        .map(|(d, &k)| {
            if !k {
                return Mat3::zeros();
            }
            d.cholesky().map(|c| c.inverse()).unwrap_or_else(|| {
                let s = d.abs().max();
                if s > 0.0 {
                    Mat3::identity() / s
                } else {
                    Mat3::identity()
                }
            })
        })
        .collect()
}

/// Solve `H u = -Xi` on the kept particles by projected block-Jacobi CG (module doc), to a
/// relative residual `rtol` within `max_iter` products with `H`.
pub(super) fn cg_xi_h_inv_xi(
    h: &BlockMatrix,
    kept: &[bool],
    xi: &[Vec3],
    rtol: f64,
    max_iter: usize,
) -> Result<CgSolve, SolveError> {
    let m = kept.iter().filter(|&&k| k).count();
    let minv = preconditioner(h, kept);
    let precondition = |r: &[Vec3]| -> Vec<Vec3> {
        let mut z: Vec<Vec3> = minv.iter().zip(r).map(|(a, x)| a * x).collect();
        project(&mut z, kept, m);
        z
    };
    let mut b: Vec<Vec3> = xi.iter().map(|x| -x).collect();
    project(&mut b, kept, m);
    let b_norm = dot(&b, &b).sqrt();
    let mut u = vec![Vec3::zeros(); xi.len()];
    let mut positive_definite = true;
    let mut iterations = 0;
    let mut converged = b_norm == 0.0;
    // H u of the last true-residual test, reused for the backward error below
    let mut hu_tested: Option<Vec<Vec3>> = None;
    if !converged {
        let target = rtol * b_norm;
        let mut r = b.clone();
        let mut z = precondition(&r);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        while iterations < max_iter {
            let q = h.apply(&p);
            iterations += 1;
            let pq = dot(&p, &q);
            if pq <= 0.0 {
                positive_definite = false;
                if pq == 0.0 {
                    break;
                }
            }
            let alpha = rz / pq;
            for ((ui, ri), (pi, qi)) in u.iter_mut().zip(r.iter_mut()).zip(p.iter().zip(&q)) {
                *ui += alpha * pi;
                *ri -= alpha * qi;
            }
            if dot(&r, &r).sqrt() <= target {
                // the recurrence says converged: test the true residual, restart from it if not
                let hu = h.apply(&u);
                iterations += 1;
                r = b.iter().zip(&hu).map(|(bi, hi)| bi - hi).collect();
                project(&mut r, kept, m);
                if dot(&r, &r).sqrt() <= target {
                    converged = true;
                    hu_tested = Some(hu);
                    break;
                }
                z = precondition(&r);
                p = z.clone();
                rz = dot(&r, &z);
                continue;
            }
            z = precondition(&r);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for (pi, zi) in p.iter_mut().zip(&z) {
                *pi = zi + beta * *pi;
            }
        }
    }
    let hu = hu_tested.unwrap_or_else(|| h.apply(&u));
    let res2: f64 = hu
        .iter()
        .zip(xi)
        .zip(kept)
        .filter(|(_, &k)| k)
        .map(|((a, x), _)| (a + x).norm_squared())
        .sum();
    let scale = dot(xi, xi).sqrt() + h.max_diag() * dot(&u, &u).sqrt();
    let residual = if scale > 0.0 {
        res2.sqrt() / scale
    } else {
        0.0
    };
    // converged means |H u + Xi| <= rtol |Xi|, hence a backward error below rtol: the
    // caller's rtol is the accuracy asked for (the direct solve's MAX_RESIDUAL is a check
    // for a singular factor, which CG does not have)
    if residual.is_nan() {
        return Err(SolveError::Inaccurate {
            what: "static Hessian (conjugate gradients)",
            residual,
        });
    }
    if !converged {
        return Err(SolveError::NotConverged {
            iterations,
            relative: res2.sqrt() / dot(xi, xi).sqrt(),
            rtol,
        });
    }
    Ok(CgSolve {
        xi_h_inv_xi: -dot(xi, &u),
        residual,
        iterations,
        positive_definite,
    })
}
