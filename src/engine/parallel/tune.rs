//! How a sweep on several threads runs, chosen while running (`force::sweep`): on all the
//! pool's threads or on one of them, and, on several, with which stores for what one
//! worker hands on to another ([`crate::engine::parallel::handoff`]) and, under
//! [`crate::engine::parallel::halo::HaloSetting::Auto`], with a halo or not ([`crate::engine::parallel::halo`]).
//!
//! Neither can be fixed in advance. Which stores are faster depends on whether the two
//! cores share a cache, which on a virtual machine may change for minutes at a time. And
//! a small system (a few chunks, `N` about 1e3) can run slower on two workers than on one:
//! each step's few chunks cross between the cores, and where the cores share no cache
//! (the *slow mode* of `validation/PERFORMANCE.md`) those crossings cost more than the
//! second core gains (two workers at 0.85× one at `N = 1e3`, eighteenth round), while
//! where they share one two workers run at 1.5× one. The sweep gives the same bits on any
//! number of workers and with either stores, so the [`Tuner`] may switch freely between
//! them.

use std::time::Duration;

use crate::engine::parallel::halo::HaloSetting;
use crate::engine::parallel::handoff::{Handoff, Stores};
use crate::engine::params::ParamError;

/// How many workers a sweep may run on (a setting of [`crate::engine::system::System`]; results
/// are bitwise the same for all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Workers {
    /// All the pool's threads, or one of them where the [`Tuner`] finds that faster.
    #[default]
    Auto,
    /// All the pool's threads always.
    All,
}

impl std::str::FromStr for Workers {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Workers::Auto),
            "all" => Ok(Workers::All),
            o => Err(ParamError::new("workers", o, "one of \"auto\", \"all\"")),
        }
    }
}

impl std::fmt::Display for Workers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Workers::Auto => "auto",
            Workers::All => "all",
        })
    }
}

/// How one sweep runs: on how many workers, with which stores, with a halo or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Plan {
    pub workers: usize,
    pub stores: Stores,
    /// With a halo ([`crate::engine::parallel::halo::Halo`]): the stores are then those of its ghosts.
    pub halo: bool,
}

impl Plan {
    const ONE: Plan = Plan {
        workers: 1,
        stores: Stores::Cached,
        halo: false,
    };
}

/// The settings a [`Tuner`] chooses plans under (those of [`crate::engine::system::System`]);
/// `halo` is `Off` where a sweep could not have one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Settings {
    pub handoff: Handoff,
    pub workers: Workers,
    pub halo: HaloSetting,
}

/// The plans the settings allow on a pool of `threads` threads, the default first (a
/// plan timed no faster than an earlier one is not taken over it): on all of them with
/// each store the handoff setting allows, with a halo, without, or (under `Auto`) both,
/// and on one of them under `Workers::Auto` unless there is always a halo. With a halo, two
/// workers ran at 1.4–1.6 times one even where the cores share no cache (N = 3e3, where
/// the rings and so the halo begin), while a plan on one worker, tried and at times held,
/// took 1–16 % of the sweeps of the benchmark's interleaved runs at 1e4 at 1.6 times the
/// cost (`validation/PERFORMANCE.md`, twentieth round).
fn plans(s: Settings, threads: usize) -> Vec<Plan> {
    if threads < 2 {
        return vec![Plan::ONE];
    }
    let stores = match s.handoff {
        Handoff::Auto => vec![Stores::Cached, Stores::Streamed],
        Handoff::Cached => vec![Stores::Cached],
        Handoff::Streamed => vec![Stores::Streamed],
    };
    let halos = match s.halo {
        HaloSetting::Auto => vec![false, true],
        HaloSetting::Off => vec![false],
        HaloSetting::On => vec![true],
    };
    let mut p: Vec<Plan> = halos
        .iter()
        .flat_map(|&halo| {
            stores.iter().map(move |&stores| Plan {
                workers: threads,
                stores,
                halo,
            })
        })
        .collect();
    if s.workers == Workers::Auto && s.halo != HaloSetting::On {
        p.push(Plan::ONE);
    }
    p
}

/// Sweeps per block of the [`Tuner`]: the median of their times is one measurement.
pub const BLOCK: usize = 8;

/// Every this many blocks, the [`Tuner`] tries a plan it does not hold fastest.
pub const EXPLORE_EVERY: u64 = 16;

/// A plan on fewer workers than the fastest, timed more than once, and more than this
/// times as slow, is tried only at some trials: first at the [`RARELY`]-th, and, while it
/// stays that slow, at ever fewer (the interval doubled after each such trial, to at most
/// [`RARELY_MAX`] trials). So one worker at `N = 1e4`, 1.6 times as slow, costs one block
/// in `EXPLORE_EVERY * RARELY` at first and one in `EXPLORE_EVERY * RARELY_MAX` later, not
/// one in `EXPLORE_EVERY`. Every other plan is tried in turn: a plan on more workers, so
/// that a tuner gone to one worker (while the host took the other's CPU, say, which makes
/// a sweep on two wait) comes back as soon as two are faster again, running on fewer
/// workers than it could being the costly mistake to make for long; a plan on the same
/// workers, since the stores change a sweep's cost by a few per cent and one slow block,
/// on cold caches, must not bury it; and a plan timed once, since a system's first blocks
/// may be twice as slow as the next.
pub const FAR: f64 = 1.25;

/// See [`FAR`].
pub const RARELY: u64 = 16;

/// See [`FAR`].
pub const RARELY_MAX: u64 = 256;

/// Block medians kept of the plan held fastest; its time is their median.
const RECENT: usize = 3;

/// Chooses the plan of the sweeps on one number of threads: blocks of [`BLOCK`] sweeps
/// with one plan each, the median sweep time of a block (which passes over a sweep or two
/// slowed by something else) standing for its plan. The first blocks try each plan once;
/// then each block runs the plan held fastest, but every [`EXPLORE_EVERY`]-th, which tries
/// another: in turn those on as many workers or more, timed once or within [`FAR`] of the
/// fastest, and, at fewer trials (from every [`RARELY`]-th to every [`RARELY_MAX`]-th), in
/// turn those beyond it on fewer. The fastest plan's time is the median of its last three
/// blocks, so that one block slowed by something else (a block started on cold caches,
/// after other work) does not make the tuner change; another plan's latest median replaces
/// the ones before (they were measured up to many blocks earlier, perhaps while the
/// threads ran elsewhere, or on a list just built, whose first sweeps are slow). So the
/// tuner follows a change of the threads' placement within about `EXPLORE_EVERY * BLOCK`
/// sweeps among plans of similar cost (within `EXPLORE_EVERY * RARELY_MAX * BLOCK` for one
/// on fewer workers and far slower before) and spends one block in `EXPLORE_EVERY` on a
/// slower plan.
#[derive(Debug, Clone, Default)]
pub struct Tuner {
    /// Per thread count: its state.
    by_threads: Vec<(usize, Arm)>,
}

#[derive(Debug, Clone)]
struct Arm {
    /// The settings the plans come from (the arm starts again if they change).
    settings: Settings,
    plans: Vec<Plan>,
    /// The plan of the current block and its sweeps' times so far.
    current: usize,
    /// The plan held fastest when the current block started.
    held: usize,
    times: Vec<f64>,
    /// Each plan's last block medians (at most [`RECENT`]), seconds per sweep.
    recent: Vec<Vec<f64>>,
    /// Blocks done.
    blocks: u64,
    /// Trials of plans tried in turn and of those beyond [`FAR`] so far (for taking them in
    /// turn).
    near_turns: u64,
    far_turns: u64,
    /// Trials between two of a plan beyond [`FAR`], and trials until the next.
    far_every: u64,
    far_wait: u64,
    /// Is the current block the trial of a plan beyond [`FAR`]?
    far_trial: bool,
    /// Sweeps run with each plan, and blocks timed.
    sweeps: Vec<u64>,
    timed: Vec<u64>,
}

impl Arm {
    fn new(settings: Settings, threads: usize) -> Self {
        let plans = plans(settings, threads);
        let k = plans.len();
        Arm {
            settings,
            plans,
            current: 0,
            held: 0,
            times: Vec::with_capacity(BLOCK),
            recent: vec![Vec::new(); k],
            blocks: 0,
            near_turns: 0,
            far_turns: 0,
            far_every: RARELY,
            far_wait: RARELY,
            far_trial: false,
            sweeps: vec![0; k],
            timed: vec![0; k],
        }
    }

    fn end_block(&mut self) {
        let mut t = std::mem::take(&mut self.times);
        t.sort_by(f64::total_cmp);
        let m = t[t.len() / 2];
        let ran = self.current;
        let r = &mut self.recent[ran];
        if ran != self.held {
            r.clear();
        } else if r.len() == RECENT {
            r.remove(0);
        }
        r.push(m);
        self.timed[ran] += 1;
        self.blocks += 1;
        let time: Vec<Option<f64>> = self
            .recent
            .iter()
            .map(|r| (!r.is_empty()).then(|| median(r.clone())))
            .collect();
        // the fastest timed (the earliest of equals)
        let mut fastest = 0;
        for (k, t) in time.iter().enumerate() {
            if let (Some(t), Some(best)) = (t, time[fastest]) {
                if *t < best {
                    fastest = k;
                }
            }
        }
        self.held = fastest;
        // a plan beyond FAR tried again: still that slow, tried half as often from now on;
        // else as often as at first
        if std::mem::take(&mut self.far_trial) {
            let best = time[fastest].expect("the fastest timed");
            self.far_every = if m > FAR * best {
                (2 * self.far_every).min(RARELY_MAX)
            } else {
                RARELY
            };
            self.far_wait = self.far_every;
        }
        self.current = match time.iter().position(Option::is_none) {
            Some(untimed) => untimed,
            None if self.blocks.is_multiple_of(EXPLORE_EVERY) => self.trial(&time),
            None => fastest,
        };
        t.clear();
        self.times = t;
    }

    /// The plan of a trial block: the next on as many workers as the fastest or more,
    /// timed once or within [`FAR`] of it, or, when its turn has come, the next beyond on
    /// fewer (whichever there are; the fastest if none).
    fn trial(&mut self, time: &[Option<f64>]) -> usize {
        let best = time[self.held].expect("every plan timed");
        let workers = self.plans[self.held].workers;
        let (near, far): (Vec<usize>, Vec<usize>) = (0..self.plans.len())
            .filter(|&k| k != self.held)
            .partition(|&k| {
                self.plans[k].workers >= workers
                    || self.timed[k] < 2
                    || time[k].expect("every plan timed") <= FAR * best
            });
        let pick = |set: &[usize], turn: &mut u64| {
            *turn += 1;
            set[((*turn - 1) % set.len() as u64) as usize]
        };
        if !far.is_empty() {
            if self.far_wait <= 1 {
                self.far_trial = true;
                return pick(&far, &mut self.far_turns);
            }
            self.far_wait -= 1;
        }
        if near.is_empty() {
            return self.held;
        }
        pick(&near, &mut self.near_turns)
    }
}

/// What the sweeps on one number of threads ran: how many, how many with streamed stores,
/// how many on one worker (see [`Tuner::sweeps`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sweeps {
    pub all: u64,
    pub streamed: u64,
    pub single: u64,
    /// With a halo ([`crate::engine::parallel::halo::Halo`]).
    pub halo: u64,
}

impl std::ops::Sub for Sweeps {
    type Output = Sweeps;
    fn sub(self, o: Sweeps) -> Sweeps {
        Sweeps {
            all: self.all - o.all,
            streamed: self.streamed - o.streamed,
            single: self.single - o.single,
            halo: self.halo - o.halo,
        }
    }
}

impl std::ops::AddAssign for Sweeps {
    fn add_assign(&mut self, o: Sweeps) {
        self.all += o.all;
        self.streamed += o.streamed;
        self.single += o.single;
        self.halo += o.halo;
    }
}

impl Tuner {
    fn arm(&mut self, settings: Settings, threads: usize) -> &mut Arm {
        let k = match self.by_threads.iter().position(|(t, _)| *t == threads) {
            Some(k) => k,
            None => {
                let arm = Arm::new(settings, threads);
                self.by_threads.push((threads, arm));
                self.by_threads.len() - 1
            }
        };
        let arm = &mut self.by_threads[k].1;
        if arm.settings != settings {
            *arm = Arm::new(settings, threads);
        }
        arm
    }

    /// The plan of the next sweep on a pool of `threads` threads under `settings` (one
    /// thread hands nothing on: ordinary stores, no halo).
    pub(crate) fn choose(&mut self, settings: Settings, threads: usize) -> Plan {
        let arm = self.arm(settings, threads);
        arm.plans[arm.current]
    }

    /// A sweep with `plan` (from [`Tuner::choose`] with the same settings) took `time`;
    /// kept where there was a choice.
    pub(crate) fn record(
        &mut self,
        settings: Settings,
        threads: usize,
        plan: Plan,
        time: Duration,
    ) {
        let arm = self.arm(settings, threads);
        if arm.plans.len() < 2 {
            return;
        }
        debug_assert_eq!(
            arm.plans[arm.current], plan,
            "a sweep recorded with the plan chosen"
        );
        arm.sweeps[arm.current] += 1;
        arm.times.push(time.as_secs_f64());
        if arm.times.len() == BLOCK {
            arm.end_block();
        }
    }

    /// The sweeps recorded on `threads` threads so far (only where there was a choice).
    pub fn sweeps(&self, threads: usize) -> Sweeps {
        let Some((_, a)) = self.by_threads.iter().find(|(t, _)| *t == threads) else {
            return Sweeps::default();
        };
        let mut s = Sweeps::default();
        for (p, &n) in a.plans.iter().zip(&a.sweeps) {
            s.all += n;
            if p.stores == Stores::Streamed {
                s.streamed += n;
            }
            if p.workers == 1 {
                s.single += n;
            }
            if p.halo {
                s.halo += n;
            }
        }
        s
    }
}

/// The median of `v` (the mean of the middle two of an even count); `v` not empty. The
/// tuner's measurement of a plan; also the benchmark's statistic.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        0.5 * (v[k / 2 - 1] + v[k / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    /// The settings `handoff`, `workers`, without a halo.
    fn set(handoff: Handoff, workers: Workers) -> Settings {
        Settings {
            handoff,
            workers,
            halo: HaloSetting::Off,
        }
    }

    /// Runs `sweeps` sweeps on two threads under `settings` whose time is `cost(sweep,
    /// plan)` seconds; the sweeps from `from` on.
    fn run(
        tuner: &mut Tuner,
        settings: (Handoff, Workers),
        sweeps: usize,
        from: usize,
        cost: impl Fn(usize, Plan) -> f64,
    ) -> Sweeps {
        let s = set(settings.0, settings.1);
        let mut before = Sweeps::default();
        for k in 0..sweeps {
            if k == from {
                before = tuner.sweeps(2);
            }
            let p = tuner.choose(s, 2);
            tuner.record(s, 2, p, Duration::from_secs_f64(cost(k, p)));
        }
        tuner.sweeps(2) - before
    }

    /// The share of the sweeps from `from` on that were streamed, among the two plans on
    /// two workers.
    fn streamed_share(
        tuner: &mut Tuner,
        sweeps: usize,
        from: usize,
        cost: impl Fn(usize, Stores) -> f64,
    ) -> f64 {
        let s = run(
            tuner,
            (Handoff::Auto, Workers::All),
            sweeps,
            from,
            |k, p| cost(k, p.stores),
        );
        assert_eq!(s.single, 0);
        s.streamed as f64 / s.all as f64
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
            assert_eq!(t.sweeps(2).all, sweeps as u64);
            assert_eq!(t.sweeps(3), Sweeps::default());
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

    /// A sweep's time with `plan` where one worker takes `one` times as long as two
    /// (streamed 5 % faster than cached on two).
    fn with_one(k: usize, plan: Plan, one: f64) -> f64 {
        if plan.workers == 1 {
            one * noisy(k, true)
        } else {
            noisy(k, plan.stores == Stores::Streamed)
        }
    }

    /// One worker 15 % faster than two (a small system where the cores share no cache):
    /// held, with the two plans on two workers, within `FAR`, tried in turn.
    #[test]
    fn runs_on_one_worker_where_that_is_faster() {
        let mut t = Tuner::default();
        let settings = (Handoff::Auto, Workers::Auto);
        let s = run(&mut t, settings, 400 * BLOCK, 3 * BLOCK, |k, p| {
            with_one(k, p, 0.85)
        });
        let single = s.single as f64 / s.all as f64;
        let expect = 1.0 - 1.0 / EXPLORE_EVERY as f64;
        assert!((single - expect).abs() < 0.01, "one worker {single}");
        // the trials alternate between the two on two workers
        let trials = s.all - s.single;
        assert!(s.streamed * 3 > trials && s.streamed * 3 < 2 * trials);
    }

    /// One worker twice as slow (a large system): timed a second time at the first trial
    /// (as any plan timed once), then tried at the `RARELY`-th trial after, then ever more
    /// rarely (its interval doubling to `RARELY_MAX` trials); the trials in between go to
    /// the other plan on two workers.
    #[test]
    fn a_far_slower_plan_is_tried_rarely() {
        let blocks = |trials: u64| (trials * EXPLORE_EVERY) as usize;
        // timed again at trial 2 (trial 1 tries the other stores), then at trials 2 +
        // RARELY, 2 + 3 RARELY, 2 + 7 RARELY, 2 + 15 RARELY, 2 + 31 RARELY (RARELY_MAX = 16
        // RARELY), then every RARELY_MAX
        assert_eq!(RARELY_MAX, 16 * RARELY);
        let after = |k: u64| k * RARELY + RARELY / 2;
        for (trials, tried) in [(after(15), 1 + 4), (after(31), 1 + 5)] {
            let mut t = Tuner::default();
            let settings = (Handoff::Auto, Workers::Auto);
            let s = run(
                &mut t,
                settings,
                blocks(trials) * BLOCK,
                3 * BLOCK,
                |k, p| with_one(k, p, 2.0),
            );
            assert_eq!(s.single, tried * BLOCK as u64, "{s:?}");
            let cached = (s.all - s.streamed - s.single) / BLOCK as u64;
            assert!(cached + tried + 1 >= trials && cached <= trials, "{s:?}");
        }
        // at most one block in EXPLORE_EVERY * RARELY_MAX in the long run, and with one
        // worker's plan the only other one, the trials in between run the fastest
        let mut u = Tuner::default();
        let long = 20 * RARELY_MAX;
        let s = run(
            &mut u,
            (Handoff::Cached, Workers::Auto),
            blocks(long) * BLOCK,
            blocks(long / 2) * BLOCK,
            |k, p| with_one(k, p, 2.0),
        );
        let tried = s.single / BLOCK as u64;
        let most = (s.all / BLOCK as u64).div_ceil(EXPLORE_EVERY * RARELY_MAX);
        assert!(
            tried >= 1 && tried <= most,
            "{tried} trials, at most {most}"
        );
    }

    /// A system just made: the first block on two workers (each stores) 2.5 times as slow as
    /// later ones, one worker 1.6 times as slow as two. One worker is then held fastest
    /// after the first three blocks, but the plans on two, timed once, are tried in turn,
    /// not rarely: the tuner is back on two workers at the first trial.
    #[test]
    fn a_slow_first_block_on_two_workers_does_not_keep_it_on_one() {
        let mut t = Tuner::default();
        let settings = (Handoff::Auto, Workers::Auto);
        let first = EXPLORE_EVERY as usize * BLOCK;
        let s = run(&mut t, settings, 50 * first, first + BLOCK, |k, p| {
            let cold = if k < 2 * BLOCK { 2.5 } else { 1.0 };
            cold * with_one(k, p, 1.6)
        });
        assert!(s.single * 20 < s.all, "{s:?}");
    }

    /// Two workers 1.3 times as fast as one (N = 3e3 where the cores share no cache), but
    /// for 40 blocks three times as slow (the host took one of the CPUs, and a sweep on two
    /// waits for it): the tuner moves to one worker then, and comes back to two within two
    /// trials after, though the two's last times are far slower than one's.
    #[test]
    fn comes_back_to_two_workers_after_a_stretch_on_one() {
        let mut t = Tuner::default();
        let settings = (Handoff::Auto, Workers::Auto);
        let start = 4 * EXPLORE_EVERY as usize * BLOCK;
        let stretch = start..start + 40 * BLOCK;
        let slow = |k: usize| if stretch.contains(&k) { 3.0 } else { 1.0 };
        let cost = |k: usize, p: Plan| {
            let two = if p.workers == 2 { slow(k) } else { 1.0 };
            two * with_one(k, p, 1.3)
        };
        let during = run(
            &mut t,
            settings,
            stretch.end,
            stretch.start + 8 * BLOCK,
            cost,
        );
        assert!(during.single * 2 > during.all, "{during:?}");
        let back = 2 * EXPLORE_EVERY as usize * BLOCK;
        let total = back + 20 * EXPLORE_EVERY as usize * BLOCK;
        let s = run(&mut t, settings, total, back, |k, p| {
            cost(k + stretch.end, p)
        });
        assert!(s.single * 10 < s.all, "{s:?}");
    }

    /// Two workers faster at first, then one (the threads moved to cores that share no
    /// cache): the tuner moves to one worker within `RARELY_MAX` trials; and back.
    #[test]
    fn follows_a_change_to_one_worker_and_back() {
        let mut t = Tuner::default();
        let settings = (Handoff::Auto, Workers::Auto);
        let first = 2 * (EXPLORE_EVERY * RARELY) as usize * BLOCK;
        let settle = (EXPLORE_EVERY * RARELY_MAX) as usize * BLOCK + BLOCK;
        let end = first + 2 * settle;
        let one = |k: usize| if k >= first { 0.7 } else { 2.0 };
        let s = run(&mut t, settings, end, first + settle, |k, p| {
            with_one(k, p, one(k))
        });
        assert!(
            s.single as f64 > 0.9 * s.all as f64,
            "{} of {}",
            s.single,
            s.all
        );
        let back = 2 * EXPLORE_EVERY as usize * BLOCK;
        let s = run(&mut t, settings, first, back, |k, p| with_one(k, p, 2.0));
        assert!(s.single * 10 < s.all, "{} of {}", s.single, s.all);
    }

    #[test]
    fn fixed_settings_and_one_thread_are_not_tuned() {
        let mut t = Tuner::default();
        let all = Workers::All;
        let on_two = |stores, halo| Plan {
            workers: 2,
            stores,
            halo,
        };
        let (cached, streamed) = (set(Handoff::Cached, all), set(Handoff::Streamed, all));
        let auto = set(Handoff::Auto, Workers::Auto);
        let halo = Settings {
            halo: HaloSetting::On,
            ..streamed
        };
        assert_eq!(t.choose(cached, 2), on_two(Stores::Cached, false));
        assert_eq!(t.choose(streamed, 2), on_two(Stores::Streamed, false));
        assert_eq!(t.choose(halo, 2), on_two(Stores::Streamed, true));
        // always a halo: never one worker
        let default = Settings {
            halo: HaloSetting::On,
            ..auto
        };
        let p = plans(default, 2);
        assert!(
            p.iter().all(|p| p.workers == 2 && p.halo) && p.len() == 2,
            "{p:?}"
        );
        assert_eq!(t.choose(streamed, 1), Plan::ONE);
        assert_eq!(t.choose(auto, 1), Plan::ONE);
        for _ in 0..3 * BLOCK {
            let d = Duration::from_micros(1);
            t.record(streamed, 2, on_two(Stores::Streamed, false), d);
            t.record(auto, 1, Plan::ONE, d);
        }
        assert_eq!(t.sweeps(2), Sweeps::default());
        assert_eq!(t.sweeps(1), Sweeps::default());
        assert!("some"
            .parse::<Workers>()
            .unwrap_err()
            .to_string()
            .contains("workers"));
        assert_eq!("all".parse::<Workers>().unwrap(), Workers::All);
    }
}
