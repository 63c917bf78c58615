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

use std::fmt::Write as _;
use std::path::Path;

use super::{atomic_write, IoError};
use crate::engine::space::Vec3;
use crate::engine::state::BridgeSet;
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

pub fn data_text(sys: &System) -> String {
    let st = &sys.state;
    let l = st.bx.l;
    let (g, xy) = tilt(sys);
    let p = &sys.params;
    let mut s = String::with_capacity(100 * st.len() + 512);
    let _ = writeln!(
        s,
        "LAMMPS data file from wetjam: gamma = {g:e}, gammadot = {:e}, Gamma_s = {:e}, convention = {}, t = {:e}\n",
        st.bx.gammadot,
        p.gamma_s,
        p.convention.name(),
        st.time
    );
    let _ = writeln!(s, "{} atoms", st.len());
    let _ = writeln!(s, "{} atom types\n", st.species_table.len());
    let _ = writeln!(s, "0 {l:e} xlo xhi");
    let _ = writeln!(s, "0 {l:e} ylo yhi");
    let _ = writeln!(s, "0 {l:e} zlo zhi");
    let _ = writeln!(s, "{xy:e} 0 0 xy xz yz\n");
    let _ = writeln!(s, "Atoms # sphere\n");
    let order = by_id(sys);
    let mut cell = Vec::with_capacity(order.len());
    for &i in &order {
        let sp = st.species_table[st.species[i] as usize];
        let density = sp.mass / (std::f64::consts::PI * sp.diameter.powi(3) / 6.0);
        let r = to_cell(st.pos[i], l, xy);
        cell.push(r);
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
    for (k, &i) in order.iter().enumerate() {
        let v = lab_velocity(sys, i, cell[k].y);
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

/// Write `stem.data`, `stem.dump` and `stem.bridges` atomically.
pub fn export(sys: &System, stem: &Path) -> Result<Vec<std::path::PathBuf>, IoError> {
    let mut out = Vec::new();
    for (ext, text) in [
        ("data", data_text(sys)),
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
