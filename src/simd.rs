//! Pass 1 of the force loop eight list entries at a time (AVX-512), for MD steps.
//!
//! The same computation as [`crate::force`]'s scalar pass, lane by lane: the same
//! comparisons of the law (SPEC §2, `crate::law`: `D >= 0`, `s <= d_c` with a bridge), the
//! same arithmetic in the same order, no fused multiply-adds, and per-particle sums added
//! in entry order after the lanes are computed. IEEE operations are correctly rounded in
//! a vector lane as in a scalar register, so the result is **bitwise identical** to the
//! scalar pass (tests/kernels.rs checks it on every variant). The law's definition lives
//! in `crate::law`; this file restates its three cases on masks:
//!
//! * elastic `k_n D` for `D >= 0` (paper Eq. 5), minus `f0` when wet (Eq. 6, first case);
//! * a stretched bridge, `D < 0` with the flag set and `s <= d_c`:
//!   `-f0 / (1 + 1.05 sh + 2.5 sh^2)`, `sh = s sqrt(ell / V_b)` (Eqs. 6–7);
//! * zero otherwise, and the flag clears;
//! * damping `-xi_n v_n` for `D >= 0` (Eq. 3), `v_n` with the SLLOD image velocity.
//!
//! Used only where it applies: a single species (one coefficient set), no measurement (the
//! measured evaluations are a small share of a run and keep the scalar pass), a CPU with
//! AVX-512 F/VL/BW/DQ, detected at run time, and (by default) at least
//! [`VECTOR_MIN_PARTICLES`] particles. Everything else runs the scalar pass.

use crate::space::Vec3;

/// Which implementation of pass 1 a force evaluation uses. Every choice gives bitwise
/// identical results; only the speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The vector pass where the CPU has it and the system has at least
    /// [`VECTOR_MIN_PARTICLES`] particles, else the scalar one.
    #[default]
    Auto,
    /// The vector pass wherever the CPU has it (for tests and timing at any size).
    Vector,
    /// Always the scalar pass.
    Scalar,
}

/// Smallest system for which [`Kernel::Auto`] takes the vector pass. Below it the scalar
/// pass is faster on the machines measured: its data-dependent branches repeat from step
/// to step and a small system's are learnt by the branch predictor (N = 1000: scalar
/// 3.4e7, vector 2.3e7 atom-steps/s dry; N = 3000 about equal; N = 1e5 vector 1.1–1.25x;
/// validation/PERFORMANCE.md).
pub const VECTOR_MIN_PARTICLES: usize = 3000;

impl Kernel {
    /// Does this machine run the vector pass?
    pub fn vector_available() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512vl")
                && std::is_x86_feature_detected!("avx512bw")
                && std::is_x86_feature_detected!("avx512dq")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// Does an MD evaluation of `n` particles take the vector pass with this choice?
    /// (Measured evaluations and mixtures of two species always take the scalar pass.)
    pub fn uses_vector(self, n: usize) -> bool {
        let wanted = match self {
            Kernel::Auto => n >= VECTOR_MIN_PARTICLES,
            Kernel::Vector => true,
            Kernel::Scalar => false,
        };
        wanted && n <= MAX_VECTOR_PARTICLES && Kernel::vector_available()
    }

    /// The pass an MD evaluation of `n` particles runs on this machine, by name.
    pub fn effective_name(self, n: usize) -> &'static str {
        if self.uses_vector(n) {
            "avx512"
        } else {
            "scalar"
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Vector => "vector",
            Kernel::Scalar => "scalar",
        }
    }
}

impl std::str::FromStr for Kernel {
    type Err = crate::params::ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Kernel::Auto),
            "vector" => Ok(Kernel::Vector),
            "scalar" => Ok(Kernel::Scalar),
            o => Err(crate::params::ParamError::new(
                "kernel",
                o,
                "one of \"auto\", \"vector\", \"scalar\"",
            )),
        }
    }
}

/// Largest particle count the vector pass handles: it gathers `pos[j]` with 32-bit
/// element offsets `3 j`.
pub const MAX_VECTOR_PARTICLES: usize = (i32::MAX / 3) as usize;

/// Largest number of list entries of one work item (`CHUNK` particles) the vector pass
/// handles: it packs an entry's offset in the item into 23 bits. (A packing has about 5.)
pub const MAX_VECTOR_CHUNK_ENTRIES: usize = 1 << 23;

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
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub x_build: &'a [Vec3],
    pub start: &'a [u32],
    pub j: &'a [u32],
    pub img: &'a [u8],
    pub flags_in: &'a [bool],
    pub offsets: &'a [Vec3; 128],
    pub i0: usize,
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{gather_avx512, pair_pass_avx512};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Chunk, Consts};
    use crate::law::ContactLaw;
    use crate::space::Vec3;
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;

    /// In-range entries gathered before the law is applied to them, eight lanes at a time.
    const BUF: usize = 512;

    /// Bits 0..23 of a packed entry's code: its offset among the chunk's entries.
    const CODE_ENTRY_MASK: i32 = (1 << CODE_OWNER_SHIFT) - 1;
    /// Bits 23..30: its first particle within the chunk (`CHUNK <= 256`); bit 31: its flag.
    const CODE_OWNER_SHIFT: i32 = 23;
    const _: () = assert!(crate::neighbor::CHUNK <= 256);

    /// The entries of the current batch that lie within the interaction range, packed:
    /// `r_ij`, `|r_ij|^2`, a code (the entry's offset in the chunk, its first particle in
    /// the chunk, its bridge flag) and `3 j` for the velocity gather.
    #[repr(C, align(64))]
    struct Packed {
        rx: [MaybeUninit<f64>; BUF + 8],
        ry: [MaybeUninit<f64>; BUF + 8],
        rz: [MaybeUninit<f64>; BUF + 8],
        r2: [MaybeUninit<f64>; BUF + 8],
        code: [MaybeUninit<i32>; BUF + 8],
        j3: [MaybeUninit<i32>; BUF + 8],
        len: usize,
    }

    /// Pass 1 over the particles `c.i0..c.i0 + f_chunk.len()`; outputs as the scalar
    /// `force::pair_pass` without measurements. Returns the largest squared displacement
    /// since the list's build and whether all were finite.
    ///
    /// Three stages per batch of particles: (a) per particle, eight entries at a time,
    /// `r_ij` and `|r_ij|^2`; entries beyond the range get a zero force and a cleared flag,
    /// the others are packed ([`Packed`]); (b) the law on the packed entries, eight per
    /// step with every lane live, forces into `p_chunk`; (c) each particle's sum of its
    /// entries' forces, in entry order.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F, VL, BW and DQ. `c.j` must hold indices below
    /// `c.pos.len() = c.vel.len()` (at most [`super::MAX_VECTOR_PARTICLES`]), `c.img` image
    /// codes, `c.start` entry offsets for these particles within `c.j`, `c.img`, and (wet)
    /// `c.flags_in`; `p_chunk` (and `b_chunk`, wet) start at entry `c.start[c.i0]` and hold
    /// the chunk's entries, fewer than [`super::MAX_VECTOR_CHUNK_ENTRIES`].
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub(crate) unsafe fn pair_pass_avx512<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
        k: &Consts,
        c: &Chunk,
        f_chunk: &mut [Vec3],
        b_chunk: &mut [bool],
        p_chunk: &mut [Vec3],
    ) -> (f64, bool) {
        let pos_p = c.pos.as_ptr() as *const f64;
        let off_p = c.offsets.as_ptr() as *const f64;
        let j_p = c.j.as_ptr() as *const i32;
        let img_p = c.img.as_ptr() as *const i8;
        let fl_in_p = c.flags_in.as_ptr() as *const i8;
        let e_base = c.start[c.i0] as usize;

        let zero = _mm512_setzero_pd();
        let range2 = _mm512_set1_pd(k.range2_guard);
        let three = _mm256_set1_epi32(3);
        let img_mask = _mm256_set1_epi32(127);
        let img_zero = _mm256_set1_epi32(crate::space::IMAGE_ZERO as i32);
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let flag_bit = _mm256_set1_epi32(i32::MIN);

        let mut buf = Packed {
            rx: [MaybeUninit::uninit(); BUF + 8],
            ry: [MaybeUninit::uninit(); BUF + 8],
            rz: [MaybeUninit::uninit(); BUF + 8],
            r2: [MaybeUninit::uninit(); BUF + 8],
            code: [MaybeUninit::uninit(); BUF + 8],
            j3: [MaybeUninit::uninit(); BUF + 8],
            len: 0,
        };
        let (mut max_d2, mut finite) = (0.0f64, true);
        let n = f_chunk.len();
        let mut q0 = 0; // first particle of the batch
        while q0 < n {
            buf.len = 0;
            let mut q1 = q0;
            // (a) pack the in-range entries of particles q0..q1
            while q1 < n {
                let i = c.i0 + q1;
                let (e0, e1) = (
                    *c.start.get_unchecked(i) as usize,
                    *c.start.get_unchecked(i + 1) as usize,
                );
                if buf.len + (e1 - e0) > BUF && q1 > q0 {
                    break; // the batch is full; a particle with more entries goes alone
                }
                let xi = *c.pos.get_unchecked(i);
                let d2 = (xi - *c.x_build.get_unchecked(q1)).norm_squared();
                finite &= d2.is_finite();
                max_d2 = max_d2.max(d2);
                let (xix, xiy, xiz) = (
                    _mm512_set1_pd(xi.x),
                    _mm512_set1_pd(xi.y),
                    _mm512_set1_pd(xi.z),
                );
                let owner = _mm256_set1_epi32((q1 as i32) << CODE_OWNER_SHIFT);
                let mut e = e0;
                while e < e1 {
                    if buf.len + 8 > BUF {
                        apply::<L, DAMP, SHEAR>(k, c, &buf, b_chunk, p_chunk);
                        buf.len = 0;
                    }
                    let lanes = (e1 - e).min(8);
                    let live: __mmask8 = (0xFFu16 >> (8 - lanes)) as u8;
                    let j3 = _mm256_mullo_epi32(_mm256_maskz_loadu_epi32(live, j_p.add(e)), three);
                    let xj = _mm512_mask_i32gather_pd::<8>(zero, live, j3, pos_p);
                    let yj = _mm512_mask_i32gather_pd::<8>(zero, live, j3, pos_p.add(1));
                    let zj = _mm512_mask_i32gather_pd::<8>(zero, live, j3, pos_p.add(2));
                    let im = _mm256_and_si256(
                        _mm256_cvtepu8_epi32(_mm_maskz_loadu_epi8(live as u16, img_p.add(e))),
                        img_mask,
                    );
                    // the zero image's offset is +0, and x - (+0) = x exactly: skip the
                    // offset gathers when every entry is in the same image
                    let moved = _mm256_mask_cmpneq_epi32_mask(live, im, img_zero);
                    let (rx, ry, rz) = if moved == 0 {
                        (
                            _mm512_sub_pd(xix, xj),
                            _mm512_sub_pd(xiy, yj),
                            _mm512_sub_pd(xiz, zj),
                        )
                    } else {
                        let im3 = _mm256_mullo_epi32(im, three);
                        let ox = _mm512_mask_i32gather_pd::<8>(zero, live, im3, off_p);
                        let oy = _mm512_mask_i32gather_pd::<8>(zero, live, im3, off_p.add(1));
                        let oz = _mm512_mask_i32gather_pd::<8>(zero, live, im3, off_p.add(2));
                        (
                            _mm512_sub_pd(_mm512_sub_pd(xix, xj), ox),
                            _mm512_sub_pd(_mm512_sub_pd(xiy, yj), oy),
                            _mm512_sub_pd(_mm512_sub_pd(xiz, zj), oz),
                        )
                    };
                    let r2 = _mm512_add_pd(
                        _mm512_add_pd(_mm512_mul_pd(rx, rx), _mm512_mul_pd(ry, ry)),
                        _mm512_mul_pd(rz, rz),
                    );
                    // the scalar pass skips `r2 > guard`; NaN goes on to the law, as there
                    let in_range = _mm512_mask_cmp_pd_mask::<_CMP_NGT_UQ>(live, r2, range2);
                    // every live entry's force and flag cleared here, branch-free; stage
                    // (b) overwrites the in-range ones
                    let pz = p_chunk.as_mut_ptr().add(e - e_base) as *mut f64;
                    let words = 0xFF_FFFFu32 >> (24 - 3 * lanes);
                    _mm512_mask_storeu_pd(pz, words as u8, zero);
                    _mm512_mask_storeu_pd(pz.add(8), (words >> 8) as u8, zero);
                    _mm512_mask_storeu_pd(pz.add(16), (words >> 16) as u8, zero);
                    if L::WET {
                        _mm_mask_storeu_epi8(
                            b_chunk.as_mut_ptr().add(e - e_base) as *mut i8,
                            live as u16,
                            _mm_setzero_si128(),
                        );
                    }
                    let at = buf.len;
                    _mm512_storeu_pd(
                        buf.rx.as_mut_ptr().cast::<f64>().add(at),
                        _mm512_maskz_compress_pd(in_range, rx),
                    );
                    _mm512_storeu_pd(
                        buf.ry.as_mut_ptr().cast::<f64>().add(at),
                        _mm512_maskz_compress_pd(in_range, ry),
                    );
                    _mm512_storeu_pd(
                        buf.rz.as_mut_ptr().cast::<f64>().add(at),
                        _mm512_maskz_compress_pd(in_range, rz),
                    );
                    _mm512_storeu_pd(
                        buf.r2.as_mut_ptr().cast::<f64>().add(at),
                        _mm512_maskz_compress_pd(in_range, r2),
                    );
                    let mut code = _mm256_or_si256(
                        _mm256_add_epi32(_mm256_set1_epi32((e - e_base) as i32), iota),
                        owner,
                    );
                    if L::WET {
                        let flags = _mm_maskz_loadu_epi8(live as u16, fl_in_p.add(e));
                        let bridged = _mm_test_epi8_mask(flags, flags) as u8;
                        code = _mm256_mask_or_epi32(code, bridged, code, flag_bit);
                    }
                    // masked stores (of at most the live lanes, the slack covers them): an
                    // unmasked unaligned 256-bit store is split in two by generic tuning
                    _mm256_mask_storeu_epi32(
                        buf.code.as_mut_ptr().add(at).cast(),
                        live,
                        _mm256_maskz_compress_epi32(in_range, code),
                    );
                    if DAMP {
                        _mm256_mask_storeu_epi32(
                            buf.j3.as_mut_ptr().add(at).cast(),
                            live,
                            _mm256_maskz_compress_epi32(in_range, j3),
                        );
                    }
                    buf.len += in_range.count_ones() as usize;
                    e += lanes;
                }
                q1 += 1;
            }
            // (b) the law on the packed entries
            apply::<L, DAMP, SHEAR>(k, c, &buf, b_chunk, p_chunk);
            // (c) each particle's sum, in entry order as the scalar pass adds them; up to
            // eight entries branch-free, padded with +0 (the running sum starts at +0, so
            // it is never -0 and adding +0 leaves its bits unchanged)
            let pf = p_chunk.as_ptr() as *const f64;
            for q in q0..q1 {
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
            q0 = q1;
        }
        (max_d2, finite)
    }

    /// Pass 2 (`force::gather_pass`) with one 3-wide vector load and add per entry: for
    /// each particle, `f -= sum of its entries' pair forces` in the transposed index's order.
    /// Up to eight entries are summed branch-free, the missing lanes masked to +0 (the sum
    /// starts at +0, so padding leaves its bits unchanged), as in the scalar gather.
    ///
    /// # Safety
    /// The CPU must support AVX-512 F and VL; `rs` (one more than `f_chunk`) must be
    /// offsets into `rentry`, whose values must be below `pair_f.len()`.
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub(crate) unsafe fn gather_avx512(
        rs: &[u32],
        rentry: &[u32],
        pair_f: &[Vec3],
        f_chunk: &mut [Vec3],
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
                    let m = ((a + l < b) as u8) * 0b111;
                    acc = _mm256_add_pd(acc, _mm256_maskz_loadu_pd(m, pf.add(3 * e)));
                }
            } else {
                for q in a..b {
                    let e = *re.add(q) as usize;
                    acc = _mm256_add_pd(acc, _mm256_maskz_loadu_pd(0b111, pf.add(3 * e)));
                }
            }
            let fp = (f as *mut Vec3).cast::<f64>();
            let cur = _mm256_maskz_loadu_pd(0b111, fp);
            _mm256_mask_storeu_pd(fp, 0b111, _mm256_sub_pd(cur, acc));
        }
    }

    /// Stage (b) of [`pair_pass_avx512`]: the law (SPEC §2) on the packed entries, their
    /// force vectors into `p_chunk` and (wet) their new flags into `b_chunk`.
    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    unsafe fn apply<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
        k: &Consts,
        c: &Chunk,
        buf: &Packed,
        b_chunk: &mut [bool],
        p_chunk: &mut [Vec3],
    ) {
        let vel_p = c.vel.as_ptr() as *const f64;
        let zero = _mm512_setzero_pd();
        let one = _mm512_set1_pd(1.0);
        let sigma = _mm512_set1_pd(k.sigma);
        let k_n = _mm512_set1_pd(k.k_n);
        let neg_xi = _mm512_set1_pd(k.neg_xi_n);
        let f0 = _mm512_set1_pd(k.f0);
        let neg_f0 = _mm512_set1_pd(-k.f0);
        let sh_scale = _mm512_set1_pd(k.sh_scale);
        let d_c = _mm512_set1_pd(k.d_c);
        let c105 = _mm512_set1_pd(1.05);
        let c25 = _mm512_set1_pd(2.5);
        let gd = _mm512_set1_pd(k.gammadot);
        let sign = _mm512_set1_pd(-0.0);
        let flag_bit = _mm256_set1_epi32(i32::MIN);
        let entry_mask = _mm256_set1_epi32(CODE_ENTRY_MASK);
        let owner_mask = _mm256_set1_epi32(0xFF);
        let three = _mm256_set1_epi32(3);
        let i0_3 = _mm256_set1_epi32(3 * c.i0 as i32);
        let (mut fx, mut fy, mut fz) = ([0.0f64; 8], [0.0f64; 8], [0.0f64; 8]);
        let mut code_out = [0i32; 8];
        let mut p = 0;
        while p < buf.len {
            let lanes = (buf.len - p).min(8);
            let live: __mmask8 = (0xFFu16 >> (8 - lanes)) as u8;
            let rx = _mm512_maskz_loadu_pd(live, buf.rx.as_ptr().cast::<f64>().add(p));
            let ry = _mm512_maskz_loadu_pd(live, buf.ry.as_ptr().cast::<f64>().add(p));
            let rz = _mm512_maskz_loadu_pd(live, buf.rz.as_ptr().cast::<f64>().add(p));
            let r2 = _mm512_maskz_loadu_pd(live, buf.r2.as_ptr().cast::<f64>().add(p));
            let code = _mm256_maskz_loadu_epi32(live, buf.code.as_ptr().cast::<i32>().add(p));
            let rl = _mm512_sqrt_pd(r2);
            let delta = _mm512_sub_pd(sigma, rl);
            let touch = _mm512_mask_cmp_pd_mask::<_CMP_GE_OQ>(live, delta, zero);
            // static force (SPEC §2, crate::law)
            let (f_s, keep) = if L::WET {
                let bridged = _mm256_mask_test_epi32_mask(live, code, flag_bit);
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
                (_mm512_mask_blend_pd(touch, tail, contact), touch | within)
            } else {
                (_mm512_maskz_mul_pd(touch, k_n, delta), 0)
            };
            let inv_r = _mm512_div_pd(one, rl);
            let f = if DAMP {
                let j3 = _mm256_maskz_loadu_epi32(live, buf.j3.as_ptr().cast::<i32>().add(p));
                let q = _mm256_and_si256(_mm256_srli_epi32::<CODE_OWNER_SHIFT>(code), owner_mask);
                let i3 = _mm256_add_epi32(_mm256_mullo_epi32(q, three), i0_3);
                let g = |idx: __m256i, d: usize| {
                    _mm512_mask_i32gather_pd::<8>(zero, touch, idx, vel_p.add(d))
                };
                let mut dux = _mm512_sub_pd(g(i3, 0), g(j3, 0));
                if SHEAR {
                    dux = _mm512_add_pd(dux, _mm512_mul_pd(gd, ry));
                }
                let duy = _mm512_sub_pd(g(i3, 1), g(j3, 1));
                let duz = _mm512_sub_pd(g(i3, 2), g(j3, 2));
                let dot = _mm512_add_pd(
                    _mm512_add_pd(_mm512_mul_pd(dux, rx), _mm512_mul_pd(duy, ry)),
                    _mm512_mul_pd(duz, rz),
                );
                let v_n = _mm512_mul_pd(dot, inv_r);
                _mm512_mask_add_pd(f_s, touch, f_s, _mm512_mul_pd(neg_xi, v_n))
            } else {
                f_s
            };
            let scale = _mm512_mul_pd(f, inv_r);
            _mm512_storeu_pd(fx.as_mut_ptr(), _mm512_mul_pd(rx, scale));
            _mm512_storeu_pd(fy.as_mut_ptr(), _mm512_mul_pd(ry, scale));
            _mm512_storeu_pd(fz.as_mut_ptr(), _mm512_mul_pd(rz, scale));
            _mm256_storeu_si256(
                code_out.as_mut_ptr() as *mut _,
                _mm256_and_si256(code, entry_mask),
            );
            for l in 0..lanes {
                let e = code_out[l] as usize;
                *p_chunk.get_unchecked_mut(e) = Vec3::new(fx[l], fy[l], fz[l]);
                if L::WET {
                    *b_chunk.get_unchecked_mut(e) = keep & (1 << l) != 0;
                }
            }
            p += lanes;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_choice_by_size_and_name() {
        for n in [1, VECTOR_MIN_PARTICLES - 1] {
            assert!(!Kernel::Auto.uses_vector(n), "auto at n = {n}");
            assert_eq!(Kernel::Auto.effective_name(n), "scalar");
        }
        assert!(!Kernel::Scalar.uses_vector(100_000));
        let cpu = Kernel::vector_available();
        assert_eq!(Kernel::Auto.uses_vector(VECTOR_MIN_PARTICLES), cpu);
        assert_eq!(Kernel::Vector.uses_vector(8), cpu);
        assert!(!Kernel::Vector.uses_vector(MAX_VECTOR_PARTICLES + 1));
        for k in [Kernel::Auto, Kernel::Vector, Kernel::Scalar] {
            assert_eq!(k.name().parse::<Kernel>().unwrap(), k);
        }
        let err = "avx".parse::<Kernel>().unwrap_err().to_string();
        assert!(
            err.contains("kernel") && err.contains("\"scalar\""),
            "{err}"
        );
    }
}
