//! Particles as structure of arrays, and the bridge set keyed by particle ids (SPEC §1–2).

use crate::engine::law::MAX_SPECIES;
use crate::engine::params::{check_min, ParamError};
use crate::engine::space::{LeBox, Vec3};

/// Diameter and mass of one particle species.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Species {
    pub diameter: f64,
    pub mass: f64,
}

impl Species {
    /// A sphere of diameter `d` and the reference density (mass 1 at `d = 1`).
    pub fn sphere(d: f64) -> Self {
        Self {
            diameter: d,
            mass: d * d * d,
        }
    }
}

/// The particles. Slots are reordered by the neighbour list (cell sorting); `id` is the
/// permanent name of a particle and everything that outlives a step is keyed by it.
#[derive(Debug, Clone)]
pub struct State {
    /// Positions (lab frame). Wrapped into the box only when the neighbour list is rebuilt.
    pub pos: Vec<Vec3>,
    /// Peculiar velocities `p_i / m_i` (SPEC §1).
    pub vel: Vec<Vec3>,
    /// Total contact force on each particle from the last evaluation that keeps them (an
    /// evaluation, a measured step, a Verlet step); an unmeasured Adams step hands each
    /// chunk's forces to the update without storing them all
    /// ([`crate::engine::system::System::forces_current`] is then false).
    pub force: Vec<Vec3>,
    /// Previous peculiar acceleration, for the Adams–Bashforth integrator.
    pub history: Vec<Vec3>,
    /// Is `history` the acceleration of the previous step (false at start or after a change)?
    pub history_valid: bool,
    /// Species index of each particle.
    pub species: Vec<u8>,
    /// Permanent particle id, `0..N`.
    pub id: Vec<u32>,
    pub species_table: Vec<Species>,
    pub bx: LeBox,
    /// Simulated time.
    pub time: f64,
}

impl State {
    /// A state of `pos.len()` particles of one species at rest.
    pub fn new(pos: Vec<Vec3>, bx: LeBox, species: Species) -> Result<Self, ParamError> {
        let n = pos.len();
        Self::with_species(pos, vec![0; n], vec![species], bx)
    }

    pub fn with_species(
        pos: Vec<Vec3>,
        species: Vec<u8>,
        species_table: Vec<Species>,
        bx: LeBox,
    ) -> Result<Self, ParamError> {
        let n = pos.len();
        if n < 2 {
            return Err(ParamError::new("n", n, "n >= 2"));
        }
        if n > u32::MAX as usize / 2 {
            return Err(ParamError::new("n", n, "n < 2^31"));
        }
        if species_table.is_empty() || species_table.len() > MAX_SPECIES {
            return Err(ParamError::new(
                "species",
                species_table.len(),
                "1 or 2 species",
            ));
        }
        for s in &species_table {
            check_min("d", s.diameter, 0.0, false, "d > 0")?;
            check_min("mass", s.mass, 0.0, false, "mass > 0")?;
        }
        if let Some(&bad) = species.iter().find(|&&s| s as usize >= species_table.len()) {
            return Err(ParamError::new(
                "species",
                bad,
                "an index into the species table",
            ));
        }
        check_min("L", bx.l, 0.0, false, "L > 0")?;
        Ok(Self {
            pos,
            vel: vec![Vec3::zeros(); n],
            force: vec![Vec3::zeros(); n],
            history: vec![Vec3::zeros(); n],
            history_valid: false,
            species,
            id: (0..n as u32).collect(),
            species_table,
            bx,
            time: 0.0,
        })
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub fn diameters(&self) -> Vec<f64> {
        self.species_table.iter().map(|s| s.diameter).collect()
    }

    #[inline(always)]
    pub fn mass(&self, i: usize) -> f64 {
        self.species_table[self.species[i] as usize].mass
    }

    /// Packing fraction `phi = sum_i pi d_i^3 / 6 / L^3`.
    pub fn phi(&self) -> f64 {
        let vs: f64 = self
            .species
            .iter()
            .map(|&s| {
                let d = self.species_table[s as usize].diameter;
                std::f64::consts::PI * d * d * d / 6.0
            })
            .sum();
        vs / self.bx.volume()
    }

    /// Kinetic temperature on peculiar velocities, `T = sum m |v|^2 / (2N)` (paper, Sect. 2).
    pub fn kinetic_temperature(&self) -> f64 {
        let s: f64 = (0..self.len())
            .map(|i| self.mass(i) * self.vel[i].norm_squared())
            .sum();
        s / (2.0 * self.len() as f64)
    }

    /// Slot of each id (`slot[id] = i`).
    pub fn slots_by_id(&self) -> Vec<u32> {
        let mut slot = vec![0u32; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            slot[id as usize] = i as u32;
        }
        slot
    }

    /// Reorder slots: new slot `k` takes old slot `perm[k]`.
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, perm: &[u32]) {
            let new: Vec<T> = perm.iter().map(|&p| v[p as usize]).collect();
            *v = new;
        }
        apply(&mut self.pos, perm);
        apply(&mut self.vel, perm);
        apply(&mut self.force, perm);
        apply(&mut self.history, perm);
        apply(&mut self.species, perm);
        apply(&mut self.id, perm);
    }
}

/// A set of bridged pairs, each `(id_lo, id_hi)` with `id_lo < id_hi`, kept sorted.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BridgeSet {
    pairs: Vec<(u32, u32)>,
}

impl BridgeSet {
    pub fn from_pairs(pairs: impl IntoIterator<Item = (u32, u32)>) -> Self {
        let mut pairs: Vec<(u32, u32)> = pairs
            .into_iter()
            .filter(|(a, b)| a != b)
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        Self { pairs }
    }

    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    pub fn contains(&self, a: u32, b: u32) -> bool {
        self.pairs.binary_search(&(a.min(b), a.max(b))).is_ok()
    }

    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Pairs in `self` and not in `other` (e.g. bridges broken between two snapshots).
    pub fn difference(&self, other: &BridgeSet) -> BridgeSet {
        BridgeSet {
            pairs: self
                .pairs
                .iter()
                .copied()
                .filter(|&(a, b)| !other.contains(a, b))
                .collect(),
        }
    }
}

/// Bridge partners per particle id in compressed rows, for lookups during a rebuild.
#[derive(Debug, Clone, Default)]
pub(crate) struct BridgeIndex {
    start: Vec<u32>,
    partners: Vec<u32>,
}

impl BridgeIndex {
    pub(crate) fn new(n: usize, set: &BridgeSet) -> Self {
        let mut count = vec![0u32; n + 1];
        for &(a, b) in set.pairs() {
            if (a as usize) < n && (b as usize) < n {
                count[a as usize + 1] += 1;
                count[b as usize + 1] += 1;
            }
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        let mut fill = count.clone();
        let mut partners = vec![0u32; count[n] as usize];
        for &(a, b) in set.pairs() {
            if (a as usize) < n && (b as usize) < n {
                partners[fill[a as usize] as usize] = b;
                fill[a as usize] += 1;
                partners[fill[b as usize] as usize] = a;
                fill[b as usize] += 1;
            }
        }
        Self {
            start: count,
            partners,
        }
    }

    #[inline]
    pub(crate) fn contains(&self, a: u32, b: u32) -> bool {
        let (s, e) = (
            self.start[a as usize] as usize,
            self.start[a as usize + 1] as usize,
        );
        self.partners[s..e].contains(&b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bridge_set_is_canonical() {
        let s = BridgeSet::from_pairs([(3, 1), (1, 3), (2, 2), (0, 5)]);
        assert_eq!(s.pairs(), &[(0, 5), (1, 3)]);
        assert!(s.contains(3, 1) && s.contains(5, 0) && !s.contains(1, 2));
        let idx = BridgeIndex::new(6, &s);
        assert!(idx.contains(3, 1) && idx.contains(1, 3) && idx.contains(5, 0));
        assert!(!idx.contains(2, 2) && !idx.contains(0, 1));
        let t = BridgeSet::from_pairs([(1, 3)]);
        assert_eq!(s.difference(&t).pairs(), &[(0, 5)]);
    }

    #[test]
    fn state_rejects_bad_input() {
        let b = LeBox::cubic(5.0);
        let e = State::new(vec![Vec3::zeros()], b, Species::sphere(1.0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid parameter `n` = 1: allowed range is n >= 2"
        );
        let e = State::new(vec![Vec3::zeros(); 2], b, Species::sphere(-1.0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid parameter `d` = -1: allowed range is d > 0"
        );
    }

    #[test]
    fn permute_keeps_ids_with_their_data() {
        let b = LeBox::cubic(5.0);
        let pos: Vec<Vec3> = (0..4).map(|k| Vec3::new(k as f64, 0.0, 0.0)).collect();
        let mut s = State::new(pos, b, Species::sphere(1.0)).unwrap();
        s.permute(&[2, 0, 3, 1]);
        assert_eq!(s.id, vec![2, 0, 3, 1]);
        for i in 0..4 {
            assert_eq!(s.pos[i].x, s.id[i] as f64);
        }
        assert_eq!(s.slots_by_id(), vec![1, 3, 0, 2]);
    }
}
