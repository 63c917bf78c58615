//! Where a compression's relaxation spends its steps (SPEC §3.2): prepare one unit of a
//! scene as `wetjam run` does, compress it with damped MD to `phi_trace`, and trace the
//! relaxation after the affine step that reaches it: every `every` steps the kinetic
//! temperature `T`, split into the centre-of-mass motion of the clusters (connected
//! components of pairs with `F_s != 0`, contacts and stretched bridges), the motion inside
//! them, and the free particles; the number of clusters and the largest one's share; and
//! the share of `T` carried by the particles without a contact (`D >= 0` with no
//! neighbour: held by stretched bridges only, where SPEC §2 applies no damping).
//!
//! `cargo run --release --example relax_trace -- SCENE GAMMA_S SEED PHI_TRACE [STEPS] [EVERY]`
//! CSV on stdout; the compression branch's relaxation steps on stderr.

use wetjam::engine::scheme::Drive;
use wetjam::protocol::run::prepare;
use wetjam::scene::Scene;
use wetjam::scene::Unit;
use wetjam::{EvalOpts, Vec3};

fn find(p: &mut [usize], mut i: usize) -> usize {
    while p[i] != i {
        p[i] = p[p[i]];
        i = p[i];
    }
    i
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 4 {
        return Err("usage: relax_trace SCENE GAMMA_S SEED PHI_TRACE [STEPS] [EVERY]".into());
    }
    let scene = Scene::from_file(std::path::Path::new(&a[0]))?;
    let unit = Unit {
        gamma_s: a[1].parse()?,
        seed: a[2].parse()?,
    };
    let phi_trace: f64 = a[3].parse()?;
    let steps: u64 = a
        .get(4)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2_000_000);
    let every: u64 = a.get(5).map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let p = &scene.protocol;
    let integ = scene.integrator()?;
    let mut sys = prepare(&scene, &unit)?;
    // the compression up to the step before phi_trace, as `wetjam run` relaxes it
    loop {
        let phi = sys.state.phi();
        let next = (phi + p.dphi).min(phi_trace);
        sys.rescale((phi / next).cbrt());
        if next >= phi_trace * (1.0 - 1e-9) {
            break;
        }
        let rep = wetjam::protocol::relax_md(
            &mut sys,
            integ,
            scene.dt(unit.gamma_s),
            p.t_th,
            p.t_check_every,
            p.max_relax_steps,
        )?;
        eprintln!(
            "phi {next:.5} relax_steps {} T {:.3e}",
            rep.steps, rep.temperature
        );
    }
    println!("step,T,T_cluster_com,T_cluster_internal,T_free,n_clusters,largest_share,bridges,n_no_contact,T_no_contact");
    let n = sys.n();
    let mut done = 0;
    while done <= steps {
        sys.evaluate_committed(EvalOpts::STATIC)?;
        let contacts = sys.contacts()?;
        let mut parent: Vec<usize> = (0..n).collect();
        for c in &contacts {
            let (i, j) = (
                find(&mut parent, c.i as usize),
                find(&mut parent, c.j as usize),
            );
            if i != j {
                parent[i] = j;
            }
        }
        // particles with no pair at D >= 0: F_d (SPEC §2) damps none of their motion
        let mut touching = vec![false; n];
        for c in contacts.iter().filter(|c| c.delta >= 0.0) {
            touching[c.i as usize] = true;
            touching[c.j as usize] = true;
        }
        let (mut n_loose, mut e_loose) = (0usize, 0.0);
        for i in (0..n).filter(|&i| !touching[i]) {
            n_loose += 1;
            e_loose += 0.5 * sys.state.mass(i) * sys.state.vel[i].norm_squared();
        }
        let mut size = vec![0usize; n];
        let mut mom = vec![Vec3::zeros(); n];
        let mut mass = vec![0.0; n];
        for i in 0..n {
            let r = find(&mut parent, i);
            size[r] += 1;
            let m = sys.state.mass(i);
            mom[r] += sys.state.vel[i] * m;
            mass[r] += m;
        }
        let (mut e_com, mut e_free, mut n_cl, mut largest) = (0.0, 0.0, 0usize, 0usize);
        for r in 0..n {
            if size[r] == 0 {
                continue;
            }
            let e = mom[r].norm_squared() / (2.0 * mass[r]);
            if size[r] == 1 {
                e_free += e;
            } else {
                n_cl += 1;
                e_com += e;
                largest = largest.max(size[r]);
            }
        }
        let t = sys.state.kinetic_temperature();
        let nn = n as f64;
        println!(
            "{done},{t:.6e},{:.6e},{:.6e},{:.6e},{n_cl},{:.4},{},{n_loose},{:.6e}",
            e_com / nn,
            t - (e_com + e_free) / nn,
            e_free / nn,
            largest as f64 / nn,
            sys.bridges().len(),
            e_loose / nn,
        );
        if t < p.t_th && done > 0 {
            break;
        }
        sys.run(integ, scene.dt(unit.gamma_s), &Drive::Fixed, every)?;
        done += every;
    }
    Ok(())
}
