//! The generic force loop: forces, the contact stress tensor and contact counts.
//!
//! `evaluate::<L, DAMP, SHEAR, MEASURE>` is monomorphised per law and per option, so a dry
//! scene compiles without bridge bookkeeping, an undamped one without velocities, an
//! unsheared one without the streaming term, and a plain MD step without measurements.
//!
//! Measurements (SPEC §3.4), over pairs `i < j` (each pair is one list entry):
//! * `W_ab = sum r_ij,a F_ij,b` — contact virial, symmetric since `F_ij || r_ij`;
//!   `sigma_xy = -W_xy / L^3` (paper Eq. 9), `P = tr(W) / (3 L^3)` (paper Eq. 10);
//! * `N_con`: pairs with `F_ij != 0` (bridged pairs apart included);
//!   `N_+` / `N_-`: pairs with `F_s > 0` / `F_s < 0`; bridge count; elastic energy.
//!
//! Two passes make the result bitwise identical for any number of threads: pass 1 computes
//! each pair's force vector once (parallel over fixed chunks of [`CHUNK`] particles, each
//! owning its entries) and sums it into the first particle; pass 2 subtracts, for every
//! particle, the pair forces in which it is second, in the fixed order of the transposed
//! index. Measurement partial sums are added in chunk order. The unmeasured MD steps of
//! the Adams integrator run both passes and the update as one sweep over the chunks
//! (`sweep`, on any number of threads, `src/engine/parallel/par.rs`): each chunk's pass 2 and update as
//! soon as pass 1 is done for the chunks that read it — the same computations in the same
//! order, with pass 2 reading pair forces still in cache, one parallel region per step,
//! and the next step's rebuild check from the displacements the update left. For lists
//! long enough the sweep keeps the pair forces in one ring of slots per worker
//! ([`crate::engine::neighbor::Ring`]), a few layers of cells long, instead of one slot per entry,
//! and each chunk's forces in a buffer of its worker, not in `force`, when that worker
//! completes the chunk right after its pass 1 (on one thread, every chunk).
//!
//! The hot loops (`pair_pass`, [`gather_pass`]) load `pos[j]`, `vel[j]` and `pair_f[e]`
//! without bounds checks: the list's index arrays are written only by its build, for a
//! known number of particles, and [`pair_forces`] checks once per call that the arrays it
//! is given have that length. Pass 1 also returns how far the particles moved since the
//! list's build ([`Motion`]), so the rebuild criterion costs no extra pass; the caller
//! rebuilds and repeats the pass in the rare step where the skin is exceeded.
//!
//! Where the CPU has AVX-512 (or AVX2), pass 1 of plain MD steps (and the gather) run eight
//! (four) entries at a time in [`crate::engine::simd`], with the same results bit for bit
//! ([`Inputs::kernel`]). The vector passes also prefetch, a few per block of entries, the
//! positions and velocities the next chunk's pass reads first
//! ([`crate::engine::neighbor::NeighborList::first_reads`]): at large N those come from memory.

use rayon::prelude::*;

use std::sync::atomic::Ordering::{AcqRel, Acquire, Release};
use std::sync::atomic::{AtomicBool, AtomicUsize};

use crate::engine::law::ContactLaw;
use crate::engine::neighbor::{displacement, NeighborList, CHUNK};
use crate::engine::parallel::halo::{Halo, Halos};
use crate::engine::parallel::handoff::Stores;
use crate::engine::parallel::par::{Padded, Parts, Progress, Rows, Spare};
use crate::engine::parallel::tune::Plan;
use crate::engine::simd::{Kernel, Pass};
use crate::engine::space::{LeBox, Vec3};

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
    /// Which implementation of pass 1 to use ([`Kernel::Auto`]: the faster one for the
    /// system where the CPU has both); all give bitwise identical results.
    pub kernel: Kernel,
}

/// How far the particles moved since the neighbour list was built, found by pass 1 on
/// the positions it read (so that no separate pass over the positions is needed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Largest `|x_i - x_build,i|^2`.
    pub max_disp2: f64,
    /// Were all these displacements finite? (`max` alone would skip a NaN.)
    pub finite: bool,
}

impl Motion {
    const NONE: Motion = Motion {
        max_disp2: 0.0,
        finite: true,
    };

    fn merge(&mut self, o: Motion) {
        self.max_disp2 = self.max_disp2.max(o.max_disp2);
        self.finite &= o.finite;
    }
}

/// What pass 1 of a chunk reads: positions and velocities as [`Rows`], since in a sweep
/// other workers update chunks behind it meanwhile (the list is a half list in slot
/// order, so pass 1 of particle `i` reads particles `i` and beyond only).
#[derive(Clone, Copy)]
struct Reads<'a> {
    /// The particles' rows (and a halo's ghosts past them).
    pos: Rows<'a, Vec3>,
    vel: Rows<'a, Vec3>,
    species: &'a [u8],
    bx: LeBox,
    nl: &'a NeighborList,
    /// The entries' second particles' rows: the list's, or a halo's ([`Halo::j`]).
    j: &'a [u32],
    /// With a halo, the particles each chunk's pass prefetches come from it.
    halo: Option<&'a Halo>,
    offsets: &'a [Vec3; 128],
}

impl Reads<'_> {
    /// The particles chunk `c`'s vector pass prefetches: the next chunk's first reads.
    fn ahead(&self, c: usize) -> &[u32] {
        match self.halo {
            Some(h) => h.ahead(c),
            None => self.nl.first_reads(c + 1),
        }
    }
}

/// Compute `force[i]` for every particle; wet laws write the pairs' new bridge flags into
/// `flags_out` (same layout as the list). `pair_f` is scratch of one vector per entry.
/// Returns the measurements when `MEASURE`.
pub fn evaluate<L: ContactLaw, const DAMP: bool, const SHEAR: bool, const MEASURE: bool>(
    law: &L,
    inp: &Inputs,
    force: &mut [Vec3],
    flags_out: &mut [bool],
    pair_f: &mut Vec<Vec3>,
) -> Measure {
    let (m, _) = pair_forces::<L, DAMP, SHEAR, MEASURE>(law, inp, force, flags_out, pair_f);
    gather_all(inp.nlist, pair_f, force, inp.kernel.pass(inp.pos.len()));
    m
}

/// Pass 2 of [`evaluate`] over all particles, in parallel ([`gather_pass`] per chunk).
pub fn gather_all(nl: &NeighborList, pair_f: &[Vec3], force: &mut [Vec3], pass: Pass) {
    force
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, f_chunk)| gather_pass(nl, pair_f, c * CHUNK, f_chunk, pass));
}

/// Pass 1 of [`evaluate`]: every pair's force into `pair_f`, their sums onto the first
/// particles in `force` (the second particles' share is added by [`gather_pass`], which
/// the integrators run fused with their update), the new bridge flags, the measurements,
/// and the largest displacement since the list was built.
pub fn pair_forces<L: ContactLaw, const DAMP: bool, const SHEAR: bool, const MEASURE: bool>(
    law: &L,
    inp: &Inputs,
    force: &mut [Vec3],
    flags_out: &mut [bool],
    pair_f: &mut Vec<Vec3>,
) -> (Measure, Motion) {
    let n = inp.pos.len();
    let nl = inp.nlist;
    let offsets = offsets128(nl, &inp.bx);
    prepare_pass1::<L>(nl, n, inp.vel, inp.species, force, flags_out);
    pad_pair_forces(pair_f, nl.entries());
    let rd = Reads {
        pos: Rows::of(inp.pos),
        vel: Rows::of(inp.vel),
        species: inp.species,
        bx: inp.bx,
        nl,
        j: nl.j(),
        halo: None,
        offsets: &offsets,
    };

    // split outputs into fixed chunks: particles [i0, i1) own entries `nl.chunk_entries(c)`
    let nchunks = n.div_ceil(CHUNK);
    let mut work = Vec::with_capacity(nchunks);
    let mut f_rest = &mut *force;
    let mut b_rest = flags_out;
    let mut p_rest = pair_f.as_mut_slice();
    for c in 0..nchunks {
        let (i0, i1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
        let (f_here, f_next) = f_rest.split_at_mut(i1 - i0);
        f_rest = f_next;
        let e_len = nl.chunk_entries(c).len();
        let b_len = if L::WET { e_len } else { 0 };
        let (b_here, b_next) = b_rest.split_at_mut(b_len);
        b_rest = b_next;
        let (p_here, p_next) = p_rest.split_at_mut(e_len);
        p_rest = p_next;
        work.push((i0, f_here, b_here, p_here));
    }

    // each pair once; its force into pair_f and onto the first particle
    let pass = pass1(law, inp.kernel, n, MEASURE);
    let partial: Vec<(Measure, Motion)> = work
        .into_par_iter()
        .map(|(i0, f_chunk, b_chunk, p_chunk)| {
            if pass.is_vector() {
                let m = Measure {
                    max_overlap: f64::NEG_INFINITY,
                    ..Default::default()
                };
                let d = pair_pass_vector::<L, DAMP, SHEAR>(
                    law, &rd, i0, f_chunk, b_chunk, p_chunk, pass,
                );
                (m, d)
            } else {
                pair_pass::<L, DAMP, SHEAR, MEASURE>(law, &rd, i0, f_chunk, b_chunk, p_chunk)
            }
        })
        .collect();

    let mut total = Measure {
        max_overlap: f64::NEG_INFINITY,
        ..Default::default()
    };
    let mut motion = Motion::NONE;
    for (m, d) in &partial {
        if MEASURE {
            total.add(m);
        }
        motion.merge(*d);
    }
    (total, motion)
}

/// `slots` pair forces and a zero after them, which `gather_pass` pads its sums with.
fn pad_pair_forces(pair_f: &mut Vec<Vec3>, slots: usize) {
    pair_f.resize(slots + 1, Vec3::zeros());
    pair_f[slots] = Vec3::zeros();
}

/// Before pass 1 of `n` particles: the lengths the passes rely on. The passes index `pos`,
/// `vel`, `species` by `j` and the pair forces by `rentry` (or a ring's slots) unchecked:
/// the list's indices are valid for exactly `built_for()` particles (only its build writes
/// them), so equal lengths are all there is to check.
fn prepare_pass1<L: ContactLaw>(
    nl: &NeighborList,
    n: usize,
    vel: &[Vec3],
    species: &[u8],
    force: &[Vec3],
    flags_out: &[bool],
) {
    assert!(
        nl.built_for() == n
            && vel.len() == n
            && species.len() == n
            && force.len() == n
            && (!L::WET || (nl.bridge.len() == nl.entries() && flags_out.len() == nl.entries())),
        "force evaluation with a neighbour list built for other particles"
    );
}

/// One step's forces and update in a single sweep over the chunks, on any number of
/// threads: pass 1 of every chunk, and each chunk's completion — its pass 2, then
/// `update(c, pos, vel, force, aux)` on its particles' slices — as soon as pass 1 is done
/// for every chunk that reads it ([`Progress`]: one segment of chunks per worker, passes 1
/// taken from the back of another segment when one's own are done). On one thread this is
/// pass 1 of chunk 0, its completion once nothing else reads it, pass 1 of chunk 1, and so
/// on. Returns the displacements since the build before and after the step, and the
/// largest value `update` returned ([`Swept`]).
///
/// Valid because the list is a half list in slot order (`j > i`): the chunks a chunk's
/// pass 1 reads are itself, the next one and those of its entries' second particles
/// ([`NeighborList::chunk_reads`]) — later ones but across the periodic boundary — and a
/// chunk whose readers' passes 1 are all done is read by no pass 1 still to run, so it may
/// be updated; those readers are also the chunks that write the pair forces its pass 2
/// sums, so its pass 2 then has all of them. Each chunk's computations and the order of
/// every sum are those of [`pair_forces`] then [`gather_pass`], whichever worker runs
/// them, so the result is bitwise the same for any number of threads. What changes is that
/// pass 2 reads pair forces written a moment before (within about one layer of cells),
/// still in cache, the update finds the chunk's positions, velocities and forces there
/// too, and a step is one parallel region.
///
/// With a [`crate::engine::neighbor::Ring`] for this number of workers, pass 1 writes the pair
/// forces to the slots of its worker's ring, copies the far ones past the rings, and
/// workers take passes from the tails of one another's segments only (a ring's slots are
/// reused in its worker's order; a tail's have slots of their own); pass 2 reads them at
/// the ring's slots. The same values are summed in the same order, so the results are the
/// same bits.
///
/// Each pass 1 sums its chunk's forces in a buffer of its worker. A chunk whose readers'
/// passes 1 are all done but its own (on one thread every chunk, the readers of a chunk
/// being itself and earlier ones; on more, all but those near the segments' ends and any
/// taken from another segment) is completed from there, its forces never stored in
/// `force`; the others' are copied to `force` for their completion. So `force` does not
/// hold the forces after a sweep (the update gets them all).
///
/// The sweep runs on the plan's `workers` workers (one segment of chunks each, `par::Progress`), at
/// most the current pool's threads, since they wait for one another's passes: on one,
/// the calling thread does it all (what [`crate::engine::parallel::tune::Tuner`] may choose on a pool of
/// several, for the same bits).
///
/// The plan's `stores` say how the far entries' copies and the forces copied to `force`
/// (what another worker mostly reads next) are written: ordinary or non-temporal stores
/// ([`crate::engine::parallel::handoff`]), the same values either way.
///
/// With the plan's `halo` (on several workers, with the AVX2 pass, where rings are laid
/// out: [`halo_applies`], [`Halos::get`]), the segments are the halo's, each worker
/// first copies its segment's ghosts (with the plan's stores) and waits for the others',
/// its passes 1 read ghosts for the entries between segments, and after each pass 1 it
/// computes again the entries between segments whose second particle is in that chunk
/// (their slots past the tails', [`crate::engine::neighbor::Ring::again_base`]); no pass is taken
/// from another segment, and every chunk is completed by its own worker. `pos` and `vel`
/// keep their lengths: the ghosts' rows are in their spare capacity.
///
/// `aux` is a per-particle array only the update touches (the integrator's history). The
/// caller must have brought the list up to date (no rebuild can happen mid-sweep): the
/// motion returned is for checking only. No measurements.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep<L: ContactLaw, A: Copy + Send + Sync, const DAMP: bool, const SHEAR: bool>(
    law: &L,
    pos: &mut Vec<Vec3>,
    vel: &mut Vec<Vec3>,
    species: &[u8],
    bx: LeBox,
    nl: &NeighborList,
    halos: &Halos,
    kernel: Kernel,
    plan: Plan,
    force: &mut [Vec3],
    flags_out: &mut [bool],
    pair_f: &mut Vec<Vec3>,
    aux: &mut [A],
    update: impl Fn(usize, &mut [Vec3], &mut [Vec3], &mut [Vec3], &mut [A]) -> f64 + Sync,
) -> Swept {
    let n = pos.len();
    let offsets = offsets128(nl, &bx);
    prepare_pass1::<L>(nl, n, vel, species, force, flags_out);
    assert_eq!(aux.len(), n, "one auxiliary value per particle");
    let pass = pass1(law, kernel, n, false);
    let gather = kernel.pass(n);
    let workers = plan.workers;
    assert!(
        (1..=rayon::current_num_threads()).contains(&workers),
        "{workers} workers on a pool of {} threads",
        rayon::current_num_threads()
    );
    // a halo where the plan has one and it can be laid out (`halo_applies`: its entries
    // computed again by the AVX2 pass's arithmetic, with reads within a chunk); else pair
    // forces in rings (and passes taken only from the segments' tails) for lists long
    // enough
    let halo = (plan.halo && halo_applies(pass, workers))
        .then(|| halos.get(nl, workers))
        .flatten();
    let halo = halo.as_deref();
    let shared_ring = if halo.is_none() {
        nl.ring(workers)
    } else {
        None
    };
    let ring = halo.map(Halo::ring).or(shared_ring.as_deref());
    let segments: std::sync::Arc<[std::ops::Range<usize>]> = match halo {
        Some(h) => h.segments().clone(),
        None => nl.segments(workers),
    };
    debug_assert!(ring.is_none_or(|r| r.segments() == &segments[..]));
    let (reads_start, reads) = halo.map_or(nl.chunk_reads(), Halo::chunk_reads);
    // one segment per worker, balanced for the work each will do (par::balanced_segments)
    // without rings, passes may be taken from anywhere in another segment; with a halo,
    // from none
    // (a halo's ring has the segments' ends for tails)
    let starts: Vec<usize> = segments.iter().map(|r| r.start).collect();
    let tails = ring.map_or(&starts[..], crate::engine::neighbor::Ring::tails);
    let progress = Progress::new(reads_start, reads, &segments, tails);
    let (slots, index) = match ring {
        Some(r) => (r.buffer_len() - 1, r.rslot()),
        None => (nl.entries(), nl.rentry()),
    };
    pad_pair_forces(pair_f, slots);
    // what one worker hands on to another: streamed or not as the plan says; with a halo,
    // its ghosts (the forces and far copies stay with their worker)
    let handoff = if halo.is_some() {
        Stores::Cached
    } else {
        plan.stores
    };
    // the ghosts' rows past the particles', in the vectors' spare capacity
    let ghosts = halo.map_or(0, Halo::ghosts);
    assert!(
        !pass.is_vector() || n + ghosts <= crate::engine::simd::MAX_VECTOR_PARTICLES,
        "{n} particles and {ghosts} ghosts for the vector pass"
    );
    let (pos_p, ghost_pos) = Spare::of(pos, ghosts);
    let (vel_p, ghost_vel) = Spare::of(vel, ghosts);
    // SAFETY: from the vectors' own pointers, `n` initialised elements each, which only
    // these views access until the sweep returns (`pos` and `vel` are not used again): the
    // parts to write a chunk's rows (its completion, once no pass 1 reads them:
    // [`Progress`]) and the rows for passes 1 to read them, never both at once for a row;
    // the ghosts' rows are written (`copy_ghosts`) before any read (the
    // count of segments copied, acquired before a worker's first pass).
    let (pos, vel, pos_rows, vel_rows) = unsafe {
        (
            Parts::from_raw(pos_p, n),
            Parts::from_raw(vel_p, n),
            Rows::from_raw(pos_p, n + ghosts),
            Rows::from_raw(vel_p, n + ghosts),
        )
    };
    let (force, flags, aux) = (Parts::of(force), Parts::of(flags_out), Parts::of(aux));
    let pair_f = Parts::of(pair_f);
    let rd = Reads {
        pos: pos_rows,
        vel: vel_rows,
        species,
        bx,
        nl,
        j: halo.map_or(nl.j(), Halo::j),
        halo,
        offsets: &offsets,
    };
    let consts = vector_consts(law, &bx);
    let particles = |c: usize| c * CHUNK..((c + 1) * CHUNK).min(n);
    // a halo's ghosts: each segment's copied once, by its own worker if it gets there
    // first (a worker may start late, or not until another returns, so none waits for
    // another to start)
    let claimed: Vec<Padded<AtomicBool>> = (0..segments.len())
        .map(|_| Padded(AtomicBool::new(false)))
        .collect();
    let copied = Padded(AtomicUsize::new(0));
    // and, wet, the committed flags of the entries computed again, copied by their first
    // particle's worker (whose pass 1 wrote them a step before), by rank
    let mut again_in = vec![false; halo.filter(|_| L::WET).map_or(0, Halo::again_entries)];
    let again_in_len = again_in.len();
    let again_in = Parts::of(&mut again_in);
    let copy_ghosts = |h: &Halo, k: usize| {
        if L::WET {
            for (rank, e) in h.owned(k) {
                // SAFETY: rank `rank` is segment k's alone (the segment claimed once); read
                // by no one before the count below
                unsafe { again_in.part(rank..rank + 1)[0] = nl.bridge[e] };
            }
        }
        let (first, of) = h.ghosts_of(k);
        for (q, &p) in of.iter().enumerate() {
            // SAFETY: particle `p` of segment `k`, not yet updated (no pass 1 has run:
            // every worker copies, or waits for the copies, before its first); ghost row
            // `first + q` is this copy's alone (the segment was claimed once), and nothing
            // reads it before the count below
            unsafe {
                plan.stores
                    .put_raw(ghost_pos.row(first + q), pos.rows().at(p as usize));
                plan.stores
                    .put_raw(ghost_vel.row(first + q), vel.rows().at(p as usize));
            }
        }
        plan.stores.fence();
        copied.fetch_add(1, Release);
    };
    // pass 2 and the update of chunk s, once no pass 1 reads it
    // with `own`, the forces of chunk s summed by its pass 1 in its worker's buffer
    let complete = |s: usize, own: Option<&mut [Vec3]>, after: &mut Motion, most: &mut f64| {
        let p = particles(s);
        // SAFETY: pass 1 is done for every chunk that reads chunk s's positions or
        // velocities or writes pair forces its pass 2 sums ([`Progress`]; with a halo, the
        // other segments read its ghosts instead, and its own worker computed its entries
        // between segments again before reporting its pass 1 done), so none of them
        // touches it again, and only this worker saw its count reach zero. The pair forces
        // read were all written by those passes and none is written again (pass 1 of each
        // chunk runs once; a ring's slots are reused only after this read).
        let (most_here, (d2, finite)) = unsafe {
            let f_chunk = match own {
                Some(f) => f,
                None => force.part(p.clone()),
            };
            let x_chunk = pos.part(p.clone());
            gather_chunk(nl.rstart(), index, pair_f.rows(), p.start, f_chunk, gather);
            let v_chunk = vel.part(p.clone());
            let u = update(s, &mut *x_chunk, v_chunk, f_chunk, aux.part(p.clone()));
            (u, chunk_displacement(x_chunk, &nl.x_build()[p], gather))
        };
        *most = most.max(most_here);
        after.merge(Motion {
            max_disp2: d2,
            finite,
        });
    };
    let worker = |w: usize| {
        progress.enter();
        if let Some(h) = halo {
            let t = segments.len();
            for k in (0..t).map(|k| (w + k) % t) {
                if !claimed[k].swap(true, AcqRel) {
                    copy_ghosts(h, k);
                }
            }
            // the others' copies, claimed by workers that have started: short waits
            while copied.load(Acquire) < t {
                std::hint::spin_loop();
            }
        }
        // SAFETY: the copied flags, none written after the copies were all counted above
        // (without a halo, or dry, none)
        let again_in: &[bool] =
            unsafe { std::slice::from_raw_parts(again_in.rows().as_ptr(), again_in_len) };
        let (mut motion, mut after, mut most) = (Motion::NONE, Motion::NONE, 0.0f64);
        // each pass 1 sums its chunk's forces here, not in `force`, so that for the chunks
        // completed right after it (all but a few) they are no stream to and from memory
        let mut buffer = [Vec3::zeros(); CHUNK];
        // the new flags of the entries computed again (those of pass 1 are kept)
        let mut again_flags = vec![false; halo.filter(|_| L::WET).map_or(0, Halo::longest_again)];
        while let Some(c) = progress.claim_pass1(w) {
            let (p, e) = (particles(c), nl.chunk_entries(c));
            let slots = match ring {
                Some(r) => r.slots(c, e.len()),
                None => e.clone(),
            };
            // SAFETY: this worker alone claimed chunk c's pass 1; until it is reported
            // done, no other worker touches the chunk's forces, flags or pair forces (its
            // completion waits for it; other chunks' ranges are disjoint from these; in a
            // ring, its slots are its segment's, holding no entry still to be read, or for
            // a chunk in a tail, which another worker may run, its own, read by no other
            // chunk's completion: [`crate::engine::neighbor::Ring`]). The particles it reads are
            // not updated before it is done ([`Progress`]), nor are ghosts.
            let (f_chunk, b_chunk, p_chunk) = unsafe {
                (
                    &mut buffer[..p.len()],
                    if L::WET {
                        flags.part(e.clone())
                    } else {
                        &mut []
                    },
                    pair_f.part(slots),
                )
            };
            let d = if pass.is_vector() {
                pair_pass_vector::<L, DAMP, SHEAR>(
                    law, &rd, p.start, f_chunk, b_chunk, p_chunk, pass,
                )
            } else {
                pair_pass::<L, DAMP, SHEAR, false>(law, &rd, p.start, f_chunk, b_chunk, p_chunk).1
            };
            motion.merge(d);
            if let (Some(h), Some(r)) = (halo, ring) {
                let (rank, [i, j], img, _) = h.again(c);
                if !i.is_empty() {
                    let at = r.again_base() + rank;
                    // SAFETY: the slots of chunk c's entries computed again, which only its
                    // completion reads, after this pass is reported done; the rows read are
                    // this chunk's (not updated before that either) and ghosts
                    let out = unsafe { pair_f.part(at..at + i.len()) };
                    let (fl_in, fl) = if L::WET {
                        (&again_in[rank..rank + i.len()], &mut again_flags[..i.len()])
                    } else {
                        (&[][..], &mut [][..])
                    };
                    again_pass::<L, DAMP, SHEAR>(&consts, &rd, [i, j], img, fl_in, out, fl);
                }
            }
            if let Some(r) = ring {
                // the entries read after their ring comes round again, or by another
                // worker, wait past the rings
                let (to, from) = r.far_of(c);
                // SAFETY: chunk c's far slots, past the rings, which no pass 1 writes; no
                // other worker touches them before chunk c's pass 1 is reported done
                let to = unsafe { pair_f.part(to) };
                for (t, &s) in to.iter_mut().zip(from) {
                    // SAFETY: a slot of this pass 1's output, just written; fenced below,
                    // before anything reads the copy or the count hands it on
                    unsafe { handoff.put(t, pair_f.rows().at(s as usize)) };
                }
            }
            // chunk c waits for no other pass 1: it is completed below, from the buffer;
            // else its forces go to `force`, for the worker that completes it
            let kept = progress.last_reader(c);
            if !kept {
                // SAFETY: chunk c's forces, which nothing reads before its pass 1 is
                // reported done
                let to = unsafe { force.part(p.clone()) };
                for (t, &f) in to.iter_mut().zip(&buffer[..p.len()]) {
                    // SAFETY: fenced below, as the copies
                    unsafe { handoff.put(t, f) };
                }
            }
            // what was streamed, ordered before the counts' release hands it on
            handoff.fence();
            let mut completed = false;
            for s in progress.finish_pass1(c) {
                let own = kept && s == c;
                completed |= own;
                complete(
                    s,
                    own.then(|| &mut buffer[..p.len()]),
                    &mut after,
                    &mut most,
                );
            }
            assert!(completed || !kept, "chunk {c} completed by its last reader");
        }
        progress.leave();
        (motion, after, most)
    };
    let (before, after, most) = match progress.workers() {
        1 => worker(0),
        t => (0..t).into_par_iter().map(worker).reduce(
            || (Motion::NONE, Motion::NONE, 0.0),
            |(mut m0, mut m1, a), (d0, d1, b)| {
                m0.merge(d0);
                m1.merge(d1);
                (m0, m1, a.max(b))
            },
        ),
    };
    assert!(
        progress.all_completed(),
        "every chunk completed by the sweep"
    );
    Swept {
        before,
        after,
        most,
    }
}

/// Can a sweep with `pass` on `workers` workers have a halo ([`Halo`])? On several, with
/// the AVX2 pass: the entries computed again take its arithmetic, and its reads, unlike
/// the AVX-512 pass's loads of eight particles, stay within a chunk's particles.
pub(crate) fn halo_applies(pass: Pass, workers: usize) -> bool {
    workers > 1 && pass == Pass::Avx2 && pass.available()
}

/// The entries a halo's worker computes again (`[i, j]`, `img` from [`Halo::again`], the
/// committed flags `fl_in` when wet), their forces into `out`, their new flags (wet) into
/// `fl_out`: the AVX2 pass's arithmetic ([`crate::engine::simd::pair_pass_listed_avx2`]), so the
/// same bits as pass 1 gave them on the other side.
fn again_pass<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
    consts: &crate::engine::simd::Consts,
    rd: &Reads,
    [i, j]: [&[u32]; 2],
    img: &[u8],
    fl_in: &[bool],
    out: &mut [Vec3],
    fl_out: &mut [bool],
) {
    #[cfg(target_arch = "x86_64")]
    {
        assert!(Pass::Avx2.available(), "AVX2 for a halo");
        let (ghosts, particles) = (rd.pos.len(), rd.nl.built_for());
        assert!(
            i.iter().all(|&g| (g as usize) < ghosts)
                && j.iter().all(|&q| (q as usize) < particles)
                && img.len() == i.len()
                && j.len() == i.len()
                && out.len() == i.len()
                && (!L::WET || (fl_in.len() == i.len() && fl_out.len() == i.len())),
            "a halo's entries for this list"
        );
        // SAFETY: AVX2 checked; the rows indexed are within the views (asserted), this
        // chunk's particles and ghosts, none written during the pass (the caller's
        // guarantee); the image codes come from the list's build (below 125).
        unsafe {
            crate::engine::simd::pair_pass_listed_avx2::<L, DAMP, SHEAR>(
                consts, rd.pos, rd.vel, rd.offsets, i, j, img, fl_in, out, fl_out,
            )
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (consts, rd, i, j, img, fl_in, out, fl_out);
        unreachable!("a halo is only laid out for the AVX2 pass")
    }
}

/// [`displacement`] of a run of particles, eight at a time with the AVX-512 pass (`pass`):
/// the same figures.
fn chunk_displacement(x: &[Vec3], x_build: &[Vec3], pass: Pass) -> (f64, bool) {
    assert_eq!(x.len(), x_build.len());
    #[cfg(target_arch = "x86_64")]
    if pass == Pass::Avx512 && pass.available() {
        // SAFETY: the CPU features checked; both runs have `x.len()` vectors, borrowed here
        return unsafe {
            crate::engine::simd::displacement_avx512(x.as_ptr(), x_build.as_ptr(), x.len())
        };
    }
    let _ = pass;
    displacement(x, x_build)
}

/// The pass 1 of an MD evaluation: `kernel`'s for `n` particles, scalar for a mixture of
/// species or with measurements.
fn pass1<L: ContactLaw>(law: &L, kernel: Kernel, n: usize, measure: bool) -> Pass {
    if measure || !law.single_species() {
        Pass::Scalar
    } else {
        kernel.pass(n)
    }
}

/// What a [`sweep`] found.
pub(crate) struct Swept {
    /// Displacements since the build of the positions the step started from.
    pub before: Motion,
    /// Displacements since the build of the positions it left.
    pub after: Motion,
    /// The largest value the update returned.
    pub most: f64,
}

/// The image offsets of the list's entries in a table of 128 (image codes are below 125),
/// so that `img & 127` indexes it without a bounds check.
fn offsets128(nl: &NeighborList, bx: &LeBox) -> [Vec3; 128] {
    let mut t = [Vec3::zeros(); 128];
    t[..125].copy_from_slice(&nl.offsets(bx));
    t
}

/// Pass 1 over the particles `i0..i0 + f_chunk.len()`: every entry's pair force into
/// `p_chunk` (zero beyond the range), their sum onto the first particle, the new bridge
/// flags into `b_chunk` (wet), the measurements of these entries, and the particles'
/// largest displacement since the list's build.
///
/// Branch-free where the result allows it: the sum takes every entry's force (a pair
/// apart contributes an exact zero, which leaves the sum's bits unchanged), and the
/// species lookup is skipped for a single species.
#[inline(never)]
fn pair_pass<L: ContactLaw, const DAMP: bool, const SHEAR: bool, const MEASURE: bool>(
    law: &L,
    rd: &Reads,
    i0: usize,
    f_chunk: &mut [Vec3],
    b_chunk: &mut [bool],
    p_chunk: &mut [Vec3],
) -> (Measure, Motion) {
    let (nl, offsets) = (rd.nl, rd.offsets);
    let (pos, vel, species) = (rd.pos, rd.vel, rd.species);
    let n = pos.len();
    let mut m = Measure {
        max_overlap: f64::NEG_INFINITY,
        ..Default::default()
    };
    let (start, j_all, img_all) = (nl.start(), rd.j, nl.img());
    let x_build = &nl.x_build()[i0..i0 + f_chunk.len()];
    let (mut max_d2, mut finite) = (0.0f64, true);
    let e_base = start[i0] as usize;
    let mono = law.single_species();
    let c_mono = *law.coeffs(0, 0);
    let flags_in: &[bool] = if L::WET { &nl.bridge } else { &[] };
    for (k, f_out) in f_chunk.iter_mut().enumerate() {
        let i = i0 + k;
        // SAFETY: `i < n`, a particle of this chunk, which no one writes before this pass
        // is done (`sweep`)
        let xi = unsafe { pos.at(i) };
        let d2 = (xi - x_build[k]).norm_squared();
        finite &= d2.is_finite();
        max_d2 = max_d2.max(d2);
        // SAFETY: as above
        let vi = if DAMP {
            unsafe { vel.at(i) }
        } else {
            Vec3::zeros()
        };
        let si = species[i] as usize;
        let mut fi = Vec3::zeros();
        let (e0, e1) = (start[i] as usize, start[i + 1] as usize);
        let len = e1 - e0;
        // every slice re-cut to `len`, so indexing by `q < len` needs no bounds check
        let js = &j_all[e0..e1][..len];
        let imgs = &img_all[e0..e1][..len];
        let pf = &mut p_chunk[e0 - e_base..e1 - e_base][..len];
        let (fl_in, fl_out): (&[bool], &mut [bool]) = if L::WET {
            (
                &flags_in[e0..e1][..len],
                &mut b_chunk[e0 - e_base..e1 - e_base][..len],
            )
        } else {
            (&[], &mut [])
        };
        for q in 0..len {
            let j = js[q] as usize;
            let pf_q = &mut pf[q];
            debug_assert!(
                j > i && j < n,
                "list entry {j} of particle {i}, {n} particles"
            );
            // SAFETY: the list was built for `n` particles (checked by `prepare_pass1`), so
            // `j < n` = the length of `pos`, `vel` and `species`; and `j > i` (a half list
            // in slot order), a particle no one writes before this pass is done (`sweep`).
            let xj = unsafe { pos.at(j) };
            let r = xi - xj - offsets[(imgs[q] & 127) as usize];
            let r2 = r.norm_squared();
            let c = if mono {
                &c_mono
            } else {
                // SAFETY: as above
                law.coeffs(si, unsafe { *species.get_unchecked(j) } as usize)
            };
            // generous early exit: the law itself decides at the range boundary
            if r2 > c.range2_guard {
                *pf_q = Vec3::zeros();
                if L::WET {
                    fl_out[q] = false; // s > d_c: no bridge survives here
                }
                continue;
            }
            let rl = r2.sqrt();
            let delta = c.sigma - rl;
            let bridge_in = L::WET && fl_in[q];
            let (f_s, bridge) = law.static_force(c, delta, bridge_in);
            if L::WET {
                fl_out[q] = bridge;
            }
            let inv_r = 1.0 / rl;
            let mut f = f_s;
            if DAMP && delta >= 0.0 {
                // SAFETY: as above
                let du = vi - unsafe { vel.at(j) };
                let dv = if SHEAR {
                    rd.bx.lab_relative_velocity(du, r)
                } else {
                    du
                };
                let v_n = dv.dot(&r) * inv_r;
                f += law.damping_force(delta, v_n);
            }
            let fv = r * (f * inv_r);
            *pf_q = fv;
            fi += fv;
            if MEASURE {
                m.n_bridges += bridge as u64;
                m.max_overlap = m.max_overlap.max(delta);
                if f != 0.0 {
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
        }
        *f_out = fi;
    }
    (
        m,
        Motion {
            max_disp2: max_d2,
            finite,
        },
    )
}

/// The constants of the vector passes (the first species' coefficients: they serve a
/// single species).
fn vector_consts<L: ContactLaw>(law: &L, bx: &LeBox) -> crate::engine::simd::Consts {
    let c = law.coeffs(0, 0);
    crate::engine::simd::Consts {
        sigma: c.sigma,
        range2_guard: c.range2_guard,
        k_n: law.k_n(),
        neg_xi_n: -law.xi_n(),
        f0: c.f0,
        sh_scale: c.sh_scale,
        d_c: c.d_c,
        gammadot: bx.gammadot,
    }
}

/// Pass 1 over one chunk by a vector pass ([`crate::engine::simd`]): outputs as [`pair_pass`]
/// without measurements. The caller chose `pass` by [`Kernel::pass`] (so the CPU runs it
/// and `n` fits its offsets) and checked that the law has one species.
fn pair_pass_vector<L: ContactLaw, const DAMP: bool, const SHEAR: bool>(
    law: &L,
    rd: &Reads,
    i0: usize,
    f_chunk: &mut [Vec3],
    b_chunk: &mut [bool],
    p_chunk: &mut [Vec3],
    pass: Pass,
) -> Motion {
    #[cfg(target_arch = "x86_64")]
    {
        let nl = rd.nl;
        let consts = vector_consts(law, &rd.bx);
        let chunk = crate::engine::simd::Chunk {
            pos: rd.pos,
            vel: rd.vel,
            x_build: &nl.x_build()[i0..i0 + f_chunk.len()],
            start: nl.start(),
            j: rd.j,
            img: nl.img(),
            owner: nl.owner(),
            flags_in: if L::WET { &nl.bridge } else { &[] },
            offsets: rd.offsets,
            i0,
            // the next chunk's first reads, to prefetch (chunks are CHUNK-aligned)
            ahead: rd.ahead(i0 / CHUNK),
        };
        assert!(
            pass.is_vector() && pass.available(),
            "a vector pass this CPU runs"
        );
        // SAFETY: the CPU features checked; the callers checked that the list was built for
        // `n = pos.len() <= MAX_VECTOR_PARTICLES` particles (so every `j < n`, every first
        // read the pass prefetches too, every image code below 125) with flags beside its
        // entries when wet, and cut the output slices at this chunk's first entry; the
        // particles it reads, this chunk's and later ones, are not written before the pass
        // is done (`sweep`).
        let (max_disp2, finite) = unsafe {
            if pass == Pass::Avx512 {
                crate::engine::simd::pair_pass_avx512::<L, DAMP, SHEAR>(
                    &consts, &chunk, f_chunk, b_chunk, p_chunk,
                )
            } else {
                crate::engine::simd::pair_pass_avx2::<L, DAMP, SHEAR>(
                    &consts, &chunk, f_chunk, b_chunk, p_chunk,
                )
            }
        };
        Motion { max_disp2, finite }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (law, rd, i0, f_chunk, b_chunk, p_chunk, pass);
        unreachable!("the vector pass is only selected on x86-64")
    }
}

/// Entries per particle that [`gather_pass`] sums without a data-dependent branch.
const GATHER_BLOCK: usize = 8;

/// Pass 2 over the particles `j0..j0 + f_chunk.len()`: subtract the forces of the entries
/// in which each is the second particle, in the order of the transposed index. `pair_f`
/// must hold one force per entry of `nl` and a zero after them (as [`pair_forces`] leaves
/// it).
///
/// A particle with at most `GATHER_BLOCK` (eight) such entries (nearly all of them in a packing)
/// is summed over exactly that many, the missing ones read as the zero at the end of
/// `pair_f`: a fixed trip count, so no branch mispredicted per particle. The bits are those
/// of the plain sum: it starts at +0 and so is never -0, and adding +0 leaves any other
/// value unchanged.
pub fn gather_pass(
    nl: &NeighborList,
    pair_f: &[Vec3],
    j0: usize,
    f_chunk: &mut [Vec3],
    pass: Pass,
) {
    let m = nl.entries();
    assert!(
        pair_f.len() == m + 1 && pair_f[m] == Vec3::zeros(),
        "one pair force per list entry and a zero after them"
    );
    // SAFETY: the length asserted above; nobody writes `pair_f` while it is borrowed here
    unsafe {
        gather_chunk(
            nl.rstart(),
            nl.rentry(),
            Rows::of(pair_f),
            j0,
            f_chunk,
            pass,
        )
    }
}

/// [`gather_pass`] on pair forces that may be written elsewhere meanwhile, at the
/// positions `index` gives for the transposed index (`rentry`, or a ring's slots).
///
/// # Safety
/// `index` is `rentry` of the list `rstart` belongs to, or its [`crate::engine::neighbor::Ring`]'s
/// `rslot`, with `pair_f` one force per entry or the ring's buffer, each ending with a
/// zero; no thread writes the pair forces of the entries in which these particles are
/// second, nor that zero, during the pass.
#[inline(never)]
unsafe fn gather_chunk(
    rstart: &[u32],
    index: &[u32],
    pair_f: Rows<Vec3>,
    j0: usize,
    f_chunk: &mut [Vec3],
    pass: Pass,
) {
    let zero = pair_f.len() - 1;
    let rs = &rstart[j0..j0 + f_chunk.len() + 1];
    #[cfg(target_arch = "x86_64")]
    if pass.is_vector() && pass.available() {
        // SAFETY: the CPU has the pass's features (checked); `rs` are offsets into
        // `index`, whose values (entries of the list or slots of its ring, written only by
        // their builds) are below `zero < pair_f.len()`, not written meanwhile (the
        // caller's guarantee).
        unsafe {
            if pass == Pass::Avx512 {
                crate::engine::simd::gather_avx512(rs, index, pair_f, f_chunk)
            } else {
                crate::engine::simd::gather_avx2(rs, index, pair_f, f_chunk)
            }
        };
        return;
    }
    let _ = pass;
    for (k, f) in f_chunk.iter_mut().enumerate() {
        let (a, b) = (rs[k] as usize, rs[k + 1] as usize);
        let mut s = Vec3::zeros();
        if b - a <= GATHER_BLOCK && a + GATHER_BLOCK <= index.len() {
            let block = &index[a..a + GATHER_BLOCK];
            for (l, &e) in block.iter().enumerate() {
                let e = if a + l < b { e as usize } else { zero };
                // SAFETY: every `index` value is an entry of the list or a slot of its
                // ring (only their builds write them), below `zero`, the last of
                // `pair_f`'s elements, not written meanwhile (the caller's guarantee).
                s += unsafe { pair_f.at(e) };
            }
        } else {
            for &e in &index[a..b] {
                // SAFETY: as above
                s += unsafe { pair_f.at(e as usize) };
            }
        }
        *f -= s;
    }
}

/// One interacting pair (`F_ij != 0`), by slot, with `i < j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub i: u32,
    pub j: u32,
    /// Static force `F_s` (positive repulsive).
    pub f_static: f64,
    /// Overlap `D` (negative for a stretched bridge).
    pub delta: f64,
    /// `r_ij = r_i - r_j` (minimum image).
    pub r: Vec3,
}

/// All pairs with a non-zero static force, from the committed bridge flags (no damping:
/// the list is for the analysis of states at rest). Serial; for analysis, not for MD.
pub fn contact_list<L: ContactLaw>(law: &L, inp: &Inputs) -> Vec<Contact> {
    let nl = inp.nlist;
    let offsets = nl.offsets(&inp.bx);
    let mut out = Vec::new();
    for i in 0..inp.pos.len() {
        for e in nl.start()[i] as usize..nl.start()[i + 1] as usize {
            let j = nl.j()[e] as usize;
            let r = inp.pos[i] - inp.pos[j] - offsets[nl.img()[e] as usize];
            let c = law.coeffs(inp.species[i] as usize, inp.species[j] as usize);
            let delta = c.sigma - r.norm();
            let bridge = L::WET && nl.bridge[e];
            let (f_s, _) = law.static_force(c, delta, bridge);
            if f_s != 0.0 {
                let (a, b) = (i.min(j) as u32, i.max(j) as u32);
                let r = if i < j { r } else { -r };
                out.push(Contact {
                    i: a,
                    j: b,
                    f_static: f_s,
                    delta,
                    r,
                });
            }
        }
    }
    out
}
