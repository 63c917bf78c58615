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
//! Particles with fewer than [`LinearOpts::min_bonds`] bonds (default 4 = d + 1) are removed
//! iteratively with their bonds (from `H`, `C`, `Xi` and the Born term). For bonds carrying
//! vanishing force this is exact: a particle held by at most 3 springs follows any affine
//! motion of its neighbours at no energy cost, so its bonds contribute nothing to `G`.
//! When the removed bonds carry force (wet: a particle hanging on stretched bridges under
//! tension) the tension term `-F/r` of those bonds is lost; set `min_bonds = 1` to keep
//! every bonded particle (then `H` may have floppy modes and the static solve can fail,
//! reported as an error). The three global translations are removed by pinning the
//! first kept particle: since every column of `H` and `Xi` sums to zero over particles,
//! the pinned solution solves the full system and `Xi^T u` equals `Xi^T H^+ Xi`.
//!
//! Solvers: sparse Cholesky (faer, AMD ordering) for the static problem, falling back to
//! sparse LU when `H` is not positive definite (an unstable or marginal state, reported in
//! [`StaticModuli::positive_definite`]); sparse LU in complex arithmetic for `A`.

mod sparse;

use nalgebra::Matrix3;

use crate::engine::law::{Law, PairCoeffs};
use crate::engine::space::Vec3;
use crate::engine::system::{SimError, System};

pub use sparse::SolveError;

/// A 3×3 block.
pub type Mat3 = Matrix3<f64>;

/// One interacting pair of the linearised network, by slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    pub i: u32,
    pub j: u32,
    /// `r_ij = r_i - r_j`, minimum image under Lees–Edwards.
    pub r: Vec3,
    /// Static force `F_s` (positive repulsive).
    pub f: f64,
    /// Normal stiffness `k = -dF_s/dr` ([`pair_stiffness`]).
    pub k: f64,
    /// In contact (`D >= 0`): the pair is damped (SPEC §2).
    pub contact: bool,
}

impl Bond {
    /// The pair block `K = k n n^T - (F/r)(I - n n^T)` (module doc).
    pub fn block(&self) -> Mat3 {
        let rl = self.r.norm();
        let n = self.r / rl;
        let nn = n * n.transpose();
        nn * self.k - (Mat3::identity() - nn) * (self.f / rl)
    }

    /// The damping block `xi_n n n^T` (contacts only, else zero).
    pub fn damping_block(&self, xi_n: f64) -> Mat3 {
        if !self.contact {
            return Mat3::zeros();
        }
        let n = self.r / self.r.norm();
        n * n.transpose() * xi_n
    }
}

/// Normal stiffness `k = -dF_s/dr` of a pair at overlap `delta` on the branch the law takes
/// with a bridge present (SPEC §2): `k_n` in contact, the derivative of the capillary tail
/// `-f0 c (1.05 + 5 sh) / q^2` for a stretched bridge (`s = -delta <= d_c`), 0 beyond.
/// Dry pairs (`f0 = 0`) have no tail.
pub fn pair_stiffness(c: &PairCoeffs, k_n: f64, delta: f64) -> f64 {
    if delta >= 0.0 {
        k_n
    } else if c.f0 > 0.0 && -delta <= c.d_c {
        let sh = -delta * c.sh_scale;
        let q = 1.0 + 1.05 * sh + 2.5 * sh * sh;
        -c.f0 * c.sh_scale * (1.05 + 5.0 * sh) / (q * q)
    } else {
        0.0
    }
}

/// The bonds of a state with their masses and box volume.
#[derive(Debug, Clone)]
pub struct Network {
    /// Number of particles (slots).
    pub n: usize,
    pub bonds: Vec<Bond>,
    /// Mass of each slot.
    pub mass: Vec<f64>,
    /// Box volume `L^3`.
    pub volume: f64,
    /// Normal damping constant `xi_n`.
    pub xi_n: f64,
}

impl Network {
    /// The network of the current configuration: every pair with `F_s != 0` from the
    /// committed bridge flags ([`System::contacts`]; evaluate and commit first).
    /// Slots are those of `sys` after this call (it may rebuild the neighbour list).
    pub fn from_system(sys: &mut System) -> Result<Self, SimError> {
        let contacts = sys.contacts()?;
        let k_n = sys.params.k_n;
        let law: Law = sys.law;
        let st = &sys.state;
        let bonds = contacts
            .iter()
            .map(|c| {
                let co = law.coeffs(
                    st.species[c.i as usize] as usize,
                    st.species[c.j as usize] as usize,
                );
                Bond {
                    i: c.i,
                    j: c.j,
                    r: c.r,
                    f: c.f_static,
                    k: pair_stiffness(&co, k_n, c.delta),
                    contact: c.delta >= 0.0,
                }
            })
            .collect();
        Ok(Self {
            n: st.len(),
            bonds,
            mass: (0..st.len()).map(|i| st.mass(i)).collect(),
            volume: st.bx.volume(),
            xi_n: law.xi_n(),
        })
    }

    /// Contact pressure `P = sum F r / (3 V)` over all bonds (SPEC §3.4).
    pub fn pressure(&self) -> f64 {
        self.bonds.iter().map(|b| b.f * b.r.norm()).sum::<f64>() / (3.0 * self.volume)
    }

    /// Shear stress `sigma_xy = -sum r_x F_y / V` over all bonds (SPEC §3.4).
    pub fn sigma_xy(&self) -> f64 {
        -self
            .bonds
            .iter()
            .map(|b| b.r.x * b.r.y * b.f / b.r.norm())
            .sum::<f64>()
            / self.volume
    }

    /// Rattlers: remove particles with fewer than `min_bonds` bonds, recount, repeat until
    /// none is removed. Returns `true` for removed slots.
    pub fn rattlers(&self, min_bonds: usize) -> Vec<bool> {
        let mut count = vec![0usize; self.n];
        for b in &self.bonds {
            count[b.i as usize] += 1;
            count[b.j as usize] += 1;
        }
        let mut removed = vec![false; self.n];
        let mut alive = vec![true; self.bonds.len()];
        loop {
            let mut changed = false;
            for p in 0..self.n {
                if !removed[p] && count[p] < min_bonds {
                    removed[p] = true;
                    changed = true;
                }
            }
            if !changed {
                return removed;
            }
            for (e, b) in self.bonds.iter().enumerate() {
                if alive[e] && (removed[b.i as usize] || removed[b.j as usize]) {
                    alive[e] = false;
                    count[b.i as usize] -= 1;
                    count[b.j as usize] -= 1;
                }
            }
        }
    }

    /// The network without the given particles' bonds (slots are kept).
    pub fn without(&self, removed: &[bool]) -> Network {
        Network {
            bonds: self
                .bonds
                .iter()
                .filter(|b| !removed[b.i as usize] && !removed[b.j as usize])
                .copied()
                .collect(),
            ..self.clone()
        }
    }
}

/// A symmetric `3N × 3N` matrix of 3×3 blocks with the sparsity of a bond network:
/// diagonal blocks and one off-diagonal block per bond (`M_ij = M_ji = off[e]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockMatrix {
    pub n: usize,
    pub diag: Vec<Mat3>,
    /// `(i, j)` of each off-diagonal block.
    pub pairs: Vec<(u32, u32)>,
    pub off: Vec<Mat3>,
}

impl BlockMatrix {
    /// Assemble `sum_bonds` of the block `block(bond)` with the Laplacian pattern
    /// `+B` on `ii` and `jj`, `-B` on `ij` and `ji`.
    pub fn assemble(n: usize, bonds: &[Bond], block: impl Fn(&Bond) -> Mat3) -> Self {
        let mut diag = vec![Mat3::zeros(); n];
        let mut pairs = Vec::with_capacity(bonds.len());
        let mut off = Vec::with_capacity(bonds.len());
        for b in bonds {
            let k = block(b);
            diag[b.i as usize] += k;
            diag[b.j as usize] += k;
            pairs.push((b.i, b.j));
            off.push(-k);
        }
        Self {
            n,
            diag,
            pairs,
            off,
        }
    }

    /// Largest absolute entry of the diagonal blocks (a scale of the matrix norm).
    pub fn max_diag(&self) -> f64 {
        self.diag.iter().map(|d| d.abs().max()).fold(0.0, f64::max)
    }

    /// `M u`.
    pub fn apply(&self, u: &[Vec3]) -> Vec<Vec3> {
        let mut out: Vec<Vec3> = self.diag.iter().zip(u).map(|(d, x)| d * x).collect();
        for (&(i, j), m) in self.pairs.iter().zip(&self.off) {
            let (i, j) = (i as usize, j as usize);
            out[i] += m * u[j];
            out[j] += m.transpose() * u[i];
        }
        out
    }

    /// The dense matrix, row-major `3N × 3N` (for tests on small systems).
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        let m = 3 * self.n;
        let mut a = vec![vec![0.0; m]; m];
        for (p, d) in self.diag.iter().enumerate() {
            for r in 0..3 {
                for c in 0..3 {
                    a[3 * p + r][3 * p + c] += d[(r, c)];
                }
            }
        }
        for (&(i, j), b) in self.pairs.iter().zip(&self.off) {
            let (i, j) = (i as usize, j as usize);
            for r in 0..3 {
                for c in 0..3 {
                    a[3 * i + r][3 * j + c] += b[(r, c)];
                    a[3 * j + r][3 * i + c] += b[(c, r)];
                }
            }
        }
        a
    }
}

/// Hessian of the static pair energy of a network (module doc): blocks `K` of each bond.
pub fn hessian_of(net: &Network) -> BlockMatrix {
    BlockMatrix::assemble(net.n, &net.bonds, Bond::block)
}

/// Hessian `d^2 E / du du` of the current configuration of `sys` with its bridge flags
/// fixed, by slot, all particles included (no rattler removal; see [`static_moduli`]).
pub fn hessian(sys: &mut System) -> Result<BlockMatrix, SimError> {
    Ok(hessian_of(&Network::from_system(sys)?))
}

/// Contact damping matrix `C`: blocks `xi_n n n^T` of the pairs in contact (SPEC §2).
pub fn damping_matrix(net: &Network) -> BlockMatrix {
    BlockMatrix::assemble(net.n, &net.bonds, |b| b.damping_block(net.xi_n))
}

/// A homogeneous deformation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Deformation {
    /// Simple shear `xy` under Lees–Edwards: `a(r) = r_y e_x`.
    ShearXY,
    /// Isotropic dilation: `a(r) = r`.
    Dilation,
}

impl Deformation {
    /// Change of a pair vector per unit deformation, `a(r)`.
    pub fn affine(self, r: Vec3) -> Vec3 {
        match self {
            Deformation::ShearXY => Vec3::new(r.y, 0.0, 0.0),
            Deformation::Dilation => r,
        }
    }
}

/// Affine quantities of one deformation (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    /// `Xi_i = d^2 E / de du_i`, by slot.
    pub xi: Vec<Vec3>,
    /// Born term `E_ee = sum a^T K a`.
    pub born: f64,
    /// Damping coupling `Xi_C,i = sum ±xi_n n n^T a` (contacts).
    pub xi_damp: Vec<Vec3>,
    /// Affine dissipation `D_aff = sum_contacts xi_n (a . n)^2`.
    pub d_aff: f64,
}

/// The coupling of the affine deformation `def` to the particle displacements.
pub fn affine_coupling(net: &Network, def: Deformation) -> Affine {
    let mut xi = vec![Vec3::zeros(); net.n];
    let mut xi_damp = vec![Vec3::zeros(); net.n];
    let (mut born, mut d_aff) = (0.0, 0.0);
    for b in &net.bonds {
        let a = def.affine(b.r);
        let ka = b.block() * a;
        born += a.dot(&ka);
        xi[b.i as usize] += ka;
        xi[b.j as usize] -= ka;
        if b.contact {
            let ca = b.damping_block(net.xi_n) * a;
            d_aff += a.dot(&ca);
            xi_damp[b.i as usize] += ca;
            xi_damp[b.j as usize] -= ca;
        }
    }
    Affine {
        xi,
        born,
        xi_damp,
        d_aff,
    }
}

/// Options of the linear-response solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOpts {
    /// Rattler threshold: particles with fewer bonds are removed iteratively (module doc).
    /// Default 4 (`d + 1` in 3D).
    pub min_bonds: usize,
}

impl Default for LinearOpts {
    fn default() -> Self {
        Self { min_bonds: 4 }
    }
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
    /// Was the reduced Hessian positive definite (Cholesky succeeded)?
    pub positive_definite: bool,
    /// Largest backward error `|H u + Xi| / (|Xi| + max|H_ii| |u|)` of the two solves.
    pub residual: f64,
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
    let removed = net.rattlers(opts.min_bonds);
    let (idx, m) = kept_index(&removed);
    if m < 2 {
        return Err(LinearError::Degenerate(format!(
            "{m} particles left after removing rattlers (fewer than {} bonds): no rigid network",
            opts.min_bonds
        )));
    }
    let sub = net.without(&removed);
    let h = hessian_of(&sub);
    let pressure = net.pressure();
    // pin the first kept particle: reduced dof of kept particle q > 0 is 3 (q - 1) + c
    let dof: Vec<Option<usize>> = idx
        .iter()
        .map(|q| q.and_then(|q| (q > 0).then(|| 3 * (q - 1))))
        .collect();
    let fac = sparse::RealFactor::new(&h, &dof, 3 * (m - 1))?;
    let mut residual: f64 = 0.0;
    let mut relaxed = |def: Deformation| -> Result<(f64, f64), LinearError> {
        let mut aff = affine_coupling(&sub, def);
        // sum_i Xi_i = 0 exactly in theory (each bond adds +Ka and -Ka); remove the
        // round-off of the sum, which the pinned particle would otherwise absorb
        let mean = aff.xi.iter().sum::<Vec3>() / m as f64;
        for (x, q) in aff.xi.iter_mut().zip(&idx) {
            if q.is_some() {
                *x -= mean;
            }
        }
        let (xu, res) = fac.xi_h_inv_xi(&h, &dof, &aff.xi)?;
        residual = residual.max(res);
        Ok((aff.born, aff.born - xu))
    };
    let (g_born, g_rel) = relaxed(Deformation::ShearXY)?;
    let (b_born, b_rel) = relaxed(Deformation::Dilation)?;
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
        positive_definite: fac.positive_definite,
        residual,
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
    let removed = net.rattlers(opts.min_bonds);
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
