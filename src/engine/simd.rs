//! Pass 1 of the force loop eight list entries at a time (AVX-512) or four (AVX2), for MD
//! steps; pass 2 (the gather) one 3-wide vector add per entry.
//!
//! The same computation as [`crate::engine::force`]'s scalar pass, lane by lane: the same
//! comparisons of the law (SPEC §2, `crate::engine::law`: `D >= 0`, `s <= d_c` with a bridge), the
//! same arithmetic in the same order, no fused multiply-adds, and per-particle sums added
//! in entry order after the lanes are computed. IEEE operations are correctly rounded in
//! a vector lane as in a scalar register, so the result is **bitwise identical** to the
//! scalar pass (tests/kernels.rs checks it on every variant). The law's definition lives
//! in `crate::engine::law`; this file restates its three cases on masks:
//!
//! * elastic `k_n D` for `D >= 0` (paper Eq. 5), minus `f0` when wet (Eq. 6, first case);
//! * a stretched bridge, `D < 0` with the flag set and `s <= d_c`:
//!   `-f0 / (1 + 1.05 sh + 2.5 sh^2)`, `sh = s sqrt(ell / V_b)` (Eqs. 6–7);
//! * zero otherwise, and the flag clears;
//! * damping `-xi_n v_n` for `D >= 0` (Eq. 3), `v_n` with the SLLOD image velocity.
//!
//! The entries of a work item are one stream, eight consecutive entries per step whatever
//! particles they belong to (a packing has about five per particle, so all lanes are live
//! but in a work item's last step). Gathers are the pass's main cost, so `pos[i]` (and
//! `vel[i]`) are not gathered when the eight entries' first particles lie within eight
//! consecutive ones (nearly always): those eight particles' 24 doubles are loaded and each
//! lane's picked by permutes. The offset gathers are skipped when all eight entries are in
//! the zero image. Forces leave in the list's layout (three interleaving permutes, three
//! full stores); each particle's sum is then added from them in entry order.
//!
//! The AVX2 pass (for CPUs without AVX-512) is the same stream four entries at a time:
//! masks are all-ones lanes instead of mask registers, and each entry's `x y z` rows are
//! loaded and transposed to lanes (four rows, seven shuffles) rather than gathered.
//!
//! Used only where it applies: a single species (one coefficient set), no measurement (the
//! measured evaluations are a small share of a run and keep the scalar pass), a CPU with
//! AVX-512 F/VL/BW/DQ or AVX2, detected at run time, and (by default, for AVX-512) at least
//! [`VECTOR_MIN_PARTICLES`] particles. Everything else runs the scalar pass.

use crate::engine::parallel::par::Rows;
use crate::engine::space::Vec3;

/// Which implementation of pass 1 a force evaluation uses. Every choice gives bitwise
/// identical results; only the speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The widest vector pass the CPU has where the system is large enough for it
    /// ([`Pass::auto_min_particles`]), else the scalar one.
    #[default]
    Auto,
    /// The widest vector pass the CPU has, at any size (for tests and timing).
    Vector,
    /// The four-lane (AVX2) pass wherever the CPU has it, also on a CPU with AVX-512 (for
    /// tests and timing).
    Avx2,
    /// Always the scalar pass.
    Scalar,
}

/// The implementations of passes 1 and 2 of an MD evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    Scalar,
    /// Four entries at a time (AVX2).
    Avx2,
    /// Eight entries at a time (AVX-512 F/VL/BW/DQ).
    Avx512,
}

impl Pass {
    /// Does this CPU run it?
    pub fn available(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Pass::Scalar => true,
                Pass::Avx2 => std::is_x86_feature_detected!("avx2"),
                Pass::Avx512 => {
                    std::is_x86_feature_detected!("avx512f")
                        && std::is_x86_feature_detected!("avx512vl")
                        && std::is_x86_feature_detected!("avx512bw")
                        && std::is_x86_feature_detected!("avx512dq")
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Pass::Scalar
        }
    }

    /// The widest pass this CPU runs.
    pub fn widest() -> Pass {
        [Pass::Avx512, Pass::Avx2]
            .into_iter()
            .find(|p| p.available())
            .unwrap_or(Pass::Scalar)
    }

    pub fn is_vector(self) -> bool {
        self != Pass::Scalar
    }

    /// Smallest system for which [`Kernel::Auto`] takes this pass where it is the widest.
    pub fn auto_min_particles(self) -> usize {
        match self {
            Pass::Avx512 => VECTOR_MIN_PARTICLES,
            Pass::Avx2 | Pass::Scalar => 0,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Pass::Scalar => "scalar",
            Pass::Avx2 => "avx2",
            Pass::Avx512 => "avx512",
        }
    }
}

/// Smallest system for which [`Kernel::Auto`] takes the AVX-512 pass. Below it the scalar
/// pass is as fast on the machines measured: its data-dependent branches repeat from step
/// to step and a small system's are learnt by the branch predictor (AVX-512 / scalar on
/// one thread: 0.99–1.00 at N = 1000, 1.2–1.5 at 3000, 1.3–1.7 at 1e4–1e5;
/// validation/PERFORMANCE.md, fourth round). The AVX2 pass is taken at every size: it was
/// faster than the scalar one from N = 256 up (sixth round there).
pub const VECTOR_MIN_PARTICLES: usize = 3000;

impl Kernel {
    /// Does this machine run a vector pass?
    pub fn vector_available() -> bool {
        Pass::widest().is_vector()
    }

    /// The pass an MD evaluation of `n` particles takes with this choice on this machine.
    /// (Measured evaluations and mixtures of two species always take the scalar pass.)
    pub fn pass(self, n: usize) -> Pass {
        let wanted = match self {
            Kernel::Auto if n >= Pass::widest().auto_min_particles() => Pass::widest(),
            Kernel::Auto | Kernel::Scalar => Pass::Scalar,
            Kernel::Vector => Pass::widest(),
            Kernel::Avx2 if Pass::Avx2.available() => Pass::Avx2,
            Kernel::Avx2 => Pass::Scalar,
        };
        if n <= MAX_VECTOR_PARTICLES {
            wanted
        } else {
            Pass::Scalar
        }
    }

    /// Does an MD evaluation of `n` particles take a vector pass with this choice?
    pub fn uses_vector(self, n: usize) -> bool {
        self.pass(n).is_vector()
    }

    /// The pass an MD evaluation of `n` particles runs on this machine, by name.
    pub fn effective_name(self, n: usize) -> &'static str {
        self.pass(n).name()
    }

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Vector => "vector",
            Kernel::Avx2 => "avx2",
            Kernel::Scalar => "scalar",
        }
    }
}

impl std::str::FromStr for Kernel {
    type Err = crate::engine::params::ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Kernel::Auto),
            "vector" => Ok(Kernel::Vector),
            "avx2" => Ok(Kernel::Avx2),
            "scalar" => Ok(Kernel::Scalar),
            o => Err(crate::engine::params::ParamError::new(
                "kernel",
                o,
                "one of \"auto\", \"vector\", \"avx2\", \"scalar\"",
            )),
        }
    }
}

/// Largest particle count the vector pass handles: it gathers `pos[j]` with 32-bit
/// element offsets `3 j`.
pub const MAX_VECTOR_PARTICLES: usize = (i32::MAX / 3) as usize;

/// The scalar constants of one evaluation of the vector pass (single species).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts {
    pub sigma: f64,
    pub range2_guard: f64,
    pub k_n: f64,
    /// `-xi_n`, as the scalar law multiplies it (`-xi_n * v_n`).
    pub neg_xi_n: f64,
    pub f0: f64,
    pub sh_scale: f64,
    pub d_c: f64,
    pub gammadot: f64,
}

/// The per-chunk slices of one call (as the scalar pass takes them).
pub(crate) struct Chunk<'a> {
    pub pos: Rows<'a, Vec3>,
    pub vel: Rows<'a, Vec3>,
    pub x_build: &'a [Vec3],
    pub start: &'a [u32],
    pub j: &'a [u32],
    pub img: &'a [u8],
    pub owner: &'a [u8],
    pub flags_in: &'a [bool],
    pub offsets: &'a [Vec3; 128],
    pub i0: usize,
    /// Particles whose positions and velocities the pass prefetches as it goes, one per
    /// four entries: those the next chunk's pass 1 reads first
    /// ([`crate::engine::neighbor::NeighborList::first_reads`]); indices below `pos.len()`.
    pub ahead: &'a [u32],
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{
    displacement_avx512, gather_avx2, gather_avx512, pair_pass_avx2, pair_pass_avx512,
    pair_pass_listed_avx2,
};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Chunk, Consts};
    use crate::engine::law::ContactLaw;
    use crate::engine::parallel::par::Rows;
    use crate::engine::space::Vec3;
    use std::arch::x86_64::*;

    /// Prefetch the lines of `pos[j]` and `vel[j]` (`pos_p`, `vel_p` the arrays' first
    /// `f64`) for `ahead[q]`, if there is one: the passes spread the next chunk's first
    /// reads over their own entries, a few at a time, so that they arrive from memory while
    /// the pass computes rather than queue up at once (N = 1e5 on one thread, 11–14 %
    /// faster; `validation/PERFORMANCE.md`, fourteenth round).
    ///
    /// # Safety
    /// Every index of `ahead` is below the arrays' length.
    #[inline(always)]
    unsafe fn prefetch_row(pos_p: *const f64, vel_p: *const f64, ahead: &[u32], q: usize) {
        if let Some(&j) = ahead.get(q) {
            let j3 = 3 * j as usize;
            _mm_prefetch::<_MM_HINT_T0>(pos_p.add(j3) as *const i8);
            _mm_prefetch::<_MM_HINT_T0>(vel_p.add(j3) as *const i8);
        }
    }

    /// The law's constants (SPEC §2) in every lane of a vector `V`, as both passes use them.
    #[derive(Clone, Copy)]
    struct Splat<V> {
        zero: V,
        one: V,
        range2: V,
        sigma: V,
        k_n: V,
        neg_xi: V,
        f0: V,
        neg_f0: V,
        sh_scale: V,
        d_c: V,
        c105: V,
        c25: V,
        gd: V,
        /// -0: its sign bit alone, to negate exactly by `xor`
        sign: V,
    }

    impl<V> Splat<V> {
        #[inline(always)]
        fn new(k: &Consts, splat: impl Fn(f64) -> V) -> Self {
            Splat {
                zero: splat(0.0),
                one: splat(1.0),
                range2: splat(k.range2_guard),
                sigma: splat(k.sigma),
                k_n: splat(k.k_n),
                neg_xi: splat(k.neg_xi_n),
                f0: splat(k.f0),
                neg_f0: splat(-k.f0),
                sh_scale: splat(k.sh_scale),
                d_c: splat(k.d_c),
                c105: splat(1.05),
                c25: splat(2.5),
                gd: splat(k.gammadot),
                sign: splat(-0.0),
            }
        }
    }

    /// Pass 1 over the particles `c.i0..c.i0 + f_chunk.len()`; outputs as the scalar
    /// `force::pair_pass` without measurements. Returns the largest squared displacement
    /// since the list's build and whether all were finite.
    ///
    /// The chunk's entries are one stream, eight consecutive entries per step whatever
    /// particles they belong to (a particle has about five), so every lane is live but in
    /// the last step: `pos[i]` and `pos[j]` gathered by the entries' first particle
    /// ([`crate::engine::neighbor::NeighborList::owner`]) and second; the law (SPEC §2) on the
    /// lanes within the range, zero force and a cleared flag on the others; the eight
    /// force vectors interleaved into `p_chunk`'s layout and stored whole. Then each
    /// particle's sum of its entries' forces, in entry order, from `p_chunk` (still in L1).
    ///
    /// # Safety
    /// The CPU must support AVX-512 F, VL, BW and DQ. `c.j` must hold indices below
    /// `c.pos.len() = c.vel.len()` (at most [`super::MAX_VECTOR_PARTICLES`]), and so must
    /// `c.ahead`, whose rows it prefetches ([`prefetch_row`]); `c.img` image
    /// codes, `c.owner` owners below `f_chunk.len()`, `c.start` entry offsets for these
    /// particles within `c.j`, `c.img`, `c.owner` and (wet) `c.flags_in`; `p_chunk` (and
    /// `b_chunk`, wet) start at entry `c.start[c.i0]` and hold the chunk's entries.
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub(crate) unsafe fn pair_pass_avx512<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
        k: &Consts,
        c: &Chunk,
        f_chunk: &mut [Vec3],
        b_chunk: &mut [bool],
        p_chunk: &mut [Vec3],
    ) -> (f64, bool) {
        let n = f_chunk.len();
        let (max_d2, finite) = displacement_avx512(c.pos.as_ptr().add(c.i0), c.x_build.as_ptr(), n);

        let e_base = c.start[c.i0] as usize;
        let m = p_chunk.len();
        let n_all = c.pos.len();
        let pos_p = c.pos.as_ptr() as *const f64;
        let vel_p = c.vel.as_ptr() as *const f64;
        let off_p = c.offsets.as_ptr() as *const f64;
        let j_p = (c.j.as_ptr() as *const i32).add(e_base);
        let img_p = (c.img.as_ptr() as *const i8).add(e_base);
        let own_p = (c.owner.as_ptr() as *const i8).add(e_base);
        let fl_in_p = (c.flags_in.as_ptr() as *const i8).wrapping_add(e_base);
        let pf_p = p_chunk.as_mut_ptr() as *mut f64;
        let fl_out_p = b_chunk.as_mut_ptr() as *mut i8;

        let Splat {
            zero,
            one,
            range2,
            sigma,
            k_n,
            neg_xi,
            f0,
            neg_f0,
            sh_scale,
            d_c,
            c105,
            c25,
            gd,
            sign,
        } = Splat::new(k, |x| _mm512_set1_pd(x));
        let three = _mm256_set1_epi32(3);
        let i0_3 = _mm256_set1_epi32(3 * c.i0 as i32);
        let img_mask = _mm256_set1_epi32(127);
        let img_zero = _mm256_set1_epi32(crate::engine::space::IMAGE_ZERO as i32);
        // (x0..x7, y0..y7, z0..z7) -> x0 y0 z0 x1 ... z7 in three vectors: two
        // two-source permutes each (index bit 3 picks the second source)
        let (t0, o0) = (
            _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10),
            _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7),
        );
        let (t1, o1) = (
            _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5),
            _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7),
        );
        let (t2, o2) = (
            _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0),
            _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15),
        );

        let mut e = 0;
        while e < m {
            // two of the next chunk's first reads per eight entries
            prefetch_row(pos_p, vel_p, c.ahead, e / 4);
            prefetch_row(pos_p, vel_p, c.ahead, e / 4 + 1);
            let lanes = (m - e).min(8);
            let live: __mmask8 = (0xFFu16 >> (8 - lanes)) as u8;
            let q8 = _mm_maskz_loadu_epi8(live as u16, own_p.add(e));
            let q = _mm256_cvtepu8_epi32(q8);
            let i3 = _mm256_add_epi32(_mm256_mullo_epi32(q, three), i0_3);
            let j3 = _mm256_mullo_epi32(_mm256_maskz_loadu_epi32(live, j_p.add(e)), three);
            let g = |base: *const f64, idx: __m256i, mask: __mmask8| {
                _mm512_mask_i32gather_pd::<8>(zero, mask, idx, base)
            };
            // the entries' first particles are a few consecutive ones: when they lie
            // within eight, load those eight (24 doubles) and pick each lane's from them,
            // instead of gathering
            let q_first = *own_p.add(e) as u8 as usize;
            let q_last = *own_p.add(e + lanes - 1) as u8 as usize;
            let window = q_last - q_first < 8 && c.i0 + q_first + 8 <= n_all;
            let i_at = 3 * (c.i0 + q_first);
            let pick_i = if window {
                let d =
                    _mm512_sub_epi64(_mm512_cvtepu8_epi64(q8), _mm512_set1_epi64(q_first as i64));
                _mm512_add_epi64(d, _mm512_add_epi64(d, d))
            } else {
                _mm512_setzero_si512()
            };
            // the first particles' vectors of `base` (positions or velocities)
            let of_i = |base: *const f64, mask: __mmask8| {
                if window {
                    rows(base.add(i_at), pick_i)
                } else {
                    (
                        g(base, i3, mask),
                        g(base.add(1), i3, mask),
                        g(base.add(2), i3, mask),
                    )
                }
            };
            let (xi, yi, zi) = of_i(pos_p, live);
            let rx = _mm512_sub_pd(xi, g(pos_p, j3, live));
            let ry = _mm512_sub_pd(yi, g(pos_p.add(1), j3, live));
            let rz = _mm512_sub_pd(zi, g(pos_p.add(2), j3, live));
            let im = _mm256_and_si256(
                _mm256_cvtepu8_epi32(_mm_maskz_loadu_epi8(live as u16, img_p.add(e))),
                img_mask,
            );
            // the zero image's offset is +0, and x - (+0) = x exactly: skip the offset
            // gathers when every entry is in the same image
            let moved = _mm256_mask_cmpneq_epi32_mask(live, im, img_zero);
            let (rx, ry, rz) = if moved == 0 {
                (rx, ry, rz)
            } else {
                let im3 = _mm256_mullo_epi32(im, three);
                (
                    _mm512_sub_pd(rx, g(off_p, im3, live)),
                    _mm512_sub_pd(ry, g(off_p.add(1), im3, live)),
                    _mm512_sub_pd(rz, g(off_p.add(2), im3, live)),
                )
            };
            let r2 = _mm512_add_pd(
                _mm512_add_pd(_mm512_mul_pd(rx, rx), _mm512_mul_pd(ry, ry)),
                _mm512_mul_pd(rz, rz),
            );
            // the scalar pass skips `r2 > guard` (zero force, flag cleared); NaN goes on
            // to the law, as there
            let in_range = _mm512_mask_cmp_pd_mask::<_CMP_NGT_UQ>(live, r2, range2);
            let rl = _mm512_sqrt_pd(r2);
            let delta = _mm512_sub_pd(sigma, rl);
            let touch = _mm512_mask_cmp_pd_mask::<_CMP_GE_OQ>(in_range, delta, zero);
            // static force (SPEC §2, crate::engine::law)
            let f_s = if L::WET {
                let flags = _mm_maskz_loadu_epi8(live as u16, fl_in_p.add(e));
                let bridged = _mm_mask_test_epi8_mask(in_range as u16, flags, flags) as u8;
                let s = _mm512_xor_pd(delta, sign); // -delta, exactly
                let within = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(bridged & !touch, s, d_c);
                let contact = _mm512_sub_pd(_mm512_mul_pd(k_n, delta), f0);
                // stretched bridges are rare in a packing: skip the division without one
                let tail = if within != 0 {
                    let sh = _mm512_mul_pd(s, sh_scale);
                    let den = _mm512_add_pd(
                        _mm512_add_pd(one, _mm512_mul_pd(c105, sh)),
                        _mm512_mul_pd(_mm512_mul_pd(c25, sh), sh),
                    );
                    _mm512_maskz_div_pd(within, neg_f0, den)
                } else {
                    zero
                };
                // the new flags: a contact, or a bridge still within d_c
                let keep = touch | within;
                _mm_mask_storeu_epi8(
                    fl_out_p.add(e),
                    live as u16,
                    _mm_maskz_set1_epi8(keep as u16, 1),
                );
                _mm512_mask_blend_pd(touch, tail, contact)
            } else {
                _mm512_maskz_mul_pd(touch, k_n, delta)
            };
            let inv_r = _mm512_div_pd(one, rl);
            let f = if DAMP && touch != 0 {
                // lanes out of contact are masked off below
                let (vix, viy, viz) = of_i(vel_p, touch);
                let mut dux = _mm512_sub_pd(vix, g(vel_p, j3, touch));
                if SHEAR {
                    dux = _mm512_add_pd(dux, _mm512_mul_pd(gd, ry));
                }
                let duy = _mm512_sub_pd(viy, g(vel_p.add(1), j3, touch));
                let duz = _mm512_sub_pd(viz, g(vel_p.add(2), j3, touch));
                let dot = _mm512_add_pd(
                    _mm512_add_pd(_mm512_mul_pd(dux, rx), _mm512_mul_pd(duy, ry)),
                    _mm512_mul_pd(duz, rz),
                );
                let v_n = _mm512_mul_pd(dot, inv_r);
                _mm512_mask_add_pd(f_s, touch, f_s, _mm512_mul_pd(neg_xi, v_n))
            } else {
                f_s
            };
            // beyond the range the scalar pass stores +0 (a product here could be -0)
            let scale = _mm512_mul_pd(f, inv_r);
            let fx = _mm512_maskz_mul_pd(in_range, rx, scale);
            let fy = _mm512_maskz_mul_pd(in_range, ry, scale);
            let fz = _mm512_maskz_mul_pd(in_range, rz, scale);
            let out = |ti: __m512i, oi: __m512i| {
                _mm512_permutex2var_pd(_mm512_permutex2var_pd(fx, ti, fy), oi, fz)
            };
            let pz = pf_p.add(3 * e);
            if lanes == 8 {
                _mm512_storeu_pd(pz, out(t0, o0));
                _mm512_storeu_pd(pz.add(8), out(t1, o1));
                _mm512_storeu_pd(pz.add(16), out(t2, o2));
            } else {
                let words = 0xFF_FFFFu32 >> (24 - 3 * lanes);
                _mm512_mask_storeu_pd(pz, words as u8, out(t0, o0));
                _mm512_mask_storeu_pd(pz.add(8), (words >> 8) as u8, out(t1, o1));
                _mm512_mask_storeu_pd(pz.add(16), (words >> 16) as u8, out(t2, o2));
            }
            e += lanes;
        }

        // each particle's sum, in entry order as the scalar pass adds them; up to eight
        // entries branch-free, padded with +0 (the running sum starts at +0, so it is
        // never -0 and adding +0 leaves its bits unchanged)
        let pf = p_chunk.as_ptr() as *const f64;
        for q in 0..n {
            let i = c.i0 + q;
            let (e0, e1) = (
                *c.start.get_unchecked(i) as usize - e_base,
                *c.start.get_unchecked(i + 1) as usize - e_base,
            );
            let len = e1 - e0;
            let mut acc = _mm256_setzero_pd();
            if len <= 8 {
                for l in 0..8 {
                    let m = ((l < len) as u8) * 0b111;
                    acc = _mm256_add_pd(acc, _mm256_maskz_loadu_pd(m, pf.add(3 * (e0 + l))));
                }
            } else {
                for e in e0..e1 {
                    acc = _mm256_add_pd(acc, _mm256_maskz_loadu_pd(0b111, pf.add(3 * e)));
                }
            }
            // the three components straight into f_chunk[q] (Vec3 is three f64)
            _mm256_mask_storeu_pd(f_chunk.as_mut_ptr().add(q).cast::<f64>(), 0b111, acc);
        }
        (max_d2, finite)
    }

    /// The largest `|x_k - x_build,k|^2` over `n` particles, eight at a time (the order of
    /// a max over finite values does not change it; a non-finite one is reported as such),
    /// each as `Vec3::norm_squared` computes it; and whether all were finite.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F and DQ; `x` and `x_build` must point to `n` vectors
    /// each, which no thread writes meanwhile.
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub(crate) unsafe fn displacement_avx512(
        x: *const Vec3,
        x_build: *const Vec3,
        n: usize,
    ) -> (f64, bool) {
        let (x_p, xb_p) = (x as *const f64, x_build as *const f64);
        let (mut max_d2, mut finite) = (0.0f64, true);
        let every3 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 18, 21);
        let mut vmax = _mm512_setzero_pd();
        let mut q = 0;
        while q + 8 <= n {
            let d = |k: usize| {
                _mm512_sub_pd(
                    _mm512_loadu_pd(x_p.add(3 * q + k)),
                    _mm512_loadu_pd(xb_p.add(3 * q + k)),
                )
            };
            let (dx, dy, dz) = pick3(d(0), d(8), d(16), every3);
            // as Vec3::norm_squared: (x^2 + y^2) + z^2
            let d2 = _mm512_add_pd(
                _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                _mm512_mul_pd(dz, dz),
            );
            // finite: d2 - d2 is 0 exactly, NaN for an infinity or a NaN
            finite &= _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(_mm512_sub_pd(d2, d2), _mm512_setzero_pd())
                == 0xFF;
            vmax = _mm512_max_pd(vmax, d2);
            q += 8;
        }
        max_d2 = max_d2.max(_mm512_reduce_max_pd(vmax));
        for q in q..n {
            let d2 = (*x.add(q) - *x_build.add(q)).norm_squared();
            finite &= d2.is_finite();
            max_d2 = max_d2.max(d2);
        }
        (max_d2, finite)
    }

    /// From eight consecutive particles' vectors at `p` (24 doubles, `x y z x y z ...`),
    /// each lane's `x`, `y` and `z` of the particle `d` where `pick = 3 d` (0 <= d < 8).
    #[inline(always)]
    unsafe fn rows(p: *const f64, pick: __m512i) -> (__m512d, __m512d, __m512d) {
        pick3(
            _mm512_loadu_pd(p),
            _mm512_loadu_pd(p.add(8)),
            _mm512_loadu_pd(p.add(16)),
            pick,
        )
    }

    /// [`rows`] on 24 doubles already in `a`, `b`, `c`.
    #[inline(always)]
    unsafe fn pick3(
        a: __m512d,
        b: __m512d,
        c: __m512d,
        pick: __m512i,
    ) -> (__m512d, __m512d, __m512d) {
        let one = _mm512_set1_epi64(1);
        let sixteen = _mm512_set1_epi64(16);
        let at = |k: __m512i| {
            // doubles 0..16 by a two-source permute (low four bits), 16..24 from `c`
            // (low three bits: k - 16)
            let lo = _mm512_permutex2var_pd(a, k, b);
            let hi = _mm512_permutexvar_pd(k, c);
            _mm512_mask_blend_pd(_mm512_cmpge_epi64_mask(k, sixteen), lo, hi)
        };
        let ky = _mm512_add_epi64(pick, one);
        let kz = _mm512_add_epi64(ky, one);
        (at(pick), at(ky), at(kz))
    }

    /// Pass 2 (`force::gather_pass`) with one 3-wide vector load and add per entry: for
    /// each particle, `f -= sum of its entries' pair forces` in the transposed index's order.
    /// Up to eight entries are summed branch-free, the missing lanes masked to +0 (the sum
    /// starts at +0, so padding leaves its bits unchanged), as in the scalar gather.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F and VL; `rs` (one more than `f_chunk`) must be
    /// offsets into `rentry`, whose values must be below `pair_f.len()`, and no thread may
    /// write those pair forces during the pass.
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub(crate) unsafe fn gather_avx512(
        rs: &[u32],
        rentry: &[u32],
        pair_f: Rows<Vec3>,
        f_chunk: &mut [Vec3],
    ) {
        gather_rows(
            rs,
            rentry,
            pair_f,
            f_chunk,
            |p, on| _mm256_maskz_loadu_pd((on as u8) * 0b111, p),
            |p, v| _mm256_mask_storeu_pd(p, 0b111, v),
        )
    }

    /// The body of both vector gathers: `load(p, on)` is the three doubles at `p` in lanes
    /// 0–2 (+0 in lane 3), or +0 in every lane without reading `p` when `!on`; `store(p, v)`
    /// writes lanes 0–2 of `v` to `p`.
    ///
    /// # Safety
    /// As [`gather_avx512`]; `load` and `store` must be instructions the CPU has.
    #[inline(always)]
    unsafe fn gather_rows(
        rs: &[u32],
        rentry: &[u32],
        pair_f: Rows<Vec3>,
        f_chunk: &mut [Vec3],
        load: impl Fn(*const f64, bool) -> __m256d,
        store: impl Fn(*mut f64, __m256d),
    ) {
        let pf = pair_f.as_ptr() as *const f64;
        let re = rentry.as_ptr();
        for (k, f) in f_chunk.iter_mut().enumerate() {
            let (a, b) = (
                *rs.get_unchecked(k) as usize,
                *rs.get_unchecked(k + 1) as usize,
            );
            let mut acc = _mm256_setzero_pd();
            if b - a <= 8 && a + 8 <= rentry.len() {
                for l in 0..8 {
                    // lanes past the particle's entries read another particle's index (a
                    // valid one) and load nothing
                    let e = *re.add(a + l) as usize;
                    acc = _mm256_add_pd(acc, load(pf.add(3 * e), a + l < b));
                }
            } else {
                for q in a..b {
                    acc = _mm256_add_pd(acc, load(pf.add(3 * *re.add(q) as usize), true));
                }
            }
            let fp = (f as *mut Vec3).cast::<f64>();
            store(fp, _mm256_sub_pd(load(fp, true), acc));
        }
    }

    /// Where the first particle and the committed flag of each entry of a [`Stream`] come
    /// from.
    trait Firsts {
        /// `3 i`, the element offset of entry `e`'s first particle `i`.
        ///
        /// # Safety
        /// `e` is an entry of the stream.
        unsafe fn i3(&self, e: usize) -> usize;
        /// Entry `e`'s committed bridge flag (wet laws only).
        ///
        /// # Safety
        /// As [`Firsts::i3`].
        unsafe fn flag(&self, e: usize) -> bool;
    }

    /// A chunk's entries: first particles by owner from the chunk's first (the list's
    /// `owner`), flags beside the entries.
    struct Owned {
        i0: usize,
        own_p: *const u8,
        fl_in_p: *const bool,
    }

    impl Firsts for Owned {
        #[inline(always)]
        unsafe fn i3(&self, e: usize) -> usize {
            3 * (self.i0 + *self.own_p.add(e) as usize)
        }
        #[inline(always)]
        unsafe fn flag(&self, e: usize) -> bool {
            *self.fl_in_p.add(e)
        }
    }

    /// Entries picked from the list: first particles by index, flags beside the entries.
    struct Listed {
        i_p: *const u32,
        fl_in_p: *const bool,
    }

    impl Firsts for Listed {
        #[inline(always)]
        unsafe fn i3(&self, e: usize) -> usize {
            3 * *self.i_p.add(e) as usize
        }
        #[inline(always)]
        unsafe fn flag(&self, e: usize) -> bool {
            *self.fl_in_p.add(e)
        }
    }

    /// A stream of entries for `block4!`: where their particles, image codes and flags
    /// are read and their forces and new flags written (entry `e` at `pf_p + 3 e` and
    /// `fl_out_p + e`).
    struct Stream<F> {
        firsts: F,
        pos_p: *const f64,
        vel_p: *const f64,
        off_p: *const f64,
        j_p: *const u32,
        img_p: *const u8,
        pf_p: *mut f64,
        fl_out_p: *mut bool,
    }

    /// The `lanes` (1 to 4) entries of the [`Stream`] `s` from `e`: the law on the lanes
    /// within the range, zero force and a cleared flag on the others; the four force
    /// vectors back to rows and stored. A macro, expanded in each AVX2 pass (whose
    /// `L`, `DAMP` and `SHEAR` it takes), so that its closures and intrinsics are compiled
    /// with the pass's AVX2 (a function would not inline them) and a full block's copy
    /// (`lanes = 4`) has none of the tail's work. To be used in `unsafe` code: `e..e +
    /// lanes` must be entries of `s`, whose pointers are valid for them (particles, image
    /// codes below 125, flags when wet).
    macro_rules! block4 {
        ($sp:expr, $s:expr, $e:expr, $lanes:expr) => {{
        let (sp, s, e, lanes): (&Splat<__m256d>, _, usize, usize) = ($sp, $s, $e, $lanes);
        let Splat {
            zero,
            one,
            range2,
            sigma,
            k_n,
            neg_xi,
            f0,
            neg_f0,
            sh_scale,
            d_c,
            c105,
            c25,
            gd,
            sign,
        } = *sp;
        let lane = _mm256_setr_epi64x(0, 1, 2, 3);
        // the four lanes' rows of `base` at element offsets `at` (3 k for vector k)
        let lanes_of = |base: *const f64, at: [usize; 4]| {
            transpose(
                load3(base.add(at[0])),
                load3(base.add(at[1])),
                load3(base.add(at[2])),
                load3(base.add(at[3])),
            )
        };
        let bit = |v: __m256d| _mm256_movemask_pd(v);
        let full = lanes == 4;
        // lanes past the stream's last entry repeat it (their results are not stored)
        let el = |l: usize| e + l.min(lanes - 1);
        let i3 = [0, 1, 2, 3].map(|l| s.firsts.i3(el(l)));
        let j3 = [0, 1, 2, 3].map(|l| 3 * *s.j_p.add(el(l)) as usize);
        // four image codes as one word, byte l for lane l
        let im = if full {
            u32::from_le_bytes(s.img_p.add(e).cast::<[u8; 4]>().read_unaligned())
        } else {
            u32::from_le_bytes([0, 1, 2, 3].map(|l| *s.img_p.add(el(l))))
        } & 0x7F7F_7F7F;
        let live = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(lanes as i64), lane));
        let (xi, yi, zi) = lanes_of(s.pos_p, i3);
        let (xj, yj, zj) = lanes_of(s.pos_p, j3);
        let (rx, ry, rz) = (
            _mm256_sub_pd(xi, xj),
            _mm256_sub_pd(yi, yj),
            _mm256_sub_pd(zi, zj),
        );
        // the zero image's offset is +0, and x - (+0) = x exactly: skip the offsets when
        // every entry is in it
        let (rx, ry, rz) = if im == u32::from_le_bytes([crate::engine::space::IMAGE_ZERO; 4]) {
            (rx, ry, rz)
        } else {
            let (ox, oy, oz) = lanes_of(s.off_p, im.to_le_bytes().map(|q| 3 * q as usize));
            (
                _mm256_sub_pd(rx, ox),
                _mm256_sub_pd(ry, oy),
                _mm256_sub_pd(rz, oz),
            )
        };
        let r2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry)),
            _mm256_mul_pd(rz, rz),
        );
        // the scalar pass skips `r2 > guard` (zero force, flag cleared); NaN goes on to
        // the law, as there
        let in_range = _mm256_and_pd(live, _mm256_cmp_pd::<_CMP_NGT_UQ>(r2, range2));
        let rl = _mm256_sqrt_pd(r2);
        let delta = _mm256_sub_pd(sigma, rl);
        let touch = _mm256_and_pd(in_range, _mm256_cmp_pd::<_CMP_GE_OQ>(delta, zero));
        // static force (SPEC §2, crate::engine::law)
        let f_s = if L::WET {
            let flag = |l: usize| -(s.firsts.flag(el(l)) as i64);
            let flags = _mm256_castsi256_pd(_mm256_setr_epi64x(flag(0), flag(1), flag(2), flag(3)));
            let bridged = _mm256_and_pd(in_range, flags);
            let sep = _mm256_xor_pd(delta, sign); // -delta, exactly
            let within = _mm256_andnot_pd(
                touch,
                _mm256_and_pd(bridged, _mm256_cmp_pd::<_CMP_LE_OQ>(sep, d_c)),
            );
            let contact = _mm256_sub_pd(_mm256_mul_pd(k_n, delta), f0);
            // stretched bridges are rare in a packing: skip the division without one
            let tail = if bit(within) != 0 {
                let sh = _mm256_mul_pd(sep, sh_scale);
                let den = _mm256_add_pd(
                    _mm256_add_pd(one, _mm256_mul_pd(c105, sh)),
                    _mm256_mul_pd(_mm256_mul_pd(c25, sh), sh),
                );
                _mm256_and_pd(within, _mm256_div_pd(neg_f0, den))
            } else {
                zero
            };
            // the new flags: a contact, or a bridge still within d_c
            let keep = bit(_mm256_or_pd(touch, within)) as usize;
            if full {
                s.fl_out_p.add(e).cast::<[u8; 4]>().write_unaligned(FLAG_BYTES[keep]);
            } else {
                for l in 0..lanes {
                    *s.fl_out_p.add(e + l) = (keep >> l) & 1 != 0;
                }
            }
            _mm256_blendv_pd(tail, contact, touch)
        } else {
            _mm256_and_pd(touch, _mm256_mul_pd(k_n, delta))
        };
        let inv_r = _mm256_div_pd(one, rl);
        let f = if DAMP && bit(touch) != 0 {
            // lanes out of contact are blended away below
            let (vix, viy, viz) = lanes_of(s.vel_p, i3);
            let (vjx, vjy, vjz) = lanes_of(s.vel_p, j3);
            let mut dux = _mm256_sub_pd(vix, vjx);
            if SHEAR {
                dux = _mm256_add_pd(dux, _mm256_mul_pd(gd, ry));
            }
            let duy = _mm256_sub_pd(viy, vjy);
            let duz = _mm256_sub_pd(viz, vjz);
            let dot = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dux, rx), _mm256_mul_pd(duy, ry)),
                _mm256_mul_pd(duz, rz),
            );
            let v_n = _mm256_mul_pd(dot, inv_r);
            _mm256_blendv_pd(f_s, _mm256_add_pd(f_s, _mm256_mul_pd(neg_xi, v_n)), touch)
        } else {
            f_s
        };
        // beyond the range the scalar pass stores +0 (a product here could be -0)
        let scale = _mm256_mul_pd(f, inv_r);
        let fx = _mm256_and_pd(in_range, _mm256_mul_pd(rx, scale));
        let fy = _mm256_and_pd(in_range, _mm256_mul_pd(ry, scale));
        let fz = _mm256_and_pd(in_range, _mm256_mul_pd(rz, scale));
        // back to rows, one per entry
        let rows = untranspose(fx, fy, fz);
        let pz = s.pf_p.add(3 * e);
        if full {
            // each full store's fourth double is overwritten by the next row's
            _mm256_storeu_pd(pz, rows[0]);
            _mm256_storeu_pd(pz.add(3), rows[1]);
            _mm256_storeu_pd(pz.add(6), rows[2]);
            store3(pz.add(9), rows[3]);
        } else {
            for (l, &r) in rows.iter().enumerate().take(lanes) {
                store3(pz.add(3 * l), r);
            }
        }
        }};
    }

    /// Pass 1's arithmetic (AVX2, `block4!`) on entries picked from the list, each with
    /// its own first particle: entry `k` is `i[k] -> j[k]` in image `img[k]` with the
    /// committed flag `flags_in[k]`; its force to `pf[k]` and its new flag to `fl_out[k]`.
    /// The same bits as the pass over the entries' chunks (the lanes' arithmetic is the
    /// same); no sums. For the entries a halo's worker computes again
    /// ([`crate::engine::parallel::halo::Halo`]).
    ///
    /// # Safety
    /// The CPU must support AVX2. `i` and `j` index rows of `pos` and `vel`, none
    /// written during the pass; `img` holds image codes
    /// below 125; `i`, `j`, `img`, `pf` and (wet) `flags_in`, `fl_out` have the same
    /// length.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn pair_pass_listed_avx2<
        L: ContactLaw,
        const DAMP: bool,
        const SHEAR: bool,
    >(
        k: &Consts,
        pos: Rows<Vec3>,
        vel: Rows<Vec3>,
        offsets: &[Vec3; 128],
        i: &[u32],
        j: &[u32],
        img: &[u8],
        flags_in: &[bool],
        pf: &mut [Vec3],
        fl_out: &mut [bool],
    ) {
        let m = pf.len();
        debug_assert!(i.len() == m && j.len() == m && img.len() == m);
        debug_assert!(!L::WET || (flags_in.len() == m && fl_out.len() == m));
        let s = Stream {
            firsts: Listed {
                i_p: i.as_ptr(),
                fl_in_p: flags_in.as_ptr(),
            },
            pos_p: pos.as_ptr() as *const f64,
            vel_p: vel.as_ptr() as *const f64,
            off_p: offsets.as_ptr() as *const f64,
            j_p: j.as_ptr(),
            img_p: img.as_ptr(),
            pf_p: pf.as_mut_ptr() as *mut f64,
            fl_out_p: fl_out.as_mut_ptr(),
        };
        let sp = Splat::new(k, |x| _mm256_set1_pd(x));
        let mut e = 0;
        while e + 4 <= m {
            block4!(&sp, &s, e, 4);
            e += 4;
        }
        if e < m {
            block4!(&sp, &s, e, m - e);
        }
    }

    /// Pass 1 as [`pair_pass_avx512`], four entries at a time with AVX2 (for CPUs without
    /// AVX-512): the same lanes, comparisons and arithmetic in the same order, so the same
    /// bits. AVX2 has no mask registers and no compress: masks are all-ones / all-zero
    /// lanes, forces beyond the range are cleared by an `and`, and the four entries'
    /// vectors are loaded as rows (`x y z`, three doubles each) and transposed to lanes,
    /// cheaper than AVX2's gathers on the machines measured.
    ///
    /// # Safety
    /// The CPU must support AVX2; otherwise as [`pair_pass_avx512`].
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn pair_pass_avx2<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
        k: &Consts,
        c: &Chunk,
        f_chunk: &mut [Vec3],
        b_chunk: &mut [bool],
        p_chunk: &mut [Vec3],
    ) -> (f64, bool) {
        let n = f_chunk.len();
        // SAFETY (of the slice): these particles are not written during the pass (the
        // caller's guarantee)
        let own = std::slice::from_raw_parts(c.pos.as_ptr().add(c.i0), n);
        let (max_d2, finite) = crate::engine::neighbor::displacement(own, c.x_build);

        let e_base = c.start[c.i0] as usize;
        let m = p_chunk.len();
        let s = Stream {
            firsts: Owned {
                i0: c.i0,
                own_p: c.owner.as_ptr().add(e_base),
                fl_in_p: c.flags_in.as_ptr().wrapping_add(e_base),
            },
            pos_p: c.pos.as_ptr() as *const f64,
            vel_p: c.vel.as_ptr() as *const f64,
            off_p: c.offsets.as_ptr() as *const f64,
            j_p: c.j.as_ptr().add(e_base),
            img_p: c.img.as_ptr().add(e_base),
            pf_p: p_chunk.as_mut_ptr() as *mut f64,
            fl_out_p: b_chunk.as_mut_ptr(),
        };
        let sp = Splat::new(k, |x| _mm256_set1_pd(x));
        let mut e = 0;
        while e + 4 <= m {
            // one of the next chunk's first reads per four entries
            prefetch_row(s.pos_p, s.vel_p, c.ahead, e / 4);
            block4!(&sp, &s, e, 4);
            e += 4;
        }
        if e < m {
            block4!(&sp, &s, e, m - e);
        }

        // each particle's sum, in entry order as the scalar pass adds them; up to eight
        // entries branch-free, padded with +0 (the running sum starts at +0, so it is
        // never -0 and adding +0 leaves its bits unchanged)
        let pf = p_chunk.as_ptr() as *const f64;
        for q in 0..n {
            let i = c.i0 + q;
            let (e0, e1) = (
                *c.start.get_unchecked(i) as usize - e_base,
                *c.start.get_unchecked(i + 1) as usize - e_base,
            );
            let len = e1 - e0;
            let mut acc = _mm256_setzero_pd();
            if len <= 8 {
                for l in 0..8 {
                    let row = masked3(pf.wrapping_add(3 * (e0 + l)), l < len);
                    acc = _mm256_add_pd(acc, row);
                }
            } else {
                for e in e0..e1 {
                    acc = _mm256_add_pd(acc, load3(pf.add(3 * e)));
                }
            }
            store3(f_chunk.as_mut_ptr().add(q).cast::<f64>(), acc);
        }
        (max_d2, finite)
    }

    /// Pass 2 as [`gather_avx512`], with AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2; otherwise as [`gather_avx512`].
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn gather_avx2(
        rs: &[u32],
        rentry: &[u32],
        pair_f: Rows<Vec3>,
        f_chunk: &mut [Vec3],
    ) {
        gather_rows(
            rs,
            rentry,
            pair_f,
            f_chunk,
            |p, on| masked3(p, on),
            |p, v| store3(p, v),
        )
    }

    /// The four flags (as bytes) of each four-bit mask, bit l for flag l.
    const FLAG_BYTES: [[u8; 4]; 16] = {
        let mut t = [[0u8; 4]; 16];
        let mut k = 0;
        while k < 16 {
            let mut l = 0;
            while l < 4 {
                t[k][l] = ((k >> l) & 1) as u8;
                l += 1;
            }
            k += 1;
        }
        t
    };

    /// The three doubles at `p` as `(x, y, z, +0)`.
    #[inline(always)]
    unsafe fn load3(p: *const f64) -> __m256d {
        _mm256_maskload_pd(p, _mm256_setr_epi64x(-1, -1, -1, 0))
    }

    /// [`load3`] if `on`, else `+0` in every lane (nothing read: `p` need not be valid).
    #[inline(always)]
    unsafe fn masked3(p: *const f64, on: bool) -> __m256d {
        let m = -(on as i64);
        _mm256_maskload_pd(p, _mm256_setr_epi64x(m, m, m, 0))
    }

    /// The first three lanes of `v` to `p`.
    #[inline(always)]
    unsafe fn store3(p: *mut f64, v: __m256d) {
        _mm_storeu_pd(p, _mm256_castpd256_pd128(v));
        _mm_store_sd(p.add(2), _mm256_extractf128_pd::<1>(v));
    }

    /// Four rows `(x, y, z, _)` to the lanes `(x0..x3)`, `(y0..y3)`, `(z0..z3)`.
    #[inline(always)]
    unsafe fn transpose(
        r0: __m256d,
        r1: __m256d,
        r2: __m256d,
        r3: __m256d,
    ) -> (__m256d, __m256d, __m256d) {
        let t0 = _mm256_unpacklo_pd(r0, r1); // x0 x1 z0 z1
        let t1 = _mm256_unpackhi_pd(r0, r1); // y0 y1 _ _
        let t2 = _mm256_unpacklo_pd(r2, r3); // x2 x3 z2 z3
        let t3 = _mm256_unpackhi_pd(r2, r3); // y2 y3 _ _
        (
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
        )
    }

    /// Lanes `(x0..x3)`, `(y0..y3)`, `(z0..z3)` to four rows `(x, y, z, +0)`.
    #[inline(always)]
    unsafe fn untranspose(x: __m256d, y: __m256d, z: __m256d) -> [__m256d; 4] {
        let zero = _mm256_setzero_pd();
        let t0 = _mm256_unpacklo_pd(x, y); // x0 y0 x2 y2
        let t1 = _mm256_unpackhi_pd(x, y); // x1 y1 x3 y3
        let t2 = _mm256_unpacklo_pd(z, zero); // z0 0 z2 0
        let t3 = _mm256_unpackhi_pd(z, zero); // z1 0 z3 0
        [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_choice_by_size_and_name() {
        let widest = Pass::widest();
        assert_eq!(Kernel::Vector.pass(8), widest);
        assert!(widest.available() && Pass::Scalar.available());
        if Pass::Avx512.available() {
            assert_eq!(widest, Pass::Avx512);
            assert!(Pass::Avx2.available(), "AVX-512 CPUs have AVX2");
        }
        // auto: the widest pass from its threshold, scalar below it
        for n in [1, VECTOR_MIN_PARTICLES - 1, VECTOR_MIN_PARTICLES, 100_000] {
            let want = if n >= widest.auto_min_particles() {
                widest
            } else {
                Pass::Scalar
            };
            assert_eq!(Kernel::Auto.pass(n), want, "auto at n = {n}");
            assert_eq!(Kernel::Auto.effective_name(n), want.name());
        }
        assert_eq!(Pass::Avx512.auto_min_particles(), VECTOR_MIN_PARTICLES);
        assert_eq!(Pass::Avx2.auto_min_particles(), 0);
        let avx2 = if Pass::Avx2.available() {
            Pass::Avx2
        } else {
            Pass::Scalar
        };
        assert_eq!(Kernel::Avx2.pass(8), avx2);
        assert!(!Kernel::Scalar.uses_vector(100_000));
        for k in [Kernel::Auto, Kernel::Vector, Kernel::Avx2] {
            assert!(!k.uses_vector(MAX_VECTOR_PARTICLES + 1));
        }
        for k in [Kernel::Auto, Kernel::Vector, Kernel::Avx2, Kernel::Scalar] {
            assert_eq!(k.name().parse::<Kernel>().unwrap(), k);
        }
        let err = "avx".parse::<Kernel>().unwrap_err().to_string();
        assert!(
            err.contains("kernel") && err.contains("\"scalar\""),
            "{err}"
        );
    }
}
