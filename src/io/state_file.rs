//! Saved states: a plain-text format that `wetjam` reloads bit for bit.
//!
//! ```text
//! # wetjam state (reduced units d = m = k_n = 1)
//! format 1
//! n 500
//! seed 1
//! box_l 7.0385e0            # box side L
//! gamma 0e0                 # Lees–Edwards strain
//! gammadot 0e0
//! time 1.2e3
//! step 240000
//! history_valid 1           # the Adams–Bashforth history below is the previous step's
//! species 1                 # then one line per species: diameter mass
//! 1e0 1e0
//! contact 1e0 1e0 3e-3 3.490658503988659e-1 7.5e-11 none paper
//! #       k_n xi_n gamma_s theta v_b d_c|none convention
//! atoms                     # then n lines: id species x y z vx vy vz ax ay az
//! 0 0 1.25e0 ...
//! bridges 1234              # then one line per bridge: id_i id_j (0-based, i < j)
//! 3 17
//! ```
//!
//! Floats are written with Rust's shortest round-trip exponent form, so a reload gives
//! the same bits. Velocities are peculiar; `a` is the previous peculiar acceleration.
//! Saving is a *checkpoint*: the neighbour list is rebuilt first, and loading builds it
//! again at once, from the same (already wrapped and sorted) slots, so the running system
//! and a reloaded copy hold the same list and continue bit-identically, whatever they do
//! first (an affine compression step moves the particles before any force evaluation).

use std::fmt::Write as _;
use std::path::Path;

use super::{atomic_write, IoError};
use crate::engine::params::{ContactParams, Convention};
use crate::engine::space::{LeBox, Vec3};
use crate::engine::state::{BridgeSet, Species, State};
use crate::engine::system::{SimError, System};

/// A state with the metadata needed to continue or analyse it.
#[derive(Debug, Clone)]
pub struct Saved {
    pub system: System,
    pub seed: u64,
}

/// Rebuild the neighbour list (wrap and sort) so that the state in memory equals the one
/// a reload produces ([`parse`] builds the list the same way).
pub fn checkpoint(sys: &mut System) -> Result<(), SimError> {
    sys.nlist.invalidate();
    sys.ensure_neighbors()?;
    sys.forces_current = false;
    Ok(())
}

/// Text of a saved state (after a [`checkpoint`]).
pub fn to_text(sys: &System, seed: u64) -> String {
    let st = &sys.state;
    let p = &sys.params;
    let mut s = String::with_capacity(120 * st.len() + 1024);
    let _ = writeln!(s, "# wetjam state (reduced units d = m = k_n = 1)");
    let _ = writeln!(s, "format 1");
    let _ = writeln!(s, "n {}", st.len());
    let _ = writeln!(s, "seed {seed}");
    let _ = writeln!(s, "box_l {:e}", st.bx.l);
    let _ = writeln!(s, "gamma {:e}", st.bx.gamma);
    let _ = writeln!(s, "gammadot {:e}", st.bx.gammadot);
    let _ = writeln!(s, "time {:e}", st.time);
    let _ = writeln!(s, "step {}", sys.step);
    let _ = writeln!(s, "history_valid {}", st.history_valid as u8);
    let _ = writeln!(s, "species {}", st.species_table.len());
    for sp in &st.species_table {
        let _ = writeln!(s, "{:e} {:e}", sp.diameter, sp.mass);
    }
    let dc = p.d_c.map_or("none".to_string(), |d| format!("{d:e}"));
    let _ = writeln!(
        s,
        "contact {:e} {:e} {:e} {:e} {:e} {} {}",
        p.k_n,
        p.xi_n,
        p.gamma_s,
        p.theta,
        p.v_b,
        dc,
        p.convention.name()
    );
    let _ = writeln!(s, "atoms");
    for i in 0..st.len() {
        let (r, v, a) = (st.pos[i], st.vel[i], st.history[i]);
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            st.id[i], st.species[i], r.x, r.y, r.z, v.x, v.y, v.z, a.x, a.y, a.z
        );
    }
    let b = sys.bridges();
    let _ = writeln!(s, "bridges {}", b.len());
    for &(i, j) in b.pairs() {
        let _ = writeln!(s, "{i} {j}");
    }
    s
}

/// Checkpoint and write `sys` to `path` atomically.
pub fn save(sys: &mut System, seed: u64, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    checkpoint(sys)?;
    atomic_write(path, to_text(sys, seed).as_bytes())?;
    Ok(())
}

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    path: &'a Path,
    line: usize,
}

impl<'a> Lines<'a> {
    fn err(&self, message: impl Into<String>) -> IoError {
        IoError::Format {
            path: self.path.to_path_buf(),
            line: self.line,
            message: message.into(),
        }
    }

    /// Next non-comment line, split into fields (comments after `#` dropped).
    fn next_fields(&mut self) -> Result<Vec<&'a str>, IoError> {
        for (k, raw) in self.it.by_ref() {
            self.line = k + 1;
            let body = raw.split('#').next().unwrap_or("").trim();
            if !body.is_empty() {
                return Ok(body.split_whitespace().collect());
            }
        }
        Err(self.err("unexpected end of file"))
    }

    fn keyed(&mut self, key: &str) -> Result<Vec<&'a str>, IoError> {
        let f = self.next_fields()?;
        if f[0] != key {
            return Err(self.err(format!("expected `{key}`, found `{}`", f[0])));
        }
        Ok(f[1..].to_vec())
    }

    fn one<T: std::str::FromStr>(&mut self, key: &str) -> Result<T, IoError> {
        let f = self.keyed(key)?;
        if f.len() != 1 {
            return Err(self.err(format!("`{key}` takes one value")));
        }
        self.parse(f[0], key)
    }

    fn parse<T: std::str::FromStr>(&self, s: &str, what: &str) -> Result<T, IoError> {
        s.parse::<T>()
            .map_err(|_| self.err(format!("cannot read {what} from `{s}`")))
    }
}

/// Read a saved state; the neighbour skin is the caller's (a scene setting).
pub fn load(path: &Path, skin: f64) -> Result<Saved, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::io(path, e))?;
    parse(&text, path, skin)
}

pub fn parse(text: &str, path: &Path, skin: f64) -> Result<Saved, Box<dyn std::error::Error>> {
    let mut l = Lines {
        it: text.lines().enumerate(),
        path,
        line: 0,
    };
    let format: u32 = l.one("format")?;
    if format != 1 {
        return Err(l
            .err(format!(
                "unknown format {format} (this program reads format 1)"
            ))
            .into());
    }
    let n: usize = l.one("n")?;
    let seed: u64 = l.one("seed")?;
    let box_l: f64 = l.one("box_l")?;
    let gamma: f64 = l.one("gamma")?;
    let gammadot: f64 = l.one("gammadot")?;
    let time: f64 = l.one("time")?;
    let step: u64 = l.one("step")?;
    let history_valid: u8 = l.one("history_valid")?;
    let nsp: usize = l.one("species")?;
    let mut table = Vec::new();
    for _ in 0..nsp {
        let f = l.next_fields()?;
        if f.len() != 2 {
            return Err(l.err("a species line is `diameter mass`").into());
        }
        table.push(Species {
            diameter: l.parse(f[0], "diameter")?,
            mass: l.parse(f[1], "mass")?,
        });
    }
    let c = l.keyed("contact")?;
    if c.len() != 7 {
        return Err(l
            .err("`contact` takes k_n xi_n gamma_s theta v_b d_c|none convention")
            .into());
    }
    let params = ContactParams {
        k_n: l.parse(c[0], "k_n")?,
        xi_n: l.parse(c[1], "xi_n")?,
        gamma_s: l.parse(c[2], "gamma_s")?,
        theta: l.parse(c[3], "theta")?,
        v_b: l.parse(c[4], "v_b")?,
        d_c: if c[5] == "none" {
            None
        } else {
            Some(l.parse(c[5], "d_c")?)
        },
        convention: c[6].parse::<Convention>()?,
    };
    l.keyed("atoms")?;
    let mut ids = Vec::with_capacity(n);
    let mut species = Vec::with_capacity(n);
    let (mut pos, mut vel, mut acc) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for _ in 0..n {
        let f = l.next_fields()?;
        if f.len() != 11 {
            return Err(l
                .err("an atom line is `id species x y z vx vy vz ax ay az`")
                .into());
        }
        let v = |k: usize| l.parse::<f64>(f[k], "a coordinate");
        ids.push(l.parse::<u32>(f[0], "id")?);
        species.push(l.parse::<u8>(f[1], "species")?);
        pos.push(Vec3::new(v(2)?, v(3)?, v(4)?));
        vel.push(Vec3::new(v(5)?, v(6)?, v(7)?));
        acc.push(Vec3::new(v(8)?, v(9)?, v(10)?));
    }
    let mut seen = vec![false; n];
    for &id in &ids {
        if id as usize >= n || std::mem::replace(&mut seen[id as usize], true) {
            return Err(l
                .err(format!("atom ids must be 0..{n} each once (bad id {id})"))
                .into());
        }
    }
    let nb: usize = l.one("bridges")?;
    let mut pairs = Vec::with_capacity(nb);
    for _ in 0..nb {
        let f = l.next_fields()?;
        if f.len() != 2 {
            return Err(l.err("a bridge line is `id_i id_j`").into());
        }
        let (a, b): (u32, u32) = (l.parse(f[0], "id")?, l.parse(f[1], "id")?);
        if a as usize >= n || b as usize >= n || a == b {
            return Err(l
                .err(format!("bridge {a} {b}: ids must differ and be below {n}"))
                .into());
        }
        pairs.push((a, b));
    }
    let bx = LeBox {
        l: box_l,
        gamma,
        gammadot,
    };
    let mut state = State::with_species(pos, species, table, bx)?;
    state.vel = vel;
    state.history = acc;
    state.id = ids;
    state.time = time;
    state.history_valid = history_valid != 0;
    let mut system = System::new(state, params, skin)?;
    system.step = step;
    system.set_bridges(BridgeSet::from_pairs(pairs));
    // the list the saving system built at its checkpoint, built here too rather than at the
    // first evaluation: the saving system keeps its list through what follows until the
    // skin is used up (through an affine step too, which only adds to the deformation), so
    // a list built later, after the particles moved, would be sorted and rebuilt at other
    // steps, and the forces summed in another order. The slots are the saved ones (sorted
    // and wrapped by the checkpoint), so this build permutes nothing. It also marks forces
    // stale, as they are in a fresh checkpoint.
    checkpoint(&mut system)?;
    Ok(Saved { system, seed })
}
