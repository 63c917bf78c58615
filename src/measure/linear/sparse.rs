//! Sparse direct solves of the linear-response problems with faer: Cholesky (LU fallback)
//! for the static Hessian, complex LU for `A = H - omega^2 M + i omega C`.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{c64, Mat, Side};

use super::network::{Affine, BlockMatrix};
use crate::engine::space::Vec3;

/// A failed factorisation or an inaccurate solution.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error("sparse {what} failed: {msg}")]
    Factor { what: &'static str, msg: String },
    #[error(
        "the {what} solve is inaccurate (relative residual {residual:.2e}): the reduced \
         matrix is singular or nearly so (floppy modes left after rattler removal?)"
    )]
    Inaccurate { what: &'static str, residual: f64 },
    #[error(
        "conjugate gradients did not reach the relative residual {rtol:.0e} in {iterations} \
         products with the Hessian (it is {relative:.2e}): raise the iteration limit, or the \
         state has a floppy or unstable mode (use the direct solver to tell)"
    )]
    NotConverged {
        iterations: usize,
        relative: f64,
        rtol: f64,
    },
}

/// Largest normwise backward error `|A x - b| / (|b| + max|A_ii| |x|)` accepted from a
/// direct solve (a stable factorisation gives ~1e-16 times a modest growth factor).
const MAX_RESIDUAL: f64 = 1e-8;

/// Triplets of the blocks of `h` on the reduced dofs `dof` (`None`: dropped particle).
fn triplets<T: Copy>(
    h: &BlockMatrix,
    dof: &[Option<usize>],
    mut val: impl FnMut(usize, bool, usize, usize) -> T,
) -> Vec<Triplet<usize, usize, T>> {
    let mut t = Vec::with_capacity(9 * (h.n + 2 * h.pairs.len()));
    for (p, d) in dof.iter().enumerate().take(h.n) {
        if let Some(d) = *d {
            for r in 0..3 {
                for c in 0..3 {
                    t.push(Triplet::new(d + r, d + c, val(p, false, r, c)));
                }
            }
        }
    }
    for (e, &(i, j)) in h.pairs.iter().enumerate() {
        if let (Some(di), Some(dj)) = (dof[i as usize], dof[j as usize]) {
            for r in 0..3 {
                for c in 0..3 {
                    let v = val(e, true, r, c);
                    t.push(Triplet::new(di + r, dj + c, v));
                    t.push(Triplet::new(dj + c, di + r, v));
                }
            }
        }
    }
    t
}

fn gather(x: &[Vec3], dof: &[Option<usize>], m: usize) -> Vec<f64> {
    let mut out = vec![0.0; m];
    for (p, d) in dof.iter().enumerate() {
        if let Some(d) = *d {
            for c in 0..3 {
                out[d + c] = x[p][c];
            }
        }
    }
    out
}

fn scatter(x: impl Fn(usize) -> f64, dof: &[Option<usize>]) -> Vec<Vec3> {
    dof.iter()
        .map(|d| match *d {
            Some(d) => Vec3::new(x(d), x(d + 1), x(d + 2)),
            None => Vec3::zeros(),
        })
        .collect()
}

fn norm(v: &[Vec3]) -> f64 {
    v.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt()
}

enum RealKind {
    Llt(faer::sparse::linalg::solvers::Llt<usize, f64>),
    Lu(Box<faer::sparse::linalg::solvers::Lu<usize, f64>>),
}

/// Factorisation of the reduced static Hessian.
pub(super) struct RealFactor {
    kind: RealKind,
    m: usize,
    pub positive_definite: bool,
}

impl RealFactor {
    pub fn new(h: &BlockMatrix, dof: &[Option<usize>], m: usize) -> Result<Self, SolveError> {
        let t = triplets(h, dof, |e, off, r, c| {
            if off {
                h.off[e][(r, c)]
            } else {
                h.diag[e][(r, c)]
            }
        });
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &t).map_err(|e| {
            SolveError::Factor {
                what: "matrix assembly",
                msg: format!("{e:?}"),
            }
        })?;
        match a.sp_cholesky(Side::Lower) {
            Ok(l) => Ok(Self {
                kind: RealKind::Llt(l),
                m,
                positive_definite: true,
            }),
            Err(_) => {
                let lu = a.sp_lu().map_err(|e| SolveError::Factor {
                    what: "LU of the Hessian",
                    msg: format!("{e:?}"),
                })?;
                Ok(Self {
                    kind: RealKind::Lu(Box::new(lu)),
                    m,
                    positive_definite: false,
                })
            }
        }
    }

    /// `Xi^T H^+ Xi` from `H u = -Xi`, and the backward error
    /// `|H u + Xi| / (|Xi| + max|H_ii| |u|)` over all particles (the pinned one included).
    pub fn xi_h_inv_xi(
        &self,
        h: &BlockMatrix,
        dof: &[Option<usize>],
        xi: &[Vec3],
    ) -> Result<(f64, f64), SolveError> {
        let rhs = gather(xi, dof, self.m);
        let mut b = Mat::<f64>::from_fn(self.m, 1, |r, _| -rhs[r]);
        match &self.kind {
            RealKind::Llt(l) => l.solve_in_place(&mut b),
            RealKind::Lu(l) => l.solve_in_place(&mut b),
        }
        let u = scatter(|d| b[(d, 0)], dof);
        let hu = h.apply(&u);
        let res: Vec<Vec3> = hu.iter().zip(xi).map(|(a, b)| a + b).collect();
        let scale = norm(xi) + h.max_diag() * norm(&u);
        let residual = if scale > 0.0 { norm(&res) / scale } else { 0.0 };
        if residual.is_nan() || residual > MAX_RESIDUAL {
            return Err(SolveError::Inaccurate {
                what: "static Hessian",
                residual,
            });
        }
        let xu: f64 = xi.iter().zip(&u).map(|(a, b)| a.dot(b)).sum();
        Ok((-xu, residual))
    }
}

/// `b^T A^{-1} b` (no conjugation: `A` is complex symmetric) for `A = H - omega^2 M +
/// i omega C`, `b = Xi + i omega Xi_C`, on the dofs `dof` (all kept particles), and the
/// relative residual of the solve.
pub(super) fn complex_btab(
    h: &BlockMatrix,
    c: &BlockMatrix,
    mass: &[f64],
    w: f64,
    dof: &[Option<usize>],
    m: usize,
    aff: &Affine,
) -> Result<(c64, f64), SolveError> {
    let t = triplets(h, dof, |e, off, r, cc| {
        if off {
            c64::new(h.off[e][(r, cc)], w * c.off[e][(r, cc)])
        } else {
            let inertia = if r == cc { w * w * mass[e] } else { 0.0 };
            c64::new(h.diag[e][(r, cc)] - inertia, w * c.diag[e][(r, cc)])
        }
    });
    let a = SparseColMat::<usize, c64>::try_new_from_triplets(m, m, &t).map_err(|e| {
        SolveError::Factor {
            what: "complex matrix assembly",
            msg: format!("{e:?}"),
        }
    })?;
    let lu = a.sp_lu().map_err(|e| SolveError::Factor {
        what: "complex LU",
        msg: format!("{e:?}"),
    })?;
    let br = gather(&aff.xi, dof, m);
    let bi: Vec<f64> = gather(&aff.xi_damp, dof, m).iter().map(|x| w * x).collect();
    let mut x = Mat::<c64>::from_fn(m, 1, |r, _| c64::new(br[r], bi[r]));
    lu.solve_in_place(&mut x);
    // residual A x - b with the real block matrices
    let xr = scatter(|d| x[(d, 0)].re, dof);
    let xim = scatter(|d| x[(d, 0)].im, dof);
    let (hr, hi, cr, ci) = (h.apply(&xr), h.apply(&xim), c.apply(&xr), c.apply(&xim));
    let (mut rn, mut bn, mut xn, mut a_max) = (0.0, 0.0, 0.0, 0.0f64);
    for (p, d) in dof.iter().enumerate() {
        if d.is_none() {
            continue;
        }
        let m2 = w * w * mass[p];
        let re = hr[p] - xr[p] * m2 - ci[p] * w - aff.xi[p];
        let im = hi[p] - xim[p] * m2 + cr[p] * w - aff.xi_damp[p] * w;
        rn += re.norm_squared() + im.norm_squared();
        bn += aff.xi[p].norm_squared() + (aff.xi_damp[p] * w).norm_squared();
        xn += xr[p].norm_squared() + xim[p].norm_squared();
        a_max = a_max.max(h.diag[p].abs().max() + m2 + w * c.diag[p].abs().max());
    }
    let scale = bn.sqrt() + a_max * xn.sqrt();
    let residual = if scale > 0.0 { rn.sqrt() / scale } else { 0.0 };
    if residual.is_nan() || residual > MAX_RESIDUAL {
        return Err(SolveError::Inaccurate {
            what: "frequency-domain",
            residual,
        });
    }
    let mut btab = c64::new(0.0, 0.0);
    for r in 0..m {
        btab += c64::new(br[r], bi[r]) * x[(r, 0)];
    }
    Ok((btab, residual))
}
