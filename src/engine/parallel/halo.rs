//! A halo for a sweep on several workers (`force::sweep`): each segment of chunks reads
//! copies of the other segments' particles it needs, and the entries between two segments
//! are computed on both sides, so that nothing but those copies crosses between the
//! workers' cores.
//!
//! Without a halo, the sweep's workers share the particles at their segments' boundaries:
//! a pass 1 near a boundary reads the positions and velocities of the other segment's
//! first (or, across the periodic boundary, last) chunks, and the force of each entry
//! between the segments is written by its first particle's worker and read by its
//! second's. Where the two cores share no cache (the *slow mode* of
//! `validation/PERFORMANCE.md`), every such line costs a round trip between them, twice a
//! step for the rows (read there, then written here) and once for the pair forces; at
//! N = 1e4 on two workers, about 10 % of a step (seventeenth round).
//!
//! With a halo, each worker first copies the particles of its segment that another
//! segment's entries name (*ghosts*; positions and velocities, as they are at the sweep's
//! start) to rows past the particles' ([`Halo::ghosts`]), then runs its segment as before,
//! but reading ghosts instead of the other segment's particles: pass 1 of an entry between
//! segments reads its second particle's ghost ([`Halo::j`]), and the second particle's
//! worker computes the entry again, from the first particle's ghost, right after the pass
//! 1 of the second particle's chunk, into slots of its own that pass 2 reads
//! ([`Halo::again`], `Ring::for_halo`). A chunk then waits only for
//! passes of its own segment, and its own worker completes it. The copies are the same
//! values and the entries computed again the same arithmetic (the AVX2 pass's lanes), so
//! every force is the same bits as without a halo, on any number of workers.

use std::ops::Range;
use std::sync::{Arc, Mutex};

use crate::engine::neighbor::{NeighborList, Ring, CHUNK};
use crate::engine::params::ParamError;

/// Whether a sweep on several workers uses a halo (a setting of
/// [`crate::engine::system::System`]; results are bitwise the same either way).
///
/// A halo is the default where one can be laid out (rings, the AVX2 pass): paired in one
/// process on two threads (`cargo run --release --example handoff_pairs`), it ran 1.05–1.10
/// times as fast as the boundary shared at N = 1e4 dry, 1.03 wet, and 1.22–1.27 / 1.11 at
/// 3e3 where the cores share no cache; 0.96 dry, 1.02 wet at 1e4 where they share one, and
/// within 3 % at 1e5; the tuner, choosing between the two, lost up to 5 % to its trials
/// among the plans (`validation/PERFORMANCE.md`, twentieth round).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HaloSetting {
    /// With or without, whichever the [`crate::engine::parallel::tune::Tuner`] finds faster.
    Auto,
    /// Never.
    Off,
    /// Wherever one can be laid out.
    #[default]
    On,
}

impl std::str::FromStr for HaloSetting {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(HaloSetting::Auto),
            "off" => Ok(HaloSetting::Off),
            "on" => Ok(HaloSetting::On),
            o => Err(ParamError::new(
                "halo",
                o,
                "one of \"auto\", \"off\", \"on\"",
            )),
        }
    }
}

impl std::fmt::Display for HaloSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HaloSetting::Auto => "auto",
            HaloSetting::Off => "off",
            HaloSetting::On => "on",
        })
    }
}

/// What computing an entry again costs a halo's worker, against an entry of pass 1 (for
/// [`balanced_segments`]).
pub(crate) const AGAIN_PER_ENTRY: f64 = 1.0;

/// Segments of `nl`'s chunks for a sweep of `workers` workers with a halo, with
/// boundaries moved so that the workers' expected work is even. Each worker runs its
/// segment's passes 1 (a chunk's cost its entries), completes all of its chunks
/// ([`crate::engine::parallel::par::COMPLETE_PER_ENTRY`] times the entries naming one of their particles
/// second) and computes again the entries between segments whose second particle is its
/// own ([`AGAIN_PER_ENTRY`] each): the last segment, which holds the second particles of
/// the entries across both of its boundaries (a half list's `j > i`), has the most of
/// those. The boundaries move as in [`crate::engine::parallel::par::balanced_segments`]
/// ([`crate::engine::parallel::par::moved_boundaries`]).
pub(crate) fn balanced_segments(nl: &NeighborList, workers: usize) -> Vec<Range<usize>> {
    let n = nl.built_for();
    let nch = n.div_ceil(CHUNK);
    let even: Vec<Range<usize>> = crate::engine::parallel::par::segments(nch, workers).collect();
    let t = even.len();
    if t < 2 {
        return even;
    }
    let (start, j) = (nl.start(), nl.j());
    let (entries, second) = nl.chunk_counts();
    let own: Vec<f64> = entries
        .iter()
        .zip(&second)
        .map(|(&e, &s)| e as f64 + crate::engine::parallel::par::COMPLETE_PER_ENTRY * s as f64)
        .collect();
    // the entries between two chunks, by chunk pair (first's, second's): a chunk's
    // entries name a few chunks
    let mut pairs: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nch];
    for i in 0..n {
        let a = i / CHUNK;
        for &jj in &j[start[i] as usize..start[i + 1] as usize] {
            let b = jj as usize / CHUNK;
            if b != a {
                match pairs[a].iter_mut().find(|(c, _)| *c == b) {
                    Some((_, k)) => *k += 1.0,
                    None => pairs[a].push((b, 1.0)),
                }
            }
        }
    }
    crate::engine::parallel::par::moved_boundaries(&even, |b| {
        let seg = |c: usize| b.partition_point(|&x| x <= c) - 1;
        let mut work = vec![0.0f64; t];
        for (a, to) in pairs.iter().enumerate() {
            work[seg(a)] += own[a];
            for &(c, k) in to {
                if seg(c) != seg(a) {
                    work[seg(c)] += AGAIN_PER_ENTRY * k;
                }
            }
        }
        work.into_iter().fold(0.0, f64::max)
    })
}

/// Halos laid out for a list's current build, kept beside the list (by the system) for
/// the last numbers of workers asked for (a benchmark alternating thread pools; a run
/// uses one), dropped when the list is built again ([`NeighborList::build_id`]).
#[derive(Debug, Default)]
pub struct Halos(Mutex<HaloCache>);

/// The build the halos are laid out for and, per number of workers, its halo, the first
/// laid out first.
type HaloCache = (u64, Vec<(usize, Option<Arc<Halo>>)>);

/// Numbers of workers whose halos are kept per build.
const HALO_LAYOUTS: usize = 2;

impl Clone for Halos {
    fn clone(&self) -> Self {
        Halos(Mutex::new(self.0.lock().expect("halo cache").clone()))
    }
}

impl Halos {
    /// The halo of a sweep of `nl` on `workers` workers ([`Halo`]), over segments balanced
    /// for it (`balanced_segments`), laid out on the first call for that number after a
    /// build; `None` on one worker or where there would be no rings.
    pub fn get(&self, nl: &NeighborList, workers: usize) -> Option<Arc<Halo>> {
        let mut cache = self.0.lock().expect("halo cache");
        if cache.0 != nl.build_id() {
            *cache = (nl.build_id(), Vec::new());
        }
        if let Some((_, h)) = cache.1.iter().find(|(w, _)| *w == workers) {
            return h.clone();
        }
        let segs = balanced_segments(nl, workers);
        let h = Halo::layout(nl, &segs).map(Arc::new);
        if cache.1.len() == HALO_LAYOUTS {
            cache.1.remove(0);
        }
        cache.1.push((workers, h.clone()));
        h
    }
}

/// The halo of one list's sweep for its segments of chunks (one per worker).
#[derive(Debug)]
pub struct Halo {
    /// The segments of chunks it is laid out for, one per worker.
    segments: std::sync::Arc<[std::ops::Range<usize>]>,
    /// The pair forces' layout with this halo.
    ring: Ring,
    /// The particles with a ghost: ghost `g` (row `n + g`) is particle `ghost[g]`; those of
    /// segment `k` are `ghost_start[k]..ghost_start[k + 1]`, ascending.
    ghost: Vec<u32>,
    ghost_start: Vec<u32>,
    /// The list's second particles, a ghost's row for an entry between segments.
    j: Vec<u32>,
    /// The chunks' reads within their own segments (as
    /// [`NeighborList::chunk_reads`]).
    reads_start: Vec<u32>,
    reads: Vec<u32>,
    /// Per chunk, the particles its pass 1 prefetches: the next chunk's first reads (as
    /// [`NeighborList::first_reads`]) where it is in the same segment, that segment's only.
    ahead_start: Vec<u32>,
    ahead: Vec<u32>,
    /// The entries computed again by their second particle's worker, per chunk of that
    /// particle: `again_start[c]..again_start[c + 1]`, in the order of the transposed
    /// index (by second particle, then entry); each its first particle's ghost row, its
    /// second particle, its image and its entry in the list.
    again_start: Vec<u32>,
    again_i: Vec<u32>,
    again_j: Vec<u32>,
    again_img: Vec<u8>,
    again_entry: Vec<u32>,
    /// Per segment, the ranks of the entries computed again whose first particle it holds
    /// (whose flags its worker copies for the other, wet): `owned[owned_start[k]..
    /// owned_start[k + 1]]`.
    owned_start: Vec<u32>,
    owned: Vec<u32>,
}

impl Halo {
    /// The halo of `nl` for the segments `segs`, or `None` on one segment, or where the
    /// pair forces would not be kept in rings ([`Ring::for_halo`]).
    pub(crate) fn layout(nl: &NeighborList, segs: &[std::ops::Range<usize>]) -> Option<Halo> {
        if segs.len() < 2 {
            return None;
        }
        let n = nl.built_for();
        let seg = crate::engine::parallel::par::segment_of(segs);
        let seg_of = |p: usize| seg[p / CHUNK];
        let (start, j) = (nl.start(), nl.j());
        // the ghosts: every particle named by an entry between segments, with its partner
        let mut needed = vec![false; n];
        for i in 0..n {
            for &jj in &j[start[i] as usize..start[i + 1] as usize] {
                if seg_of(i) != seg_of(jj as usize) {
                    needed[i] = true;
                    needed[jj as usize] = true;
                }
            }
        }
        let mut ghost = Vec::new();
        let mut ghost_start = vec![0u32];
        let mut row = vec![u32::MAX; n];
        for r in segs {
            let particles = r.start * CHUNK..(r.end * CHUNK).min(n);
            for p in particles.filter(|&p| needed[p]) {
                row[p] = (n + ghost.len()) as u32;
                ghost.push(p as u32);
            }
            ghost_start.push(ghost.len() as u32);
        }
        // pass 1 reads a ghost for an entry between segments
        let mut jh = j.to_vec();
        for i in 0..n {
            for q in &mut jh[start[i] as usize..start[i + 1] as usize] {
                if seg_of(i) != seg_of(*q as usize) {
                    *q = row[*q as usize];
                }
            }
        }
        // the entries computed again, in the transposed index's order, ranked
        let (rstart, rentry) = (nl.rstart(), nl.rentry());
        let mut first_of = vec![0u32; nl.entries()];
        for i in 0..n {
            first_of[start[i] as usize..start[i + 1] as usize].fill(i as u32);
        }
        let nch = segs.last().map_or(0, |r| r.end);
        let mut rank = vec![u32::MAX; nl.entries()];
        let (mut again_start, mut again_i, mut again_j, mut again_img, mut again_entry) =
            (vec![0u32], Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for c in 0..nch {
            for jj in c * CHUNK..((c + 1) * CHUNK).min(n) {
                for &e in &rentry[rstart[jj] as usize..rstart[jj + 1] as usize] {
                    let i = first_of[e as usize] as usize;
                    if seg_of(i) != seg_of(jj) {
                        rank[e as usize] = again_entry.len() as u32;
                        again_i.push(row[i]);
                        again_j.push(jj as u32);
                        again_img.push(nl.img()[e as usize]);
                        again_entry.push(e);
                    }
                }
            }
            again_start.push(again_entry.len() as u32);
        }
        // the entries computed again by the segment of their first particle
        let mut owned_start = vec![0u32];
        let mut owned = Vec::new();
        for k in 0..segs.len() {
            owned.extend(
                (0..again_entry.len() as u32)
                    .filter(|&r| seg_of(first_of[again_entry[r as usize] as usize] as usize) == k),
            );
            owned_start.push(owned.len() as u32);
        }
        // each chunk's reads and first reads within its segment
        let (rs, rd) = nl.chunk_reads();
        let (mut reads_start, mut reads) = (vec![0u32], Vec::new());
        let (mut ahead_start, mut ahead) = (vec![0u32], Vec::new());
        for c in 0..nch {
            let own = |s: &&u32| seg[**s as usize] == seg[c];
            reads.extend(rd[rs[c] as usize..rs[c + 1] as usize].iter().filter(own));
            reads_start.push(reads.len() as u32);
            if c + 1 < nch && seg[c + 1] == seg[c] {
                ahead.extend(
                    nl.first_reads(c + 1)
                        .iter()
                        .filter(|&&p| seg_of(p as usize) == seg[c]),
                );
            }
            ahead_start.push(ahead.len() as u32);
        }
        let ring = Ring::for_halo(nl, segs, (&reads_start, &reads), &rank)?;
        Some(Halo {
            segments: segs.into(),
            ring,
            ghost,
            ghost_start,
            j: jh,
            reads_start,
            reads,
            ahead_start,
            ahead,
            again_start,
            again_i,
            again_j,
            again_img,
            again_entry,
            owned_start,
            owned,
        })
    }

    /// The segments of chunks it is laid out for, one per worker.
    pub fn segments(&self) -> &std::sync::Arc<[std::ops::Range<usize>]> {
        &self.segments
    }

    /// The pair forces' layout with this halo.
    pub fn ring(&self) -> &Ring {
        &self.ring
    }

    /// Number of ghost rows.
    pub fn ghosts(&self) -> usize {
        self.ghost.len()
    }

    /// The particles whose ghosts the worker of segment `k` copies, ghost row `n + first
    /// + q` for the `q`-th: `(first, particles)`.
    pub fn ghosts_of(&self, k: usize) -> (usize, &[u32]) {
        let (a, b) = (
            self.ghost_start[k] as usize,
            self.ghost_start[k + 1] as usize,
        );
        (a, &self.ghost[a..b])
    }

    /// Segments (workers) it is laid out for.
    pub fn workers(&self) -> usize {
        self.ghost_start.len() - 1
    }

    /// The list's second particles, with a ghost's row (at or past the particles') for an
    /// entry between segments.
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// As [`NeighborList::chunk_reads`], within each chunk's segment.
    pub fn chunk_reads(&self) -> (&[u32], &[u32]) {
        (&self.reads_start, &self.reads)
    }

    /// The particles chunk `c`'s pass 1 prefetches: the next chunk's first reads
    /// ([`NeighborList::first_reads`]) if it is in the same segment, that segment's only.
    pub fn ahead(&self, c: usize) -> &[u32] {
        let (a, b) = (
            self.ahead_start[c] as usize,
            self.ahead_start[c + 1] as usize,
        );
        &self.ahead[a..b]
    }

    /// The entries computed again after the pass 1 of chunk `c`: their rank (the first's
    /// slot is `ring().again_base()` plus it) and, per entry, the first particle's ghost
    /// row, the second particle, the image code and the entry.
    pub fn again(&self, c: usize) -> (usize, [&[u32]; 2], &[u8], &[u32]) {
        let (a, b) = (
            self.again_start[c] as usize,
            self.again_start[c + 1] as usize,
        );
        (
            a,
            [&self.again_i[a..b], &self.again_j[a..b]],
            &self.again_img[a..b],
            &self.again_entry[a..b],
        )
    }

    /// The entries computed again whose first particle segment `k` holds: their ranks and
    /// their entries in the list, for its worker to copy their committed flags (wet).
    pub fn owned(&self, k: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (a, b) = (
            self.owned_start[k] as usize,
            self.owned_start[k + 1] as usize,
        );
        self.owned[a..b]
            .iter()
            .map(|&r| (r as usize, self.again_entry[r as usize] as usize))
    }

    /// The most entries computed again after one chunk's pass 1.
    pub fn longest_again(&self) -> usize {
        self.again_start
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .max()
            .unwrap_or(0)
    }

    /// Number of entries computed again.
    pub fn again_entries(&self) -> usize {
        self.again_entry.len()
    }
}
