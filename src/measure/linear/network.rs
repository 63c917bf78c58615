//! The linearised contact and bridge network of a state (see the module doc of `linear`): its
//! bonds, the Hessian and damping matrices as 3×3 blocks, and the affine coupling of a
//! deformation.

use nalgebra::Matrix3;

use crate::engine::law::{Law, PairCoeffs};
use crate::engine::space::Vec3;
use crate::engine::system::{SimError, System};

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

/// Whether a particle is held by its bonds with its neighbours fixed: its own block of the
/// Hessian, `sum K` over its `count` bonds, is positive definite (smallest eigenvalue above
/// 1e-9 of the largest). A particle with fewer than three bonds is held only by the tension
/// term `-F/r` of bridges pulling on it (two bridges in line hold a particle like a bead on
/// a taut string); a dry particle with three contacts in a plane is not held. A count of
/// bonds cannot tell these apart: in a wet packing a particle hanging on two or three
/// stretched bridges carries stress and belongs to the network.
pub fn held(own: &Mat3, count: usize) -> bool {
    if count == 0 {
        return false;
    }
    let e = own.symmetric_eigenvalues();
    let (lo, hi) = (e.min(), e.abs().max());
    hi > 0.0 && lo > 1e-9 * hi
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

    /// Rattlers: remove particles with fewer than `min_bonds` bonds, and, with
    /// `local_stability`, particles that their bonds cannot hold with the neighbours fixed
    /// (their own block `sum K` of the Hessian not positive definite, [`held`]); recount,
    /// repeat until none is removed. Returns `true` for removed slots.
    pub fn rattlers(&self, min_bonds: usize, local_stability: bool) -> Vec<bool> {
        let mut count = vec![0usize; self.n];
        let mut own = vec![Mat3::zeros(); self.n];
        let blocks: Vec<Mat3> = self.bonds.iter().map(Bond::block).collect();
        for (b, k) in self.bonds.iter().zip(&blocks) {
            for p in [b.i as usize, b.j as usize] {
                count[p] += 1;
                own[p] += k;
            }
        }
        let mut removed = vec![false; self.n];
        let mut alive = vec![true; self.bonds.len()];
        loop {
            let mut changed = false;
            for p in 0..self.n {
                if !removed[p]
                    && (count[p] < min_bonds || (local_stability && !held(&own[p], count[p])))
                {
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
                    for p in [b.i as usize, b.j as usize] {
                        count[p] -= 1;
                        own[p] -= blocks[e];
                    }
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
/// fixed, by slot, all particles included (no rattler removal; see [`crate::measure::linear::static_moduli`]).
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
