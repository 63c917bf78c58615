//! How a worker of a parallel sweep (`force::sweep`) hands on what another
//! worker reads next, and which way is chosen.
//!
//! On several workers, pass 1 of a chunk near a segment's end writes pair forces that a
//! completion on the other side of the boundary reads: the copies of its *far* entries
//! ([`crate::neighbor::Ring`]), and, for a chunk completed by another pass's worker, its
//! forces. Ordinary stores ([`Handoff::Cached`]) leave those lines in the writer's cache,
//! from where the reader's core fetches them. That is cheap where the two cores share a
//! cache. Where they do not (two sockets, or two virtual CPUs the host places on cores of
//! different last-level caches, which on the machine of `validation/PERFORMANCE.md` comes
//! and goes for minutes at a time), the writer must first take back each line the reader
//! read a step before: 13–14 ns a line there against 3.4–3.6 with non-temporal stores
//! ([`Handoff::Streamed`]), which write the line to memory and drop every cached copy (and
//! the reader's later read, from memory, costs 4.8–5.0 ns a line against 5.8–6.1 from the
//! other core; `cargo run --release --example line_transfer`, eighteenth round). Where
//! the cores share a cache, the writer's stores cost about the same either way (3.6
//! against 2.9 ns a line there), but the reader's read of a streamed line comes from
//! memory: 4.4 ns a line against 1.1 from the shared cache.
//!
//! Which is faster depends on where the threads run, which may change during a run, so
//! [`Handoff::Auto`] has a [`Tuner`] time the sweeps with each and keep the faster,
//! trying the other now and then. The values stored are the same either way: the results
//! are bitwise identical whichever is chosen.

use std::time::Duration;

use crate::params::ParamError;
use crate::space::Vec3;

/// How the sweep's workers store what another worker reads next (a setting of
/// [`crate::system::System`]; results are bitwise the same for all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Handoff {
    /// Whichever of the two the [`Tuner`] finds faster on the number of threads running.
    #[default]
    Auto,
    /// Ordinary stores always.
    Cached,
    /// Non-temporal stores always (on x86-64; elsewhere ordinary ones).
    Streamed,
}

impl std::str::FromStr for Handoff {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Handoff::Auto),
            "cached" => Ok(Handoff::Cached),
            "streamed" => Ok(Handoff::Streamed),
            o => Err(ParamError::new(
                "handoff",
                o,
                "one of \"auto\", \"cached\", \"streamed\"",
            )),
        }
    }
}

impl std::fmt::Display for Handoff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Handoff::Auto => "auto",
            Handoff::Cached => "cached",
            Handoff::Streamed => "streamed",
        })
    }
}

/// The stores of one sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stores {
    Cached,
    Streamed,
}

impl Stores {
    fn index(self) -> usize {
        self as usize
    }

    fn other(self) -> Stores {
        match self {
            Stores::Cached => Stores::Streamed,
            Stores::Streamed => Stores::Cached,
        }
    }

    /// Writes `v` to `*dst`.
    ///
    /// # Safety
    /// The caller calls [`Stores::fence`] after its last `put` and before any access to
    /// `*dst`, by this thread or another, and before the release that hands it on: a
    /// non-temporal store is ordered by nothing else.
    #[inline(always)]
    pub unsafe fn put(self, dst: &mut Vec3, v: Vec3) {
        #[cfg(target_arch = "x86_64")]
        if self == Stores::Streamed {
            let q = (dst as *mut Vec3).cast::<i64>();
            // SAFETY: `dst` is a valid, exclusive `Vec3`, three `f64` in a row (nalgebra's
            // column storage); MOVNTI is SSE2, which every x86-64 CPU has. The caller
            // fences before the stores are accessed or handed on.
            unsafe {
                use std::arch::x86_64::_mm_stream_si64;
                _mm_stream_si64(q, v.x.to_bits() as i64);
                _mm_stream_si64(q.add(1), v.y.to_bits() as i64);
                _mm_stream_si64(q.add(2), v.z.to_bits() as i64);
            }
            return;
        }
        *dst = v;
    }

    /// Orders the non-temporal stores before the stores after it (x86's ordinary store
    /// order does not cover them): to be called before the release that hands them on.
    #[inline(always)]
    pub fn fence(self) {
        #[cfg(target_arch = "x86_64")]
        if self == Stores::Streamed {
            // SAFETY: SFENCE is SSE, which every x86-64 CPU has
            unsafe { std::arch::x86_64::_mm_sfence() };
        }
    }
}

/// Sweeps per block of the [`Tuner`]: the median of their times is one measurement.
pub const BLOCK: usize = 8;

/// Every this many blocks, the [`Tuner`] tries the variant it does not hold faster.
pub const EXPLORE_EVERY: u64 = 16;

/// Block medians kept of the variant held faster; its time is their median.
const RECENT: usize = 3;

/// Chooses the stores of the sweeps on one number of threads: blocks of [`BLOCK`] sweeps
/// with one variant each, the median sweep time of a block (which passes over a sweep or
/// two slowed by something else) standing for its variant. Each block runs the variant
/// held faster, but every [`EXPLORE_EVERY`]-th, which tries the other (the first two
/// blocks try one each). The faster variant's time is the median of its last three
/// blocks, so that one block slowed by something else (a block started on cold caches,
/// after other work) does not make the tuner change; the other's latest median replaces
/// the ones before (they were measured up to `EXPLORE_EVERY` blocks earlier, perhaps
/// while the threads ran elsewhere, or on a list just built, whose first sweeps are
/// slow). So the tuner follows a change of the threads' placement within about
/// `EXPLORE_EVERY * BLOCK` sweeps and spends one block in `EXPLORE_EVERY` on the slower
/// variant.
#[derive(Debug, Clone, Default)]
pub struct Tuner {
    /// Per thread count: its state.
    by_threads: Vec<(usize, Arm)>,
}

#[derive(Debug, Clone)]
struct Arm {
    /// The variant of the current block and its sweeps' times so far.
    current: Stores,
    /// The variant held faster when the current block started.
    held: Stores,
    times: Vec<f64>,
    /// Each variant's last block medians (at most [`RECENT`]), seconds per sweep.
    recent: [Vec<f64>; 2],
    /// Blocks done.
    blocks: u64,
    /// Sweeps run with each variant.
    sweeps: [u64; 2],
}

impl Arm {
    fn new() -> Self {
        Arm {
            current: Stores::Cached,
            held: Stores::Cached,
            times: Vec::with_capacity(BLOCK),
            recent: [Vec::new(), Vec::new()],
            blocks: 0,
            sweeps: [0; 2],
        }
    }

    fn end_block(&mut self) {
        let mut t = std::mem::take(&mut self.times);
        t.sort_by(f64::total_cmp);
        let m = t[t.len() / 2];
        let r = &mut self.recent[self.current.index()];
        if self.current != self.held {
            r.clear();
        } else if r.len() == RECENT {
            r.remove(0);
        }
        r.push(m);
        self.blocks += 1;
        let time = |r: &Vec<f64>| (!r.is_empty()).then(|| crate::bench::median(r.clone()));
        let faster = match self.recent.each_ref().map(time) {
            [Some(c), Some(s)] => {
                if s < c {
                    Stores::Streamed
                } else {
                    Stores::Cached
                }
            }
            // the one not yet timed
            [None, _] => Stores::Cached,
            [_, None] => Stores::Streamed,
        };
        let explore = self.blocks.is_multiple_of(EXPLORE_EVERY);
        self.held = faster;
        self.current = if explore { faster.other() } else { faster };
        t.clear();
        self.times = t;
    }
}

impl Tuner {
    fn arm(&mut self, threads: usize) -> &mut Arm {
        let k = match self.by_threads.iter().position(|(t, _)| *t == threads) {
            Some(k) => k,
            None => {
                self.by_threads.push((threads, Arm::new()));
                self.by_threads.len() - 1
            }
        };
        &mut self.by_threads[k].1
    }

    /// The stores of the next sweep on `threads` threads with the setting `handoff`
    /// (one thread hands nothing on: ordinary stores).
    pub(crate) fn choose(&mut self, handoff: Handoff, threads: usize) -> Stores {
        match handoff {
            _ if threads < 2 => Stores::Cached,
            Handoff::Cached => Stores::Cached,
            Handoff::Streamed => Stores::Streamed,
            Handoff::Auto => self.arm(threads).current,
        }
    }

    /// A sweep on `threads` threads with `stores` (from [`Tuner::choose`]) took `time`;
    /// kept only for those of [`Handoff::Auto`] on several threads.
    pub(crate) fn record(
        &mut self,
        handoff: Handoff,
        threads: usize,
        stores: Stores,
        time: Duration,
    ) {
        if handoff != Handoff::Auto || threads < 2 {
            return;
        }
        let arm = self.arm(threads);
        debug_assert_eq!(
            arm.current, stores,
            "a sweep recorded with the stores chosen"
        );
        arm.sweeps[stores.index()] += 1;
        arm.times.push(time.as_secs_f64());
        if arm.times.len() == BLOCK {
            arm.end_block();
        }
    }

    /// Sweeps on `threads` threads so far, streamed and in all, under [`Handoff::Auto`].
    pub fn sweeps(&self, threads: usize) -> (u64, u64) {
        self.by_threads
            .iter()
            .find(|(t, _)| *t == threads)
            .map_or((0, 0), |(_, a)| (a.sweeps[1], a.sweeps[0] + a.sweeps[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `sweeps` sweeps on two threads whose time is `cost(sweep, stores)` seconds;
    /// the share of those from `from` on that were streamed.
    fn streamed_share(
        tuner: &mut Tuner,
        sweeps: usize,
        from: usize,
        cost: impl Fn(usize, Stores) -> f64,
    ) -> f64 {
        let mut streamed = 0;
        for k in 0..sweeps {
            let s = tuner.choose(Handoff::Auto, 2);
            if k >= from && s == Stores::Streamed {
                streamed += 1;
            }
            tuner.record(Handoff::Auto, 2, s, Duration::from_secs_f64(cost(k, s)));
        }
        streamed as f64 / (sweeps - from) as f64
    }

    /// A sweep's time: `fast` or 5 % more, with a sweep in 10 three times as long (a
    /// descheduled thread), which the block's median passes over.
    fn noisy(k: usize, fast: bool) -> f64 {
        let base = if fast { 300e-6 } else { 315e-6 };
        if k % 10 == 3 {
            3.0 * base
        } else {
            base
        }
    }

    #[test]
    fn keeps_the_faster_variant_and_tries_the_other_one_block_in_explore_every() {
        let explored = 1.0 / EXPLORE_EVERY as f64;
        let sweeps = 400 * BLOCK;
        for streamed_faster in [false, true] {
            let mut t = Tuner::default();
            let share = streamed_share(&mut t, sweeps, 2 * BLOCK, |k, s| {
                noisy(k, (s == Stores::Streamed) == streamed_faster)
            });
            let expect = if streamed_faster {
                1.0 - explored
            } else {
                explored
            };
            assert!(
                (share - expect).abs() < 0.01,
                "streamed faster {streamed_faster}: share {share}, expected {expect}"
            );
            assert_eq!(t.sweeps(2).1, sweeps as u64);
            assert_eq!(t.sweeps(3), (0, 0));
        }
    }

    /// Streaming 5 % faster, but its first block (the second) slow, as if the threads had
    /// run elsewhere meanwhile: that median is replaced at the variant's next trial, not
    /// averaged with it, so the tuner takes it from that trial on (averaged, three trials
    /// later).
    #[test]
    fn a_slow_first_measurement_does_not_hold_the_faster_variant_back() {
        let mut t = Tuner::default();
        let explore = EXPLORE_EVERY as usize * BLOCK;
        // from the first trial after the first two blocks to four periods later
        let share = streamed_share(&mut t, 5 * explore, explore + BLOCK, |k, s| {
            let slow = if (BLOCK..2 * BLOCK).contains(&k) {
                1.5
            } else {
                1.0
            };
            slow * noisy(k, s == Stores::Streamed)
        });
        assert!(share > 0.9, "share {share}");
    }

    /// Streaming 5 % faster, and every 12th block, whichever its variant, a third slower
    /// (as a block of steps started on caches other work left): the tuner keeps streaming.
    #[test]
    fn a_slow_block_now_and_then_does_not_make_it_change() {
        let mut t = Tuner::default();
        let share = streamed_share(&mut t, 400 * BLOCK, 2 * BLOCK, |k, s| {
            let cold = if (k / BLOCK) % 12 == 5 { 1.3 } else { 1.0 };
            cold * noisy(k, s == Stores::Streamed)
        });
        let most = 1.0 - 1.0 / EXPLORE_EVERY as f64;
        assert!(share > most - 0.02, "share {share}");
    }

    #[test]
    fn follows_a_change_of_the_faster_variant() {
        let mut t = Tuner::default();
        let half = 200 * BLOCK;
        // cached faster, then streamed: most of the second half's sweeps streamed once
        // the tuner has seen it (within two exploration periods)
        let settle = 2 * EXPLORE_EVERY as usize * BLOCK;
        let share = streamed_share(&mut t, 2 * half, half + settle, |k, s| {
            noisy(k, (s == Stores::Streamed) == (k >= half))
        });
        assert!(share > 0.9, "share {share}");
    }

    #[test]
    fn fixed_settings_and_one_thread_are_not_tuned() {
        let mut t = Tuner::default();
        assert_eq!(t.choose(Handoff::Cached, 2), Stores::Cached);
        assert_eq!(t.choose(Handoff::Streamed, 2), Stores::Streamed);
        assert_eq!(t.choose(Handoff::Streamed, 1), Stores::Cached);
        assert_eq!(t.choose(Handoff::Auto, 1), Stores::Cached);
        for _ in 0..3 * BLOCK {
            t.record(
                Handoff::Streamed,
                2,
                Stores::Streamed,
                Duration::from_micros(1),
            );
            t.record(Handoff::Auto, 1, Stores::Cached, Duration::from_micros(1));
        }
        assert_eq!(t.sweeps(2), (0, 0));
        assert_eq!(t.sweeps(1), (0, 0));
        assert!("fast"
            .parse::<Handoff>()
            .unwrap_err()
            .to_string()
            .contains("handoff"));
        assert_eq!("streamed".parse::<Handoff>().unwrap(), Handoff::Streamed);
    }

    #[test]
    fn a_put_stores_the_value_either_way() {
        let v = Vec3::new(1.5, -2.25, f64::MIN_POSITIVE);
        for s in [Stores::Cached, Stores::Streamed] {
            let mut d = [Vec3::zeros(); 3];
            // SAFETY: fenced before the array is read
            unsafe { s.put(&mut d[1], v) };
            s.fence();
            assert_eq!(d, [Vec3::zeros(), v, Vec3::zeros()]);
        }
    }
}
