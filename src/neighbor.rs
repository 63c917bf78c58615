//! Cell list + Verlet list with skin, under Lees–Edwards strain.
//!
//! * The list is a *half* list: each pair once, as `i -> j` with slot `j > i`. A transposed
//!   index (`rstart`, `rentry`) lists for each particle the entries in which it is `j`, so
//!   forces are gathered per particle in a fixed order — the result does not depend on the
//!   number of threads (see [`crate::force`]).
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

use rayon::prelude::*;

use crate::space::{Image, LeBox, Vec3};
use crate::state::{BridgeIndex, BridgeSet, State};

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
    /// [`crate::system::System`] calls wherever positions may change outside a sweep.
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
                                    let img = crate::space::pack_image(nx, ny, nz);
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
        self.valid = true;
        self.builds += 1;
        self.build_seconds += t0.elapsed().as_secs_f64();
    }

    /// Image offsets for the current strain, indexed by the entries' image codes.
    pub fn offsets(&self, bx: &LeBox) -> [Vec3; 125] {
        bx.offset_table(self.gamma_ref)
    }
}
