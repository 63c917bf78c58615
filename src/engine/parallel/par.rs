//! What the workers of one parallel sweep ([`crate::engine::force::sweep`]) share: arrays that
//! some read in one place while others write elsewhere, and the chunks' progress.
//!
//! In a sweep, pass 1 of one chunk reads positions and velocities of particles anywhere
//! ahead of it while another worker updates a chunk behind, and pass 2 of a chunk reads
//! pair forces of earlier chunks while later ones are being written. No shared reference
//! may cover memory that is written meanwhile, so the arrays are held as raw pointers:
//! [`Rows`] reads single elements, [`Parts`] lends a worker one range to write. Which
//! ranges may be read or written when is decided by [`Progress`]; the safety of each
//! access is argued where it is made.

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::Ordering::{AcqRel, Acquire, Relaxed, SeqCst};
use std::sync::atomic::{AtomicU32, AtomicU64, AtomicUsize};

/// A read-only view of an array of which other parts may be written meanwhile.
pub(crate) struct Rows<'a, T> {
    ptr: *const T,
    len: usize,
    _life: PhantomData<&'a [T]>,
}

impl<T> Clone for Rows<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Rows<'_, T> {}

// SAFETY: a `Rows` only reads, and each read's caller guarantees no concurrent write to
// that element; sharing it is sharing `&[T]`.
unsafe impl<T: Sync> Send for Rows<'_, T> {}
unsafe impl<T: Sync> Sync for Rows<'_, T> {}

impl<'a, T: Copy> Rows<'a, T> {
    /// A view of an array nobody writes while the view lives.
    pub fn of(s: &'a [T]) -> Self {
        Self {
            ptr: s.as_ptr(),
            len: s.len(),
            _life: PhantomData,
        }
    }

    /// A view of `len` elements from `ptr`.
    ///
    /// # Safety
    /// `ptr` is valid for reads of `len` elements while the view lives, and each element
    /// is initialised before it is read ([`Rows::at`]'s callers guarantee no write
    /// meanwhile).
    pub unsafe fn from_raw(ptr: *const T, len: usize) -> Self {
        Self {
            ptr,
            len,
            _life: PhantomData,
        }
    }

    pub fn len(self) -> usize {
        self.len
    }

    pub fn as_ptr(self) -> *const T {
        self.ptr
    }

    /// Element `i`.
    ///
    /// # Safety
    /// `i < self.len()`, and no thread writes element `i` while it is read.
    #[inline(always)]
    pub unsafe fn at(self, i: usize) -> T {
        debug_assert!(i < self.len);
        // SAFETY: in bounds and not written meanwhile (the caller's guarantee)
        unsafe { self.ptr.add(i).read() }
    }
}

/// An array lent to the workers of a sweep, one range at a time.
pub(crate) struct Parts<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: PhantomData<&'a mut [T]>,
}

// SAFETY: the ranges handed out are disjoint while they live (the callers of `part`
// guarantee it), so this is sharing `&mut [T]` split into pieces.
unsafe impl<T: Send> Send for Parts<'_, T> {}
unsafe impl<T: Send + Sync> Sync for Parts<'_, T> {}

impl<'a, T: Copy> Parts<'a, T> {
    pub fn of(s: &'a mut [T]) -> Self {
        Self {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _life: PhantomData,
        }
    }

    /// The `len` initialised elements from `ptr`.
    ///
    /// # Safety
    /// `ptr` is valid for reads and writes of `len` initialised elements while the view
    /// lives, and nothing else accesses them meanwhile but through it.
    pub unsafe fn from_raw(ptr: *mut T, len: usize) -> Self {
        Self {
            ptr,
            len,
            _life: PhantomData,
        }
    }

    /// The whole array for reading the elements no worker writes meanwhile.
    pub fn rows(&self) -> Rows<'a, T> {
        Rows {
            ptr: self.ptr,
            len: self.len,
            _life: PhantomData,
        }
    }

    /// Elements `r` to write.
    ///
    /// # Safety
    /// `r` within the array; while the slice lives, no other thread reads or writes
    /// these elements and no other `part` overlaps them.
    #[allow(clippy::mut_from_ref)] // the disjointness is the caller's guarantee
    pub unsafe fn part(&self, r: Range<usize>) -> &'a mut [T] {
        assert!(
            r.start <= r.end && r.end <= self.len,
            "part {r:?} of {}",
            self.len
        );
        // SAFETY: in bounds (asserted); exclusive while it lives (the caller's guarantee)
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.end - r.start) }
    }
}

/// Rows in a vector's spare capacity, past its elements, lent to the workers of a sweep to
/// write before anyone reads them (a halo's ghosts, [`crate::engine::parallel::halo::Halo`]).
pub(crate) struct Spare<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: PhantomData<&'a mut Vec<T>>,
}

// SAFETY: as `Parts`: the rows written are disjoint (the callers of `row` guarantee it)
unsafe impl<T: Send> Send for Spare<'_, T> {}
unsafe impl<T: Send + Sync> Sync for Spare<'_, T> {}

impl<'a, T> Spare<'a, T> {
    /// The first `len` rows of `v`'s spare capacity (reserved here), from `v.as_mut_ptr()`
    /// with `v`'s elements: the pointer the other views of `v` are to be made from.
    pub fn of(v: &'a mut Vec<T>, len: usize) -> (*mut T, Self) {
        v.reserve(len);
        let n = v.len();
        let ptr = v.as_mut_ptr();
        // SAFETY: `n + len` within the capacity just reserved
        let spare = unsafe { ptr.add(n) };
        (
            ptr,
            Self {
                ptr: spare,
                len,
                _life: PhantomData,
            },
        )
    }

    /// Row `k`, to write.
    ///
    /// # Safety
    /// No other thread accesses row `k` while it is written.
    pub unsafe fn row(&self, k: usize) -> *mut T {
        assert!(k < self.len, "row {k} of {}", self.len);
        // SAFETY: within the reserved capacity (asserted)
        unsafe { self.ptr.add(k) }
    }
}

/// A value alone in its pair of cache lines (the L2 fetches 64-byte lines in aligned
/// pairs), so that one worker's updates of it do not take from another core the line of a
/// neighbouring value that core is updating: the segments' claims and the chunks' counts
/// of [`Progress`], packed, shared lines between the workers (padded, 1.2–4.5 % faster on
/// two threads at N = 1e4 and 1e5; `validation/PERFORMANCE.md`, fourteenth round).
/// (Also the flag [`crate::bench::ceiling::round_trip_ns`] passes between two threads.)
#[repr(align(128))]
pub(crate) struct Padded<T>(pub(crate) T);

impl<T> std::ops::Deref for Padded<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// The chunks' progress through one sweep of `T` workers.
///
/// The chunks are cut into `T` segments of consecutive chunks, one per worker, so that a
/// worker's pass 1, pass 2 and updates mostly touch data of its own segment (in its own
/// cache). A worker runs the passes 1 of its segment from the front; one whose segment
/// has none left takes them from the back of another's — of its *tail* only, in a sweep
/// keeping pair forces in per-segment rings ([`crate::engine::neighbor::Ring`], whose slots are
/// reused in the order of the segment's own worker; a tail's chunks write none). So a
/// worker on a core running slower than the other's for a while (on a virtual machine,
/// one whose host core is shared) does not hold up the sweep by the whole difference.
///
/// A chunk's completion (pass 2 and the update) needs pass 1 to be done for every chunk
/// that reads its particles (which are also those that write the pair forces its pass 2
/// sums; [`crate::engine::neighbor::NeighborList::chunk_reads`]). Each chunk counts the passes it
/// waits for; the worker whose pass 1 brings a count to zero completes that chunk at
/// once. So every chunk is completed once, as early as it can be, by a worker that has
/// just worked beside it, before the last worker returns, whatever the number of workers
/// and however the threads are scheduled. No worker waits for another while work is left
/// (one with nothing left spins briefly for the others to finish: [`Progress::leave`]).
pub(crate) struct Progress<'a> {
    /// Per segment, the passes 1 still to run: `front << 32 | back`, chunks `front..back`.
    segments: Vec<Padded<AtomicU64>>,
    /// Per chunk `c`, the chunks it reads: `reads[reads_start[c]..reads_start[c + 1]]`.
    reads_start: &'a [u32],
    reads: &'a [u32],
    /// Per chunk, the passes 1 its completion still waits for.
    waiting: Vec<Padded<AtomicU32>>,
    /// Per segment, the first chunk another worker may take: its start, any; its end, none.
    tails: Vec<usize>,
    /// Workers that have started and not yet left.
    active: Padded<AtomicUsize>,
}

/// Longest a worker spins in [`Progress::leave`] (about the time of a few chunks).
const LEAVE_SPIN: std::time::Duration = std::time::Duration::from_micros(100);

/// The even segments of `chunks` chunks for `workers` workers: `t` of them, as many as
/// workers but at most one per chunk, segment `k` the chunks `k chunks / t..(k + 1)
/// chunks / t` (where [`balanced_segments`] starts).
pub(crate) fn segments(chunks: usize, workers: usize) -> impl Iterator<Item = Range<usize>> {
    let t = workers.clamp(1, chunks.max(1));
    (0..t).map(move |k| k * chunks / t..(k + 1) * chunks / t)
}

/// A segment's tail, which other workers may take passes 1 from in a sweep keeping pair
/// forces in rings, is its last `1 / TAIL_SHARE` of chunks: on two workers, enough for
/// one running at half the other's speed to take no longer than the other (the faster
/// then runs a third of the slower's segment; speeds `1` and `s` call for `(1 - s) / (1 +
/// s)`). The tails' entries do without the ring; measured on two threads against no tails
/// in one process, 1.00–1.07 at N = 1e4 and 1e5, and 1.28–1.33 at 1e4 with one worker's
/// passes made twice as long (`validation/PERFORMANCE.md`, fifteenth round).
pub(crate) const TAIL_SHARE: usize = 3;

/// Per segment of `segs`, the first chunk of its tail for a sweep with rings
/// ([`TAIL_SHARE`]; none of a segment of fewer than that many chunks), none on one
/// worker.
pub(crate) fn steal_tails(segs: &[Range<usize>]) -> Vec<usize> {
    segs.iter()
        .map(|r| {
            if segs.len() > 1 {
                r.end - r.len() / TAIL_SHARE
            } else {
                r.end
            }
        })
        .collect()
}

/// The segment of each chunk, for segments `segs` (consecutive ranges from chunk 0).
pub(crate) fn segment_of(segs: &[Range<usize>]) -> Vec<usize> {
    let mut seg = vec![0; segs.last().map_or(0, |r| r.end)];
    for (k, r) in segs.iter().enumerate() {
        seg[r.clone()].fill(k);
    }
    seg
}

/// What completing a chunk costs against its pass 1, per entry: the gather reads each
/// entry's force once where pass 1 computed it (timed per chunk on one thread at
/// N = 1e4, `validation/PERFORMANCE.md`, twelfth round: 6.3 µs against 12.4).
pub(crate) const COMPLETE_PER_ENTRY: f64 = 0.5;

/// How much more a completion costs on a worker other than its segment's: the chunk's
/// particles and pair forces were last written or read by the other core, and its update
/// is read there next. Timed so on two threads, 1.9–2.2×, but the boundary it puts at
/// N = 1e4 (one chunk further than 1.5's) gained less when both were measured
/// (`validation/PERFORMANCE.md`, twelfth round), so the model takes 1.5.
pub(crate) const COMPLETE_ELSEWHERE: f64 = 1.5;

/// Segments of the chunks, as many as [`segments`], with boundaries moved so that the
/// workers' expected work is even. A chunk's completion falls to the worker of its last
/// reader ([`Progress`]): the first chunks of each segment but the first are read by the
/// end of the segment before, whose worker completes them at the end of its passes, so
/// an even split leaves that worker the most to do (on two threads at N = 1e4, 6–9 %
/// of a step more than the other). Here a chunk's pass 1 costs its entries (`entries[c]`)
/// and its completion [`COMPLETE_PER_ENTRY`] times the entries that name one of its
/// particles second (`second[c]`), [`COMPLETE_ELSEWHERE`] times that on another segment's
/// worker; the last reader is the one furthest through its segment (the worker runs its
/// segment's passes 1 in order). The interior boundaries are moved one at a time, each to
/// where the larger of all segments' work is least (the nearest to the even split among
/// equals) within a sixteenth of a segment, until none moves (at most `4 t` rounds).
/// `reads_start`/`reads` are [`crate::engine::neighbor::NeighborList::chunk_reads`].
pub(crate) fn balanced_segments(
    reads_start: &[u32],
    reads: &[u32],
    entries: &[usize],
    second: &[usize],
    workers: usize,
) -> Vec<Range<usize>> {
    let n = entries.len();
    assert_eq!(second.len(), n);
    assert_eq!(reads_start.len(), n + 1);
    let even: Vec<Range<usize>> = segments(n, workers).collect();
    let t = even.len();
    if t < 2 {
        return even;
    }
    let readers = readers_of(reads_start, reads);
    moved_boundaries(&even, |b| {
        segment_work(&readers, entries, second, b)
            .into_iter()
            .fold(0.0, f64::max)
    })
}

/// The segments `even` (of chunks `0..n`, in order) with their interior boundaries moved
/// one at a time, each to where `most` (the larger of all segments' work, given the
/// boundaries `b`: segment `k` is `b[k]..b[k + 1]`) is least, the nearest to the even split
/// among equals, within a sixteenth of a segment, until none moves (at most `4 t` rounds
/// for `t` segments). Used by [`balanced_segments`] and `crate::engine::parallel::halo::balanced_segments`.
pub(crate) fn moved_boundaries(
    even: &[Range<usize>],
    most: impl Fn(&[usize]) -> f64,
) -> Vec<Range<usize>> {
    let t = even.len();
    let n = even.last().map_or(0, |r| r.end);
    let mut b: Vec<usize> = even.iter().map(|r| r.start).chain([n]).collect();
    let start = b.clone();
    // a boundary moves by at most this many chunks a round (a sixteenth of a segment)
    let reach = (n / (16 * t.max(1))).max(2);
    // at most a few rounds: each move lowers the objective or keeps it and moves nearer
    // to the even split
    for _ in 0..4 * t {
        let mut moved = false;
        for i in 1..t {
            let (lo, hi) = (
                (b[i - 1] + 1).max(b[i].saturating_sub(reach)),
                (b[i + 1] - 1).min(b[i] + reach),
            );
            let mut best = (most(&b), b[i].abs_diff(start[i]), b[i]);
            for x in lo..=hi {
                let mut trial = b.clone();
                trial[i] = x;
                let cand = (most(&trial), x.abs_diff(start[i]), x);
                if cand.0 < best.0 || (cand.0 == best.0 && cand.1 < best.1) {
                    best = cand;
                }
            }
            if best.2 != b[i] {
                b[i] = best.2;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    (0..t).map(|k| b[k]..b[k + 1]).collect()
}

/// Per chunk, the chunks whose pass 1 reads it (`reads_start`/`reads` as in
/// [`balanced_segments`]), ascending.
fn readers_of(reads_start: &[u32], reads: &[u32]) -> Vec<Vec<usize>> {
    let n = reads_start.len() - 1;
    let mut readers = vec![Vec::new(); n];
    for c in 0..n {
        for &s in &reads[reads_start[c] as usize..reads_start[c + 1] as usize] {
            readers[s as usize].push(c);
        }
    }
    readers
}

/// The model's work of each segment for the boundaries `b` (`b[0] = 0`, the last the
/// number of chunks; [`balanced_segments`]): its chunks' passes 1, and the completions of
/// the chunks whose last reader it runs.
fn segment_work(
    readers: &[Vec<usize>],
    entries: &[usize],
    second: &[usize],
    b: &[usize],
) -> Vec<f64> {
    let (n, t) = (entries.len(), b.len() - 1);
    let mut seg = vec![0usize; n];
    for k in 0..t {
        seg[b[k]..b[k + 1]].fill(k);
    }
    // how far through its segment a chunk's pass 1 runs
    let through = |c: usize| {
        let k = seg[c];
        (c + 1 - b[k]) as f64 / (b[k + 1] - b[k]) as f64
    };
    let mut work = vec![0.0f64; t];
    for s in 0..n {
        work[seg[s]] += entries[s] as f64;
        // the last reader, its own segment's among equals
        let last = readers[s]
            .iter()
            .copied()
            .fold(None, |best: Option<usize>, c| match best {
                Some(q)
                    if through(q) > through(c)
                        || (through(q) == through(c) && seg[q] == seg[s]) =>
                {
                    Some(q)
                }
                _ => Some(c),
            });
        let k = last.map_or(seg[s], |c| seg[c]);
        let elsewhere = if k == seg[s] { 1.0 } else { COMPLETE_ELSEWHERE };
        work[k] += COMPLETE_PER_ENTRY * elsewhere * second[s] as f64;
    }
    work
}

fn pack(front: usize, back: usize) -> u64 {
    ((front as u64) << 32) | back as u64
}

fn unpack(v: u64) -> (usize, usize) {
    ((v >> 32) as usize, (v & 0xFFFF_FFFF) as usize)
}

impl<'a> Progress<'a> {
    /// Progress over the chunks `c` that read `reads[reads_start[c]..reads_start[c + 1]]`
    /// ([`crate::engine::neighbor::NeighborList::chunk_reads`]), for one worker per segment of
    /// `segs` (consecutive ranges covering the chunks: [`segments`],
    /// [`balanced_segments`]), which take passes 1 from segment `k`'s back down to chunk
    /// `tails[k]` when they have none left of their own (the segment's start for any, its
    /// end for none; for rings [`steal_tails`], [`crate::engine::neighbor::Ring::tails`]).
    pub fn new(
        reads_start: &'a [u32],
        reads: &'a [u32],
        segs: &[Range<usize>],
        tails: &[usize],
    ) -> Self {
        let n = reads_start.len() - 1;
        assert!(n < 1 << 31, "{n} chunks");
        assert!(
            !segs.is_empty()
                && segs[0].start == 0
                && segs.last().is_some_and(|r| r.end == n)
                && segs.windows(2).all(|w| w[0].end == w[1].start),
            "segments {segs:?} of {n} chunks"
        );
        let segments = segs
            .iter()
            .map(|r| Padded(AtomicU64::new(pack(r.start, r.end))))
            .collect();
        assert!(
            tails.len() == segs.len()
                && tails
                    .iter()
                    .zip(segs)
                    .all(|(&t, r)| r.start <= t && t <= r.end),
            "tails {tails:?} of segments {segs:?}"
        );
        let mut count = vec![0u32; n];
        for &s in &reads[..reads_start[n] as usize] {
            count[s as usize] += 1;
        }
        Self {
            segments,
            reads_start,
            reads,
            waiting: count
                .into_iter()
                .map(|c| Padded(AtomicU32::new(c)))
                .collect(),
            tails: tails.to_vec(),
            active: Padded(AtomicUsize::new(0)),
        }
    }

    /// Number of segments (at most one per worker, at most one per chunk).
    pub fn workers(&self) -> usize {
        self.segments.len()
    }

    /// The next pass 1 for worker `w` (`0..workers()`): the front of its segment, else the
    /// back of another's tail; `None` when no pass 1 is left for it to claim.
    pub fn claim_pass1(&self, w: usize) -> Option<usize> {
        let t = self.segments.len();
        (0..t).find_map(|k| {
            let k = (w + k) % t;
            let (seg, own) = (&self.segments[k], k == w);
            let mut v = seg.load(Relaxed);
            loop {
                let (front, back) = unpack(v);
                if front >= back || (!own && back <= self.tails[k]) {
                    return None;
                }
                let (next, c) = if own {
                    (pack(front + 1, back), front)
                } else {
                    (pack(front, back - 1), back - 1)
                };
                match seg.compare_exchange_weak(v, next, Relaxed, Relaxed) {
                    Ok(_) => return Some(c),
                    Err(now) => v = now,
                }
            }
        })
    }

    /// Pass 1 of chunk `c` is done: the chunks that no longer wait for anything, in
    /// ascending order, which the caller is to complete. The count's release publishes
    /// the pass's writes (and orders its reads) before the completion, whose worker
    /// acquires every count's decrement through the last.
    pub fn finish_pass1(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        let r = &self.reads[self.reads_start[c] as usize..self.reads_start[c + 1] as usize];
        r.iter().filter_map(move |&s| {
            let s = s as usize;
            (self.waiting[s].fetch_sub(1, AcqRel) == 1).then_some(s)
        })
    }

    /// Is pass 1 of chunk `c` (claimed, not yet reported done) the last its completion
    /// waits for? Then [`Progress::finish_pass1`] of `c` returns `c`: the other readers'
    /// counts are in, and none is left to take it. (False means only that it was not so
    /// yet.)
    pub fn last_reader(&self, c: usize) -> bool {
        self.waiting[c].load(Acquire) == 1
    }

    /// A worker starts.
    pub fn enter(&self) {
        self.active.fetch_add(1, SeqCst);
    }

    /// A worker with nothing left to do leaves: it waits, spinning for at most
    /// [`LEAVE_SPIN`], until the other workers that have started leave too. The sweep
    /// cannot end before they do anyway, and a thread that waits for them inside the
    /// thread pool soon sleeps, to be woken (tens of microseconds later on a virtual
    /// machine) when the last one is done; spinning, it returns at once.
    pub fn leave(&self) {
        self.active.fetch_sub(1, SeqCst);
        let t = std::time::Instant::now();
        // the clock read only every 64 rounds: it costs more than the spin
        let mut round = 0u32;
        while self.active.load(SeqCst) > 0
            && (!round.is_multiple_of(64) || t.elapsed() < LEAVE_SPIN)
        {
            std::hint::spin_loop();
            round = round.wrapping_add(1);
        }
    }

    /// Was every chunk completed? (For checking after the workers have returned.)
    /// Every count reached zero once, each by one worker, which completed that chunk.
    pub fn all_completed(&self) -> bool {
        self.waiting.iter().all(|w| w.load(SeqCst) == 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    /// The segments' claims and the chunks' counts, each in an aligned pair of cache lines
    /// of its own ([`Padded`]).
    #[test]
    fn no_two_claims_or_counts_share_a_pair_of_cache_lines() {
        let (reads_start, reads) = (vec![0u32, 1, 3, 5, 6], vec![0u32, 1, 2, 2, 3, 3]);
        let p = Progress::new(&reads_start, &reads, &[0..2, 2..4], &[2, 4]);
        let pairs = |v: Vec<usize>| {
            let mut lines: Vec<usize> = v.iter().map(|a| a / 128).collect();
            lines.dedup();
            assert_eq!(lines.len(), v.len(), "addresses {v:x?}");
        };
        pairs(
            p.waiting
                .iter()
                .map(|w| &w.0 as *const _ as usize)
                .collect(),
        );
        pairs(
            p.segments
                .iter()
                .map(|w| &w.0 as *const _ as usize)
                .collect(),
        );
        assert_eq!(std::mem::align_of::<Padded<AtomicU32>>(), 128);
    }

    /// Many sweeps with more workers than threads and uneven passes 1, over chunks that
    /// read themselves, the next three and, for the first ones, the last two as across a
    /// periodic boundary: every chunk's pass 1 run once, every chunk completed once, and
    /// only after pass 1 of each chunk that reads it has finished; passes run by another
    /// worker than their segment's only where allowed (anywhere, nowhere, in the tails),
    /// and some taken from tails.
    #[test]
    fn every_chunk_is_completed_once_after_the_passes_it_needs() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        // passes taken from tails, over all cases
        let mut stolen_tails = 0;
        for n in [1usize, 2, 3, 7, 40] {
            let mut reads_start = vec![0u32];
            let mut reads = Vec::new();
            for c in 0..n {
                let mut r: Vec<u32> = (c..(c + 4).min(n)).map(|s| s as u32).collect();
                if c < 2 {
                    r.extend((n.saturating_sub(2)..n).map(|s| s as u32));
                }
                r.sort_unstable();
                r.dedup();
                reads.extend(r);
                reads_start.push(reads.len() as u32);
            }
            // does every chunk read only itself and later ones (as a half list's do)?
            let forward = (0..n).all(|c| {
                reads[reads_start[c] as usize..reads_start[c + 1] as usize]
                    .iter()
                    .all(|&s| s as usize >= c)
            });
            // per chunk, the chunks that read it
            let readers: Vec<Vec<usize>> = (0..n)
                .map(|s| {
                    (0..n)
                        .filter(|&c| {
                            reads[reads_start[c] as usize..reads_start[c + 1] as usize]
                                .contains(&(s as u32))
                        })
                        .collect()
                })
                .collect();
            // passes taken from anywhere in another segment (`Any`), from none, or from
            // its tail only
            #[derive(Debug, Clone, Copy, PartialEq)]
            enum Steal {
                Any,
                No,
                Tail,
            }
            let cases = [
                (1, Steal::Any),
                (2, Steal::Any),
                (2, Steal::No),
                (2, Steal::Tail),
                (3, Steal::Any),
                (3, Steal::Tail),
                (6, Steal::No),
                (6, Steal::Tail),
            ];
            for ((workers, steal), balanced) in
                cases.into_iter().flat_map(|c| [(c, false), (c, true)])
            {
                let segs: Vec<_> = if balanced {
                    balanced_segments(&reads_start, &reads, &vec![100; n], &vec![100; n], workers)
                } else {
                    segments(n, workers).collect()
                };
                let tails: Vec<usize> = match steal {
                    Steal::Any => segs.iter().map(|r| r.start).collect(),
                    Steal::No => segs.iter().map(|r| r.end).collect(),
                    Steal::Tail => steal_tails(&segs),
                };
                for round in 0..50u64 {
                    let p = Progress::new(&reads_start, &reads, &segs, &tails);
                    let pass1: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    let completed: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    let early = AtomicUsize::new(0);
                    // chunks whose pass 1 was the last they waited for, and those of them
                    // not completed by it
                    let (kept, missed) = (AtomicUsize::new(0), AtomicUsize::new(0));
                    let by: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    pool.install(|| {
                        (0..p.workers()).into_par_iter().for_each(|w| {
                            p.enter();
                            while let Some(c) = p.claim_pass1(w) {
                                // a pass of 0 to about 30 microseconds
                                let len = (c as u64 * 7919 + round * 104_729) % 13;
                                let t = std::time::Instant::now();
                                while t.elapsed().as_nanos() < u128::from(len * 2500) {
                                    std::hint::spin_loop();
                                }
                                pass1[c].fetch_add(1, SeqCst);
                                by[c].store(w, SeqCst);
                                let last = p.last_reader(c);
                                let mut own = false;
                                for s in p.finish_pass1(c) {
                                    if readers[s].iter().any(|&k| pass1[k].load(SeqCst) != 1) {
                                        early.fetch_add(1, SeqCst);
                                    }
                                    completed[s].fetch_add(1, SeqCst);
                                    own |= s == c;
                                }
                                if last {
                                    kept.fetch_add(1, SeqCst);
                                    if !own {
                                        missed.fetch_add(1, SeqCst);
                                    }
                                }
                            }
                            p.leave();
                        })
                    });
                    let what = format!("{n} chunks, {segs:?}, steal {steal:?}");
                    assert_eq!(early.load(SeqCst), 0, "{what}: completed before a reader");
                    assert_eq!(missed.load(SeqCst), 0, "{what}: last reader not completing");
                    if workers == 1 && forward {
                        // the readers of a chunk being itself and earlier ones
                        assert_eq!(kept.load(SeqCst), n, "{what}: every chunk its last reader");
                    }
                    assert!(p.all_completed(), "{what}");
                    assert!(pass1.iter().all(|c| c.load(SeqCst) == 1), "{what}");
                    assert!(completed.iter().all(|c| c.load(SeqCst) == 1), "{what}");
                    // a pass run by another worker than its segment's only in a tail
                    for (w, seg) in segs.iter().cloned().enumerate() {
                        for c in seg {
                            let ok = by[c].load(SeqCst) == w || c >= tails[w];
                            assert!(
                                ok,
                                "{what}: chunk {c} taken from outside the tails {tails:?}"
                            );
                        }
                    }
                    if steal == Steal::Tail && workers > 1 {
                        stolen_tails += segs
                            .iter()
                            .enumerate()
                            .flat_map(|(w, r)| r.clone().map(move |c| (w, c)))
                            .filter(|&(w, c)| by[c].load(SeqCst) != w)
                            .count();
                    }
                }
            }
        }
        assert!(stolen_tails > 0, "no pass taken from a tail");
    }

    /// Chunks that read themselves and the next three, the first two also the last two
    /// (a half list's pattern): the first chunks of a segment are completed by the worker
    /// before, so on two workers the balanced split gives the first fewer chunks and
    /// lowers the most either has to do; on more it never raises it; one worker or one
    /// chunk per worker are left as they are, and the segments always cover the chunks in
    /// order.
    #[test]
    fn balanced_segments_give_the_worker_completing_its_neighbours_chunks_fewer() {
        for n in [8usize, 40, 391] {
            let mut reads_start = vec![0u32];
            let mut reads = Vec::new();
            for c in 0..n {
                let mut r: Vec<u32> = (c..(c + 4).min(n)).map(|s| s as u32).collect();
                if c < 2 {
                    r.extend((n - 2..n).map(|s| s as u32));
                }
                r.sort_unstable();
                r.dedup();
                reads.extend(r);
                reads_start.push(reads.len() as u32);
            }
            let (entries, second) = (vec![1000; n], vec![1000; n]);
            let readers = readers_of(&reads_start, &reads);
            let most = |segs: &[Range<usize>]| {
                let b: Vec<usize> = segs.iter().map(|r| r.start).chain([n]).collect();
                segment_work(&readers, &entries, &second, &b)
                    .into_iter()
                    .fold(0.0, f64::max)
            };
            if n == 8 {
                // by hand: segment 0 runs its four passes (4000) and completes its own
                // chunks (4 x 500) and chunks 4-6, whose last reader is its chunk 3
                // (3 x 750); segment 1 its passes and chunk 7
                assert_eq!(
                    segment_work(&readers, &entries, &second, &[0, 4, 8]),
                    [8250.0, 4500.0]
                );
            }
            for workers in [1, 2, 3, 4] {
                let even: Vec<_> = segments(n, workers).collect();
                let bal = balanced_segments(&reads_start, &reads, &entries, &second, workers);
                assert_eq!(bal.len(), even.len());
                assert!(bal[0].start == 0 && bal.last().unwrap().end == n);
                assert!(bal
                    .windows(2)
                    .all(|w| w[0].end == w[1].start && !w[1].is_empty()));
                assert!(most(&bal) <= most(&even), "{n} chunks, {workers}: {bal:?}");
                if workers == 1 {
                    assert_eq!(bal, even);
                } else if workers == 2 && n >= 40 {
                    // the first segment completes the second's first chunks
                    assert!(bal[0].end < even[0].end, "{n} chunks: {bal:?}");
                    assert!(most(&bal) < most(&even), "{n} chunks, {workers}: {bal:?}");
                }
            }
            let one_each = balanced_segments(&reads_start, &reads, &entries, &second, n + 3);
            assert_eq!(one_each, segments(n, n).collect::<Vec<_>>());
        }
    }
}
