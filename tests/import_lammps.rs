//! `wetjam import-lammps` (src/io/lammps.rs): a state exported to LAMMPS comes back bit for
//! bit, and bad or inconsistent files are refused with a message naming what is wrong.

mod common;

use std::path::{Path, PathBuf};

use wetjam::io::lammps::{self, ImportOptions, Template};
use wetjam::io::state_file::{self, Saved};
use wetjam::System;

const SKIN: f64 = 0.15;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wetjam-import-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sheared wet state with bridges (some stretched), as saved: wrapped and sorted.
fn wet_state(gammadot: f64) -> System {
    let mut sys = common::sheared_wet_system(300, 4);
    sys.state.bx.gammadot = gammadot;
    state_file::checkpoint(&mut sys).unwrap();
    assert!(sys.bridges().len() > 100 && sys.state.bx.gamma != 0.0);
    sys
}

fn opts(template: Option<Template>) -> ImportOptions {
    ImportOptions {
        template,
        gamma: None,
        gammadot: None,
        skin: SKIN,
    }
}

fn export(sys: &System, d: &Path) -> PathBuf {
    let stem = d.join("s");
    lammps::export(sys, 7, &stem).unwrap();
    stem
}

fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(format!(".{ext}"));
    PathBuf::from(s)
}

/// Per id: (position, velocity, species) of each particle.
fn by_id(sys: &System) -> Vec<(wetjam::Vec3, wetjam::Vec3, u8)> {
    let st = &sys.state;
    st.slots_by_id()
        .iter()
        .map(|&s| {
            let s = s as usize;
            (st.pos[s], st.vel[s], st.species[s])
        })
        .collect()
}

#[test]
fn an_exported_data_file_comes_back_bit_for_bit() {
    let d = dir("data");
    let sys = wet_state(0.0);
    let stem = export(&sys, &d);
    // no template: the title line of the exported data file carries the rest
    let back: Saved = lammps::import(
        &with_ext(&stem, "data"),
        Some(&with_ext(&stem, "bridges")),
        &opts(None),
    )
    .unwrap();
    let b = &back.system;
    assert_eq!(back.seed, 7);
    assert_eq!(b.state.bx, sys.state.bx);
    assert_eq!(b.params, sys.params);
    assert_eq!(b.state.species_table, sys.state.species_table);
    assert_eq!((b.state.time, b.step), (sys.state.time, sys.step));
    assert_eq!(b.bridges(), sys.bridges());
    let (x, y) = (by_id(&sys), by_id(b));
    for (id, (p, q)) in x.iter().zip(&y).enumerate() {
        assert!(
            p.0 == q.0 && p.1 == q.1 && p.2 == q.2,
            "id {id}: {p:?} -> {q:?}"
        );
    }
    // LAMMPS does not store the Adams history
    assert!(!b.state.history_valid);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn under_shear_the_peculiar_velocity_is_one_rounding_away() {
    let d = dir("sheared");
    let sys = wet_state(0.01);
    let stem = export(&sys, &d);
    let back = lammps::import(
        &with_ext(&stem, "data"),
        Some(&with_ext(&stem, "bridges")),
        &opts(None),
    )
    .unwrap();
    let (x, y) = (by_id(&sys), by_id(&back.system));
    let l = sys.state.bx.l;
    for (p, q) in x.iter().zip(&y) {
        assert_eq!(p.0, q.0);
        // u -> u + gammadot y -> (u + gammadot y) - gammadot y
        let tol = 2.0 * f64::EPSILON * (p.1.norm() + 0.01 * l);
        assert!((p.1 - q.1).norm() <= tol, "{:?} -> {:?}", p.1, q.1);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// LAMMPS's `write_data` adds image flags to the position in its cell. They change nothing:
/// under shear the positions come back bit for bit and the velocities as without flags (an
/// unwrap by the flags, then wetjam's wrap, moved positions by a rounding of L, and took
/// the peculiar velocity from the unwrapped y, off by gammadot L per y image).
#[test]
fn image_flags_of_a_lammps_data_file_change_nothing() {
    let d = dir("images");
    let sys = wet_state(0.01);
    let stem = export(&sys, &d);
    let data = std::fs::read_to_string(with_ext(&stem, "data")).unwrap();
    let mut in_atoms = false;
    let flagged: Vec<String> = data
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if l.starts_with("Atoms") || l.starts_with("Velocities") {
                in_atoms = l.starts_with("Atoms");
            }
            let fields = l.split_whitespace().count();
            if in_atoms && fields == 7 {
                let flags = ["1 -1 2", "0 3 0", "-2 0 -1"][k % 3];
                format!("{l} {flags}")
            } else {
                l.to_string()
            }
        })
        .collect();
    let with_flags = d.join("flags.data");
    std::fs::write(&with_flags, flagged.join("\n") + "\n").unwrap();
    assert!(flagged.iter().any(|l| l.ends_with(" 0 3 0")));
    let bridges = with_ext(&stem, "bridges");
    let plain = lammps::import(&with_ext(&stem, "data"), Some(&bridges), &opts(None)).unwrap();
    let flags = lammps::import(&with_flags, Some(&bridges), &opts(None)).unwrap();
    let (x, y) = (by_id(&plain.system), by_id(&flags.system));
    for (id, (p, q)) in x.iter().zip(&y).enumerate() {
        assert!(p == q, "id {id}: {p:?} -> {q:?}");
    }
    assert_eq!(plain.system.bridges(), flags.system.bridges());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_dump_in_the_triclinic_cell_comes_back_to_the_same_particles() {
    let d = dir("dump");
    let sys = wet_state(0.0);
    let stem = export(&sys, &d);
    let saved = Saved {
        system: sys.clone(),
        seed: 7,
    };
    let back = lammps::import(
        &with_ext(&stem, "dump"),
        Some(&with_ext(&stem, "bridges")),
        &opts(Some(Template::of(&saved))),
    )
    .unwrap();
    let b = &back.system;
    assert_eq!(b.state.bx, sys.state.bx);
    assert_eq!(b.bridges(), sys.bridges());
    // the dump maps positions into the tilted cell: the same particle up to a lattice
    // vector, to round-off
    let l = sys.state.bx.l;
    for (p, q) in by_id(&sys).iter().zip(&by_id(b)) {
        let bx = sys.state.bx;
        let dr = bx.min_image(q.0 - p.0, bx.gamma_ref()).0;
        assert!(dr.norm() < 1e-12 * l, "{:?} -> {:?}", p.0, q.0);
        assert_eq!(p.1, q.1);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Import a changed copy of the exported data file (`edit` of its text), or its bridges.
fn refused(edit_data: impl Fn(&str) -> String, edit_bridges: impl Fn(&str) -> String) -> String {
    let d = dir(&format!("bad{:x}", rand_tag()));
    let sys = wet_state(0.0);
    let stem = export(&sys, &d);
    let (data, bridges) = (with_ext(&stem, "data"), with_ext(&stem, "bridges"));
    let text = std::fs::read_to_string(&data).unwrap();
    std::fs::write(&data, edit_data(&text)).unwrap();
    let text = std::fs::read_to_string(&bridges).unwrap();
    std::fs::write(&bridges, edit_bridges(&text)).unwrap();
    let err = lammps::import(&data, Some(&bridges), &opts(None))
        .expect_err("this file must be refused")
        .to_string();
    std::fs::remove_dir_all(&d).ok();
    err
}

fn rand_tag() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

fn keep(s: &str) -> String {
    s.to_string()
}

/// The text with the line starting with `start` replaced by `by`.
/// The first line of `text` that `pred` accepts.
fn line(text: &str, pred: impl Fn(&str) -> bool) -> String {
    text.lines().find(|l| pred(l)).unwrap().to_string()
}

fn replace_line(text: &str, start: &str, by: &str) -> String {
    let mut done = false;
    text.lines()
        .map(|l| {
            if !done && l.starts_with(start) {
                done = true;
                by.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn bad_files_are_refused_by_name() {
    // an atom renumbered out of 1..N: atom 5 is missing
    let e = refused(
        |t| {
            let atom = line(t, |l| l.starts_with("5 "));
            let rest = atom.split_once(' ').unwrap().1;
            t.replacen(&atom, &format!("100000 {rest}"), 1)
        },
        keep,
    );
    assert!(e.contains("atom 5 is missing"), "{e}");
    // the header promises more atoms than the section has
    let e = refused(|t| replace_line(t, "300 atoms", "301 atoms"), keep);
    assert!(e.contains("301 atoms") && e.contains("has 300"), "{e}");
    // a bridge naming an unknown atom
    let e = refused(keep, |t| format!("{t}1 301\n"));
    assert!(
        e.contains("names atom 301") && e.contains("ids 1..300"),
        "{e}"
    );
    // a bridges file cut short (its writer killed): fewer pairs than its header declares,
    // in wetjam's header and in the one LAMMPS's wet/bridges fix writes
    let cut = |t: &str| {
        t.lines()
            .take(50)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    };
    let e = refused(keep, cut);
    assert!(
        e.contains("declares") && e.contains("lists 49") && e.contains("incomplete"),
        "{e}"
    );
    let e = refused(keep, |t| {
        let body: Vec<&str> = t.lines().skip(1).take(10).collect();
        format!(
            "# wetjam bridges: one bridged pair per line, LAMMPS atom ids i < j\n# step 7 count 11\n{}\n",
            body.join("\n")
        )
    });
    assert!(e.contains("declares 11") && e.contains("lists 10"), "{e}");
    // a box that is not cubic
    let e = refused(
        |t| {
            let z = line(t, |l| l.ends_with("zlo zhi"));
            let hi: f64 = z.split_whitespace().nth(1).unwrap().parse().unwrap();
            t.replacen(&z, &format!("0 {:e} zlo zhi", hi * 1.01), 1)
        },
        keep,
    );
    assert!(e.contains("cubic"), "{e}");
    // a tilt the strain does not give
    let e = refused(
        |t| {
            let xy = line(t, |l| l.ends_with("xy xz yz"));
            t.replacen(&xy, "0.5 0 0 xy xz yz", 1)
        },
        keep,
    );
    assert!(e.contains("--gamma") && e.contains("xy = 0.5"), "{e}");
    // a tilt wetjam does not shear in
    let e = refused(
        |t| {
            let xy = line(t, |l| l.ends_with("xy xz yz"));
            let a = xy.split_whitespace().next().unwrap().to_string();
            t.replacen(&xy, &format!("{a} 0.25 0 xy xz yz"), 1)
        },
        keep,
    );
    assert!(e.contains("xz = 0.25") && e.contains("xy alone"), "{e}");
    // a type the template has no species for
    let e = refused(
        |t| {
            let atom = line(t, |l| l.starts_with("7 1 "));
            t.replacen(&atom, &atom.replacen("7 1 ", "7 2 ", 1), 1)
        },
        keep,
    );
    assert!(e.contains("type 2") && e.contains("1 species"), "{e}");
    // a file LAMMPS wrote has no wetjam title: the template must be given
    let e = refused(
        |t| {
            replace_line(
                t,
                "LAMMPS data file from wetjam",
                "LAMMPS data file via write_data",
            )
        },
        keep,
    );
    assert!(e.contains("--like"), "{e}");
}

fn wetjam(args: &[&str]) -> (bool, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_wetjam"))
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

#[test]
fn the_command_imports_and_the_imported_state_measures_the_same() {
    let d = dir("cli");
    let mut sys = wet_state(0.0);
    let orig = d.join("orig.state");
    state_file::save(&mut sys, 7, &orig).unwrap();
    let stem = export(&sys, &d);
    let back = d.join("back.state");
    let (data, bridges) = (with_ext(&stem, "data"), with_ext(&stem, "bridges"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // a wet state without its bridges file is refused, by name
    let (ok, out) = wetjam(&["import-lammps", &s(&data), "--out", &s(&back)]);
    assert!(
        !ok && out.contains("`--bridges`") && out.contains("wet"),
        "{out}"
    );
    assert!(!back.exists());
    let (ok, out) = wetjam(&[
        "import-lammps",
        &s(&data),
        "--bridges",
        &s(&bridges),
        "--like",
        &s(&orig),
        "--out",
        &s(&back),
    ]);
    assert!(ok, "{out}");
    // the same forces, stress and contacts, evaluated by wetjam on both states
    let eval = |p: &Path| {
        let (ok, out) = wetjam(&["evaluate", &s(p), "--threads", "1"]);
        assert!(ok, "{out}");
        let mut l = out.lines();
        let head: Vec<String> = l.next().unwrap().split(',').map(str::to_string).collect();
        let vals: Vec<f64> = l
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        head.into_iter().zip(vals).collect::<Vec<_>>()
    };
    let (a, b) = (eval(&orig), eval(&back));
    assert_eq!(a.len(), b.len());
    for ((k, x), (_, y)) in a.iter().zip(&b) {
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1e-12),
            "{k}: {x} against {y}"
        );
    }
    // a strain that does not give the box's tilt
    let (ok, out) = wetjam(&[
        "import-lammps",
        &s(&data),
        "--bridges",
        &s(&bridges),
        "--gamma",
        "0.3",
        "--out",
        &s(&back),
    ]);
    assert!(!ok && out.contains("--gamma 0.3"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}
