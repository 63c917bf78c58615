//! Cell list + Verlet list with skin, under Lees–Edwards strain.
//!
//! * The list is a *half* list: each pair once, as `i -> j` with slot `j > i`. A transposed
//!   index (`rstart`, `rentry`) lists for each particle the entries in which it is `j`, so
//!   forces are gathered per particle in a fixed order — the result does not depend on the
//!   number of threads (see [`crate::engine::force`]).
//! * Each entry stores the periodic image of `j` it refers to. Positions are wrapped only
//!   at a rebuild, so images stay valid between rebuilds; the image offset is recomputed
//!   from the current strain every evaluation (the Lees–Edwards shift moves continuously).
//! * Rebuild when `2 max|x - x_build| + |gamma - gamma_build| L + deformation > skin`, a
//!   bound on how much any pair distance can have changed since the build.
//! * Bridge flags live beside the entries (double-buffered: committed / tentative) and are
//!   carried through a rebuild — each new entry's pair looked up among the old entries
//!   through the re-sorting's permutation (a set given by particle id at a build that
//!   follows `set_bridges`) — so they survive re-sorting and wrapping.
//!   A bridged pair has `s <= d_c`, hence lies inside the list cutoff `range + skin`: it is
//!   never dropped while the bridge can exist.
//! * At every rebuild particles are sorted by cell (counting sort) for memory locality.
//!   The list records which particles each chunk's pass 1 reads first
//!   ([`NeighborList::first_reads`]), for the pass before it to prefetch.
//! * For the force loop's sweep, the list lays out on first use where each entry's pair
//!   force is kept: rings of slots reused layer after layer ([`Ring`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use rayon::prelude::*;

use crate::engine::space::{Image, LeBox, Vec3};
use crate::engine::state::{BridgeIndex, BridgeSet, State};

/// Particles per parallel work item; fixed so that reductions have a fixed order.
pub const CHUNK: usize = 256;

/// Particles per parallel work item of the displacement check.
const DISPLACEMENT_CHUNK: usize = 4096;

#[derive(Debug, Clone)]
pub struct NeighborList {
    /// Verlet skin beyond the largest interaction range.
    pub skin: f64,
    /// List cutoff `max_range + skin` at the last build.
    pub cutoff: f64,
    /// Entries of particle `i` are `start[i]..start[i+1]`. The index arrays are private:
    /// only [`NeighborList::build`] writes them, so every `j` is below the number of
    /// particles it was built for and every `rentry` below the number of entries, which the
    /// force loop relies on to index without bounds checks (read them with the accessors).
    start: Vec<u32>,
    j: Vec<u32>,
    img: Vec<Image>,
    /// First particle of each entry, counted from the first particle of its work item of
    /// [`CHUNK`] particles (so that a `u8` holds it), for the vector pass's entry stream.
    owner: Vec<u8>,
    /// Per chunk of [`CHUNK`] particles, the chunks whose particles its pass 1 reads:
    /// `reads[reads_start[c]..reads_start[c + 1]]`, ascending.
    reads_start: Vec<u32>,
    reads: Vec<u32>,
    /// Entries in which particle `j` is the second member: `rentry[rstart[j]..rstart[j+1]]`.
    rstart: Vec<u32>,
    rentry: Vec<u32>,
    /// Per chunk, the particles of later chunks its pass 1 reads before any other chunk's
    /// pass does: `first[first_start[c]..first_start[c + 1]]`, in the order of its entries
    /// (each particle in at most one chunk's).
    first_start: Vec<u32>,
    first: Vec<u32>,
    /// Number of particles of the last build (0 before the first).
    n_built: usize,
    /// Committed bridge flag of each entry (wet laws only; empty when dry).
    pub bridge: Vec<bool>,
    /// Flags written by the last force evaluation, committed by [`NeighborList::commit`].
    pub bridge_next: Vec<bool>,
    /// Integer strain the images refer to.
    pub gamma_ref: f64,
    x_build: Vec<Vec3>,
    gamma_build: f64,
    deformation: f64,
    pending: Option<BridgeSet>,
    valid: bool,
    /// Largest `|x - x_build|^2` of the positions a sweep left, for the next step's
    /// rebuild check ([`NeighborList::take_displacement_hint`]).
    hint: Option<f64>,
    /// Number of builds so far.
    pub builds: u64,
    /// Wall time spent in builds so far, in seconds (for the benchmark's neighbour share).
    pub build_seconds: f64,
    /// The pair-force rings of a sweep, laid out on first use after a build.
    ring: RingCache,
    /// This build's id ([`NeighborList::build_id`]).
    build_id: u64,
}

/// The last build id handed out, over all lists of the process.
static BUILD_IDS: AtomicU64 = AtomicU64::new(0);

fn next_build_id() -> u64 {
    BUILD_IDS.fetch_add(1, Ordering::Relaxed) + 1
}

/// A cell index `raw` in `-nc..2 nc` wrapped into `0..nc`, with the image it lies in
/// (`-1`, `0` or `1`); comparisons, not integer divisions, in the build's inner loop.
#[inline(always)]
fn wrap_cell(raw: i64, nc: usize) -> (usize, i32) {
    let nc = nc as i64;
    debug_assert!((-nc..2 * nc).contains(&raw));
    if raw < 0 {
        ((raw + nc) as usize, -1)
    } else if raw >= nc {
        ((raw - nc) as usize, 1)
    } else {
        (raw as usize, 0)
    }
}

/// The largest `|x - x_build|^2` over a run of particles, and whether all were finite
/// (`max` alone would skip a NaN); branch-free, so the loop vectorises.
pub(crate) fn displacement(x: &[Vec3], x_build: &[Vec3]) -> (f64, bool) {
    let (mut m, mut finite) = (0.0f64, true);
    for (x, x0) in x.iter().zip(x_build) {
        let d2 = (x - x0).norm_squared();
        finite &= d2.is_finite();
        m = m.max(d2);
    }
    (m, finite)
}

/// The pair forces of a sweep in buffers that cycle through the cache, instead of one
/// force per entry: a step writes and reads them once each, and at N = 1e5 the whole array
/// (24 B per entry, 4.6 entries per particle in a packing at phi = 0.66 with skin 0.1) is
/// a stream to and from memory, while a ring the size of the few layers of cells a worker
/// has in flight stays in cache.
///
/// The sweep's workers (`force::sweep`) each run the passes 1 of their own segment of
/// chunks ([`NeighborList::segments`]) in order, each pass 1 followed by the completions
/// (pass 2) it allows; a worker with none left takes passes from the back of another
/// segment's *tail* (its last chunks, [`Ring::tails`]; none on one worker). An entry's
/// force is written by its first particle's chunk `a` and read by its second's, `b >= a`,
/// once every chunk that reads `b` has done its pass 1: right after `b`'s own pass 1, on
/// the same worker, when those readers are all in `b`'s segment and `b` is not in a tail
/// (*inner* chunks `b`; `a`, one of them, is then in it too). That is within about one
/// layer of cells for most entries, two across the Lees–Edwards boundary in `y` (cells are
/// in `x`-fastest order).
///
/// Each segment has a ring of `ring_len()` slots; chunk `c`'s entries get the slots
/// `base(c)..base(c) + len(c)` of its segment's ring, placed one after the other and from
/// the ring's start again when the next does not fit: contiguous for pass 1's output. An
/// entry is *near* when `b` is inner and no chunk after `a` up to `b` is given one of its
/// slots. The others are *far*: those across the periodic boundary in `z`, read a box
/// later, and those read by a chunk that another worker's pass 1 also reads, read whenever
/// that worker gets there, or in a tail's chunk. They are copied after `a`'s pass 1 to
/// slots past the rings, one per far entry, chunk after chunk, each chunk's in the order
/// pass 2 reads them (by second particle, then entry). A tail chunk's entries, whose
/// pass may run out of its segment's order on another worker, write no ring: they have
/// slots of their own past the far copies (`base(c)` there). Pass 2 reads each entry of
/// the transposed index at its slot ([`Ring::rslot`]); the buffer's last slot is the zero
/// it pads its sums with.
///
/// A ring is sized to the most entries from the start of a near entry's first chunk to the
/// end of its second's (among those spanning at most half the list), plus the longest
/// chunk (the slots skipped at a wrap), so that every such entry is near.
#[derive(Debug)]
pub struct Ring {
    /// The segments of chunks it is laid out for, one per worker of the sweep.
    segments: Vec<std::ops::Range<usize>>,
    /// Slots per segment's ring; the far entries' copies follow the `workers` rings.
    len: usize,
    /// Per chunk, its first slot.
    base: Vec<u32>,
    /// Far entries of chunk `c`: `far_slot[far_start[c]..far_start[c + 1]]`, the ring slots
    /// they are copied from, the `k`-th to slot `far_base() + k`.
    far_start: Vec<u32>,
    far_slot: Vec<u32>,
    /// Per segment, the first chunk of its tail, whose passes 1 another worker may take
    /// ([`crate::engine::parallel::par::steal_tails`]): a tail chunk's entries have slots of their own past
    /// the far copies (so it writes no ring), and the entries it is second in are far.
    tails: Vec<usize>,
    /// Slots of the tails' entries.
    direct: usize,
    /// Slots of the entries a halo's workers compute again ([`crate::engine::parallel::halo::Halo`]), past
    /// the tails' (none without a halo).
    again: usize,
    /// The slot of each entry of the transposed index (`rentry`), position for position.
    rslot: Vec<u32>,
}

impl Ring {
    /// The layout of `nl`'s pair forces for the segments `segs`, or `None` when the buffer
    /// would hold more forces than there are entries, or on one worker more than half as
    /// many (small systems, whose forces stay in cache anyway; more workers need more
    /// rings). On several workers a ring as long as the worker's share of the entries still
    /// pays: it stays in the worker's core's cache, where that share of one slot per entry
    /// need not (N = 1e4 on two workers, a buffer of 0.59 slots per entry, 3–6 % faster;
    /// `validation/PERFORMANCE.md`, thirteenth round; 0.80 with the tails' slots).
    fn layout(nl: &NeighborList, segs: &[std::ops::Range<usize>]) -> Option<Ring> {
        let tails = crate::engine::parallel::par::steal_tails(segs);
        Ring::layout_with(nl, segs, &tails, (&nl.reads_start, &nl.reads), None)
    }

    /// The layout of a sweep with a halo ([`crate::engine::parallel::halo::Halo`]): no tails, the chunks
    /// reading only their own segment's (`reads`, as [`NeighborList::chunk_reads`]), and
    /// the entries between segments (`again[e]`, their rank among those computed again,
    /// else `u32::MAX`) written by pass 1 to a slot of its ring that nothing reads, their
    /// forces read at the slots of the copies computed again (from [`Ring::again_base`],
    /// by rank).
    pub(crate) fn for_halo(
        nl: &NeighborList,
        segs: &[std::ops::Range<usize>],
        reads: (&[u32], &[u32]),
        again: &[u32],
    ) -> Option<Ring> {
        let ends: Vec<usize> = segs.iter().map(|r| r.end).collect();
        Ring::layout_with(nl, segs, &ends, reads, Some(again))
    }

    /// [`Ring::layout`] with tails from `tails` (per segment; its end for none), the
    /// chunks' reads `reads` and the entries computed again `again` (with a halo).
    fn layout_with(
        nl: &NeighborList,
        segs: &[std::ops::Range<usize>],
        tails: &[usize],
        reads: (&[u32], &[u32]),
        again: Option<&[u32]>,
    ) -> Option<Ring> {
        let (m, nch) = (nl.entries(), nl.n_built.div_ceil(CHUNK));
        if nch < 4 {
            return None;
        }
        let longest = (0..nch)
            .map(|c| nl.chunk_entries(c).len())
            .max()
            .unwrap_or(0);
        let inner = inner_chunks(segs, tails, reads.0, reads.1);
        let between = |e: usize| again.is_some_and(|a| a[e] != u32::MAX);
        // the most entries a near entry holds in flight: its first chunk's start to the end
        // of its second's, among those spanning at most half the list
        let mut span = 0;
        for a in 0..nch {
            let ea = nl.chunk_entries(a);
            for (e, &jj) in ea.clone().zip(&nl.j[ea.clone()]) {
                let b = jj as usize / CHUNK;
                let need = nl.chunk_entries(b).end - ea.start;
                if inner[b] && need <= m / 2 && !between(e) {
                    span = span.max(need);
                }
            }
        }
        let len = span + longest;
        let rings = segs.len();
        let most = if rings > 1 { m } else { m / 2 };
        if rings * len > most {
            return None;
        }
        let ring = Ring::place(nl, segs, tails, &inner, len, again);
        (ring.buffer_len() <= most + ring.again).then_some(ring)
    }

    /// The layout with rings of `len` slots (at least the longest chunk's entries) for the
    /// segments `segs` with tails from `tails` (per segment; its end for none), inner
    /// chunks `inner` (none of a tail's) and the entries computed again `again` (ranks, as
    /// [`Ring::for_halo`]).
    fn place(
        nl: &NeighborList,
        segs: &[std::ops::Range<usize>],
        tails: &[usize],
        inner: &[bool],
        len: usize,
        again: Option<&[u32]>,
    ) -> Ring {
        let between = |e: usize| again.is_some_and(|a| a[e] != u32::MAX);
        let seg = crate::engine::parallel::par::segment_of(segs);
        let tail = |c: usize| c >= tails[seg[c]];
        let (nch, workers) = (seg.len(), segs.len());
        let chunk_len = |c: usize| nl.chunk_entries(c).len();
        // slots, chunk after chunk in each segment's ring, from its start again when the
        // next chunk does not fit; a tail's chunks get theirs past the far copies, below
        let mut base = Vec::with_capacity(nch);
        let mut at = 0;
        for c in 0..nch {
            if tail(c) {
                base.push(0);
                continue;
            }
            assert!(chunk_len(c) <= len, "a ring shorter than a chunk's entries");
            if c == 0 || seg[c] != seg[c - 1] || at + chunk_len(c) > len {
                at = 0;
            }
            base.push((seg[c] * len + at) as u32);
            at += chunk_len(c);
        }
        // the first later chunk given one of chunk a's slots (nch if none)
        let overlap = |a: usize, c: usize| {
            let (ba, bc) = (base[a] as usize, base[c] as usize);
            chunk_len(a) > 0 && chunk_len(c) > 0 && bc < ba + chunk_len(a) && ba < bc + chunk_len(c)
        };
        let far_base = workers * len;
        // the near entries' slots; the far ones marked, counted per chunk
        const FAR: u32 = u32::MAX;
        let mut slot_of = vec![0u32; nl.entries()];
        let mut far_start = vec![0u32; nch + 1];
        // each chunk's first entry (and the entries' end)
        let firsts: Vec<usize> = (0..=nch).map(|c| nl.chunk_entries(c).start).collect();
        for a in 0..nch {
            if tail(a) {
                // its own slots, below (a tail writes no ring slot)
                continue;
            }
            let kill = (a + 1..nch)
                .take_while(|&c| seg[c] == seg[a])
                .find(|&c| !tail(c) && overlap(a, c))
                .unwrap_or(nch);
            let mut far = 0;
            let ea = firsts[a]..firsts[a + 1];
            let e0 = ea.start;
            for (k, (slot, &j)) in slot_of[ea.clone()].iter_mut().zip(&nl.j[ea]).enumerate() {
                let b = j as usize / CHUNK;
                // b inner: a, one of its readers, is in its segment; an entry between
                // segments with a halo is written here and read nowhere
                if (inner[b] && b < kill) || between(e0 + k) {
                    *slot = base[a] + k as u32;
                } else {
                    *slot = FAR;
                    far += 1;
                }
            }
            far_start[a + 1] = far;
        }
        for a in 0..nch {
            far_start[a + 1] += far_start[a];
        }
        // the tails' entries, in entry order past the far copies
        let mut direct = 0;
        for a in (0..nch).filter(|&a| tail(a)) {
            let ea = nl.chunk_entries(a);
            base[a] = (far_base + far_start[nch] as usize + direct) as u32;
            for (k, e) in ea.clone().enumerate() {
                slot_of[e] = base[a] + k as u32;
            }
            direct += ea.len();
        }
        // each chunk's far copies in the order pass 2 reads them: by second particle, then
        // entry (the transposed index's order), so that a completion reads the copies of
        // another chunk's entries in runs rather than one line per entry (on two threads
        // at N = 1e4, 1–3 % faster; `validation/PERFORMANCE.md`, sixteenth round)
        let mut next = far_start.clone();
        let mut far_slot = vec![0u32; far_start[nch] as usize];
        let again_base = far_base + far_start[nch] as usize + direct;
        let rslot = nl
            .rentry
            .iter()
            .map(|&e| {
                let e = e as usize;
                if between(e) {
                    let rank = again.expect("a halo's entries")[e];
                    return (again_base + rank as usize) as u32;
                }
                if slot_of[e] != FAR {
                    return slot_of[e];
                }
                let a = firsts.partition_point(|&f| f <= e) - 1;
                let k = next[a] as usize;
                next[a] += 1;
                far_slot[k] = base[a] + (e - firsts[a]) as u32;
                (far_base + k) as u32
            })
            .collect();
        Ring {
            segments: segs.to_vec(),
            len,
            base,
            far_start,
            far_slot,
            tails: tails.to_vec(),
            direct,
            again: again.map_or(0, |a| a.iter().filter(|&&r| r != u32::MAX).count()),
            rslot,
        }
    }

    /// The segments of chunks it is laid out for, one per worker.
    pub fn segments(&self) -> &[std::ops::Range<usize>] {
        &self.segments
    }

    /// Segments (workers) it is laid out for.
    pub fn workers(&self) -> usize {
        self.segments.len()
    }

    /// Slots in each segment's ring.
    pub fn ring_len(&self) -> usize {
        self.len
    }

    /// The slot of the first far entry's copy (past the rings).
    pub fn far_base(&self) -> usize {
        self.workers() * self.len
    }

    /// Number of far entries.
    pub fn far(&self) -> usize {
        self.far_slot.len()
    }

    /// Length of the buffer: the rings, the far entries' copies, the tails' entries, the
    /// entries a halo's workers compute again and a zero.
    pub fn buffer_len(&self) -> usize {
        self.again_base() + self.again + 1
    }

    /// The slot of the first entry a halo's worker computes again (past the tails').
    pub fn again_base(&self) -> usize {
        self.far_base() + self.far() + self.direct
    }

    /// Per segment, the first chunk of its tail (its end if it has none): the passes 1
    /// another worker may take (the sweep's `par::Progress`).
    pub fn tails(&self) -> &[usize] {
        &self.tails
    }

    /// The slots of chunk `c`'s entries, `len_c` of them.
    pub fn slots(&self, c: usize, len_c: usize) -> std::ops::Range<usize> {
        let b = self.base[c] as usize;
        b..b + len_c
    }

    /// Chunk `c`'s far entries: the slots of their copies and the ring slots to copy them
    /// from.
    pub fn far_of(&self, c: usize) -> (std::ops::Range<usize>, &[u32]) {
        let (a, b) = (self.far_start[c] as usize, self.far_start[c + 1] as usize);
        (
            self.far_base() + a..self.far_base() + b,
            &self.far_slot[a..b],
        )
    }

    /// [`NeighborList::rentry`] with each entry replaced by its slot.
    pub fn rslot(&self) -> &[u32] {
        &self.rslot
    }
}

/// Per chunk, is it read only by chunks of its own segment of `segs`, and not in its tail
/// (from `tails[k]` for segment `k`)? The reads are [`NeighborList::chunk_reads`].
fn inner_chunks(
    segs: &[std::ops::Range<usize>],
    tails: &[usize],
    reads_start: &[u32],
    reads: &[u32],
) -> Vec<bool> {
    let seg = crate::engine::parallel::par::segment_of(segs);
    let mut inner = vec![true; seg.len()];
    for (r, &t) in segs.iter().zip(tails) {
        inner[t..r.end].fill(false);
    }
    for c in 0..seg.len() {
        for &r in &reads[reads_start[c] as usize..reads_start[c + 1] as usize] {
            if seg[r as usize] != seg[c] {
                inner[r as usize] = false;
            }
        }
    }
    inner
}

/// Layouts kept per build, for the last numbers of workers laid out for (a benchmark
/// alternating thread pools; a run uses one).
const RING_LAYOUTS: usize = 2;

/// A sweep's layout for one number of workers: its segments of chunks
/// ([`crate::engine::parallel::par::balanced_segments`]) and rings, laid out on first use
/// (a halo's layout is kept beside the list: [`crate::engine::parallel::halo::Halos`]).
type Layout = (
    Arc<[std::ops::Range<usize>]>,
    Arc<OnceLock<Option<Arc<Ring>>>>,
);

/// The layouts of the last numbers of workers [`NeighborList::ring`] or
/// [`NeighborList::segments`] laid out for, the first laid out first.
#[derive(Debug, Default)]
struct RingCache(Mutex<Vec<(usize, Layout)>>);

impl Clone for RingCache {
    fn clone(&self) -> Self {
        RingCache(Mutex::new(self.0.lock().expect("ring cache").clone()))
    }
}

/// The bridges a build carries over to its new entries.
enum Carry {
    /// No bridges (a dry law, or flags for another number of particles).
    Nothing,
    /// A set by particle id.
    Ids(BridgeSet),
    /// The flags of the list being replaced, by entry (its `start`, `j` and flags, in the
    /// slots before the build's permutation).
    Slots {
        start: Vec<u32>,
        j: Vec<u32>,
        bridge: Vec<bool>,
    },
}

impl NeighborList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            cutoff: 0.0,
            start: Vec::new(),
            j: Vec::new(),
            img: Vec::new(),
            owner: Vec::new(),
            reads_start: Vec::new(),
            reads: Vec::new(),
            rstart: Vec::new(),
            rentry: Vec::new(),
            first_start: Vec::new(),
            first: Vec::new(),
            n_built: 0,
            bridge: Vec::new(),
            bridge_next: Vec::new(),
            gamma_ref: 0.0,
            x_build: Vec::new(),
            gamma_build: 0.0,
            deformation: 0.0,
            pending: None,
            valid: false,
            hint: None,
            builds: 0,
            build_seconds: 0.0,
            ring: RingCache::default(),
            build_id: next_build_id(),
        }
    }

    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Force a rebuild at the next evaluation (bridge flags are kept).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    pub fn entries(&self) -> usize {
        self.j.len()
    }

    /// Entries of particle `i` are `start()[i]..start()[i + 1]`.
    pub fn start(&self) -> &[u32] {
        &self.start
    }

    /// Second particle (slot) of each entry.
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// Periodic image code of each entry's second particle (see [`LeBox::offset_table`]).
    pub fn img(&self) -> &[Image] {
        &self.img
    }

    /// First particle of each entry less the first particle of its chunk: entry `e` of
    /// the chunk starting at particle `i0` belongs to particle `i0 + owner()[e]`.
    pub fn owner(&self) -> &[u8] {
        &self.owner
    }

    /// The entries of chunk `c` of [`CHUNK`] particles (those of particles `c * CHUNK..`).
    pub fn chunk_entries(&self, c: usize) -> std::ops::Range<usize> {
        let n = self.n_built;
        self.start[(c * CHUNK).min(n)] as usize..self.start[((c + 1) * CHUNK).min(n)] as usize
    }

    /// Per chunk `c` of [`CHUNK`] particles (`c * CHUNK..`), the chunks whose particles
    /// its pass 1 reads, ascending, as `reads[reads_start[c]..reads_start[c + 1]]` of
    /// `(reads_start, reads)`: `c` itself, the next one (a vector load of eight particles
    /// may reach into it) and those of its entries' second particles — which are also the
    /// chunks whose pass 2 sums pair forces `c` writes. Later chunks only, a half list
    /// being in slot order, but for the periodic boundary, which the first chunks read
    /// across into the last ones. For the one-sweep step of the force loop.
    pub fn chunk_reads(&self) -> (&[u32], &[u32]) {
        (&self.reads_start, &self.reads)
    }

    /// The particles of later chunks that chunk `c`'s pass 1 reads first, before any other
    /// chunk's pass 1 (empty past the last chunk). In a sweep their positions and
    /// velocities come from memory, not from a cache, at large N: the pass of chunk `c - 1`
    /// prefetches them (`simd::Chunk::ahead`).
    pub fn first_reads(&self, c: usize) -> &[u32] {
        match (self.first_start.get(c), self.first_start.get(c + 1)) {
            (Some(&a), Some(&b)) => &self.first[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Transposed index: the entries in which particle `j` is second are
    /// `rentry()[rstart()[j]..rstart()[j + 1]]`, in entry order.
    pub fn rstart(&self) -> &[u32] {
        &self.rstart
    }

    /// See [`NeighborList::rstart`].
    pub fn rentry(&self) -> &[u32] {
        &self.rentry
    }

    /// Number of particles the list was built for: its indices are valid for arrays of
    /// exactly this length (0 before the first build).
    pub fn built_for(&self) -> usize {
        self.n_built
    }

    /// Positions at the last build, for the displacement criterion.
    pub fn x_build(&self) -> &[Vec3] {
        &self.x_build
    }

    /// Where a sweep of `workers` workers keeps the pair forces ([`Ring`]), laid out on
    /// the first call for that number after a build (the layouts for the last two
    /// numbers are kept); `None` when the list is too small
    /// for rings to be much shorter than one force per entry.
    pub fn ring(&self, workers: usize) -> Option<Arc<Ring>> {
        let (segs, ring) = self.layout(workers);
        ring.get_or_init(|| Ring::layout(self, &segs).map(Arc::new))
            .clone()
    }

    /// The segments of chunks of a sweep of `workers` workers, one per worker (at most
    /// one per chunk), laid out with the rings ([`NeighborList::ring`]) and balanced for
    /// the work each worker will do: a chunk's pass 1 costs its entries, its completion
    /// about half its entries as second particles, more on the worker of another segment,
    /// which completes a segment's first chunks (`par::balanced_segments`).
    pub fn segments(&self, workers: usize) -> Arc<[std::ops::Range<usize>]> {
        self.layout(workers).0
    }

    /// An id of this build, unique among all builds of all lists of the process (a copy of
    /// the list has its original's): what layouts derived from a build and kept outside
    /// the list are keyed by ([`crate::engine::parallel::halo::Halos`]).
    pub fn build_id(&self) -> u64 {
        self.build_id
    }

    /// Per chunk, its entries (its pass 1's) and the entries naming one of its particles
    /// second (its completion's): the costs the segments are balanced for.
    pub(crate) fn chunk_counts(&self) -> (Vec<usize>, Vec<usize>) {
        let n = self.n_built;
        let nch = n.div_ceil(CHUNK);
        let entries = (0..nch).map(|c| self.chunk_entries(c).len()).collect();
        let second = (0..nch)
            .map(|c| {
                let (a, b) = ((c * CHUNK).min(n), ((c + 1) * CHUNK).min(n));
                (self.rstart[b] - self.rstart[a]) as usize
            })
            .collect();
        (entries, second)
    }

    fn layout(&self, workers: usize) -> Layout {
        let mut cache = self.ring.0.lock().expect("ring cache");
        if let Some((_, l)) = cache.iter().find(|(w, _)| *w == workers) {
            return l.clone();
        }
        let (entries, second) = self.chunk_counts();
        let segs: Arc<[std::ops::Range<usize>]> = crate::engine::parallel::par::balanced_segments(
            &self.reads_start,
            &self.reads,
            &entries,
            &second,
            workers,
        )
        .into();
        // the rings laid out when first asked for
        let l = (segs, Arc::default());
        if cache.len() == RING_LAYOUTS {
            cache.remove(0);
        }
        cache.push((workers, l.clone()));
        l
    }

    /// Does a largest displacement `max_disp` since the build (with the strain and
    /// deformation accumulated since) call for a rebuild? The criterion of the module doc.
    pub fn exceeds_skin(&self, state: &State, max_disp: f64) -> bool {
        let strain = (state.bx.gamma - self.gamma_build).abs() * state.bx.l;
        2.0 * max_disp + strain + self.deformation > self.skin
    }

    /// Account for an affine rescaling of all coordinates by `factor`.
    pub fn rescaled(&mut self, factor: f64) {
        for x in &mut self.x_build {
            *x *= factor;
        }
        self.deformation += (factor - 1.0).abs() * self.cutoff;
        self.hint = None;
    }

    /// The squared displacement the last sweep left, if nothing else has happened since
    /// (taken: the hint serves one step). Set by [`NeighborList::set_displacement_hint`],
    /// dropped by a build and by [`NeighborList::drop_displacement_hint`], which
    /// [`crate::engine::system::System`] calls wherever positions may change outside a sweep.
    pub(crate) fn take_displacement_hint(&mut self) -> Option<f64> {
        self.hint.take()
    }

    pub(crate) fn set_displacement_hint(&mut self, max_disp2: f64) {
        self.hint = Some(max_disp2);
    }

    pub(crate) fn drop_displacement_hint(&mut self) {
        self.hint = None;
    }

    /// Largest displacement since the build, or the first non-finite position.
    fn max_displacement(&self, state: &State) -> Result<f64, usize> {
        let (m, finite) = state
            .pos
            .par_chunks(DISPLACEMENT_CHUNK)
            .zip(self.x_build.par_chunks(DISPLACEMENT_CHUNK))
            .map(|(x, x0)| displacement(x, x0))
            .reduce(|| (0.0, true), |a, b| (a.0.max(b.0), a.1 & b.1));
        if !finite {
            let i = (0..state.len())
                .find(|&i| !(state.pos[i] - self.x_build[i]).norm_squared().is_finite())
                .unwrap_or(0);
            return Err(i);
        }
        Ok(m.sqrt())
    }

    /// Does the list need a rebuild? `Err(slot)` names a particle with a non-finite position.
    pub fn needs_rebuild(&self, state: &State) -> Result<bool, usize> {
        if self.is_stale(state) {
            return Ok(true);
        }
        let d = self.max_displacement(state)?;
        Ok(self.exceeds_skin(state, d))
    }

    /// Must the list be rebuilt whatever the particles' displacements: never built or
    /// invalidated, built for another number of particles, or beyond its skin already
    /// through strain or deformation?
    pub fn is_stale(&self, state: &State) -> bool {
        !self.valid || self.n_built != state.len() || self.exceeds_skin(state, 0.0)
    }

    /// The committed bridge set, by particle id.
    pub fn bridges(&self, state: &State) -> BridgeSet {
        if let Some(p) = &self.pending {
            return p.clone();
        }
        // flags match the slots from a build until the next build permutes them
        if self.bridge.is_empty() || self.start.len() != state.len() + 1 {
            return BridgeSet::default();
        }
        let mut pairs = Vec::new();
        for i in 0..state.len() {
            let idi = state.id[i];
            for e in self.start[i] as usize..self.start[i + 1] as usize {
                if self.bridge[e] {
                    pairs.push((idi, state.id[self.j[e] as usize]));
                }
            }
        }
        BridgeSet::from_pairs(pairs)
    }

    /// Replace the bridge set; it takes effect at the next build (forced).
    pub fn set_bridges(&mut self, set: BridgeSet) {
        self.pending = Some(set);
        self.valid = false;
    }

    /// Accept the flags of the last force evaluation.
    pub fn commit(&mut self) {
        std::mem::swap(&mut self.bridge, &mut self.bridge_next);
    }

    /// Rebuild: wrap positions, sort particles by cell, find all pairs within
    /// `range + skin`, carry bridge flags over (by slot through the sort's permutation, or
    /// by id from a set given with [`NeighborList::set_bridges`]). `wet` selects bridge
    /// bookkeeping.
    pub fn build(&mut self, state: &mut State, range: f64, wet: bool) {
        let t0 = std::time::Instant::now();
        let n = state.len();
        // bridges to carry over: a set by id if one is pending, else the committed flags
        // of the list being replaced, looked up by slot (the build's permutation maps the
        // new slots to the old); none if they cannot apply (another number of particles)
        let carried = if !wet {
            self.pending = None;
            Carry::Nothing
        } else if let Some(set) = self.pending.take() {
            Carry::Ids(set)
        } else if !self.bridge.is_empty() && self.start.len() == n + 1 {
            Carry::Slots {
                start: std::mem::take(&mut self.start),
                j: std::mem::take(&mut self.j),
                bridge: std::mem::take(&mut self.bridge),
            }
        } else {
            Carry::Nothing
        };
        let bx = state.bx;
        let l = bx.l;
        let gamma_ref = bx.gamma_ref();
        let cutoff = range + self.skin;
        for p in &mut state.pos {
            *p = bx.wrap(*p);
        }

        // cells: at least 3 per side, else one cell (tiny boxes only)
        let mut nc = (l / cutoff).floor() as usize;
        if nc < 3 {
            nc = 1;
        }
        let w = l / nc as f64;
        let cell_of = |p: &Vec3| -> [usize; 3] {
            let c = |x: f64| ((x / w) as usize).min(nc - 1);
            [c(p.x), c(p.y), c(p.z)]
        };
        let flat = |c: [usize; 3]| (c[2] * nc + c[1]) * nc + c[0];

        // counting sort by cell
        let ncell = nc * nc * nc;
        let cells: Vec<usize> = state.pos.iter().map(|p| flat(cell_of(p))).collect();
        let mut cell_start = vec![0u32; ncell + 1];
        for &c in &cells {
            cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut perm = vec![0u32; n];
        for (i, &c) in cells.iter().enumerate() {
            perm[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        state.permute(&perm);

        let pos = &state.pos;
        let shift = bx.shift_rel(gamma_ref);
        let rc2 = cutoff * cutoff;
        let nchunks = n.div_ceil(CHUNK);
        const _: () = assert!(CHUNK <= 256, "chunk-relative owners are u8");
        type Part = (Vec<u32>, Vec<u32>, Vec<Image>, Vec<u32>);
        let parts: Vec<Part> = (0..nchunks)
            .into_par_iter()
            .map(|c| {
                let (i0, i1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
                let mut counts = Vec::with_capacity(i1 - i0);
                let mut js = Vec::new();
                let mut imgs = Vec::new();
                let scan = |i: usize, j: usize, js: &mut Vec<u32>, imgs: &mut Vec<Image>| {
                    if j <= i {
                        return; // each pair once, from its lower slot
                    }
                    let (r, img) = bx.min_image(pos[i] - pos[j], gamma_ref);
                    if r.norm_squared() < rc2 {
                        js.push(j as u32);
                        imgs.push(img);
                    }
                };
                #[allow(clippy::needless_range_loop)] // i is also a particle index for `scan`
                for i in i0..i1 {
                    let before = js.len();
                    if nc == 1 {
                        for j in 0..n {
                            scan(i, j, &mut js, &mut imgs);
                        }
                    } else {
                        let ci = cell_of(&pos[i]);
                        for dz in -1i64..=1 {
                            let (cz, nz) = wrap_cell(ci[2] as i64 + dz, nc);
                            for dy in -1i64..=1 {
                                let (cy, ny) = wrap_cell(ci[1] as i64 + dy, nc);
                                // images of row cy appear shifted by ny * shift in x
                                let xc = pos[i].x - ny as f64 * shift;
                                let lo = ((xc - cutoff) / w).floor() as i64;
                                let hi = ((xc + cutoff) / w).floor() as i64;
                                // the row's cells lo..=hi in at most three runs of one
                                // image each (nx = -1, 0, 1); a run's cells are adjacent
                                // in cell order, so its particles are one slot range
                                let mut a = lo;
                                while a <= hi {
                                    let (cx, nx) = wrap_cell(a, nc);
                                    let b = hi.min(a + (nc - 1 - cx) as i64);
                                    let first = cell_start[flat([cx, cy, cz])] as usize;
                                    let last = cell_start[flat([cx + (b - a) as usize, cy, cz]) + 1]
                                        as usize;
                                    // every particle of this run is seen through one image;
                                    // within the cutoff (< L/2) it is the minimum image
                                    // (`LeBox::min_image`)
                                    let img = crate::engine::space::pack_image(nx, ny, nz);
                                    let xi = pos[i] - bx.image_offset_of(nx, ny, nz, gamma_ref);
                                    // each pair once, from its lower slot
                                    for j in first.max(i + 1)..last.max(i + 1) {
                                        if (xi - pos[j]).norm_squared() < rc2 {
                                            js.push(j as u32);
                                            imgs.push(img);
                                        }
                                    }
                                    a = b + 1;
                                }
                            }
                        }
                    }
                    counts.push((js.len() - before) as u32);
                }
                // the chunks this one reads
                // (consecutive entries mostly fall in one chunk: drop repeats before sorting)
                let mut reads: Vec<u32> = Vec::new();
                for &j in &js {
                    let r = j / CHUNK as u32;
                    if reads.last() != Some(&r) {
                        reads.push(r);
                    }
                }
                reads.push(c as u32);
                if c + 1 < nchunks {
                    reads.push(c as u32 + 1);
                }
                reads.sort_unstable();
                reads.dedup();
                (counts, js, imgs, reads)
            })
            .collect();

        self.start.clear();
        self.start.reserve(n + 1);
        self.start.push(0);
        self.j.clear();
        self.img.clear();
        self.owner.clear();
        self.reads_start.clear();
        self.reads_start.push(0);
        self.reads.clear();
        for (counts, js, imgs, reads) in parts {
            for (q, c) in counts.into_iter().enumerate() {
                let last = *self.start.last().expect("start is non-empty");
                self.start.push(last + c);
                self.owner.extend(std::iter::repeat_n(q as u8, c as usize));
            }
            self.reads.extend_from_slice(&reads);
            self.reads_start.push(self.reads.len() as u32);
            self.j.extend_from_slice(&js);
            self.img.extend_from_slice(&imgs);
        }

        // transposed index: for each particle, the entries where it is `j`, in entry order
        let mut rstart = vec![0u32; n + 1];
        for &j in &self.j {
            rstart[j as usize + 1] += 1;
        }
        for k in 0..n {
            rstart[k + 1] += rstart[k];
        }
        let mut fill = rstart.clone();
        let mut rentry = vec![0u32; self.j.len()];
        for (e, &j) in self.j.iter().enumerate() {
            rentry[fill[j as usize] as usize] = e as u32;
            fill[j as usize] += 1;
        }
        self.rstart = rstart;
        self.rentry = rentry;

        // each chunk's first reads: the particles of later chunks whose first entry as
        // second particle (the transposed index keeps entry order) is one of the chunk's
        let (start, j, rstart, rentry) = (&self.start, &self.j, &self.rstart, &self.rentry);
        let firsts: Vec<Vec<u32>> = (0..nchunks)
            .into_par_iter()
            .map(|c| {
                let (i1, e0) = (((c + 1) * CHUNK).min(n), start[c * CHUNK] as usize);
                let here = &j[e0..start[i1] as usize];
                (e0..)
                    .zip(here)
                    .filter(|&(e, &jj)| {
                        jj as usize >= i1 && rentry[rstart[jj as usize] as usize] as usize == e
                    })
                    .map(|(_, &jj)| jj)
                    .collect()
            })
            .collect();
        self.first_start.clear();
        self.first_start.push(0);
        self.first.clear();
        for f in firsts {
            self.first.extend_from_slice(&f);
            self.first_start.push(self.first.len() as u32);
        }

        self.bridge.clear();
        self.bridge_next.clear();
        // each new entry's flag, over the chunks in parallel
        let (start, j) = (&self.start, &self.j);
        let entries_of = |c: usize| {
            let (i0, i1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
            (i0..i1).flat_map(move |i| (start[i]..start[i + 1]).map(move |e| (i, j[e as usize])))
        };
        match carried {
            // wet, nothing to carry: every flag clear
            Carry::Nothing if wet => self.bridge = vec![false; self.j.len()],
            Carry::Nothing => {}
            Carry::Ids(set) => {
                let index = BridgeIndex::new(n, &set);
                let id = &state.id;
                self.bridge = (0..nchunks)
                    .into_par_iter()
                    .flat_map_iter(|c| {
                        entries_of(c).map(|(i, j)| index.contains(id[i], id[j as usize]))
                    })
                    .collect();
            }
            Carry::Slots {
                start: old_start,
                j: old_j,
                bridge: old_bridge,
            } => {
                let perm = &perm;
                self.bridge = (0..nchunks)
                    .into_par_iter()
                    .flat_map_iter(|c| {
                        entries_of(c).map(|(i, j)| {
                            // the pair's old slots; the old entry is the lower one's
                            let (a, b) = (perm[i], perm[j as usize]);
                            let (lo, hi) = (a.min(b) as usize, a.max(b));
                            let e0 = old_start[lo] as usize;
                            old_j[e0..old_start[lo + 1] as usize]
                                .iter()
                                .position(|&x| x == hi)
                                .is_some_and(|q| old_bridge[e0 + q])
                        })
                    })
                    .collect();
            }
        }
        if wet {
            self.bridge_next = self.bridge.clone();
        }

        self.cutoff = cutoff;
        self.gamma_ref = gamma_ref;
        self.gamma_build = bx.gamma;
        self.deformation = 0.0;
        self.x_build = state.pos.clone();
        self.hint = None;
        self.n_built = n;
        self.ring = RingCache::default();
        self.build_id = next_build_id();
        self.valid = true;
        self.builds += 1;
        self.build_seconds += t0.elapsed().as_secs_f64();
    }

    /// Image offsets for the current strain, indexed by the entries' image codes.
    pub fn offsets(&self, bx: &LeBox) -> [Vec3; 125] {
        bx.offset_table(self.gamma_ref)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::parallel::halo::{Halo, Halos};

    /// Replays a sweep of `r.workers()` workers with entry numbers for forces: each worker
    /// runs the passes 1 of its segment in order, then takes them from the back of other
    /// segments' tails ([`Ring::tails`]; the first it finds, searching from its own), the
    /// worker to go next picked by `pick(step, workers with passes left)`. A pass 1 writes
    /// each entry's number to its slot and copies the far ones past the rings, then
    /// completes the chunks whose readers are all done ([`crate::engine::parallel::par::Progress`]'s rule):
    /// their pass 2 reads each entry of the transposed index at its slot. Every read must
    /// find the entry it is for, and the padding slot must stay untouched. Returns the
    /// number of far entries and of passes run by another worker than their segment's.
    /// With a halo (whose ring `r` is), the chunks' reads are its own and each pass 1 also
    /// writes the numbers of the entries its worker computes again to their slots.
    fn replay(
        nl: &NeighborList,
        r: &Ring,
        halo: Option<&Halo>,
        pick: impl Fn(usize, &[usize]) -> usize,
    ) -> (usize, usize) {
        let n = nl.built_for();
        let nch = n.div_ceil(CHUNK);
        let pad = r.buffer_len() - 1;
        let mut buf = vec![u32::MAX; r.buffer_len()];
        let (reads_start, reads) = halo.map_or(nl.chunk_reads(), Halo::chunk_reads);
        let mut waiting = vec![0usize; nch];
        for &c in reads {
            waiting[c as usize] += 1;
        }
        let mut next: Vec<_> = r.segments().to_vec();
        let t = next.len();
        assert_eq!(t, r.workers());
        let tails = r.tails();
        let seg = crate::engine::parallel::par::segment_of(r.segments());
        // the segment worker w takes its next pass from, and whether from the front
        let source = |next: &[std::ops::Range<usize>], w: usize| {
            if !next[w].is_empty() {
                return Some((w, true));
            }
            (1..t)
                .map(|k| (w + k) % t)
                .find(|&k| !next[k].is_empty() && next[k].end > tails[k])
                .map(|k| (k, false))
        };
        let mut stolen = 0;
        for step in 0.. {
            let ready: Vec<usize> = (0..t).filter(|&w| source(&next, w).is_some()).collect();
            if ready.is_empty() {
                break;
            }
            let w = pick(step, &ready);
            let c = match source(&next, w) {
                Some((k, true)) => next[k].next(),
                Some((k, false)) => {
                    stolen += 1;
                    next[k].next_back()
                }
                None => None,
            }
            .unwrap();
            let e = nl.chunk_entries(c);
            let in_tail = c >= tails[seg[c]];
            for (slot, e) in r.slots(c, e.len()).zip(e) {
                // a tail's chunk writes its own slots past the far copies, the others their
                // ring's
                let own = r.far_base() + r.far() <= slot && slot < r.again_base();
                assert!(
                    if in_tail { own } else { slot < r.far_base() },
                    "chunk {c}: slot {slot} (tail {in_tail})"
                );
                buf[slot] = e as u32;
            }
            if let Some(h) = halo {
                let (rank, _, _, entry) = h.again(c);
                for (k, &e) in entry.iter().enumerate() {
                    buf[r.again_base() + rank + k] = e;
                }
            }
            let (to, from) = r.far_of(c);
            for (t, &s) in to.zip(from) {
                buf[t] = buf[s as usize];
            }
            for &s in &reads[reads_start[c] as usize..reads_start[c + 1] as usize] {
                let s = s as usize;
                waiting[s] -= 1;
                if waiting[s] > 0 {
                    continue;
                }
                for j in s * CHUNK..((s + 1) * CHUNK).min(n) {
                    for q in nl.rstart()[j] as usize..nl.rstart()[j + 1] as usize {
                        assert_eq!(
                            buf[r.rslot()[q] as usize],
                            nl.rentry()[q],
                            "particle {j} reads another entry's force"
                        );
                    }
                }
            }
        }
        assert!(waiting.iter().all(|&w| w == 0));
        assert_eq!(buf[pad], u32::MAX, "the padding slot was written");
        (r.far(), stolen)
    }

    /// Orders of the workers' passes: round robin, the last worker first, the first
    /// first, and two pseudo-random interleavings.
    /// Picks the worker to go next: `(step, workers with passes left) -> worker`.
    type Pick = Box<dyn Fn(usize, &[usize]) -> usize>;

    fn schedules() -> Vec<Pick> {
        let random = |seed: u64| {
            move |step: usize, ready: &[usize]| {
                let h = (step as u64 + seed).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 33;
                ready[h as usize % ready.len()]
            }
        };
        vec![
            Box::new(|step, ready: &[usize]| ready[step % ready.len()]),
            Box::new(|_, ready: &[usize]| ready[ready.len() - 1]),
            Box::new(|_, ready: &[usize]| ready[0]),
            Box::new(random(1)),
            Box::new(random(2)),
        ]
    }

    fn list(n: usize, phi: f64, gamma: f64, seed: u64) -> NeighborList {
        let mut st = crate::prepare::random_state(n, phi, seed).unwrap();
        st.bx.gamma = gamma;
        let mut nl = NeighborList::new(0.1);
        nl.build(&mut st, 1.0, false);
        nl
    }

    #[test]
    fn each_chunks_first_reads_are_the_later_particles_no_earlier_chunk_reads() {
        for (n, gamma) in [(3000, 0.0), (10_000, 0.3)] {
            let nl = list(n, 0.64, gamma, 5);
            let nch = n.div_ceil(CHUNK);
            // the first chunk whose pass 1 reads each particle as a second one
            let mut reader = vec![usize::MAX; n];
            for c in 0..nch {
                for &j in &nl.j()[nl.chunk_entries(c)] {
                    reader[j as usize] = reader[j as usize].min(c);
                }
            }
            let mut listed = vec![0usize; n];
            for c in 0..nch {
                let first = nl.first_reads(c);
                for &j in first {
                    listed[j as usize] += 1;
                    assert_eq!(reader[j as usize], c, "particle {j} listed for chunk {c}");
                }
                // in the order the chunk's entries first name them
                let mut named = Vec::new();
                for &j in &nl.j()[nl.chunk_entries(c)] {
                    if first.contains(&j) && !named.contains(&j) {
                        named.push(j);
                    }
                }
                assert_eq!(first, &named[..], "chunk {c}");
            }
            for j in 0..n {
                let later = reader[j] < j / CHUNK;
                assert_eq!(
                    listed[j], later as usize,
                    "particle {j}, first read by {}",
                    reader[j]
                );
            }
            assert!(nl.first_reads(nch).is_empty());
            // most particles are read first by an earlier chunk in a packing this size
            let total: usize = listed.iter().sum();
            assert!(total > n / 2, "{total} of {n} first reads");
        }
    }

    #[test]
    fn every_pair_force_is_read_from_the_rings_before_it_is_overwritten() {
        // (N, phi, strain, the most ring slots per entry on one worker)
        let mut shared = 0;
        for (n, phi, gamma, most) in [
            (3000, 0.62, 0.0, 0.5),
            (10000, 0.66, 0.37, 0.3),
            (20000, 0.5, -0.2, 0.3),
            (40000, 0.6, 0.45, 0.3),
        ] {
            let nl = list(n, phi, gamma, 7);
            for workers in [1, 2, 3] {
                let Some(r) = nl.ring(workers) else {
                    assert!(workers > 1, "N = {n}: no ring for one worker");
                    continue;
                };
                shared += (workers > 1) as usize;
                assert_eq!(r.workers(), workers);
                // on several workers, tails others may take from, and some taken
                let tails = r.tails();
                let segs = r.segments();
                assert!(tails.iter().zip(segs).all(|(&t, s)| s.contains(&t)) || workers == 1);
                assert!(tails.iter().zip(segs).all(|(&t, s)| t == s.end) || workers > 1);
                let mut stolen = 0;
                for pick in schedules() {
                    let (far, s) = replay(&nl, &r, None, pick);
                    assert!(far > 0, "N = {n}: no far entries");
                    stolen += s;
                }
                assert_eq!(
                    stolen > 0,
                    workers > 1,
                    "N = {n}, {workers}: {stolen} taken"
                );
                if workers == 1 {
                    assert!(
                        (r.ring_len() as f64) < most * nl.entries() as f64,
                        "N = {n}: a ring of {} slots for {} entries",
                        r.ring_len(),
                        nl.entries()
                    );
                }
                eprintln!(
                    "N = {n}, {workers} workers: {} entries, rings of {}, far {}",
                    nl.entries(),
                    r.ring_len(),
                    r.far()
                );
            }
        }
        assert!(shared >= 3, "rings for several workers in {shared} cases");
    }

    #[test]
    fn each_chunks_far_copies_are_in_the_order_pass_2_reads_them() {
        let nl = list(10000, 0.66, 0.37, 7);
        let nch = nl.built_for().div_ceil(CHUNK);
        for workers in [1, 2, 3] {
            let Some(r) = nl.ring(workers) else {
                continue;
            };
            let mut copies = 0;
            for c in 0..nch {
                let (to, from) = r.far_of(c);
                assert_eq!(to.len(), from.len());
                let e0 = nl.chunk_entries(c).start;
                // each copy's entry, from its ring slot
                let es: Vec<usize> = from
                    .iter()
                    .map(|&s| e0 + (s - r.base[c]) as usize)
                    .collect();
                assert!(
                    es.windows(2)
                        .all(|w| (nl.j[w[0]], w[0]) < (nl.j[w[1]], w[1])),
                    "{workers} workers, chunk {c}: far copies out of the readers' order"
                );
                // and the transposed index finds each at its copy
                for (k, &e) in es.iter().enumerate() {
                    let j = nl.j[e] as usize;
                    let q = (nl.rstart[j]..nl.rstart[j + 1])
                        .find(|&q| nl.rentry[q as usize] as usize == e)
                        .expect("the entry in its second particle's index");
                    assert_eq!(r.rslot()[q as usize] as usize, to.start + k);
                }
                copies += es.len();
            }
            assert!(copies > 0, "{workers} workers: no far copies");
        }
    }

    #[test]
    fn rings_too_short_for_most_entries_still_give_every_read_its_entry() {
        // rings of one to five chunks' entries: most entries far, and chunks overlapping
        // the slots of one read later in every way
        let nl = list(10000, 0.66, 0.1, 3);
        let nch = nl.built_for().div_ceil(CHUNK);
        let longest = (0..nch).map(|c| nl.chunk_entries(c).len()).max().unwrap();
        for workers in [1, 2, 3] {
            let segs: Vec<_> = crate::engine::parallel::par::segments(nch, workers).collect();
            let (reads_start, reads) = nl.chunk_reads();
            let tails = crate::engine::parallel::par::steal_tails(&segs);
            let inner = inner_chunks(&segs, &tails, reads_start, reads);
            for len in [
                longest,
                longest + 1,
                2 * longest - 3,
                3 * longest + 7,
                5 * longest,
            ] {
                let r = Ring::place(&nl, &segs, &tails, &inner, len, None);
                let mut stolen = 0;
                for pick in schedules() {
                    let (far, s) = replay(&nl, &r, None, pick);
                    assert!(far > 0 && far < nl.entries(), "{far} far entries");
                    stolen += s;
                }
                assert_eq!(stolen > 0, workers > 1, "{workers} workers: {stolen} taken");
            }
        }
    }

    /// A halo on two and three workers: each entry between segments reads its second
    /// particle's ghost in pass 1 and is computed again once, after the pass 1 of its
    /// second particle's chunk, from its first particle's ghost; each ghost is a particle
    /// of the segment that copies it; the chunks read and prefetch only their own
    /// segment's particles; and a sweep with it finds every pair force where pass 2 reads
    /// it, whatever the order of the workers' passes.
    #[test]
    fn a_halo_reads_ghosts_across_segments_and_computes_each_entry_between_them_again() {
        for (n, phi, gamma) in [(10000, 0.66, 0.37), (20000, 0.5, -0.2)] {
            let nl = list(n, phi, gamma, 7);
            let nch = n.div_ceil(CHUNK);
            let halos = Halos::default();
            assert!(halos.get(&nl, 1).is_none());
            for workers in [2, 3] {
                let h = halos.get(&nl, workers).expect("a halo");
                assert_eq!(h.workers(), workers);
                let segs = &h.segments()[..];
                assert_eq!(h.ring().segments(), segs);
                assert_eq!(
                    segs,
                    &crate::engine::parallel::halo::balanced_segments(&nl, workers)[..]
                );
                let seg = crate::engine::parallel::par::segment_of(segs);
                let seg_of = |p: usize| seg[p / CHUNK];
                // the ghosts' rows, each segment's copied by its worker
                let mut particle = vec![u32::MAX; h.ghosts()];
                for k in 0..workers {
                    let (first, of) = h.ghosts_of(k);
                    for (q, &p) in of.iter().enumerate() {
                        assert_eq!(seg_of(p as usize), k, "ghost of particle {p}");
                        particle[first + q] = p;
                    }
                }
                assert!(particle.iter().all(|&p| p != u32::MAX));
                let ghost = |row: u32| {
                    assert!(row as usize >= n, "row {row} is no ghost's");
                    particle[row as usize - n] as usize
                };
                // the entries computed again, by chunk of their second particle
                let mut again = vec![0u32; nl.entries()];
                let mut ranks = 0;
                for c in 0..nch {
                    let (rank, [i, j], img, entry) = h.again(c);
                    assert_eq!(rank, ranks, "chunk {c}'s entries in rank order");
                    ranks += entry.len();
                    for k in 0..entry.len() {
                        let e = entry[k] as usize;
                        assert_eq!(j[k] as usize / CHUNK, c);
                        assert_eq!(j[k], nl.j()[e]);
                        assert_eq!(img[k], nl.img()[e]);
                        let first = nl.start().partition_point(|&s| s as usize <= e) - 1;
                        assert_eq!(ghost(i[k]), first, "entry {e}'s first particle");
                        again[e] += 1;
                    }
                }
                assert_eq!(ranks, h.again_entries());
                let mut between = 0;
                for i in 0..n {
                    let es = nl.start()[i] as usize..nl.start()[i + 1] as usize;
                    for (e, &times) in es.clone().zip(&again[es]) {
                        let jj = nl.j()[e] as usize;
                        if seg_of(i) != seg_of(jj) {
                            between += 1;
                            assert_eq!(times, 1, "entry {e} between segments");
                            assert_eq!(ghost(h.j()[e]), jj, "entry {e}'s ghost");
                        } else {
                            assert_eq!(times, 0, "entry {e} within a segment");
                            assert_eq!(h.j()[e] as usize, jj);
                        }
                    }
                }
                assert!(between > 0 && between == h.again_entries());
                // reads and prefetches within each chunk's segment
                let (rs, rd) = h.chunk_reads();
                for c in 0..nch {
                    let reads = &rd[rs[c] as usize..rs[c + 1] as usize];
                    assert!(reads.contains(&(c as u32)));
                    assert!(reads.iter().all(|&r| seg[r as usize] == seg[c]));
                    assert!(h.ahead(c).iter().all(|&p| seg_of(p as usize) == seg[c]));
                }
                for pick in schedules() {
                    let (_, stolen) = replay(&nl, h.ring(), Some(&h), pick);
                    assert_eq!(stolen, 0, "a pass taken from another segment");
                }
            }
        }
    }

    #[test]
    fn ring_layouts_are_kept_for_the_last_worker_counts_until_a_build() {
        let mut st = crate::prepare::random_state(20000, 0.5, 5).unwrap();
        let mut nl = NeighborList::new(0.1);
        nl.build(&mut st, 1.0, false);
        let one = nl.ring(1).expect("a ring for one worker");
        let two = nl.ring(2).expect("rings for two workers");
        // alternating thread counts reuse both layouts
        assert!(Arc::ptr_eq(&one, &nl.ring(1).unwrap()));
        assert!(Arc::ptr_eq(&two, &nl.ring(2).unwrap()));
        // a third count (rings or none) displaces the first laid out, not the other
        let _ = nl.ring(3);
        assert!(Arc::ptr_eq(&two, &nl.ring(2).unwrap()));
        assert!(
            !Arc::ptr_eq(&one, &nl.ring(1).unwrap()),
            "kept more than {RING_LAYOUTS}"
        );
        // with the segments the rings are laid out for: balanced, not the even split (the
        // first worker completes the second's first chunks), covering the chunks in order
        let segs = nl.segments(2);
        assert!(Arc::ptr_eq(&segs, &nl.segments(2)));
        assert_eq!(two.segments(), &segs[..]);
        let nch = nl.built_for().div_ceil(CHUNK);
        let even: Vec<_> = crate::engine::parallel::par::segments(nch, 2).collect();
        assert_eq!((segs.len(), segs[0].start, segs[1].end), (2, 0, nch));
        assert_eq!(segs[0].end, segs[1].start);
        assert!(segs[0].end < even[0].end, "{segs:?} against {even:?}");
        // a build lays them out again
        nl.build(&mut st, 1.0, false);
        assert!(!Arc::ptr_eq(&two, &nl.ring(2).unwrap()));
    }

    #[test]
    fn small_lists_have_no_ring() {
        let nl = list(500, 0.6, 0.0, 1);
        assert!(nl.ring(1).is_none());
    }

    #[test]
    fn several_workers_keep_rings_up_to_one_slot_per_entry_one_up_to_half() {
        // 10 000 particles as the benchmark's packing: on one worker a ring of at most
        // half a slot per entry; on two, rings of more than that (refused on one worker)
        // and at most one; on five, none (they would be longer than the entries)
        let nl = list(10000, 0.64, 0.0, 3);
        let m = nl.entries();
        let one = nl.ring(1).expect("a ring for one worker");
        assert!(
            2 * one.buffer_len() <= m,
            "{} slots, {m} entries",
            one.buffer_len()
        );
        let two = nl.ring(2).expect("rings for two workers");
        assert!(
            2 * two.buffer_len() > m && two.buffer_len() <= m,
            "{} slots, {m} entries",
            two.buffer_len()
        );
        assert!(nl.ring(5).is_none());
    }
}
