//! Shared test helpers: small states and an independent O(N^2) oracle of SPEC §2–3.4.
#![allow(dead_code)]

use std::f64::consts::PI;

use wetjam::engine::fire::{minimize, FireParams};
use wetjam::engine::rng::Rng;
use wetjam::prepare::random_state;
use wetjam::{
    BridgeSet, ContactParams, Convention, Drive, EvalOpts, Integrator, LeBox, Species, State,
    System, Vec3,
};

/// A wet system with bridges, some of them stretched, at nonzero strain and strain rate,
/// with random velocities: every branch of the law is populated.
pub fn sheared_wet_system(n: usize, seed: u64) -> System {
    let st = random_state(n, 0.60, seed).unwrap();
    let mut sys = System::new(st, ContactParams::default(), 0.15).unwrap();
    let mut fp = FireParams::new(0.05, 1e-9);
    fp.max_iter = 20_000;
    minimize(&mut sys, &fp).unwrap();
    // compress so that contacts overlap, then go wet and let bridges form
    sys.rescale(0.985);
    let wet = ContactParams {
        gamma_s: 3e-3,
        v_b: 1e-6, // d_c = 0.0117: many stretched bridges after the expansion below
        ..Default::default()
    };
    sys.set_params(wet).unwrap();
    sys.run(Integrator::Adams, 0.01, &Drive::Fixed, 50).unwrap();
    // expand: many bridged contacts open into stretched bridges (s < d_c)
    sys.rescale(1.006);
    sys.state.bx.gamma = 0.137;
    sys.state.bx.gammadot = 0.01;
    let mut rng = Rng::new(seed ^ 0xabc);
    for v in &mut sys.state.vel {
        *v = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 1e-2;
    }
    sys.touch();
    // random placement leaves overlaps up to ~0.6 d that 20000 FIRE iterations do not all
    // remove: far beyond the overlap guard's limit, which these bookkeeping tests disable
    sys.guard.config.max_overlap = Some(f64::INFINITY);
    sys
}

/// Lees–Edwards minimum image, written independently of `wetjam::engine::space`.
/// Returns the displacement and the `y` image index of `j`.
pub fn le_image(ri: Vec3, rj: Vec3, l: f64, gamma: f64) -> (Vec3, f64) {
    let mut d = ri - rj;
    let ny = (d.y / l).round();
    d.y -= ny * l;
    d.x -= ny * gamma * l;
    d.x -= (d.x / l).round() * l;
    d.z -= (d.z / l).round() * l;
    (d, ny)
}

/// The result of the brute-force oracle.
pub struct Oracle {
    pub force: Vec<Vec3>,
    /// `W_ab = sum_{i<j} r_a F_b` as xx yy zz xy xz yz.
    pub virial: [f64; 6],
    pub n_con: u64,
    pub n_plus: u64,
    pub n_minus: u64,
    pub bridges: BridgeSet,
    pub cross_boundary_pairs: u64,
    pub stretched_bridges: u64,
}

/// SPEC §2 for every pair `i < j`, by hand, from the bridge set before the evaluation.
/// Forces are indexed by particle id.
pub fn oracle(
    sys: &System,
    p: &ContactParams,
    bridges_before: &BridgeSet,
    damping: bool,
) -> Oracle {
    let st = &sys.state;
    let n = st.len();
    let slot = st.slots_by_id();
    let (l, gamma, gd) = (st.bx.l, st.bx.gamma, st.bx.gammadot);
    let ell = match p.convention {
        Convention::Paper => 1.0,
        Convention::Willett => 0.5,
    };
    let f0 = 2.0 * PI * p.gamma_s * ell * p.theta.cos();
    let dc = p
        .d_c
        .unwrap_or((1.0 + p.theta / 2.0) * p.v_b.powf(1.0 / 3.0));
    let wet = p.gamma_s > 0.0;
    let mut o = Oracle {
        force: vec![Vec3::zeros(); n],
        virial: [0.0; 6],
        n_con: 0,
        n_plus: 0,
        n_minus: 0,
        bridges: BridgeSet::default(),
        cross_boundary_pairs: 0,
        stretched_bridges: 0,
    };
    let mut new_bridges = Vec::new();
    for a in 0..n as u32 {
        for b in a + 1..n as u32 {
            let (i, j) = (slot[a as usize] as usize, slot[b as usize] as usize);
            let (r, ny) = le_image(st.pos[i], st.pos[j], l, gamma);
            let rl = r.norm();
            let delta = 1.0 - rl;
            let mut bridge = wet && bridges_before.contains(a, b);
            if delta >= 0.0 && wet {
                bridge = true;
            }
            if -delta > dc {
                bridge = false;
            }
            let f_s = if delta >= 0.0 {
                p.k_n * delta - if wet { f0 } else { 0.0 }
            } else if bridge {
                let sh = -delta * (ell / p.v_b).sqrt();
                -f0 / (1.0 + 1.05 * sh + 2.5 * sh * sh)
            } else {
                0.0
            };
            let mut f = f_s;
            if damping && delta >= 0.0 {
                // lab-frame velocities; the image of j across y moves faster by ny*gd*L
                let vi = st.vel[i] + Vec3::new(gd * st.pos[i].y, 0.0, 0.0);
                let vj = st.vel[j] + Vec3::new(gd * st.pos[j].y + ny * gd * l, 0.0, 0.0);
                f -= p.xi_n * (vi - vj).dot(&(r / rl));
            }
            if bridge {
                new_bridges.push((a, b));
                if delta < 0.0 {
                    o.stretched_bridges += 1;
                }
            }
            if f != 0.0 {
                let fv = r / rl * f;
                o.force[a as usize] += fv;
                o.force[b as usize] -= fv;
                o.virial[0] += r.x * fv.x;
                o.virial[1] += r.y * fv.y;
                o.virial[2] += r.z * fv.z;
                o.virial[3] += r.x * fv.y;
                o.virial[4] += r.x * fv.z;
                o.virial[5] += r.y * fv.z;
                o.n_con += 1;
                o.n_plus += (f_s > 0.0) as u64;
                o.n_minus += (f_s < 0.0) as u64;
                if ny != 0.0 {
                    o.cross_boundary_pairs += 1;
                }
            }
        }
    }
    o.bridges = BridgeSet::from_pairs(new_bridges);
    o
}

/// FCC lattice of `4 m^3` sites with cubic lattice constant `a`, shifted by `origin`.
pub fn fcc(m: usize, a: f64, origin: Vec3) -> Vec<Vec3> {
    let basis = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.5, 0.5, 0.0),
        Vec3::new(0.5, 0.0, 0.5),
        Vec3::new(0.0, 0.5, 0.5),
    ];
    let mut out = Vec::new();
    for ix in 0..m {
        for iy in 0..m {
            for iz in 0..m {
                for b in &basis {
                    let c = Vec3::new(ix as f64, iy as f64, iz as f64) + b;
                    out.push(c * a + origin);
                }
            }
        }
    }
    out
}

/// Two unit spheres on the x axis of a cubic box of side `l`, centres `sep` apart,
/// approaching at relative speed `v_rel` (negative: separating), total momentum zero.
pub fn head_on_pair(params: ContactParams, l: f64, sep: f64, v_rel: f64) -> System {
    let c = 0.5 * l;
    let pos = vec![
        Vec3::new(c - 0.5 * sep, c, c),
        Vec3::new(c + 0.5 * sep, c, c),
    ];
    let mut st =
        wetjam::State::new(pos, wetjam::LeBox::cubic(l), wetjam::Species::sphere(1.0)).unwrap();
    st.vel[0] = Vec3::new(0.5 * v_rel, 0.0, 0.0);
    st.vel[1] = Vec3::new(-0.5 * v_rel, 0.0, 0.0);
    System::new(st, params, 0.15).unwrap()
}

/// Centre distance of particles id 0 and id 1 of a pair system (minimum image along x).
pub fn pair_distance(sys: &System) -> f64 {
    let slot = sys.state.slots_by_id();
    let (a, b) = (
        sys.state.pos[slot[0] as usize],
        sys.state.pos[slot[1] as usize],
    );
    let (d, _) = le_image(a, b, sys.state.bx.l, sys.state.bx.gamma);
    d.norm()
}

/// A system on the FCC crystal of [`fcc`] (`4 * 3^3` sites) with nearest-neighbour distance
/// `r0`; when the law is wet every nearest-neighbour bond is bridged (formed at contact, then
/// moved to `r0`). Forces evaluated.
pub fn fcc_system(r0: f64, params: ContactParams) -> System {
    let a = 2f64.sqrt() * r0;
    let pos = fcc(3, a, Vec3::new(0.1, 0.2, 0.3) * a);
    let state = State::new(pos, LeBox::cubic(3.0 * a), Species::sphere(1.0)).unwrap();
    let mut sys = System::new(state, params, 0.15).unwrap();
    if params.is_wet() {
        let mut tmp = sys.clone();
        tmp.rescale(0.99 / r0);
        tmp.evaluate_committed(EvalOpts::STATIC).unwrap();
        sys.set_bridges(tmp.bridges());
    }
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    sys
}

/// A wet state (`Gamma_s = 3e-3`, `V_b = 1e-6`) in mechanical equilibrium with stretched
/// bridges: a dry jammed packing at `phi = 0.66`, wetted (bridges at every contact), expanded
/// by 0.3% so that contacts open into bridges, and relaxed with FIRE to `max |F| < f_tol`
/// (FIRE commits the bridges of the configurations it keeps).
pub fn relaxed_wet_state(n: usize, seed: u64, f_tol: f64, max_iter: u64) -> System {
    let mut sys = wetjam::prepare::jammed_state(n, 0.66, seed, 1e-10, 100_000).unwrap();
    sys.set_params(ContactParams {
        gamma_s: 3e-3,
        v_b: 1e-6,
        ..Default::default()
    })
    .unwrap();
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    sys.rescale(1.003);
    let mut fp = FireParams::new(0.02, f_tol);
    fp.max_iter = max_iter;
    minimize(&mut sys, &fp).unwrap();
    sys.evaluate_committed(EvalOpts::STATIC).unwrap();
    sys
}
