//! The pair contact law, SPEC §2 (paper Eqs. 3–7). The file a physicist opens first.
//!
//! Per pair: overlap `D = sigma_ij - r_ij` (positive when touching), separation `s = -D`.
//! The scalar force `F` is positive when repulsive; the force on `i` is `F n_ij`.
//!
//! * elastic `F_e = k_n D` for `D >= 0`                                   (paper Eq. 5)
//! * damping `F_d = -xi_n v_n` for `D >= 0`, `v_n` from lab-frame velocities (paper Eq. 3)
//! * capillary bridge, irreversible, one flag per pair                   (paper Eqs. 6–7):
//!   the flag becomes true at `D >= 0`, false at `s > d_c`, else keeps its value;
//!   `F_cap = -f0` in contact, `-f0 / (1 + 1.05 sh + 2.5 sh^2)` for a stretched bridge
//!   (`sh = s sqrt(ell / V_b)`), 0 otherwise.
//!
//! The same comparisons (`D >= 0`, `s > d_c`) and the same arithmetic order are used in
//! `lammps/wet_law.h`, so both codes take the same branch for the same pair.
//!
//! A law is a zero-cost value implementing [`ContactLaw`]; the force loop in
//! [`crate::engine::force`] is generic over it, so the dry law carries no bridge bookkeeping.

use crate::engine::params::{ContactParams, ParamError};

/// Largest number of particle species (bidisperse mixtures use two).
pub const MAX_SPECIES: usize = 2;

/// Coefficients of one species pair, precomputed once per scene.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairCoeffs {
    /// Contact distance `sigma_ij = (d_i + d_j) / 2`.
    pub sigma: f64,
    /// Interaction range: `sigma + d_c` when wet, `sigma` when dry.
    pub range: f64,
    /// `range^2 (1 + 1e-9)`: pairs beyond it are skipped without evaluating the law (the
    /// margin leaves the decision at `s = d_c` to the law's own comparison).
    pub range2_guard: f64,
    /// `f0 = 2 pi Gamma_s ell cos(theta)`.
    pub f0: f64,
    /// `sqrt(ell / V_b)`, so that `sh = s * sh_scale`.
    pub sh_scale: f64,
    /// Rupture distance `d_c`.
    pub d_c: f64,
}

/// One evaluation of the law for a pair.
pub trait ContactLaw: Copy + Send + Sync {
    /// Does this law keep bridge flags? (`false`: no bookkeeping is compiled in.)
    const WET: bool;

    /// The parameters both laws share.
    fn core(&self) -> &LawCore;

    #[inline(always)]
    fn k_n(&self) -> f64 {
        self.core().k_n
    }
    #[inline(always)]
    fn xi_n(&self) -> f64 {
        self.core().xi_n
    }
    #[inline(always)]
    fn coeffs(&self, si: usize, sj: usize) -> &PairCoeffs {
        &self.core().table.c[si][sj]
    }
    /// Largest interaction range over species pairs.
    fn max_range(&self) -> f64 {
        self.core().table.max_range
    }
    /// One species only (the coefficient lookup needs no species index).
    #[inline(always)]
    fn single_species(&self) -> bool {
        self.core().table.single
    }

    /// Static force `F_s = F_e + F_cap` and the pair's bridge flag after this evaluation,
    /// given the overlap `delta` and the flag before it (SPEC §2).
    fn static_force(&self, c: &PairCoeffs, delta: f64, bridge: bool) -> (f64, bool);

    /// Viscous force `F_d = -xi_n v_n` while in contact (`D >= 0`), paper Eq. 3.
    #[inline(always)]
    fn damping_force(&self, delta: f64, v_n: f64) -> f64 {
        if delta >= 0.0 {
            -self.xi_n() * v_n
        } else {
            0.0
        }
    }

    /// Elastic energy `k_n D^2 / 2` of the spring (capillary work is path dependent).
    #[inline(always)]
    fn elastic_energy(&self, delta: f64) -> f64 {
        if delta >= 0.0 {
            0.5 * self.k_n() * delta * delta
        } else {
            0.0
        }
    }
}

/// Per species-pair coefficient table shared by both laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairTable {
    c: [[PairCoeffs; MAX_SPECIES]; MAX_SPECIES],
    max_range: f64,
    single: bool,
}

impl PairTable {
    fn new(p: &ContactParams, diameters: &[f64]) -> Self {
        let mut c = [[PairCoeffs::default(); MAX_SPECIES]; MAX_SPECIES];
        let wet = p.is_wet();
        let d_c = if wet { p.rupture_distance() } else { 0.0 };
        let mut max_range: f64 = 0.0;
        for (a, &da) in diameters.iter().enumerate() {
            for (b, &db) in diameters.iter().enumerate() {
                let sigma = 0.5 * (da + db);
                let ell = p.length_scale(da, db);
                c[a][b] = PairCoeffs {
                    sigma,
                    range: sigma + d_c,
                    range2_guard: (sigma + d_c) * (sigma + d_c) * (1.0 + 1e-9),
                    f0: p.f0(da, db),
                    sh_scale: (ell / p.v_b).sqrt(),
                    d_c,
                };
                max_range = max_range.max(sigma + d_c);
            }
        }
        Self {
            c,
            max_range,
            single: diameters.len() == 1,
        }
    }
}

/// What both laws carry: spring, damping and the per species-pair coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawCore {
    k_n: f64,
    xi_n: f64,
    table: PairTable,
}

/// Dry frictionless spheres: linear spring (+ damping). No bridge bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dry(LawCore);

/// Wet spheres: linear spring (+ damping) and the irreversible capillary bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wet(LawCore);

impl ContactLaw for Dry {
    const WET: bool = false;
    #[inline(always)]
    fn core(&self) -> &LawCore {
        &self.0
    }
    #[inline(always)]
    fn static_force(&self, _c: &PairCoeffs, delta: f64, _bridge: bool) -> (f64, bool) {
        // paper Eq. 5 with Gamma_s = 0
        if delta >= 0.0 {
            (self.0.k_n * delta, false)
        } else {
            (0.0, false)
        }
    }
}

impl ContactLaw for Wet {
    const WET: bool = true;
    #[inline(always)]
    fn core(&self) -> &LawCore {
        &self.0
    }
    #[inline(always)]
    fn static_force(&self, c: &PairCoeffs, delta: f64, bridge: bool) -> (f64, bool) {
        if delta >= 0.0 {
            // in contact: F_e + F_cap = k_n D - f0, and the bridge forms (Eq. 6, first case)
            (self.0.k_n * delta - c.f0, true)
        } else if bridge && -delta <= c.d_c {
            // stretched bridge, s <= d_c (Eqs. 6–7, second case)
            let sh = -delta * c.sh_scale;
            (-c.f0 / (1.0 + 1.05 * sh + 2.5 * sh * sh), true)
        } else {
            // apart and unbridged, or s > d_c: the bridge (if any) ruptures (Eq. 6, third case)
            (0.0, false)
        }
    }
}

/// The law chosen by a scene; dispatched once per force evaluation, never per pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    Dry(Dry),
    Wet(Wet),
}

impl Law {
    /// Build the law for the species diameters `diameters` (one or two species).
    pub fn new(p: &ContactParams, diameters: &[f64]) -> Result<Self, ParamError> {
        p.validate()?;
        if diameters.is_empty() || diameters.len() > MAX_SPECIES {
            return Err(ParamError::new(
                "diameters",
                diameters.len(),
                "1 or 2 species",
            ));
        }
        for &d in diameters {
            crate::engine::params::check_min("d", d, 0.0, false, "d > 0")?;
        }
        let core = LawCore {
            k_n: p.k_n,
            xi_n: p.xi_n,
            table: PairTable::new(p, diameters),
        };
        Ok(if p.is_wet() {
            Law::Wet(Wet(core))
        } else {
            Law::Dry(Dry(core))
        })
    }

    pub fn is_wet(&self) -> bool {
        matches!(self, Law::Wet(_))
    }

    fn core(&self) -> &LawCore {
        match self {
            Law::Dry(l) => l.core(),
            Law::Wet(l) => l.core(),
        }
    }

    pub fn max_range(&self) -> f64 {
        self.core().table.max_range
    }

    /// One species only ([`ContactLaw::single_species`]).
    pub fn single_species(&self) -> bool {
        self.core().table.single
    }

    pub fn k_n(&self) -> f64 {
        self.core().k_n
    }

    pub fn xi_n(&self) -> f64 {
        self.core().xi_n
    }

    pub fn coeffs(&self, si: usize, sj: usize) -> PairCoeffs {
        self.core().table.c[si][sj]
    }

    /// Static force and new bridge flag, for callers outside the hot loop.
    pub fn static_force(&self, si: usize, sj: usize, delta: f64, bridge: bool) -> (f64, bool) {
        match self {
            Law::Dry(l) => l.static_force(l.coeffs(si, sj), delta, bridge),
            Law::Wet(l) => l.static_force(l.coeffs(si, sj), delta, bridge),
        }
    }
}

/// The two-particle static force of species 0 along approach then separation (paper
/// Fig. 1): `(D, F_s)` samples, half of them on the bridge tail `[-1.5 d_c, 0)` and half on
/// the contact branch `[0, 2 delta_0)`, the bridge flag carried from sample to sample.
pub type Curve = Vec<(f64, f64)>;

pub fn hysteresis_loop(law: &Law, n: usize) -> (Curve, Curve) {
    let c = law.coeffs(0, 0);
    let k_n = law.k_n();
    let lo = -1.5 * c.d_c.max(1e-6);
    let hi = 2.0 * (c.f0 / k_n).max(1e-4);
    let n = n.max(2);
    let h = n / 2;
    let grid: Vec<f64> = (0..n)
        .map(|k| {
            if k < h {
                lo * (1.0 - (k as f64 + 0.5) / h as f64)
            } else {
                hi * ((k - h) as f64 + 0.5) / (n - h) as f64
            }
        })
        .collect();
    let mut bridge = false;
    let mut walk = |deltas: &mut dyn Iterator<Item = f64>| -> Curve {
        deltas
            .map(|delta| {
                let (f, b) = law.static_force(0, 0, delta, bridge);
                bridge = b;
                (delta, f)
            })
            .collect()
    };
    let approach = walk(&mut grid.iter().copied());
    let separation = walk(&mut grid.iter().rev().copied());
    (approach, separation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::params::Convention;
    use std::f64::consts::PI;

    fn wet(conv: Convention) -> (ContactParams, Law) {
        let p = ContactParams {
            gamma_s: 3e-3,
            theta: PI / 9.0,
            v_b: 7.5e-11,
            convention: conv,
            ..Default::default()
        };
        (p, Law::new(&p, &[1.0]).unwrap())
    }

    /// Hand calculation of SPEC §2, written independently of the implementation.
    fn hand(p: &ContactParams, delta: f64, bridged: bool) -> f64 {
        let ell = match p.convention {
            Convention::Paper => 1.0,
            Convention::Willett => 0.5,
        };
        let f0 = 2.0 * PI * p.gamma_s * ell * p.theta.cos();
        let dc = (1.0 + p.theta / 2.0) * p.v_b.powf(1.0 / 3.0);
        if delta >= 0.0 {
            p.k_n * delta - f0
        } else if bridged && -delta <= dc {
            let sh = -delta * (ell / p.v_b).sqrt();
            -f0 / (1.0 + 1.05 * sh + 2.5 * sh.powi(2))
        } else {
            0.0
        }
    }

    #[test]
    fn approach_then_separation_follows_the_hysteresis_loop() {
        for conv in [Convention::Paper, Convention::Willett] {
            let (p, law) = wet(conv);
            let dc = p.rupture_distance();
            let mut bridge = false;
            // approach from s = 2 d_c to D = 0.01: zero force until contact
            let approach: Vec<f64> = (0..200)
                .map(|k| -2.0 * dc + (k as f64 + 0.5) * 1e-5)
                .collect();
            for &delta in &approach {
                let (f, b) = law.static_force(0, 0, delta, bridge);
                bridge = b;
                let expect = hand(&p, delta, delta >= 0.0);
                assert!(
                    (f - expect).abs() <= 1e-14 * expect.abs().max(1e-3),
                    "{conv:?} D={delta}"
                );
                if delta < 0.0 {
                    assert_eq!(f, 0.0, "no force before contact, D={delta}");
                    assert!(!bridge);
                } else {
                    assert!(bridge);
                }
            }
            assert!(bridge, "contact must form a bridge");
            // separate: the tail is felt down to s = d_c, then nothing
            for k in 0..400 {
                let delta = 1e-3 - (k as f64 + 0.37) * 5e-6;
                let (f, b) = law.static_force(0, 0, delta, bridge);
                bridge = b;
                let s = -delta;
                let expect = hand(&p, delta, true);
                assert!(
                    (f - expect).abs() <= 1e-13 * expect.abs().max(1e-6),
                    "{conv:?} D={delta}"
                );
                if s > dc {
                    assert_eq!(f, 0.0);
                    assert!(!bridge, "bridge must rupture beyond d_c");
                } else if s > 0.0 {
                    assert!(f < 0.0, "stretched bridge attracts");
                    assert!(bridge);
                }
            }
        }
    }

    #[test]
    fn static_force_is_continuous_at_contact() {
        for conv in [Convention::Paper, Convention::Willett] {
            let (p, law) = wet(conv);
            let f0 = p.f0(1.0, 1.0);
            let eps = 1e-13;
            let (f_in, _) = law.static_force(0, 0, eps, true);
            let (f_out, _) = law.static_force(0, 0, -eps, true);
            assert!((f_in + f0).abs() < 1e-12);
            // continuous: the change over 2 eps is bounded by the steepest slope on either side
            let slope = p.k_n + p.tail_stiffness(1.0, 1.0);
            assert!(
                (f_in - f_out).abs() <= 1.01 * slope * 2.0 * eps,
                "{f_in} vs {f_out}"
            );
            // zero-force overlap delta_0 = f0 / k_n
            let d0 = p.delta_0(1.0, 1.0);
            assert!(law.static_force(0, 0, d0 * (1.0 + 1e-9), true).0 > 0.0);
            assert!(law.static_force(0, 0, d0 * (1.0 - 1e-9), true).0 < 0.0);
        }
    }

    #[test]
    fn tail_values_by_hand() {
        // paper convention, sh = s sqrt(d/V_b): at sh = 1 the force is f0 / 4.55
        let (p, law) = wet(Convention::Paper);
        let f0 = p.f0(1.0, 1.0);
        let s = (p.v_b).sqrt();
        let (f, b) = law.static_force(0, 0, -s, true);
        assert!(b);
        assert!((f + f0 / 4.55).abs() < 1e-15, "{f} vs {}", -f0 / 4.55);
        // Willett: sh = s sqrt(0.5/V_b), f0 halved
        let (pw, laww) = wet(Convention::Willett);
        let (fw, _) = laww.static_force(0, 0, -s, true);
        let shw = 0.5f64.sqrt();
        let expect = -pw.f0(1.0, 1.0) / (1.0 + 1.05 * shw + 2.5 * shw * shw);
        assert!((fw - expect).abs() < 1e-15);
    }

    #[test]
    fn bridge_persists_when_a_separating_pair_turns_back() {
        let (p, law) = wet(Convention::Paper);
        let dc = p.rupture_distance();
        let (_, b) = law.static_force(0, 0, 1e-4, false);
        assert!(b);
        // move apart to s = 0.6 d_c, then back to s = 0.2 d_c: still bridged, still attracting
        let (f1, b) = law.static_force(0, 0, -0.6 * dc, b);
        let (f2, b) = law.static_force(0, 0, -0.2 * dc, b);
        assert!(
            b && f1 < 0.0 && f2 < f1,
            "tail grows as the gap closes: {f1} {f2}"
        );
        // past d_c it ruptures and does not come back when closing the gap again
        let (f3, b) = law.static_force(0, 0, -1.01 * dc, b);
        assert!(!b && f3 == 0.0);
        let (f4, b) = law.static_force(0, 0, -0.5 * dc, b);
        assert!(!b && f4 == 0.0);
    }

    #[test]
    fn dry_law_has_no_attraction_and_no_range_beyond_contact() {
        let p = ContactParams::default();
        let law = Law::new(&p, &[1.0]).unwrap();
        assert!(!law.is_wet());
        assert_eq!(law.max_range(), 1.0);
        assert_eq!(law.static_force(0, 0, 0.01, false), (0.01, false));
        assert_eq!(law.static_force(0, 0, -1e-6, true), (0.0, false));
    }

    #[test]
    fn bidisperse_coefficients() {
        let p = ContactParams {
            gamma_s: 1e-2,
            ..Default::default()
        };
        let law = Law::new(&p, &[1.0, 1.4]).unwrap();
        let c = law.coeffs(0, 1);
        assert!((c.sigma - 1.2).abs() < 1e-15);
        // paper convention ell = 2 R* = 2 * 2 * 0.5 * 0.7 / 1.2
        let ell = 2.0 * 2.0 * 0.5 * 0.7 / 1.2;
        assert!((c.f0 - 2.0 * PI * 1e-2 * ell * (PI / 9.0).cos()).abs() < 1e-15);
        assert_eq!(law.coeffs(1, 0), c);
        assert!(Law::new(&p, &[1.0, 1.2, 1.4]).is_err());
        assert!(Law::new(&p, &[0.0])
            .unwrap_err()
            .to_string()
            .contains("`d`"));
    }
}
