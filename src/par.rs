//! What the workers of one parallel sweep ([`crate::force::sweep`]) share: arrays that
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
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::SeqCst};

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

/// The chunks' progress through one sweep of `T` workers.
///
/// The chunks are cut into `T` segments of consecutive chunks, one per worker, so that a
/// worker's pass 1, pass 2 and updates mostly touch data of its own segment (in its own
/// cache); a worker whose segment has no pass 1 left takes chunks from the others.
///
/// A chunk's completion (pass 2 and the update) needs pass 1 to be done for every chunk
/// that reads its particles or writes pair forces it sums: its *readers*, at least its
/// predecessor (a pass 1 may load a few particles beyond its own) and at most the chunks
/// from its first reader `first_reader[c]` to itself
/// ([`crate::neighbor::NeighborList::first_reader`]). A chunk whose readers all lie in its
/// segment is *local*, completed as soon as pass 1 is done for it and for every chunk of
/// the segment before it (a walk along the segment in order); the others (the first
/// chunks of a segment, read from the segment before; the last chunks, read by chunk 0
/// across the periodic boundary) are completed once every pass 1 is done.
///
/// No worker ever waits for another: each, after every pass 1, completes what has become
/// ready, and the worker whose pass 1 finishes last finds everything ready and completes
/// what is left — so every chunk is completed once before the last worker returns,
/// whatever the number of workers and however the threads are scheduled.
pub(crate) struct Progress {
    n: usize,
    segments: Vec<Segment>,
    done: Vec<AtomicBool>,
    local: Vec<bool>,
    /// Number of chunks whose pass 1 is done.
    passes: AtomicUsize,
    nonlocal: Vec<usize>,
    next_nonlocal: AtomicUsize,
    /// Workers that have started and not yet left.
    active: AtomicUsize,
}

struct Segment {
    end: usize,
    /// Next chunk of the segment whose pass 1 is to be claimed.
    next: AtomicUsize,
    /// Next chunk of the segment the walk of completions reaches.
    walk: AtomicUsize,
}

/// Longest a worker spins in [`Progress::leave`] (about the time of a few chunks).
const LEAVE_SPIN: std::time::Duration = std::time::Duration::from_micros(100);

/// What to do with a chunk.
pub(crate) enum Task {
    /// Its pass 1.
    Pass1(usize),
    /// Its pass 2 and update.
    Complete(usize),
}

impl Progress {
    /// Progress over `first_reader.len()` chunks for `workers` workers.
    pub fn new(first_reader: &[u32], workers: usize) -> Self {
        let n = first_reader.len();
        let t = workers.clamp(1, n.max(1));
        let bounds: Vec<usize> = (0..=t).map(|k| k * n / t).collect();
        let segments = (0..t)
            .map(|k| Segment {
                end: bounds[k + 1],
                next: AtomicUsize::new(bounds[k]),
                walk: AtomicUsize::new(bounds[k]),
            })
            .collect();
        let mut local = vec![false; n];
        for k in 0..t {
            for c in bounds[k]..bounds[k + 1] {
                let first = (first_reader[c] as usize).min(c.saturating_sub(1));
                local[c] = first >= bounds[k];
            }
        }
        let nonlocal = (0..n).filter(|&c| !local[c]).collect();
        Self {
            n,
            segments,
            done: (0..n).map(|_| AtomicBool::new(false)).collect(),
            local,
            passes: AtomicUsize::new(0),
            nonlocal,
            next_nonlocal: AtomicUsize::new(0),
            active: AtomicUsize::new(0),
        }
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
        while self.active.load(SeqCst) > 0 && t.elapsed() < LEAVE_SPIN {
            std::hint::spin_loop();
        }
    }

    /// Number of segments (at most one per worker, at most one per chunk).
    pub fn workers(&self) -> usize {
        self.segments.len()
    }

    /// The next pass 1 for worker `w`: from its own segment, else from the next ones.
    fn claim_pass1(&self, w: usize) -> Option<usize> {
        let t = self.segments.len();
        (0..t).find_map(|k| {
            let seg = &self.segments[(w + k) % t];
            let c = seg.next.fetch_add(1, SeqCst);
            (c < seg.end).then_some(c)
        })
    }

    /// A completion that is ready and unclaimed, if any: the next local chunk of a walk
    /// (worker `w`'s segment first), or a non-local chunk once every pass 1 is done.
    fn claim_completion(&self, w: usize) -> Option<usize> {
        let t = self.segments.len();
        for k in 0..t {
            let seg = &self.segments[(w + k) % t];
            loop {
                let u = seg.walk.load(SeqCst);
                if u >= seg.end || !self.done[u].load(SeqCst) {
                    break;
                }
                // past a non-local chunk too (its pass 1 is done; it is completed later)
                if seg.walk.compare_exchange(u, u + 1, SeqCst, SeqCst).is_ok() && self.local[u] {
                    return Some(u);
                }
            }
        }
        if self.passes.load(SeqCst) < self.n {
            return None;
        }
        let k = self.next_nonlocal.fetch_add(1, SeqCst);
        self.nonlocal.get(k).copied()
    }

    /// The next task of worker `w` (`0..workers()`): a completion that is ready, else a
    /// pass 1, else `None` — nothing left for this worker, though others may still run.
    /// `finished`: the pass 1 the worker just did, now done.
    ///
    /// Sequentially consistent throughout, so that of two workers finishing pass 1 at once
    /// at least one sees the other's flag (with release and acquire alone both could miss
    /// it and leave a chunk never completed), and the last count of the passes done is
    /// seen after every flag.
    pub fn next(&self, w: usize, finished: Option<usize>) -> Option<Task> {
        if let Some(c) = finished {
            self.done[c].store(true, SeqCst);
            self.passes.fetch_add(1, SeqCst);
        }
        if let Some(c) = self.claim_completion(w) {
            return Some(Task::Complete(c));
        }
        self.claim_pass1(w).map(Task::Pass1)
    }

    /// Was every chunk completed? (For checking after the workers have returned.)
    pub fn all_completed(&self) -> bool {
        self.passes.load(SeqCst) == self.n
            && self.segments.iter().all(|s| s.walk.load(SeqCst) >= s.end)
            && self.next_nonlocal.load(SeqCst) >= self.nonlocal.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    /// Many sweeps with more workers than threads and uneven passes 1, over chunks read
    /// by the chunks up to three before them and, for the last ones, by chunk 0 as across
    /// a periodic boundary: every chunk's pass 1 run once, every chunk completed once, and
    /// only after pass 1 of each of its readers has finished.
    #[test]
    fn every_chunk_is_completed_once_after_the_passes_it_needs() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        for n in [1usize, 2, 3, 7, 40] {
            let first_reader: Vec<u32> = (0..n)
                .map(|c| {
                    if c + 3 >= n {
                        0
                    } else {
                        c.saturating_sub(3) as u32
                    }
                })
                .collect();
            for workers in [1, 2, 3, 6] {
                for round in 0..100u64 {
                    let p = Progress::new(&first_reader, workers);
                    let pass1: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    let completed: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    let early = AtomicBool::new(false);
                    pool.install(|| {
                        (0..p.workers()).into_par_iter().for_each(|w| {
                            let mut finished = None;
                            while let Some(task) = p.next(w, finished.take()) {
                                match task {
                                    Task::Pass1(c) => {
                                        // a pass of 0 to about 30 microseconds
                                        let len = (c as u64 * 7919 + round * 104_729) % 13;
                                        let t = std::time::Instant::now();
                                        while t.elapsed().as_nanos() < u128::from(len * 2500) {
                                            std::hint::spin_loop();
                                        }
                                        pass1[c].fetch_add(1, SeqCst);
                                        finished = Some(c);
                                    }
                                    Task::Complete(s) => {
                                        let first = (first_reader[s] as usize).min(s.max(1) - 1);
                                        if (first..=s).any(|k| pass1[k].load(SeqCst) != 1) {
                                            early.store(true, SeqCst);
                                        }
                                        completed[s].fetch_add(1, SeqCst);
                                    }
                                }
                            }
                        })
                    });
                    let what = format!("{n} chunks, {workers} workers");
                    assert!(
                        !early.load(SeqCst),
                        "{what}: completed before a reader's pass"
                    );
                    assert!(p.all_completed(), "{what}");
                    assert!(pass1.iter().all(|c| c.load(SeqCst) == 1), "{what}");
                    assert!(completed.iter().all(|c| c.load(SeqCst) == 1), "{what}");
                }
            }
        }
    }
}
