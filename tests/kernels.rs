//! The vector pass of the force loop (`wetjam::engine::simd`) against the scalar pass: the same
//! forces, bridge flags and trajectories, bit for bit, for every variant it compiles
//! (dry / wet, with and without damping, with and without shear, both integrators).

mod common;

use common::sheared_wet_system;
use wetjam::engine::simd::Kernel;
use wetjam::{ContactParams, Drive, EvalOpts, Integrator, System, Vec3};

fn bits(v: &[Vec3]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

fn note_if_scalar_only() {
    if !Kernel::vector_available() {
        eprintln!("this CPU has no vector pass: both kernels run the scalar pass here");
    }
}

/// The vector passes this CPU runs, each once (AVX-512 and AVX2 where it has both): each is
/// compared with the scalar pass. Without any, the scalar one (compared with itself).
fn vector_kernels() -> Vec<Kernel> {
    let mut ks = vec![Kernel::Vector];
    if Kernel::Avx2.uses_vector(8) && Kernel::Avx2.pass(8) != Kernel::Vector.pass(8) {
        ks.push(Kernel::Avx2);
    }
    ks
}

/// Dry and wet versions of the sheared wet test system (bridges, stretched bridges,
/// cross-boundary pairs, strain rate 0.01, random velocities).
fn systems() -> Vec<(&'static str, System)> {
    let wet = sheared_wet_system(400, 11);
    let mut dry = wet.clone();
    dry.set_params(ContactParams::default()).unwrap();
    vec![("wet", wet), ("dry", dry)]
}

/// `n` particles placed at random at `phi` (overlaps kept, the overlap guard off), sheared
/// at a strain rate of 0.01.
fn random_system(n: usize, phi: f64, seed: u64, params: ContactParams, skin: f64) -> System {
    let st = wetjam::prepare::random_state(n, phi, seed).unwrap();
    let mut sys = System::new(st, params, skin).unwrap();
    sys.guard.config.max_overlap = Some(f64::INFINITY);
    sys.state.bx.gammadot = 0.01;
    sys
}

/// Forces (as bits) and new bridge flags of one evaluation.
type Outcome = (Vec<[u64; 3]>, Vec<bool>);

/// Each system with each of [`vector_kernels`].
fn with_each_vector_kernel(
    cases: Vec<(&'static str, System)>,
) -> Vec<(&'static str, System, Kernel)> {
    cases
        .into_iter()
        .flat_map(|(name, s)| {
            vector_kernels()
                .into_iter()
                .map(move |k| (name, s.clone(), k))
        })
        .collect()
}

/// One MD evaluation of `base` with `vector` and with the scalar kernel: the two outcomes,
/// and the system after the vector pass's evaluation.
fn both_kernels(base: &System, vector: Kernel) -> (Outcome, Outcome, System) {
    let eval = |kernel: Kernel| {
        let mut s = base.clone();
        s.kernel = kernel;
        s.evaluate(EvalOpts::MD).unwrap();
        ((bits(&s.state.force), s.nlist.bridge_next.clone()), s)
    };
    let (vector, after) = eval(vector);
    let (scalar, _) = eval(Kernel::Scalar);
    (vector, scalar, after)
}

#[test]
fn one_evaluation_gives_the_same_bits_in_every_variant() {
    note_if_scalar_only();
    for (name, base, vk) in with_each_vector_kernel(systems()) {
        for damping in [true, false] {
            for gammadot in [0.01, 0.0] {
                let eval = |kernel: Kernel| {
                    let mut s = base.clone();
                    s.state.bx.gammadot = gammadot;
                    s.kernel = kernel;
                    let opts = EvalOpts {
                        damping,
                        measure: false,
                    };
                    s.evaluate(opts).unwrap();
                    (bits(&s.state.force), s.nlist.bridge_next.clone(), s)
                };
                let (fa, ba, sa) = eval(vk);
                let (fb, bb, _) = eval(Kernel::Scalar);
                let what = format!(
                    "{name}, {}, damping {damping}, gammadot {gammadot}",
                    vk.name()
                );
                assert_eq!(fa, fb, "forces differ: {what}");
                assert_eq!(ba, bb, "bridge flags differ: {what}");
                // the comparison covers every branch of the law
                let nonzero = sa.state.force.iter().filter(|f| f.norm() > 0.0).count();
                assert!(
                    nonzero > sa.n() / 2,
                    "{what}: only {nonzero} particles feel a force"
                );
                if name == "wet" {
                    let kept = ba.iter().filter(|&&b| b).count();
                    assert!(kept > 100, "{what}: only {kept} bridges");
                }
            }
        }
    }
}

#[test]
fn trajectories_are_bitwise_identical_for_both_kernels() {
    note_if_scalar_only();
    let drive = Drive::Oscillatory {
        gamma_0: 2e-2,
        omega: 0.05,
        t0: 0.0,
    };
    for (name, base, vk) in with_each_vector_kernel(systems()) {
        for integ in [Integrator::Adams, Integrator::VelocityVerlet] {
            let run = |kernel: Kernel| {
                let mut s = base.clone();
                s.kernel = kernel;
                let mut builds = 0;
                for k in 0..300 {
                    // a measured step every 25 (the measured pass is always scalar)
                    s.step(integ, 0.005, &drive, k % 25 == 0).unwrap();
                    builds = s.nlist.builds;
                }
                (s, builds)
            };
            let (a, builds) = run(vk);
            let (b, _) = run(Kernel::Scalar);
            let what = format!("{name}, {}, {}", vk.name(), integ.name());
            assert_eq!(a.state.id, b.state.id, "{what}");
            assert_eq!(bits(&a.state.pos), bits(&b.state.pos), "positions: {what}");
            assert_eq!(bits(&a.state.vel), bits(&b.state.vel), "velocities: {what}");
            assert_eq!(a.bridges(), b.bridges(), "bridges: {what}");
            assert!(builds >= 2, "{what}: the run should cross list rebuilds");
        }
    }
}

#[test]
fn a_list_with_hundreds_of_entries_per_particle_gives_the_same_bits() {
    // skin 5: about 520 entries per particle, so many blocks of eight entries within one
    // particle and long per-particle sums
    note_if_scalar_only();
    let wet = ContactParams {
        gamma_s: 3e-3,
        v_b: 1e-6,
        ..Default::default()
    };
    let base = random_system(3000, 0.60, 5, wet, 5.0);
    for vk in vector_kernels() {
        let ((fa, ba), (fb, bb), sa) = both_kernels(&base, vk);
        let most = (0..sa.n())
            .map(|i| sa.nlist.start()[i + 1] - sa.nlist.start()[i])
            .max()
            .unwrap();
        assert!(most > 512, "largest entry count {most}");
        assert_eq!(fa, fb, "forces differ: {}", vk.name());
        assert_eq!(ba, bb, "bridge flags differ: {}", vk.name());
    }
}

#[test]
fn a_dilute_gas_with_entries_spread_over_many_particles_gives_the_same_bits() {
    // phi = 0.05, skin 0.5: most particles have no entry, so eight consecutive entries often
    // belong to particles more than eight apart, and the vector pass gathers `pos[i]`
    // instead of picking it from eight consecutive particles
    note_if_scalar_only();
    let wet = ContactParams {
        gamma_s: 3e-3,
        ..Default::default()
    };
    let base = random_system(3000, 0.05, 7, wet, 0.5);
    for vk in vector_kernels() {
        let ((fa, ba), (fb, bb), sa) = both_kernels(&base, vk);
        // both ways of loading `pos[i]` occur: spans of eight entries' owners within one
        // work item of 256 particles, below eight and beyond it
        let (start, owner) = (sa.nlist.start(), sa.nlist.owner());
        let (mut near, mut far) = (0, 0);
        for c in 0..sa.n().div_ceil(256) {
            let (e0, e1) = (
                start[c * 256] as usize,
                start[((c + 1) * 256).min(sa.n())] as usize,
            );
            for e in (e0..e1.saturating_sub(7)).step_by(8) {
                if owner[e + 7] - owner[e] < 8 {
                    near += 1;
                } else {
                    far += 1;
                }
            }
        }
        assert!(
            near > 0 && far > 0,
            "spans below eight: {near}, beyond: {far}"
        );
        let nonzero = sa.state.force.iter().filter(|f| f.norm() > 0.0).count();
        assert!(nonzero > 50, "only {nonzero} particles feel a force");
        assert_eq!(fa, fb, "forces differ: {}", vk.name());
        assert_eq!(ba, bb, "bridge flags differ: {}", vk.name());
    }
}

#[test]
fn the_sweep_gives_the_same_bits_as_the_two_pass_step_on_any_number_of_threads() {
    // unmeasured Adams steps run as one sweep over the chunks, each chunk's pass 2 and
    // update as soon as pass 1 is done for it and every chunk before it, by whichever
    // worker; measured steps run pass 1 over all chunks, then pass 2 with the update. The
    // same trajectory, bit for bit, on 1 to 5 threads (more than the cores, so that the
    // workers interleave in many ways), with either kernel, through rebuilds.
    let drive = Drive::Oscillatory {
        gamma_0: 2e-2,
        omega: 0.05,
        t0: 0.0,
    };
    let wet = ContactParams {
        gamma_s: 3e-3,
        ..Default::default()
    };
    let mut cases = systems();
    // twelve chunks of 256 particles, enough for one worker's sweep to keep pair forces in
    // a ring (`wetjam::engine::neighbor::Ring`), with far entries; and 79 chunks, enough for rings
    // on 2 workers
    cases.push((
        "wet, 3000 at phi = 0.62",
        random_system(3000, 0.62, 3, wet, 0.1),
    ));
    cases.push((
        "dry, 20000 at phi = 0.55",
        random_system(20000, 0.55, 5, ContactParams::default(), 0.1),
    ));
    for (name, base) in cases {
        let mut s = base.clone();
        s.ensure_neighbors().unwrap();
        let rings: Vec<usize> = [1, 2, 3, 5]
            .into_iter()
            .filter(|&t| s.nlist.ring(t).is_some_and(|r| r.far() > 0))
            .collect();
        let expected: &[usize] = match s.n() {
            3000 => &[1],
            20000 => &[1, 2],
            _ => &[],
        };
        assert!(
            expected.iter().all(|t| rings.contains(t)),
            "{name}: rings for {rings:?} workers"
        );
        for kernel in vector_kernels().into_iter().chain([Kernel::Scalar]) {
            let run = |threads: usize, measure: bool| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut s = base.clone();
                s.kernel = kernel;
                pool.install(|| {
                    for _ in 0..300 {
                        s.step(Integrator::Adams, 0.005, &drive, measure).unwrap();
                    }
                });
                s
            };
            let a = run(1, true);
            assert!(
                a.nlist.builds >= 3,
                "{name}: the run should cross list rebuilds"
            );
            for threads in [1, 2, 3, 5] {
                let b = run(threads, false);
                let what = format!("{name}, {}, {threads} threads", kernel.name());
                assert_eq!(a.nlist.builds, b.nlist.builds, "{what}");
                assert_eq!(a.state.id, b.state.id, "{what}");
                assert_eq!(bits(&a.state.pos), bits(&b.state.pos), "positions: {what}");
                assert_eq!(bits(&a.state.vel), bits(&b.state.vel), "velocities: {what}");
                assert_eq!(
                    bits(&a.state.history),
                    bits(&b.state.history),
                    "accelerations: {what}"
                );
                assert_eq!(a.bridges(), b.bridges(), "bridges: {what}");
            }
        }
    }
}
