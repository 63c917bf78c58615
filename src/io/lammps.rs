//! LAMMPS data, dump and bridges files (readable by LAMMPS, OVITO and MDAnalysis).
//!
//! * The Lees–Edwards strain is the triclinic tilt `xy = gamma L` (the image above is
//!   shifted by `+gamma L` in `x`), with `gamma` reduced to `[-1/2, 1/2]` (an integer strain
//!   is a lattice vector) so LAMMPS accepts the box.
//! * `atom_style sphere`: `id type diameter density x y z`, ids 1-based, types = species + 1,
//!   density such that the mass is the species mass. Positions are mapped into the
//!   triclinic cell.
//! * Velocities are lab-frame: `v = u + gammadot y e_x` (`u` peculiar, `y` from `ylo = 0`),
//!   with zero angular velocities (`id vx vy vz wx wy wz`).
//! * Bridges file: `id_i id_j` per line (LAMMPS ids, `id_i < id_j`), `#` comments; read by
//!   the `wet/bridges` fix of `lammps/`.
//! * The data file holds the positions as wetjam holds them (LAMMPS maps them into its
//!   triclinic cell when it reads them); its title line carries what LAMMPS does not store
//!   (seed, strain, time, step, species masses, the law), so that [`import`] of an exported
//!   file gives the state back bit for bit (with an unsheared box: under shear the peculiar
//!   velocity `v - gammadot y` is one rounding away). The dump is a viewer's frame: positions
//!   in the triclinic cell.
//!
//! [`import`] reads a data file (`write_data`, `atom_style sphere`) or a text dump (columns
//! by name: `id`, `x y z` or `xu yu zu`; optional `type` (else 1), `vx vy vz`,
//! `diameter`/`radius`, `mass`)
//! with its bridges file. What LAMMPS does not store comes from a wetjam state given as the
//! template (or from the title line of a wetjam data file): the law, the species masses, the
//! seed, the time, and the strain when the tilt alone does not give it.

use std::fmt::Write as _;
use std::path::Path;

use super::state_file::Saved;
use super::{atomic_write, IoError};
use crate::engine::params::{ContactParams, Convention};
use crate::engine::space::{LeBox, Vec3};
use crate::engine::state::{BridgeSet, Species, State};
use crate::engine::system::System;

/// Reduced strain and tilt.
fn tilt(sys: &System) -> (f64, f64) {
    let bx = sys.state.bx;
    let g = bx.gamma - bx.gamma.round();
    (g, g * bx.l)
}

/// Position mapped into the triclinic cell `[0, L)` in fractional coordinates.
fn to_cell(r: Vec3, l: f64, xy: f64) -> Vec3 {
    let mut p = r;
    let fy = (p.y / l).floor();
    p.y -= fy * l;
    p.x -= fy * xy;
    let sx = (p.x - xy * p.y / l) / l;
    p.x -= sx.floor() * l;
    let fz = (p.z / l).floor();
    p.z -= fz * l;
    p
}

fn lab_velocity(sys: &System, i: usize, y: f64) -> Vec3 {
    let u = sys.state.vel[i];
    Vec3::new(u.x + sys.state.bx.gammadot * y, u.y, u.z)
}

/// Slots in id order.
fn by_id(sys: &System) -> Vec<usize> {
    sys.state
        .slots_by_id()
        .iter()
        .map(|&s| s as usize)
        .collect()
}

/// The title line of an exported data file (what LAMMPS does not store).
const TITLE: &str = "LAMMPS data file from wetjam:";

fn title(sys: &System, seed: u64) -> String {
    let st = &sys.state;
    let p = &sys.params;
    let species: Vec<String> = st
        .species_table
        .iter()
        .map(|sp| format!("{:e} {:e}", sp.diameter, sp.mass))
        .collect();
    let dc = p.d_c.map_or("none".to_string(), |d| format!("{d:e}"));
    format!(
        "{TITLE} seed {seed}; gamma {:e}; gammadot {:e}; time {:e}; step {}; species {}; \
         contact {:e} {:e} {:e} {:e} {:e} {dc} {}",
        st.bx.gamma,
        st.bx.gammadot,
        st.time,
        sys.step,
        species.join(" "),
        p.k_n,
        p.xi_n,
        p.gamma_s,
        p.theta,
        p.v_b,
        p.convention.name()
    )
}

/// The data file; its title line records `seed` (the state file's) and what else LAMMPS
/// does not store.
pub fn data_text(sys: &System, seed: u64) -> String {
    let st = &sys.state;
    let l = st.bx.l;
    let (_, xy) = tilt(sys);
    let mut s = String::with_capacity(100 * st.len() + 512);
    let _ = writeln!(s, "{}\n", title(sys, seed));
    let _ = writeln!(s, "{} atoms", st.len());
    let _ = writeln!(s, "{} atom types\n", st.species_table.len());
    let _ = writeln!(s, "0 {l:e} xlo xhi");
    let _ = writeln!(s, "0 {l:e} ylo yhi");
    let _ = writeln!(s, "0 {l:e} zlo zhi");
    let _ = writeln!(s, "{xy:e} 0 0 xy xz yz\n");
    let _ = writeln!(s, "Atoms # sphere\n");
    let order = by_id(sys);
    for &i in &order {
        let sp = st.species_table[st.species[i] as usize];
        let density = sp.mass / (std::f64::consts::PI * sp.diameter.powi(3) / 6.0);
        // as held: LAMMPS maps a periodic coordinate into its cell itself, and a position
        // moved by a lattice vector here would not come back bit for bit
        let r = st.pos[i];
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e}",
            st.id[i] + 1,
            st.species[i] + 1,
            sp.diameter,
            density,
            r.x,
            r.y,
            r.z
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for &i in &order {
        let v = lab_velocity(sys, i, st.pos[i].y);
        // atom_style sphere: id vx vy vz wx wy wz (frictionless spheres do not spin)
        let _ = writeln!(s, "{} {:e} {:e} {:e} 0 0 0", st.id[i] + 1, v.x, v.y, v.z);
    }
    s
}

/// A LAMMPS text dump of one frame (`ITEM: ATOMS id type diameter x y z vx vy vz`).
pub fn dump_text(sys: &System, timestep: u64) -> String {
    let st = &sys.state;
    let l = st.bx.l;
    let (_, xy) = tilt(sys);
    let mut s = String::with_capacity(100 * st.len() + 512);
    let _ = writeln!(s, "ITEM: TIMESTEP\n{timestep}");
    let _ = writeln!(s, "ITEM: NUMBER OF ATOMS\n{}", st.len());
    let _ = writeln!(s, "ITEM: BOX BOUNDS xy xz yz pp pp pp");
    let _ = writeln!(s, "{:e} {:e} {xy:e}", xy.min(0.0), l + xy.max(0.0));
    let _ = writeln!(s, "0e0 {l:e} 0e0");
    let _ = writeln!(s, "0e0 {l:e} 0e0");
    let _ = writeln!(s, "ITEM: ATOMS id type diameter x y z vx vy vz");
    for i in by_id(sys) {
        let sp = st.species_table[st.species[i] as usize];
        let r = to_cell(st.pos[i], l, xy);
        let v = lab_velocity(sys, i, r.y);
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            st.id[i] + 1,
            st.species[i] + 1,
            sp.diameter,
            r.x,
            r.y,
            r.z,
            v.x,
            v.y,
            v.z
        );
    }
    s
}

/// The bridges file of `sys` (`bridge_set_text`).
pub fn bridges_text(sys: &System) -> String {
    bridge_set_text(&sys.bridges())
}

/// A bridges file of the set `b` (particle ids, written 1-based as LAMMPS atom ids).
pub fn bridge_set_text(b: &BridgeSet) -> String {
    let mut s = String::with_capacity(16 * b.len() + 128);
    let _ = writeln!(
        s,
        "# wetjam bridges: {} pairs, LAMMPS atom ids (1-based), id_i < id_j",
        b.len()
    );
    for &(i, j) in b.pairs() {
        let _ = writeln!(s, "{} {}", i + 1, j + 1);
    }
    s
}

/// Write `stem.data`, `stem.dump` and `stem.bridges` atomically (`seed`: the state's).
pub fn export(sys: &System, seed: u64, stem: &Path) -> Result<Vec<std::path::PathBuf>, IoError> {
    let mut out = Vec::new();
    for (ext, text) in [
        ("data", data_text(sys, seed)),
        ("dump", dump_text(sys, sys.step)),
        ("bridges", bridges_text(sys)),
    ] {
        // append (not replace): stems such as `phi0.64000` contain a dot
        let mut name = stem.as_os_str().to_owned();
        name.push(format!(".{ext}"));
        let p = std::path::PathBuf::from(name);
        atomic_write(&p, text.as_bytes())?;
        out.push(p);
    }
    Ok(out)
}

/// What a LAMMPS file does not store: taken from a wetjam state ([`Template::of`]) or from
/// the title line of a wetjam data file.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    pub params: ContactParams,
    pub species: Vec<Species>,
    pub seed: u64,
    pub time: f64,
    pub step: u64,
    /// The strain and its rate (the imported state's, unless given otherwise).
    pub gamma: f64,
    pub gammadot: f64,
}

impl Template {
    pub fn of(saved: &Saved) -> Self {
        let sys = &saved.system;
        Self {
            params: sys.params,
            species: sys.state.species_table.clone(),
            seed: saved.seed,
            time: sys.state.time,
            step: sys.step,
            gamma: sys.state.bx.gamma,
            gammadot: sys.state.bx.gammadot,
        }
    }
}

/// How to import: the template, and the strain of the tilt.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// `None`: from the title line of a wetjam data file.
    pub template: Option<Template>,
    /// The Lees–Edwards strain (default: the template's, if its tilt is the file's).
    pub gamma: Option<f64>,
    /// The strain rate, to make the lab velocities peculiar (default: the template's).
    pub gammadot: Option<f64>,
    pub skin: f64,
}

/// A periodic box as LAMMPS writes it.
#[derive(Debug, Clone, Copy)]
struct LmpBox {
    lo: [f64; 3],
    hi: [f64; 3],
    xy: f64,
    xz: f64,
    yz: f64,
}

/// One atom as read (LAMMPS id, type; position and lab velocity).
#[derive(Debug, Clone, Copy)]
struct LmpAtom {
    id: u64,
    ty: u64,
    diameter: Option<f64>,
    mass: Option<f64>,
    pos: Vec3,
    vel: Option<Vec3>,
}

fn ferr(path: &Path, line: usize, message: impl Into<String>) -> IoError {
    IoError::Format {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn num(path: &Path, line: usize, s: &str, what: &str) -> Result<f64, IoError> {
    s.parse::<f64>()
        .map_err(|_| ferr(path, line, format!("cannot read {what} from `{s}`")))
}

fn int(path: &Path, line: usize, s: &str, what: &str) -> Result<u64, IoError> {
    s.parse::<u64>()
        .map_err(|_| ferr(path, line, format!("cannot read {what} from `{s}`")))
}

/// A `write_data` file of `atom_style sphere`: (title, box, atoms).
fn parse_data(text: &str, path: &Path) -> Result<(String, LmpBox, Vec<LmpAtom>), IoError> {
    let lines: Vec<&str> = text.lines().collect();
    let title = lines.first().copied().unwrap_or("").to_string();
    let mut n_atoms = None;
    let mut bx = LmpBox {
        lo: [f64::NAN; 3],
        hi: [f64::NAN; 3],
        xy: 0.0,
        xz: 0.0,
        yz: 0.0,
    };
    let mut k = 1;
    // header: up to the first section keyword
    while k < lines.len() {
        let body = lines[k].split('#').next().unwrap_or("").trim();
        let f: Vec<&str> = body.split_whitespace().collect();
        if f.is_empty() {
            k += 1;
            continue;
        }
        if f[0].parse::<f64>().is_err() {
            break; // a section
        }
        let ln = k + 1;
        match f.as_slice() {
            [n, "atoms"] => n_atoms = Some(int(path, ln, n, "the number of atoms")? as usize),
            [a, b, "xlo", "xhi"] | [a, b, "ylo", "yhi"] | [a, b, "zlo", "zhi"] => {
                let d = match f[2] {
                    "xlo" => 0,
                    "ylo" => 1,
                    _ => 2,
                };
                bx.lo[d] = num(path, ln, a, "a box bound")?;
                bx.hi[d] = num(path, ln, b, "a box bound")?;
            }
            [a, b, c, "xy", "xz", "yz"] => {
                bx.xy = num(path, ln, a, "xy")?;
                bx.xz = num(path, ln, b, "xz")?;
                bx.yz = num(path, ln, c, "yz")?;
            }
            _ => {} // atom types, bonds, ...: not needed
        }
        k += 1;
    }
    let n = n_atoms.ok_or_else(|| ferr(path, k, "no `N atoms` line in the header"))?;
    if bx.lo.iter().chain(&bx.hi).any(|x| x.is_nan()) {
        return Err(ferr(
            path,
            k,
            "the header lacks one of the xlo xhi, ylo yhi, zlo zhi lines",
        ));
    }
    let mut atoms: Vec<LmpAtom> = Vec::with_capacity(n);
    let mut vel: std::collections::HashMap<u64, Vec3> = std::collections::HashMap::new();
    let mut section = String::new();
    while k < lines.len() {
        let raw = lines[k];
        let body = raw.split('#').next().unwrap_or("").trim();
        let ln = k + 1;
        k += 1;
        if body.is_empty() {
            continue;
        }
        let f: Vec<&str> = body.split_whitespace().collect();
        if f[0].parse::<f64>().is_err() {
            section = body.to_string();
            if section == "Atoms" {
                let style = raw.split('#').nth(1).map(str::trim).unwrap_or("sphere");
                if style != "sphere" {
                    return Err(ferr(
                        path,
                        ln,
                        format!("Atoms of atom_style `{style}`: wetjam reads atom_style sphere"),
                    ));
                }
            }
            continue;
        }
        match section.as_str() {
            "Atoms" => {
                // id type diameter density x y z [ix iy iz]
                if f.len() != 7 && f.len() != 10 {
                    return Err(ferr(
                        path,
                        ln,
                        "an Atoms line of atom_style sphere is `id type diameter density x y z \
                         [ix iy iz]`",
                    ));
                }
                let d = num(path, ln, f[2], "a diameter")?;
                let rho = num(path, ln, f[3], "a density")?;
                let r = Vec3::new(
                    num(path, ln, f[4], "x")?,
                    num(path, ln, f[5], "y")?,
                    num(path, ln, f[6], "z")?,
                );
                if f.len() == 10 {
                    // The image flags are read (a malformed one is refused) and not applied:
                    // wetjam holds positions wrapped into its box, which the position in
                    // LAMMPS's cell gives bit for bit where it lies inside [0, L)^3 (an
                    // unwrap and wrap would move it by a rounding of L), and the lab
                    // velocity belongs to the wrapped position (`fix deform remap v` jumps
                    // it as the atom crosses y), so the peculiar one is taken from that y.
                    for c in &f[7..10] {
                        num(path, ln, c, "an image flag")?;
                    }
                }
                atoms.push(LmpAtom {
                    id: int(path, ln, f[0], "an atom id")?,
                    ty: int(path, ln, f[1], "an atom type")?,
                    diameter: Some(d),
                    mass: Some(rho * std::f64::consts::PI * d.powi(3) / 6.0),
                    pos: r,
                    vel: None,
                });
            }
            "Velocities" => {
                if f.len() < 4 {
                    return Err(ferr(
                        path,
                        ln,
                        "a Velocities line is `id vx vy vz [wx wy wz]`",
                    ));
                }
                let id = int(path, ln, f[0], "an atom id")?;
                let v = Vec3::new(
                    num(path, ln, f[1], "vx")?,
                    num(path, ln, f[2], "vy")?,
                    num(path, ln, f[3], "vz")?,
                );
                vel.insert(id, v);
            }
            _ => {}
        }
    }
    if atoms.len() != n {
        return Err(ferr(
            path,
            lines.len(),
            format!(
                "the header says {n} atoms, the Atoms section has {}",
                atoms.len()
            ),
        ));
    }
    check_ids(&mut atoms, path)?;
    if !vel.is_empty() {
        for a in &mut atoms {
            a.vel = Some(*vel.get(&a.id).ok_or_else(|| {
                ferr(
                    path,
                    lines.len(),
                    format!("atom {} has no line in Velocities", a.id),
                )
            })?);
        }
    }
    Ok((title, bx, atoms))
}

/// Sort by id and require the ids 1..N, each once.
fn check_ids(atoms: &mut [LmpAtom], path: &Path) -> Result<(), IoError> {
    let n = atoms.len();
    atoms.sort_by_key(|a| a.id);
    for k in 0..n {
        if atoms[k].id != k as u64 + 1 {
            let what = if k > 0 && atoms[k].id == atoms[k - 1].id {
                format!("atom id {} appears twice", atoms[k].id)
            } else {
                format!("atom {} is missing (ids must be 1..{n}, each once)", k + 1)
            };
            return Err(IoError::Content {
                path: path.to_path_buf(),
                message: what,
            });
        }
    }
    Ok(())
}

/// The last frame of a LAMMPS text dump (columns by name).
fn parse_dump(text: &str, path: &Path) -> Result<(LmpBox, Vec<LmpAtom>), IoError> {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .rposition(|l| l.starts_with("ITEM: TIMESTEP"))
        .ok_or_else(|| ferr(path, 1, "not a LAMMPS text dump (no `ITEM: TIMESTEP`)"))?;
    let mut k = start;
    let mut n = None;
    let mut bx = None;
    let mut cols: Vec<String> = Vec::new();
    while k < lines.len() {
        let l = lines[k];
        k += 1;
        if l.starts_with("ITEM: NUMBER OF ATOMS") {
            let s = lines.get(k).copied().unwrap_or("").trim();
            n = Some(int(path, k + 1, s, "the number of atoms")? as usize);
            k += 1;
        } else if let Some(rest) = l.strip_prefix("ITEM: BOX BOUNDS") {
            let tri = rest.split_whitespace().take(3).collect::<Vec<_>>() == ["xy", "xz", "yz"];
            let mut b = [[0.0; 3]; 3];
            for row in &mut b {
                let f: Vec<&str> = lines
                    .get(k)
                    .copied()
                    .unwrap_or("")
                    .split_whitespace()
                    .collect();
                if f.len() < 2 || (tri && f.len() < 3) {
                    return Err(ferr(path, k + 1, "a BOX BOUNDS line is `lo hi [tilt]`"));
                }
                for (c, x) in f.iter().take(3).enumerate() {
                    row[c] = num(path, k + 1, x, "a box bound")?;
                }
                k += 1;
            }
            let (xy, xz, yz) = if tri {
                (b[0][2], b[1][2], b[2][2])
            } else {
                (0.0, 0.0, 0.0)
            };
            // the bounds of a triclinic dump enclose the tilted cell (LAMMPS Howto triclinic)
            let xlo = b[0][0] - 0f64.min(xy).min(xz).min(xy + xz);
            let xhi = b[0][1] - 0f64.max(xy).max(xz).max(xy + xz);
            let ylo = b[1][0] - 0f64.min(yz);
            let yhi = b[1][1] - 0f64.max(yz);
            bx = Some(LmpBox {
                lo: [xlo, ylo, b[2][0]],
                hi: [xhi, yhi, b[2][1]],
                xy,
                xz,
                yz,
            });
        } else if let Some(rest) = l.strip_prefix("ITEM: ATOMS") {
            cols = rest.split_whitespace().map(str::to_string).collect();
            break;
        }
    }
    let n = n.ok_or_else(|| ferr(path, k, "no `ITEM: NUMBER OF ATOMS` in the last frame"))?;
    let bx = bx.ok_or_else(|| ferr(path, k, "no `ITEM: BOX BOUNDS` in the last frame"))?;
    let col = |name: &str| cols.iter().position(|c| c == name);
    let need = |name: &str| {
        col(name).ok_or_else(|| {
            ferr(
                path,
                k,
                format!(
                    "the dump has no `{name}` column (it has: {})",
                    cols.join(" ")
                ),
            )
        })
    };
    // without a `type` column every atom is of type 1 (a one-species template)
    let (id_c, ty_c) = (need("id")?, col("type"));
    let xyz = match (col("x"), col("xu")) {
        (Some(_), _) => [need("x")?, need("y")?, need("z")?],
        (None, Some(_)) => [need("xu")?, need("yu")?, need("zu")?],
        _ => {
            return Err(ferr(
                path,
                k,
                format!(
                    "the dump has neither `x y z` nor `xu yu zu` (it has: {}); scaled \
                     coordinates are not read",
                    cols.join(" ")
                ),
            ))
        }
    };
    let v_c = match (col("vx"), col("vy"), col("vz")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let (d_c, r_c, m_c) = (col("diameter"), col("radius"), col("mass"));
    let mut atoms = Vec::with_capacity(n);
    for i in 0..n {
        let ln = k + i + 1;
        let f: Vec<&str> = lines
            .get(k + i)
            .ok_or_else(|| ferr(path, ln, format!("the frame ends after {i} of {n} atoms")))?
            .split_whitespace()
            .collect();
        if f.len() != cols.len() {
            return Err(ferr(
                path,
                ln,
                format!("{} values for {} columns", f.len(), cols.len()),
            ));
        }
        let g = |c: usize, what: &str| num(path, ln, f[c], what);
        let diameter = match (d_c, r_c) {
            (Some(c), _) => Some(g(c, "a diameter")?),
            (None, Some(c)) => Some(2.0 * g(c, "a radius")?),
            _ => None,
        };
        atoms.push(LmpAtom {
            id: int(path, ln, f[id_c], "an atom id")?,
            ty: ty_c.map_or(Ok(1), |c| int(path, ln, f[c], "an atom type"))?,
            diameter,
            mass: m_c.map(|c| g(c, "a mass")).transpose()?,
            pos: Vec3::new(g(xyz[0], "x")?, g(xyz[1], "y")?, g(xyz[2], "z")?),
            vel: v_c
                .map(|c| -> Result<Vec3, IoError> {
                    Ok(Vec3::new(g(c[0], "vx")?, g(c[1], "vy")?, g(c[2], "vz")?))
                })
                .transpose()?,
        });
    }
    Ok((bx, atoms))
}

/// The template a wetjam data file's title line describes (`None` for another title).
fn template_of_title(title: &str, path: &Path) -> Result<Option<Template>, IoError> {
    let Some(rest) = title.strip_prefix(TITLE) else {
        return Ok(None);
    };
    let bad = |m: String| ferr(path, 1, format!("the wetjam title line: {m}"));
    let mut kv = std::collections::HashMap::new();
    for part in rest.split(';') {
        let mut it = part.split_whitespace();
        if let Some(key) = it.next() {
            kv.insert(key.to_string(), it.map(str::to_string).collect::<Vec<_>>());
        }
    }
    let get = |k: &str| kv.get(k).ok_or_else(|| bad(format!("no `{k}`")));
    let f64_of = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| bad(format!("cannot read `{s}`")))
    };
    let one = |k: &str| -> Result<f64, IoError> {
        let v = get(k)?;
        f64_of(
            v.first()
                .ok_or_else(|| bad(format!("`{k}` has no value")))?,
        )
    };
    let sp = get("species")?;
    if sp.is_empty() || sp.len() % 2 != 0 {
        return Err(bad("`species` is a list of `diameter mass`".into()));
    }
    let mut table = Vec::new();
    for c in sp.chunks(2) {
        table.push(Species {
            diameter: f64_of(&c[0])?,
            mass: f64_of(&c[1])?,
        });
    }
    let c = get("contact")?;
    if c.len() != 7 {
        return Err(bad(
            "`contact` is `k_n xi_n gamma_s theta v_b d_c|none convention`".into(),
        ));
    }
    let params = ContactParams {
        k_n: f64_of(&c[0])?,
        xi_n: f64_of(&c[1])?,
        gamma_s: f64_of(&c[2])?,
        theta: f64_of(&c[3])?,
        v_b: f64_of(&c[4])?,
        d_c: if c[5] == "none" {
            None
        } else {
            Some(f64_of(&c[5])?)
        },
        convention: c[6].parse::<Convention>().map_err(|e| bad(e.to_string()))?,
    };
    Ok(Some(Template {
        params,
        species: table,
        seed: one("seed")? as u64,
        time: one("time")?,
        step: one("step")? as u64,
        gamma: one("gamma")?,
        gammadot: one("gammadot")?,
    }))
}

/// Relative tolerance for "the same length" (box sides, diameters).
const SAME: f64 = 1e-12;

/// Tolerance, in box lengths, on a tilt against the strain that should give it: the two
/// codes accumulate the strain over many steps, each with its round-off.
const TILT_TOL: f64 = 1e-9;

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME * a.abs().max(b.abs()).max(1e-300)
}

/// The number of bridges the header comments of a bridges file declare, if they do.
fn declared_bridges(text: &str) -> Option<usize> {
    for line in text.lines().take_while(|l| l.starts_with('#')) {
        let w: Vec<&str> = line.split_whitespace().collect();
        for (k, x) in w.iter().enumerate() {
            if *x == "count" {
                return w.get(k + 1)?.parse().ok();
            }
            if x.starts_with("pairs") && k > 0 {
                return w[k - 1].parse().ok();
            }
        }
    }
    None
}

/// Read a LAMMPS data file or text dump (by its content) with its bridges file (`None`:
/// no bridges) into a wetjam state (see the module documentation).
pub fn import(
    file: &Path,
    bridges: Option<&Path>,
    opts: &ImportOptions,
) -> Result<Saved, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(file).map_err(|e| IoError::io(file, e))?;
    let is_dump = text
        .lines()
        .next()
        .is_some_and(|l| l.starts_with("ITEM: TIMESTEP"));
    let (title, bx, mut atoms) = if is_dump {
        let (b, a) = parse_dump(&text, file)?;
        (String::new(), b, a)
    } else {
        parse_data(&text, file)?
    };
    let template = match &opts.template {
        Some(t) => t.clone(),
        None => template_of_title(&title, file)?.ok_or_else(|| {
            format!(
                "{}: a LAMMPS file does not store the law, the masses or the seed: give a \
                 wetjam state as the template (--like STATE), e.g. the one the LAMMPS run \
                 started from",
                file.display()
            )
        })?,
    };
    let t = &template;
    // the box: cubic, tilted in xy alone
    let l = [
        bx.hi[0] - bx.lo[0],
        bx.hi[1] - bx.lo[1],
        bx.hi[2] - bx.lo[2],
    ];
    if !(same(l[0], l[1]) && same(l[0], l[2])) || l[0] <= 0.0 {
        return Err(format!(
            "{}: the box is {} x {} x {}; wetjam's box is cubic (allowed: equal sides to \
             a relative 1e-12)",
            file.display(),
            l[0],
            l[1],
            l[2]
        )
        .into());
    }
    if bx.xz != 0.0 || bx.yz != 0.0 {
        return Err(format!(
            "{}: the box has tilts xz = {}, yz = {}; wetjam shears in xy alone (allowed: xz \
             = yz = 0)",
            file.display(),
            bx.xz,
            bx.yz
        )
        .into());
    }
    let side = l[0];
    // the tilt is the strain up to a lattice vector: gamma L = xy + k L, k an integer (each
    // code flips the tilt at its own bound); both accumulate the strain step by step
    let fits = |g: f64| {
        let k = (g * side - bx.xy) / side;
        (k - k.round()).abs() <= TILT_TOL
    };
    let gamma = match opts.gamma {
        Some(g) if fits(g) => g,
        Some(g) => {
            return Err(format!(
                "{}: --gamma {g} gives the tilt gamma L = {} (mod L = {side}), the box has xy \
                 = {}",
                file.display(),
                g * side,
                bx.xy
            )
            .into())
        }
        None if fits(t.gamma) => t.gamma,
        None => {
            return Err(format!(
                "{}: the box has the tilt xy = {}, the template's strain {} gives gamma L = {} \
                 (mod L = {side}): give the strain of this box with --gamma",
                file.display(),
                bx.xy,
                t.gamma,
                t.gamma * side
            )
            .into())
        }
    };
    let gammadot = opts.gammadot.unwrap_or(t.gammadot);
    // atoms: ids 1..N each once, types of the template's species
    let n = atoms.len();
    check_ids(&mut atoms, file)?;
    let table = t.species.clone();
    let mut species = Vec::with_capacity(n);
    for a in &atoms {
        let s =
            a.ty.checked_sub(1)
                .filter(|&s| (s as usize) < table.len())
                .ok_or_else(|| {
                    format!(
                        "{}: atom {} has type {}; the template has {} species (types 1..{})",
                        file.display(),
                        a.id,
                        a.ty,
                        table.len(),
                        table.len()
                    )
                })? as usize;
        let sp = table[s];
        if let Some(d) = a.diameter.filter(|&d| !same(d, sp.diameter)) {
            return Err(format!(
                "{}: atom {} (type {}) has diameter {d}, the template's species {s} has {}",
                file.display(),
                a.id,
                a.ty,
                sp.diameter
            )
            .into());
        }
        // a density times pi d^3 / 6 is the mass to a rounding or two
        if let Some(m) = a.mass.filter(|&m| (m - sp.mass).abs() > 1e-9 * sp.mass) {
            return Err(format!(
                "{}: atom {} (type {}) has mass {m}, the template's species {s} has {}",
                file.display(),
                a.id,
                a.ty,
                sp.mass
            )
            .into());
        }
        species.push(s as u8);
    }
    let origin = Vec3::new(bx.lo[0], bx.lo[1], bx.lo[2]);
    let pos: Vec<Vec3> = atoms.iter().map(|a| a.pos - origin).collect();
    let vel: Vec<Vec3> = atoms
        .iter()
        .zip(&pos)
        .map(|(a, r)| {
            let v = a.vel.unwrap_or_else(Vec3::zeros);
            // lab -> peculiar (SPEC §1), y measured from the bottom of the box
            if gammadot == 0.0 {
                v
            } else {
                Vec3::new(v.x - gammadot * r.y, v.y, v.z)
            }
        })
        .collect();
    let lebox = LeBox {
        l: side,
        gamma,
        gammadot,
    };
    let mut st = State::with_species(pos, species, table, lebox)?;
    st.vel = vel;
    st.id = (0..n as u32).collect();
    st.time = t.time;
    st.history_valid = false; // LAMMPS does not store the Adams history
    let mut system = System::new(st, t.params, opts.skin)?;
    system.step = t.step;
    // bridges: pairs of known atoms
    let mut pairs = Vec::new();
    if let Some(bp) = bridges {
        let btext = std::fs::read_to_string(bp).map_err(|e| IoError::io(bp, e))?;
        for (k, raw) in btext.lines().enumerate() {
            let body = raw.split('#').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            let f: Vec<&str> = body.split_whitespace().collect();
            if f.len() != 2 {
                return Err(ferr(bp, k + 1, "a bridge line is `id_i id_j` (LAMMPS ids)").into());
            }
            let (a, b) = (
                int(bp, k + 1, f[0], "an atom id")?,
                int(bp, k + 1, f[1], "an atom id")?,
            );
            for id in [a, b] {
                if id == 0 || id > n as u64 {
                    return Err(ferr(
                        bp,
                        k + 1,
                        format!(
                            "bridge {a} {b} names atom {id}, not in {} (ids 1..{n})",
                            file.display()
                        ),
                    )
                    .into());
                }
            }
            if a == b {
                return Err(
                    ferr(bp, k + 1, format!("bridge {a} {b} joins an atom to itself")).into(),
                );
            }
            pairs.push((a as u32 - 1, b as u32 - 1));
        }
        // a file cut short (a writer killed in the middle) has fewer pairs than its header
        // declares: `# step S count C` (LAMMPS's wet/bridges fix), `: C pairs` (wetjam's)
        if let Some(declared) = declared_bridges(&btext) {
            if declared != pairs.len() {
                return Err(ferr(
                    bp,
                    1,
                    format!(
                        "the header declares {declared} bridges, the file lists {}: \
                         incomplete file",
                        pairs.len()
                    ),
                )
                .into());
            }
        }
    }
    system.set_bridges(BridgeSet::from_pairs(pairs));
    super::state_file::checkpoint(&mut system)?;
    Ok(Saved {
        system,
        seed: t.seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triclinic_cell_mapping_is_a_lattice_translation() {
        let (l, xy) = (10.0, 1.3);
        for r in [
            Vec3::new(0.5, 9.9, 3.0),
            Vec3::new(-0.2, 0.1, 10.5),
            Vec3::new(11.0, 10.2, -0.1),
        ] {
            let p = to_cell(r, l, xy);
            let (fy, fz) = ((r.y - p.y) / l, (r.z - p.z) / l);
            let fx = (r.x - p.x - fy * xy) / l;
            for f in [fx, fy, fz] {
                assert!((f - f.round()).abs() < 1e-12, "{r:?} -> {p:?}");
            }
            let sx = (p.x - xy * p.y / l) / l;
            assert!((0.0..1.0).contains(&sx) && (0.0..l).contains(&p.y) && (0.0..l).contains(&p.z));
        }
    }
}
