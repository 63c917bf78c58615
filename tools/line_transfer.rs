//! What a cache line costs when another core touched it last: a thread times its pass over
//! `LINES` lines (one `f64` per line read or written, or whole lines written, in order)
//! after a second thread, spinning on the other core, wrote them or read them. On a
//! virtual machine whose two virtual CPUs may run on cores that share a cache or on cores
//! that do not (the round trip `wetjam bench --round-trip` reports, about 60 or 400–500
//! ns), this separates the costs the 2-thread sweep pays at its segments' boundaries
//! (`validation/PERFORMANCE.md`, seventeenth and eighteenth rounds):
//!
//! * `write whole lines, read there`: all eight `f64` of each line, which this core wrote,
//!   the other then read — what pass 1 costs on the far copies and forces it hands on;
//! * `stream whole lines, ...`: the same with non-temporal stores (`MOVNTPD`, then
//!   `SFENCE`), over lines the other core read, and over lines no other core touched;
//! * `read, streamed there`: lines the other core wrote so (from memory, not its cache);
//! * `read, written there`: lines the other core wrote since this one last had them;
//! * `... prefetched`: the same, with `PREFETCHT0` of each line spread over some work
//!   first (timed: the pass after the work only);
//! * `write, written there`: the same lines written, not read;
//! * `write, read there`: lines this core wrote, the other then read (so both hold a copy),
//!   written again — what an update costs on rows the other worker's pass read;
//! * `... after prefetchnta`: the same, the other core having read each line after a
//!   `PREFETCHNTA` (a hint to keep it out of its caches' outer levels);
//! * `... prefetchw`: the same, with `PREFETCHW` of each line spread over the work first;
//! * `... flushed there`: the other core flushed them (`CLFLUSHOPT`) after reading, and
//!   `PREFETCHW` spread over the work (the other core's flush timed apart, per line);
//! * `write, own lines`: lines no other core touched (the baseline).
//!
//! Each figure is the median over `ROUNDS` rounds of the timed pass, per line.
//!
//!   cargo run --release --example line_transfer [-- LINES ROUNDS]

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// One cache line.
#[repr(align(64))]
struct Line([f64; 8]);

/// What the other core did to the lines last, and how the timed thread treats them.
#[derive(Clone, Copy, PartialEq)]
enum Before {
    /// The other core wrote them.
    Wrote,
    /// The timed thread wrote them, then the other core read them.
    Read,
    /// As `Read`, then the other core flushed them.
    ReadFlushed,
    /// Nobody but the timed thread touches them.
    Own,
    /// The other core wrote whole lines with non-temporal stores.
    WroteStreamed,
    /// As `Read`, the other core reading each line after `PREFETCHNTA`.
    ReadNta,
}

#[derive(Clone, Copy, PartialEq)]
enum Ahead {
    Nothing,
    Prefetch,
    PrefetchW,
}

#[derive(Clone, Copy, PartialEq)]
enum Pass {
    Read,
    /// One element per line.
    Write,
    /// Whole lines, ordinary stores.
    WriteLines,
    /// Whole lines, non-temporal stores, then `SFENCE`.
    StreamLines,
}

struct Pattern {
    name: &'static str,
    before: Before,
    ahead: Ahead,
    pass: Pass,
}

const PATTERNS: [Pattern; 13] = [
    Pattern {
        name: "write whole lines, read there",
        before: Before::Read,
        ahead: Ahead::Nothing,
        pass: Pass::WriteLines,
    },
    Pattern {
        name: "stream whole lines, read there",
        before: Before::Read,
        ahead: Ahead::Nothing,
        pass: Pass::StreamLines,
    },
    Pattern {
        name: "stream whole lines, own lines",
        before: Before::Own,
        ahead: Ahead::Nothing,
        pass: Pass::StreamLines,
    },
    Pattern {
        name: "read, streamed there",
        before: Before::WroteStreamed,
        ahead: Ahead::Nothing,
        pass: Pass::Read,
    },
    Pattern {
        name: "read, written there",
        before: Before::Wrote,
        ahead: Ahead::Nothing,
        pass: Pass::Read,
    },
    Pattern {
        name: "read, written there, prefetched",
        before: Before::Wrote,
        ahead: Ahead::Prefetch,
        pass: Pass::Read,
    },
    Pattern {
        name: "write, written there",
        before: Before::Wrote,
        ahead: Ahead::Nothing,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, read there",
        before: Before::Read,
        ahead: Ahead::Nothing,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, read there after prefetchnta",
        before: Before::ReadNta,
        ahead: Ahead::Nothing,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, read there, prefetchw",
        before: Before::Read,
        ahead: Ahead::PrefetchW,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, read and flushed there, prefetchw",
        before: Before::ReadFlushed,
        ahead: Ahead::PrefetchW,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, own lines",
        before: Before::Own,
        ahead: Ahead::Nothing,
        pass: Pass::Write,
    },
    Pattern {
        name: "write, own lines, prefetchw",
        before: Before::Own,
        ahead: Ahead::PrefetchW,
        pass: Pass::Write,
    },
];

/// Writes the line `p` with non-temporal stores (AVX; every x86-64 CPU with AVX2 this
/// crate's kernels target has it).
///
/// # Safety
/// `p` valid for writes; the CPU has AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn stream_line(p: *mut Line, v: f64) {
    use std::arch::x86_64::{_mm256_set1_pd, _mm256_stream_pd};
    let x = _mm256_set1_pd(v);
    let q = p as *mut f64;
    _mm256_stream_pd(q, x);
    _mm256_stream_pd(q.add(4), x);
}

/// Some floating-point work that touches no memory.
fn work(iters: u64) -> f64 {
    let mut x = 1.000001f64;
    for _ in 0..iters {
        x = x * 1.0000001 + 1e-9;
    }
    x
}

fn wait_for(a: &AtomicU64, v: u64) {
    while a.load(Ordering::Acquire) < v {
        std::hint::spin_loop();
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn arg(i: usize, name: &str, default: usize, range: std::ops::RangeInclusive<usize>) -> usize {
    match std::env::args().nth(i) {
        None => default,
        Some(s) => match s.parse() {
            Ok(v) if range.contains(&v) => v,
            _ => {
                eprintln!(
                    "line_transfer: {name} must be an integer in {}..={}, got {s:?}",
                    range.start(),
                    range.end()
                );
                std::process::exit(2);
            }
        },
    }
}

/// CPUID: `CLFLUSHOPT` (leaf 7, EBX bit 23) and `PREFETCHW` (leaf 0x8000_0001, ECX bit 8).
#[cfg(target_arch = "x86_64")]
fn has_flush_and_prefetchw() -> bool {
    use std::arch::x86_64::{__cpuid, __cpuid_count};
    // the leaves asked for are checked against the largest the CPU has
    let (max, max_ext) = (__cpuid(0).eax, __cpuid(0x8000_0000).eax);
    max >= 7
        && max_ext >= 0x8000_0001
        && __cpuid_count(7, 0).ebx & (1 << 23) != 0
        && __cpuid(0x8000_0001).ecx & (1 << 8) != 0
}

#[cfg(target_arch = "x86_64")]
fn main() {
    let lines = arg(1, "LINES", 700, 1..=1 << 20);
    let rounds = arg(2, "ROUNDS", 1000, 1..=1 << 20) as u64;
    if !has_flush_and_prefetchw() {
        eprintln!("line_transfer: needs CLFLUSHOPT and PREFETCHW");
        std::process::exit(2);
    }
    let buf: Vec<Line> = (0..lines).map(|_| Line([0.0; 8])).collect();
    let base = buf.as_ptr() as usize;
    // the work the prefetches are spread over: about 20 µs
    let per_line = (20_000 / lines as u64).max(1);
    let np = PATTERNS.len() as u64;
    // round r: the timed thread reaches 3r + 1 (its lines written), the other 3r + 2 (its
    // part done), the timed thread 3r + 3 (timed)
    let (mine, theirs) = (AtomicU64::new(0), AtomicU64::new(0));
    let round_trip = wetjam::bench::ceiling::round_trip_ns(100_000, 1);
    let (times, flushes) = std::thread::scope(|s| {
        let other = s.spawn(|| {
            let p = base as *mut Line;
            let mut flush_ns = Vec::new();
            let mut sink = 0.0;
            for r in 0..rounds * np {
                let pat = &PATTERNS[(r % np) as usize];
                wait_for(&mine, 3 * r + 1);
                // SAFETY: the threads take turns on the lines (the two counters)
                unsafe {
                    match pat.before {
                        Before::Wrote => (0..lines).for_each(|i| (*p.add(i)).0[0] += 1.0),
                        Before::Read | Before::ReadFlushed => {
                            (0..lines).for_each(|i| sink += (*p.add(i)).0[0]);
                            if pat.before == Before::ReadFlushed {
                                let t = Instant::now();
                                for i in 0..lines {
                                    std::arch::asm!("clflushopt [{0}]", in(reg) p.add(i),
                                        options(nostack, preserves_flags));
                                }
                                flush_ns.push(t.elapsed().as_nanos() as f64 / lines as f64);
                            }
                        }
                        Before::Own => {}
                        Before::ReadNta => {
                            for i in 0..lines {
                                std::arch::asm!("prefetchnta [{0}]", in(reg) p.add(i),
                                    options(nostack, preserves_flags));
                            }
                            (0..lines).for_each(|i| sink += (*p.add(i)).0[0]);
                        }
                        Before::WroteStreamed => {
                            (0..lines).for_each(|i| stream_line(p.add(i), r as f64));
                            std::arch::x86_64::_mm_sfence();
                        }
                    }
                }
                theirs.store(3 * r + 2, Ordering::Release);
            }
            std::hint::black_box(sink);
            flush_ns
        });
        let p = base as *mut Line;
        let mut times = vec![Vec::new(); PATTERNS.len()];
        let mut sink = 0.0;
        for r in 0..rounds * np {
            let pat = &PATTERNS[(r % np) as usize];
            // SAFETY: as above
            unsafe {
                let own_write = matches!(
                    pat.before,
                    Before::Read | Before::ReadFlushed | Before::Own | Before::ReadNta
                );
                if own_write {
                    (0..lines).for_each(|i| (*p.add(i)).0[1] += 1.0);
                }
                mine.store(3 * r + 1, Ordering::Release);
                wait_for(&theirs, 3 * r + 2);
                if pat.ahead != Ahead::Nothing {
                    for i in 0..lines {
                        if pat.ahead == Ahead::Prefetch {
                            std::arch::asm!("prefetcht0 [{0}]", in(reg) p.add(i),
                                options(nostack, preserves_flags));
                        } else {
                            std::arch::asm!("prefetchw [{0}]", in(reg) p.add(i),
                                options(nostack, preserves_flags));
                        }
                        sink += work(per_line);
                    }
                }
                let t = Instant::now();
                match pat.pass {
                    Pass::Write => (0..lines).for_each(|i| (*p.add(i)).0[2] = r as f64),
                    Pass::WriteLines => (0..lines).for_each(|i| (*p.add(i)).0 = [r as f64; 8]),
                    Pass::StreamLines => {
                        (0..lines).for_each(|i| stream_line(p.add(i), r as f64));
                        std::arch::x86_64::_mm_sfence();
                    }
                    Pass::Read => (0..lines).for_each(|i| sink += (*p.add(i)).0[0]),
                }
                times[(r % np) as usize].push(t.elapsed().as_nanos() as f64 / lines as f64);
            }
            mine.store(3 * r + 3, Ordering::Release);
        }
        std::hint::black_box(sink);
        (times, other.join().expect("the other thread"))
    });
    let after = wetjam::bench::ceiling::round_trip_ns(100_000, 1);
    println!(
        "{lines} lines, {rounds} rounds; round trip {round_trip:.0} ns before, {after:.0} ns \
         after"
    );
    println!("pattern,ns_per_line");
    for (pat, t) in PATTERNS.iter().zip(times) {
        println!("{},{:.2}", pat.name, median(t));
    }
    println!("the other core's flush,{:.2}", median(flushes));
}

#[cfg(not(target_arch = "x86_64"))]
fn main() {
    eprintln!("line_transfer: x86-64 only (it times PREFETCHW and CLFLUSHOPT)");
    std::process::exit(2);
}
