//! How a worker of a parallel sweep (`force::sweep`) hands on what another
//! worker reads next, and which way is chosen.
//!
//! On several workers, pass 1 of a chunk near a segment's end writes pair forces that a
//! completion on the other side of the boundary reads: the copies of its *far* entries
//! ([`crate::engine::neighbor::Ring`]), and, for a chunk completed by another pass's worker, its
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
//! [`Handoff::Auto`] has the [`crate::engine::parallel::tune::Tuner`] time the sweeps with each and keep the
//! faster, trying the other now and then. The values stored are the same either way: the results
//! are bitwise identical whichever is chosen.

use crate::engine::params::ParamError;
use crate::engine::space::Vec3;

/// How the sweep's workers store what another worker reads next (a setting of
/// [`crate::engine::system::System`]; results are bitwise the same for all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Handoff {
    /// Whichever of the two the [`crate::engine::parallel::tune::Tuner`] finds faster on the number of
    /// threads running.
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
    /// Writes `v` to `*dst`.
    ///
    /// # Safety
    /// The caller calls [`Stores::fence`] after its last `put` and before any access to
    /// `*dst`, by this thread or another, and before the release that hands it on: a
    /// non-temporal store is ordered by nothing else.
    #[inline(always)]
    pub unsafe fn put(self, dst: &mut Vec3, v: Vec3) {
        // SAFETY: a valid, exclusive `Vec3`; the fence is the caller's
        unsafe { self.put_raw(dst, v) }
    }

    /// [`Stores::put`] through a pointer, to memory that may be uninitialised.
    ///
    /// # Safety
    /// `dst` is valid for writes of a `Vec3`, which no other thread accesses meanwhile;
    /// fenced as [`Stores::put`].
    #[inline(always)]
    pub unsafe fn put_raw(self, dst: *mut Vec3, v: Vec3) {
        #[cfg(target_arch = "x86_64")]
        if self == Stores::Streamed {
            let q = dst.cast::<i64>();
            // SAFETY: `dst` is valid for an exclusive `Vec3`, three `f64` in a row
            // (nalgebra's column storage); MOVNTI is SSE2, which every x86-64 CPU has. The
            // caller fences before the stores are accessed or handed on.
            unsafe {
                use std::arch::x86_64::_mm_stream_si64;
                _mm_stream_si64(q, v.x.to_bits() as i64);
                _mm_stream_si64(q.add(1), v.y.to_bits() as i64);
                _mm_stream_si64(q.add(2), v.z.to_bits() as i64);
            }
            return;
        }
        // SAFETY: valid for writes, exclusive (the caller's guarantee)
        unsafe { dst.write(v) };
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

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn settings_parse_and_name_the_parameter() {
        assert!("fast"
            .parse::<Handoff>()
            .unwrap_err()
            .to_string()
            .contains("handoff"));
        assert_eq!("streamed".parse::<Handoff>().unwrap(), Handoff::Streamed);
        for h in [Handoff::Auto, Handoff::Cached, Handoff::Streamed] {
            assert_eq!(h.to_string().parse::<Handoff>().unwrap(), h);
        }
    }
}
