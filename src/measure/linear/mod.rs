//! Linear response of the contact and bridge network: the Hessian of the static pair
//! energy, the affine–nonaffine coupling, the static moduli `G` and `B`, and the
//! frequency-domain storage and loss moduli `G'(omega)`, `G''(omega)` of the linearised
//! SLLOD dynamics (SPEC §4: "linear response from the Hessian of the contact network").
//!
//! Everything is for a **fixed bridge network**: the pairs that interact now (`F_s != 0`,
//! SPEC §2, from the committed bridge flags) keep their branch of the law; no bridge forms
//! or breaks. This is the `gamma_0 -> 0` limit of the oscillatory protocol (SPEC §3.3).
//!
//! # Pair energy and its derivatives
//!
//! For a fixed flag the static force `F_s(r)` of SPEC §2 (positive repulsive, force on `i`
//! equal to `F n`, `n = r / |r|`, `r = r_i - r_j`) is a function of the distance only, so
//! it derives from a pair potential `phi(r)` with `F = -phi'(r)`. Write
//! `k = phi''(r) = -dF/dr` for the pair's normal stiffness ([`pair_stiffness`]):
//!
//! * in contact (`D = sigma - r >= 0`): `F = k_n D - f0`, so `k = k_n` (the capillary force is
//!   constant there);
//! * stretched bridge (`s = r - sigma`, `0 < s <= d_c`): `F = -f0 / q(sh)`,
//!   `q = 1 + 1.05 sh + 2.5 sh^2`, `sh = c s`, `c = sqrt(ell / V_b)`, so
//!   `k = -dF/ds = -f0 c (1.05 + 5 sh) / q^2 < 0`: a **negative** stiffness (the attraction
//!   weakens as the gap opens).
//!
//! The second derivative of `phi(|r|)` with respect to the vector `r` is
//!
//! `K = d^2 phi / dr dr = phi'' n n^T + (phi' / r) (I - n n^T) = k n n^T - (F / r) (I - n n^T)`.
//!
//! The transverse ("tension") term is `-F/r`: a compressed contact (`F > 0`) softens
//! transverse motion, a bridge in tension (`F < 0`) stiffens it. The Hessian
//! `H = d^2 E / du du` of `E = sum_pairs phi(|r_ij|)` has the blocks `H_ii += K`,
//! `H_jj += K`, `H_ij = H_ji -= K` for each pair ([`hessian`]); the force on `i` after
//! displacements `u` changes by `-(H u)_i`, which the tests check against finite
//! differences of [`System::evaluate`].
//!
//! # Affine deformations and the coupling `Xi`
//!
//! A homogeneous deformation with parameter `e` moves every pair vector by `e a(r)`:
//! simple shear `xy` (`a = r_y e_x`; under Lees–Edwards the image across `y` is shifted by
//! `gamma L`, so the *minimum-image* `r_y` including the `±L` of the image is the right
//! one) or isotropic dilation (`a = r`). With `E(e, u)`:
//!
//! * `E_e = sum phi' (a . n)`; for shear this is `-sum F r_x r_y / r = -W_xy`, so
//!   `sigma_xy = E_e / V` (SPEC §3.4); for dilation `E_e = -sum F r = -3 P V`;
//! * `E_ee = sum a^T K a` (the Born term with the pre-stress term);
//! * `Xi_i = d^2 E / de du_i = sum_j ±K a` (`+` on `i`, `-` on `j`).
//!
//! Relaxing `u` to mechanical equilibrium at each `e` (`H du/de = -Xi`) gives
//! `d^2 E / de^2 = E_ee - Xi^T H^+ Xi`, hence ([`static_moduli`]):
//!
//! * `G = (E_ee - Xi^T H^+ Xi) / V` for shear `xy`;
//! * `B = V d^2E/dV^2 = -V dP/dV = phi dP/dphi` (SPEC §3.4). With `V = V_0 (1 + e)^3`,
//!   `d^2E/dV^2 = (E_ee - 2 E_e) / (9 V^2)` at `e = 0`, so
//!   `B = (E_ee - Xi^T H^+ Xi) / (9 V) + 2 P / 3` (`-2 E_e = 6 P V`).
//!
//! # The frequency domain
//!
//! Write lab positions as the affine motion plus `u`: `r_i = r_i0 + gamma(t) y_i e_x + u_i`.
//! To first order in `gamma_0` the SLLOD equations (SPEC §1; the `-gammadot p_y` term is
//! second order) give `M u'' = -H u - Xi gamma + F_damp`, and the damping force (SPEC §2,
//! lab-frame relative velocity `u'_i - u'_j + gammadot a`, contacts with `D >= 0` only) is
//! `F_damp = -C u' - Xi_C gammadot`, with `C` assembled like `H` from the blocks
//! `xi_n n n^T` and `Xi_C = sum ±xi_n n n^T a`. For `gamma = gamma_0 e^{i omega t}`:
//!
//! `(H - omega^2 M + i omega C) u = -(Xi + i omega Xi_C) gamma_0`.
//!
//! The shear stress `sigma_xy = -W_xy / V` includes the damping forces; linearised,
//! `V sigma_xy = V sigma_0 + E_ee gamma + Xi^T u + Xi_C^T u' + D_aff gammadot`,
//! `D_aff = sum_contacts xi_n (a . n)^2` (the dissipation of the affine flow). So with
//! `A = H - omega^2 M + i omega C` (complex symmetric) and `b = Xi + i omega Xi_C`:
//!
//! `G* = G' + i G'' = (E_ee + i omega D_aff - b^T A^{-1} b) / V`  ([`shear_response`]),
//!
//! where `G'` and `G''` are those of SPEC §3.4 (`sigma = gamma_0 (G' sin + G'' cos)` for
//! `gamma = gamma_0 sin`). At `omega -> 0` this is the static `G`.
//!
//! # Rattlers and translations
//!
//! Rattlers are removed iteratively with their bonds (from `H`, `C`, `Xi` and the Born
//! term): by default ([`LinearOpts::local_stability`]) the particles that their bonds cannot
//! hold with the neighbours fixed, i.e. whose own 3×3 block of `H` is not positive definite
//! (`network::held`); a particle with no stiffness in some direction follows any motion of
//! its neighbours in that direction at no energy cost. A count of bonds is not the
//! criterion in a wet packing: a particle hanging on two or three stretched bridges in
//! tension is held (the tension term `-F/r`) and carries stress, and removing it loses its
//! bonds' share of `G` and `B`. Removing every particle with fewer than `d + 1 = 4` bonds
//! (`min_bonds = 4, local_stability = false`, the criterion before) gave at `Gamma_s = 3e-2`,
//! N = 3000, `phi = 0.62`–`0.70` a `G` 7–11 % below the quasi-static one and a `B` 7–10 % below
//! the held rule's; the held particles give `G` equal to the quasi-static `G` to 3e-6 in every
//! jammed state tested (`validation/paper/linear-rattlers.md`).
//! `min_bonds` adds a count floor. The three global translations are removed by pinning the
//! first kept particle: since every column of `H` and `Xi` sums to zero over particles,
//! the pinned solution solves the full system and `Xi^T u` equals `Xi^T H^+ Xi`.
//!
//! Solvers: sparse Cholesky (faer, AMD ordering) for the static problem, falling back to
//! sparse LU when `H` is not positive definite (an unstable or marginal state, reported in
//! [`StaticModuli::positive_definite`]), or block-Jacobi preconditioned conjugate gradients
//! (`iterative`) above [`AUTO_DIRECT_MAX_KEPT`] kept particles, where the Cholesky's fill
//! does not fit ([`LinearSolver`]); sparse LU in complex arithmetic for `A`.

mod iterative;
mod network;
mod sparse;

use crate::engine::space::Vec3;
use crate::engine::system::{SimError, System};

pub use network::{
    affine_coupling, damping_matrix, hessian, hessian_of, pair_stiffness, Affine, BlockMatrix,
    Bond, Deformation, Mat3, Network,
};
pub use sparse::SolveError;

/// Options of the linear-response solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOpts {
    /// Rattler threshold: particles with fewer bonds are removed iteratively (module doc).
    /// Default 1.
    pub min_bonds: usize,
    /// Remove also the particles that their bonds cannot hold (module doc). Default true.
    pub local_stability: bool,
    /// How the static problem is solved. Default [`LinearSolver::Auto`].
    pub solver: LinearSolver,
    /// Which static moduli [`static_moduli`] computes. Default both.
    pub moduli: Moduli,
}

impl Default for LinearOpts {
    fn default() -> Self {
        Self {
            min_bonds: 1,
            local_stability: true,
            solver: LinearSolver::Auto,
            moduli: Moduli::Both,
        }
    }
}

/// The solver of the static problem `H u = -Xi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinearSolver {
    /// [`LinearSolver::Direct`] up to [`AUTO_DIRECT_MAX_KEPT`] kept particles, conjugate
    /// gradients at `CG_RTOL` above.
    Auto,
    /// Sparse Cholesky (sparse LU when the Hessian is not positive definite). One
    /// factorisation serves both moduli; its fill grows faster than N.
    Direct,
    /// Block-Jacobi preconditioned conjugate gradients (`iterative`'s doc) to the relative
    /// residual `rtol` within `max_iter` products with `H`, one solve per modulus.
    Cg { rtol: f64, max_iter: usize },
}

/// Above this many kept particles [`LinearSolver::Auto`] uses conjugate gradients. At
/// N = 1e4 the Cholesky takes seconds; at N = 1e5 its fill took 16.5 GB and had not
/// finished one state in 16 min (`validation/engine-demo/`).
pub const AUTO_DIRECT_MAX_KEPT: usize = 30_000;

/// The relative residual of [`LinearSolver::Auto`]'s conjugate gradients. Where `H` is
/// positive definite the error of `Xi^T H^+ Xi` is quadratic in it (`iterative`'s doc):
/// `examples/cg_bench` measures the error of `G` and `B` against the Cholesky at each
/// `rtol` (`validation/error-vs-runtime/linear-cg.csv`).
pub const CG_RTOL: f64 = 1e-10;

/// The iteration limit of [`LinearSolver::Auto`]'s conjugate gradients.
pub const CG_MAX_ITER: usize = 200_000;

impl LinearSolver {
    /// The solver used for `kept` particles: `Auto` resolved.
    pub fn resolve(self, kept: usize) -> Self {
        match self {
            Self::Auto if kept <= AUTO_DIRECT_MAX_KEPT => Self::Direct,
            Self::Auto => Self::Cg {
                rtol: CG_RTOL,
                max_iter: CG_MAX_ITER,
            },
            s => s,
        }
    }
}

/// Which of the static moduli to compute. With conjugate gradients each is a solve of its
/// own, so a caller that needs one asks for one; the other is reported as NaN.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moduli {
    Both,
    /// `G` only (`b`, `b_affine` NaN).
    Shear,
    /// `B` only (`g`, `g_affine` NaN).
    Bulk,
}

/// Static moduli of a fixed network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticModuli {
    /// Shear modulus `G = (E_ee - Xi^T H^+ Xi) / V`.
    pub g: f64,
    /// Its affine (Born) part `E_ee / V`.
    pub g_affine: f64,
    /// Bulk modulus `B = (E_ee - Xi^T H^+ Xi) / (9V) + 2P/3`.
    pub b: f64,
    /// Its affine part `E_ee / (9V) + 2P/3`.
    pub b_affine: f64,
    /// Contact pressure of all bonds (SPEC §3.4).
    pub pressure: f64,
    /// Bonds and particles kept after rattler removal.
    pub n_bonds: usize,
    pub n_kept: usize,
    pub n_rattlers: usize,
    /// Was the reduced Hessian positive definite? Direct: the Cholesky succeeded. CG: no
    /// search direction had `p^T H p <= 0` (evidence, not a proof).
    pub positive_definite: bool,
    /// Largest backward error `|H u + Xi| / (|Xi| + max|H_ii| |u|)` of the solves.
    pub residual: f64,
    /// "cholesky", "lu" or "cg".
    pub solver: &'static str,
    /// Products with `H` of the CG solves (0 for a direct solve).
    pub iterations: usize,
}

/// Linear-response failure.
#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Solve(#[from] SolveError),
    #[error("linear response: {0}")]
    Degenerate(String),
}

/// Slot -> reduced particle index for the kept particles (rattlers removed).
fn kept_index(removed: &[bool]) -> (Vec<Option<usize>>, usize) {
    let mut idx = vec![None; removed.len()];
    let mut m = 0;
    for (p, &r) in removed.iter().enumerate() {
        if !r {
            idx[p] = Some(m);
            m += 1;
        }
    }
    (idx, m)
}

/// Static `G` and `B` of the network of `sys` (module doc), rattlers removed per `opts`.
pub fn static_moduli(sys: &mut System, opts: &LinearOpts) -> Result<StaticModuli, LinearError> {
    static_moduli_of(&Network::from_system(sys)?, opts)
}

/// As [`static_moduli`], for a given network.
pub fn static_moduli_of(net: &Network, opts: &LinearOpts) -> Result<StaticModuli, LinearError> {
    let removed = net.rattlers(opts.min_bonds, opts.local_stability);
    let (idx, m) = kept_index(&removed);
    if m < 2 {
        return Err(LinearError::Degenerate(format!(
            "{m} particles left after removing rattlers (fewer than {} bonds, or not held by \
             their bonds): no rigid network",
            opts.min_bonds
        )));
    }
    let sub = net.without(&removed);
    let h = hessian_of(&sub);
    let pressure = net.pressure();
    let solver = opts.solver.resolve(m);
    // pin the first kept particle for the direct solve: reduced dof of kept particle q > 0
    // is 3 (q - 1) + c; CG keeps every kept particle and projects out the translations
    let dof: Vec<Option<usize>> = idx
        .iter()
        .map(|q| q.and_then(|q| (q > 0).then(|| 3 * (q - 1))))
        .collect();
    let kept: Vec<bool> = removed.iter().map(|r| !r).collect();
    // the direct solve factorises once for both moduli
    let fac = match solver {
        LinearSolver::Cg { .. } => None,
        _ => Some(sparse::RealFactor::new(&h, &dof, 3 * (m - 1))?),
    };
    let mut residual: f64 = 0.0;
    let mut iterations = 0;
    let mut positive_definite = fac.as_ref().is_none_or(|f| f.positive_definite);
    let mut relaxed = |def: Deformation| -> Result<(f64, f64), LinearError> {
        let mut aff = affine_coupling(&sub, def);
        // sum_i Xi_i = 0 exactly in theory (each bond adds +Ka and -Ka); remove the
        // round-off of the sum, which the pinned particle (or the projection) would
        // otherwise absorb
        let mean = aff.xi.iter().sum::<Vec3>() / m as f64;
        for (x, q) in aff.xi.iter_mut().zip(&idx) {
            if q.is_some() {
                *x -= mean;
            }
        }
        let (xu, res) = match (&fac, solver) {
            (None, LinearSolver::Cg { rtol, max_iter }) => {
                let s = iterative::cg_xi_h_inv_xi(&h, &kept, &aff.xi, rtol, max_iter)?;
                iterations += s.iterations;
                positive_definite &= s.positive_definite;
                (s.xi_h_inv_xi, s.residual)
            }
            (Some(fac), _) => fac.xi_h_inv_xi(&h, &dof, &aff.xi)?,
            (None, _) => unreachable!("only conjugate gradients go without a factor"),
        };
        residual = residual.max(res);
        Ok((aff.born, aff.born - xu))
    };
    let nan = (f64::NAN, f64::NAN);
    let (g_born, g_rel) = match opts.moduli {
        Moduli::Both | Moduli::Shear => relaxed(Deformation::ShearXY)?,
        Moduli::Bulk => nan,
    };
    let (b_born, b_rel) = match opts.moduli {
        Moduli::Both | Moduli::Bulk => relaxed(Deformation::Dilation)?,
        Moduli::Shear => nan,
    };
    let v = net.volume;
    Ok(StaticModuli {
        g: g_rel / v,
        g_affine: g_born / v,
        b: b_rel / (9.0 * v) + 2.0 * pressure / 3.0,
        b_affine: b_born / (9.0 * v) + 2.0 * pressure / 3.0,
        pressure,
        n_bonds: sub.bonds.len(),
        n_kept: m,
        n_rattlers: net.n - m,
        positive_definite,
        residual,
        solver: match &fac {
            Some(f) if f.positive_definite => "cholesky",
            Some(_) => "lu",
            None => "cg",
        },
        iterations,
    })
}

/// Storage and loss moduli at one angular frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplexModulus {
    pub omega: f64,
    /// `G'(omega)`.
    pub storage: f64,
    /// `G''(omega)`.
    pub loss: f64,
    /// Backward error `|A x - b| / (|b| + max|A_ii| |x|)` of the complex solve.
    pub residual: f64,
}

/// `G'(omega)`, `G''(omega)` of the linearised SLLOD dynamics for shear `xy` (module doc:
/// `G* = (E_ee + i omega D_aff - b^T A^{-1} b) / V`), for each `omega > 0` in `omegas`.
pub fn shear_response(
    sys: &mut System,
    omegas: &[f64],
    opts: &LinearOpts,
) -> Result<Vec<ComplexModulus>, LinearError> {
    shear_response_of(&Network::from_system(sys)?, omegas, opts)
}

/// As [`shear_response`], for a given network.
pub fn shear_response_of(
    net: &Network,
    omegas: &[f64],
    opts: &LinearOpts,
) -> Result<Vec<ComplexModulus>, LinearError> {
    let removed = net.rattlers(opts.min_bonds, opts.local_stability);
    let (idx, m) = kept_index(&removed);
    if m < 2 {
        return Err(LinearError::Degenerate(format!(
            "{m} particles left after removing rattlers: no rigid network"
        )));
    }
    let sub = net.without(&removed);
    let h = hessian_of(&sub);
    let c = damping_matrix(&sub);
    let aff = affine_coupling(&sub, Deformation::ShearXY);
    let dof: Vec<Option<usize>> = idx.iter().map(|q| q.map(|q| 3 * q)).collect();
    let mut out = Vec::with_capacity(omegas.len());
    for &w in omegas {
        if !(w.is_finite() && w > 0.0) {
            return Err(LinearError::Degenerate(format!(
                "omega = {w}: the frequency-domain solve needs omega > 0 (use static_moduli)"
            )));
        }
        let (btab, res) = sparse::complex_btab(&h, &c, &net.mass, w, &dof, 3 * m, &aff)?;
        let v = net.volume;
        out.push(ComplexModulus {
            omega: w,
            storage: (aff.born - btab.re) / v,
            loss: (w * aff.d_aff - btab.im) / v,
            residual: res,
        });
    }
    Ok(out)
}
