//! The generic force loop: forces, the contact stress tensor and contact counts.
//!
//! `evaluate::<L, DAMP, SHEAR, MEASURE>` is monomorphised per law and per option, so a dry
//! scene compiles without bridge bookkeeping, an undamped one without velocities, an
//! unsheared one without the streaming term, and a plain MD step without measurements.
//!
//! Measurements (SPEC §3.4), over pairs `i < j` (the full list counts each pair twice and
//! the sums are halved, which is exact):
//! * `W_ab = sum r_ij,a F_ij,b` — contact virial, symmetric since `F_ij || r_ij`;
//!   `sigma_xy = -W_xy / L^3` (paper Eq. 9), `P = tr(W) / (3 L^3)` (paper Eq. 10);
//! * `N_con`: pairs with `F_ij != 0` (bridged pairs apart included);
//!   `N_+` / `N_-`: pairs with `F_s > 0` / `F_s < 0`; bridge count; elastic energy.
//!
//! Reductions run over fixed chunks of [`CHUNK`] particles whose partial sums are added
//! in chunk order, so every result is bitwise identical for any number of threads.

use rayon::prelude::*;

use crate::law::ContactLaw;
use crate::neighbor::{NeighborList, CHUNK};
use crate::space::{LeBox, Vec3};

/// What one evaluation measured (contact part only, sums over pairs `i < j`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measure {
    /// Contact virial `W` as `[xx, yy, zz, xy, xz, yz]`.
    pub virial: [f64; 6],
    /// Elastic energy `sum k_n D^2 / 2`.
    pub energy: f64,
    pub n_con: u64,
    pub n_plus: u64,
    pub n_minus: u64,
    pub n_bridges: u64,
    /// Largest overlap `D` over pairs (negative when nothing touches).
    pub max_overlap: f64,
}

impl Measure {
    fn add(&mut self, o: &Measure) {
        for k in 0..6 {
            self.virial[k] += o.virial[k];
        }
        self.energy += o.energy;
        self.n_con += o.n_con;
        self.n_plus += o.n_plus;
        self.n_minus += o.n_minus;
        self.n_bridges += o.n_bridges;
        self.max_overlap = self.max_overlap.max(o.max_overlap);
    }

    fn halve(&mut self) {
        for w in &mut self.virial {
            *w *= 0.5;
        }
        self.energy *= 0.5;
        self.n_con /= 2;
        self.n_plus /= 2;
        self.n_minus /= 2;
        self.n_bridges /= 2;
    }

    /// Contact stress tensor component `sigma_xy = -W_xy / V` (paper Eq. 9).
    pub fn sigma_xy(&self, volume: f64) -> f64 {
        -self.virial[3] / volume
    }

    /// Contact pressure `P = (W_xx + W_yy + W_zz) / (3 V)` (paper Eq. 10).
    pub fn pressure(&self, volume: f64) -> f64 {
        (self.virial[0] + self.virial[1] + self.virial[2]) / (3.0 * volume)
    }

    /// Full contact stress tensor `sigma = -W / V` as `[xx, yy, zz, xy, xz, yz]`.
    pub fn stress(&self, volume: f64) -> [f64; 6] {
        self.virial.map(|w| -w / volume)
    }

    /// Coordination number `Z = 2 N_con / N`.
    pub fn z(&self, n: usize) -> f64 {
        2.0 * self.n_con as f64 / n as f64
    }
}

/// Read-only inputs of one evaluation.
pub struct Inputs<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub species: &'a [u8],
    pub bx: LeBox,
    pub nlist: &'a NeighborList,
}

/// Compute `force[i]` for every particle; wet laws write the pairs' new bridge flags into
/// `flags_out` (same layout as the list). Returns the measurements when `MEASURE`.
pub fn evaluate<L: ContactLaw, const DAMP: bool, const SHEAR: bool, const MEASURE: bool>(
    law: &L,
    inp: &Inputs,
    force: &mut [Vec3],
    flags_out: &mut [bool],
) -> Measure {
    let n = inp.pos.len();
    let nl = inp.nlist;
    let offsets = nl.offsets(&inp.bx);
    let flags_in: &[bool] = &nl.bridge;

    // split outputs into fixed chunks: particles [i0, i1) own entries [start[i0], start[i1])
    let nchunks = n.div_ceil(CHUNK);
    let mut work = Vec::with_capacity(nchunks);
    let mut f_rest = force;
    let mut b_rest = flags_out;
    for c in 0..nchunks {
        let (i0, i1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
        let (f_here, f_next) = f_rest.split_at_mut(i1 - i0);
        f_rest = f_next;
        let b_len = if L::WET {
            (nl.start[i1] - nl.start[i0]) as usize
        } else {
            0
        };
        let (b_here, b_next) = b_rest.split_at_mut(b_len);
        b_rest = b_next;
        work.push((i0, f_here, b_here));
    }

    let partial: Vec<Measure> = work
        .into_par_iter()
        .map(|(i0, f_chunk, b_chunk)| {
            let mut m = Measure {
                max_overlap: f64::NEG_INFINITY,
                ..Default::default()
            };
            let e_base = nl.start[i0] as usize;
            for (k, f_out) in f_chunk.iter_mut().enumerate() {
                let i = i0 + k;
                let xi = inp.pos[i];
                let si = inp.species[i] as usize;
                let mut fi = Vec3::zeros();
                for e in nl.start[i] as usize..nl.start[i + 1] as usize {
                    let j = nl.j[e] as usize;
                    let r = xi - inp.pos[j] - offsets[nl.img[e] as usize];
                    let r2 = r.norm_squared();
                    let c = law.coeffs(si, inp.species[j] as usize);
                    // generous early exit: the law itself decides at the range boundary
                    if r2 > c.range * c.range * (1.0 + 1e-9) {
                        if L::WET {
                            b_chunk[e - e_base] = false; // s > d_c: no bridge survives here
                        }
                        continue;
                    }
                    let rl = r2.sqrt();
                    let delta = c.sigma - rl;
                    let bridge_in = L::WET && flags_in[e];
                    let (f_s, bridge) = law.static_force(c, delta, bridge_in);
                    if L::WET {
                        b_chunk[e - e_base] = bridge;
                    }
                    let inv_r = 1.0 / rl;
                    let mut f = f_s;
                    if DAMP && delta >= 0.0 {
                        let du = inp.vel[i] - inp.vel[j];
                        let dv = if SHEAR {
                            inp.bx.lab_relative_velocity(du, r)
                        } else {
                            du
                        };
                        let v_n = dv.dot(&r) * inv_r;
                        f += law.damping_force(delta, v_n);
                    }
                    if MEASURE {
                        m.n_bridges += bridge as u64;
                        m.max_overlap = m.max_overlap.max(delta);
                    }
                    if f == 0.0 {
                        continue;
                    }
                    let fv = r * (f * inv_r);
                    fi += fv;
                    if MEASURE {
                        m.virial[0] += r.x * fv.x;
                        m.virial[1] += r.y * fv.y;
                        m.virial[2] += r.z * fv.z;
                        m.virial[3] += r.x * fv.y;
                        m.virial[4] += r.x * fv.z;
                        m.virial[5] += r.y * fv.z;
                        m.energy += law.elastic_energy(delta);
                        m.n_con += 1;
                        m.n_plus += (f_s > 0.0) as u64;
                        m.n_minus += (f_s < 0.0) as u64;
                    }
                }
                *f_out = fi;
            }
            m
        })
        .collect();

    let mut total = Measure {
        max_overlap: f64::NEG_INFINITY,
        ..Default::default()
    };
    if MEASURE {
        for p in &partial {
            total.add(p);
        }
        total.halve();
    }
    total
}
