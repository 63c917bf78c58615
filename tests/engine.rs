//! Engine tests: forces, stress and counts against an O(N^2) oracle; neighbour list
//! against brute force under shear; bridge history through rebuilds; determinism.

mod common;

use common::{le_image, oracle, sheared_wet_system};
use wetjam::engine::fire::{minimize, FireParams};
use wetjam::engine::parallel::halo::HaloSetting;
use wetjam::engine::parallel::handoff::Handoff;
use wetjam::engine::parallel::tune::Workers;
use wetjam::engine::simd::Pass;
use wetjam::prepare::random_state;
use wetjam::{BridgeSet, ContactParams, Drive, EvalOpts, Integrator, System, Vec3};

fn max_rel_force_error(sys: &System, expect_by_id: &[Vec3]) -> f64 {
    let scale = expect_by_id.iter().map(|f| f.norm()).fold(0.0, f64::max);
    (0..sys.n())
        .map(|i| (sys.state.force[i] - expect_by_id[sys.state.id[i] as usize]).norm())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn forces_stress_and_counts_match_the_oracle_at_nonzero_strain() {
    let mut sys = sheared_wet_system(400, 3);
    let p = sys.params;
    let before = sys.bridges();
    let o = oracle(&sys, &p, &before, true);
    assert!(
        o.cross_boundary_pairs > 20,
        "need pairs across the sheared boundary"
    );
    assert!(
        o.stretched_bridges > 20,
        "need stretched bridges: {}",
        o.stretched_bridges
    );
    assert!(o.n_minus > 0 && o.n_plus > 0);

    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE).unwrap();
    let err = max_rel_force_error(&sys, &o.force);
    assert!(err < 1e-12, "max relative force error {err:e}");
    let wscale = o.virial.iter().map(|w| w.abs()).fold(0.0, f64::max);
    for k in 0..6 {
        assert!(
            (m.virial[k] - o.virial[k]).abs() < 1e-12 * wscale,
            "virial[{k}] {} vs {}",
            m.virial[k],
            o.virial[k]
        );
    }
    assert_eq!(
        (m.n_con, m.n_plus, m.n_minus),
        (o.n_con, o.n_plus, o.n_minus)
    );
    assert_eq!(m.n_bridges as usize, o.bridges.len());
    assert_eq!(sys.bridges(), o.bridges);
    // Newton's third law
    let net = sys.net_force();
    assert!(
        net.norm() < 1e-13 * sys.max_force() * sys.n() as f64,
        "{net:?}"
    );
    // sigma_xy and P from the same virial
    let v = sys.state.bx.volume();
    assert!((m.sigma_xy(v) + o.virial[3] / v).abs() < 1e-12 * wscale / v);
    let p_oracle = (o.virial[0] + o.virial[1] + o.virial[2]) / (3.0 * v);
    assert!((m.pressure(v) - p_oracle).abs() < 1e-12 * p_oracle.abs());
}

#[test]
fn dry_forces_match_the_oracle() {
    let mut sys = sheared_wet_system(300, 5);
    let dry = ContactParams::default();
    sys.set_params(dry).unwrap();
    let o = oracle(&sys, &dry, &BridgeSet::default(), true);
    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE).unwrap();
    assert!(max_rel_force_error(&sys, &o.force) < 1e-12);
    assert_eq!(m.n_minus, 0);
    assert_eq!(m.n_bridges, 0);
    assert_eq!(m.n_con, o.n_con);
    assert!(sys.bridges().is_empty());
}

/// Every pair within the list cutoff, by brute force, is in the list with the right image.
fn check_list_against_brute_force(sys: &System) {
    let st = &sys.state;
    let nl = &sys.nlist;
    let bx = st.bx;
    let offs = nl.offsets(&bx);
    let rc = nl.cutoff - 1e-9;
    let range = sys.law.max_range();
    let mut checked = 0;
    for i in 0..st.len() {
        let listed: Vec<(usize, Vec3)> = (nl.start()[i] as usize..nl.start()[i + 1] as usize)
            .map(|e| {
                let j = nl.j()[e] as usize;
                (j, st.pos[i] - st.pos[j] - offs[nl.img()[e] as usize])
            })
            .collect();
        for j in i + 1..st.len() {
            let (r, _) = le_image(st.pos[i], st.pos[j], bx.l, bx.gamma);
            if r.norm() < range {
                // within interaction range now: must be listed with this displacement
                let hit = listed.iter().find(|(jj, _)| *jj == j);
                let (_, rl) = hit.unwrap_or_else(|| panic!("pair {i}-{j} at {} missing", r.norm()));
                assert!((rl - r).norm() < 1e-9, "wrong image for {i}-{j}");
                checked += 1;
            }
            let _ = rc;
        }
    }
    assert!(
        checked > st.len(),
        "too few interacting pairs checked: {checked}"
    );
}

#[test]
fn neighbour_list_matches_brute_force_after_rebuilds_under_shear() {
    let mut sys = sheared_wet_system(300, 11);
    let drive = Drive::Steady {
        rate: 0.02,
        gamma_start: 0.137,
        t0: sys.state.time,
    };
    let b0 = sys.nlist.builds;
    for _ in 0..10 {
        sys.run(Integrator::VelocityVerlet, 0.01, &drive, 200)
            .unwrap();
        check_list_against_brute_force(&sys);
    }
    assert!(
        sys.nlist.builds - b0 >= 5,
        "expected rebuilds: {}",
        sys.nlist.builds - b0
    );
    // the strain passed half a box shift: images re-referenced, list still right
    assert!(sys.state.bx.gamma > 0.5, "gamma {}", sys.state.bx.gamma);
}

#[test]
fn stretched_bridges_survive_a_forced_rebuild_and_resorting() {
    let mut sys = sheared_wet_system(400, 7);
    sys.evaluate_committed(EvalOpts::MD).unwrap();
    let bridges = sys.bridges();
    let f_before: Vec<(u32, Vec3)> = sys
        .state
        .id
        .iter()
        .copied()
        .zip(sys.state.force.iter().copied())
        .collect();
    // move every particle by a whole box in y: wrapping applies the Lees-Edwards shift
    let bx = sys.state.bx;
    for p in &mut sys.state.pos {
        p.y += bx.l;
        p.x += bx.gamma * bx.l;
    }
    sys.nlist.invalidate();
    sys.evaluate(EvalOpts::MD).unwrap();
    assert_eq!(
        sys.bridges(),
        bridges,
        "committed bridges survive the rebuild"
    );
    sys.commit_bridges();
    assert_eq!(
        sys.bridges(),
        bridges,
        "and are reproduced by the new evaluation"
    );
    let slot = sys.state.slots_by_id();
    let worst = f_before
        .iter()
        .map(|(id, f)| (sys.state.force[slot[*id as usize] as usize] - f).norm())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "force changed across the rebuild by {worst:e}"
    );
}

#[test]
fn bridge_history_tracks_an_id_keyed_oracle_through_rebuilds_and_boundary_crossings() {
    let mut sys = sheared_wet_system(200, 17);
    let p = sys.params;
    let drive = Drive::Steady {
        rate: 0.05,
        gamma_start: sys.state.bx.gamma,
        t0: sys.state.time,
    };
    let mut expect = sys.bridges();
    let b0 = sys.nlist.builds;
    let (mut formed, mut broken) = (0, 0);
    for _ in 0..400 {
        // the Adams step evaluates (and commits) at the configuration it starts from
        let next = oracle(&sys, &p, &expect, true).bridges;
        formed += next.difference(&expect).len();
        broken += expect.difference(&next).len();
        expect = next;
        sys.step(Integrator::Adams, 0.01, &drive, false).unwrap();
        assert_eq!(sys.bridges(), expect, "at step {}", sys.step);
    }
    assert!(
        sys.nlist.builds - b0 >= 5,
        "rebuilds: {}",
        sys.nlist.builds - b0
    );
    assert!(formed > 0 && broken > 0, "formed {formed} broken {broken}");
}

#[test]
fn bridge_set_round_trips_from_outside() {
    let mut sys = sheared_wet_system(300, 9);
    sys.evaluate_committed(EvalOpts::MD).unwrap();
    let bridges = sys.bridges();
    assert!(bridges.len() > 50);
    let mut other = sys.clone();
    other.set_bridges(BridgeSet::default());
    other.evaluate_committed(EvalOpts::MD).unwrap();
    // without history the stretched bridges are gone
    assert!(other.bridges().len() < bridges.len());
    other.set_bridges(bridges.clone());
    other.evaluate_committed(EvalOpts::MD).unwrap();
    assert_eq!(other.bridges(), bridges);
}

/// On one thread and on two, with each way of handing on what the other worker reads
/// (`wetjam::engine::parallel::handoff`; `auto` trying both, 8 sweeps each, then keeping one), without and
/// with a halo (`wetjam::engine::parallel::halo`; where there are rings for one), and with the tuner free
/// to run a sweep on one worker of the two or to choose a halo (`wetjam::engine::parallel::tune`): a wet
/// (or, not `wet`, dry) system of `n` spheres minimised from random placement (at most
/// `fire_iters` FIRE iterations), sheared for `steps` steps; with `far`, some pair forces
/// copied past the rings. (The same values are stored either way; that the streamed stores
/// are fenced before they are handed on is argued in `force::sweep`, not shown here: x86's
/// locked counts drain them anyway.)
fn bitwise_across_threads_and_handoffs(
    n: usize,
    fire_iters: u64,
    steps: u64,
    far: bool,
    wet: bool,
) {
    let base = {
        let st = random_state(n, 0.64, 21).unwrap();
        let mut sys = System::new(st, ContactParams::default(), 0.15).unwrap();
        let mut fp = FireParams::new(0.05, 1e-6);
        fp.max_iter = fire_iters;
        minimize(&mut sys, &fp).unwrap();
        if wet {
            sys.set_params(ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            })
            .unwrap();
        }
        sys
    };
    let drive = Drive::Oscillatory {
        gamma_0: 1e-2,
        omega: 0.05,
        t0: 0.0,
    };
    let run = |threads: usize, handoff: Handoff, workers: Workers, halo: HaloSetting| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut sys = base.clone();
        sys.handoff = handoff;
        sys.workers = workers;
        sys.halo = halo;
        let mut last = None;
        pool.install(|| {
            for k in 0..steps {
                last = sys
                    .step(Integrator::Adams, 0.005, &drive, k % 50 == 0)
                    .unwrap()
                    .or(last);
            }
        });
        (sys, last.unwrap())
    };
    let (a, ma) = run(1, Handoff::Cached, Workers::All, HaloSetting::Off);
    assert_eq!(ma.n_bridges > 0, wet);
    assert!(ma.n_con > 0);
    let (off, on) = (HaloSetting::Off, HaloSetting::On);
    let settings = [
        (Handoff::Cached, Workers::All, off),
        (Handoff::Streamed, Workers::All, off),
        (Handoff::Auto, Workers::All, off),
        (Handoff::Streamed, Workers::All, on),
        (Handoff::Cached, Workers::All, on),
        (Handoff::Auto, Workers::Auto, HaloSetting::Auto),
        (Handoff::Auto, Workers::Auto, on),
    ];
    // a halo where the pass is AVX2's and there are rings for it (at N = 1e4, where some
    // entries are copied past the rings, there are)
    let halo_here = |sys: &System| {
        let avx2 = sys.kernel.pass(n) == Pass::Avx2;
        assert!(
            !avx2 || !far || sys.halos.get(&sys.nlist, 2).is_some(),
            "N = {n}: no halo"
        );
        avx2 && sys.halos.get(&sys.nlist, 2).is_some()
    };
    for (h, w, halo) in settings {
        let (b, mb) = run(2, h, w, halo);
        let has_halo = halo_here(&b);
        let h = format!("{h}, {w}, {halo}");
        assert_eq!(a.state.id, b.state.id);
        assert!(a.state.pos == b.state.pos, "{h}: positions differ");
        assert!(a.state.vel == b.state.vel, "{h}: velocities differ");
        assert_eq!(ma, mb, "{h}");
        assert_eq!(a.bridges(), b.bridges(), "{h}");
        let copied = b.nlist.ring(2).map_or(0, |r| r.far());
        assert_eq!(
            copied > 0,
            far,
            "N = {n}: {copied} entries copied past the rings"
        );
        // the tuner tried each plan the settings allow
        let s = b.tuner.sweeps(2);
        let cached_on_two = s.all - s.streamed - s.single;
        match (w, halo) {
            // always a halo where one applies: never one worker then
            (Workers::Auto, HaloSetting::On) if has_halo => assert!(
                s.streamed > 0 && cached_on_two > 0 && s.single == 0 && s.halo == s.all,
                "{h}: {s:?}"
            ),
            (Workers::Auto, _) => assert!(
                s.streamed > 0
                    && s.single > 0
                    && cached_on_two > 0
                    && (s.halo > 0) == has_halo
                    && s.halo < s.all,
                "{h}: {s:?}"
            ),
            (Workers::All, HaloSetting::Off) if h.starts_with("auto") => assert!(
                s.streamed > 0 && cached_on_two > 0 && s.single == 0 && s.halo == 0,
                "{h}: {s:?}"
            ),
            (Workers::All, _) => assert_eq!(s.all, 0, "{h}"),
        }
    }
}

#[test]
fn results_are_bitwise_identical_for_one_and_two_threads() {
    bitwise_across_threads_and_handoffs(3000, 3000, 150, false, true);
}

/// As above, large enough for rings on two workers and entries copied past them; wet and
/// dry.
#[test]
fn results_are_bitwise_identical_for_one_and_two_threads_with_rings() {
    bitwise_across_threads_and_handoffs(10000, 300, 60, true, true);
    bitwise_across_threads_and_handoffs(10000, 300, 60, true, false);
}

#[test]
fn blow_up_is_reported_with_step_and_particle() {
    let mut sys = sheared_wet_system(200, 13);
    sys.set_params(ContactParams {
        xi_n: 0.0,
        gamma_s: 3e-2,
        v_b: 7.5e-11,
        ..Default::default()
    })
    .unwrap();
    // dt far beyond the bridge tail's stability limit (slope ~2e4): it must blow up
    let err = sys
        .run(Integrator::VelocityVerlet, 1.0, &Drive::Fixed, 5000)
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("at step") && msg.contains("particle id"),
        "{msg}"
    );
    assert!(matches!(
        err,
        wetjam::SimError::Unstable { .. } | wetjam::SimError::NonFinite { .. }
    ));
    // the same system at a stable dt runs on
    let mut ok = sheared_wet_system(200, 13);
    ok.run(Integrator::VelocityVerlet, 0.01, &Drive::Fixed, 200)
        .unwrap();
    let e = ok
        .run(Integrator::Adams, 0.0, &Drive::Fixed, 1)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter `dt` = 0: allowed range is dt > 0"
    );
}

#[test]
fn box_shorter_than_two_ranges_is_rejected() {
    let st = random_state(2, 0.5, 1).unwrap();
    let l = st.bx.l;
    assert!(l < 2.0);
    let e = System::new(st, ContactParams::default(), 0.1).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("invalid parameter `L` = {l}: allowed range is L > 2 x interaction range (largest diameter + d_c)")
    );
    let e = random_state(10, 1.0, 1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter `phi` = 1: allowed range is 0 < phi < 1"
    );
}

#[test]
#[should_panic(expected = "neighbour list built for other particles")]
fn force_loop_refuses_a_list_of_other_particles() {
    // the hot loops index positions by list entries without bounds checks; a list that
    // does not belong to the particles it is given must stop the evaluation, not read
    // out of bounds
    let mut sys = sheared_wet_system(300, 7);
    sys.evaluate_committed(EvalOpts::MD).unwrap();
    let keep = sys.n() / 2;
    let inp = wetjam::engine::force::Inputs {
        pos: &sys.state.pos[..keep],
        vel: &sys.state.vel[..keep],
        species: &sys.state.species[..keep],
        bx: sys.state.bx,
        nlist: &sys.nlist,
        kernel: wetjam::engine::simd::Kernel::Auto,
    };
    let mut force = vec![Vec3::zeros(); keep];
    let mut flags = vec![false; sys.nlist.entries()];
    let mut scratch = Vec::new();
    if let wetjam::Law::Wet(l) = sys.law {
        wetjam::engine::force::evaluate::<_, true, false, false>(
            &l,
            &inp,
            &mut force,
            &mut flags,
            &mut scratch,
        );
    }
    unreachable!("the law of sheared_wet_system is wet");
}

/// Pairs of the current neighbour list, by particle id.
fn listed_pairs(sys: &System) -> std::collections::HashSet<(u32, u32)> {
    let (nl, id) = (&sys.nlist, &sys.state.id);
    let mut set = std::collections::HashSet::new();
    for i in 0..sys.n() {
        for e in nl.start()[i] as usize..nl.start()[i + 1] as usize {
            let (a, b) = (id[i], id[nl.j()[e] as usize]);
            set.insert((a.min(b), a.max(b)));
        }
    }
    set
}

#[test]
fn a_move_beyond_the_skin_found_by_the_force_pass_rebuilds_and_repeats_it() {
    // pass 1 measures the displacements since the list's build on its way; when they
    // exceed the skin the list is rebuilt and the pass repeated within the same evaluation
    let mut sys = sheared_wet_system(300, 11);
    sys.evaluate_committed(EvalOpts::MD).unwrap();
    let skin = sys.nlist.skin;
    let shift = |sys: &mut System, amp: f64| {
        for (i, p) in sys.state.pos.iter_mut().enumerate() {
            let a = i as f64;
            let u = Vec3::new(a.sin(), (1.7 * a).cos(), (2.3 * a + 0.5).sin()).normalize();
            *p += u * amp;
        }
        sys.touch();
    };
    for (amp, rebuild) in [(0.2 * skin, false), (1.5 * skin, true)] {
        let old_pairs = listed_pairs(&sys);
        let builds = sys.nlist.builds;
        shift(&mut sys, amp);
        let (p, before) = (sys.params, sys.bridges());
        let o = oracle(&sys, &p, &before, true);
        sys.evaluate(EvalOpts::MD).unwrap();
        assert_eq!(sys.nlist.builds - builds, rebuild as u64, "move of {amp}");
        let err = max_rel_force_error(&sys, &o.force);
        assert!(
            err < 1e-12,
            "move of {amp}: max relative force error {err:e}"
        );
        if rebuild {
            // the old list would have missed interacting pairs
            let contacts = sys.contacts().unwrap();
            let id = &sys.state.id;
            let missed = contacts
                .iter()
                .filter(|c| {
                    let (a, b) = (id[c.i as usize], id[c.j as usize]);
                    !old_pairs.contains(&(a.min(b), a.max(b)))
                })
                .count();
            assert!(missed > 0, "the move must bring new pairs into range");
        }
        sys.commit_bridges();
    }
}

#[test]
fn particles_moved_between_steps_need_touch() {
    // an unmeasured Adams step checks the neighbour list against the displacements the
    // previous step left; particles moved since without `System::touch` are caught by
    // the step's own pass, never used with a stale list
    let mut sys = sheared_wet_system(400, 17);
    for _ in 0..5 {
        sys.step(Integrator::Adams, 0.005, &Drive::Fixed, false)
            .unwrap();
    }
    let jump = Vec3::new(sys.nlist.skin, 0.0, 0.0);

    let mut untold = sys.clone();
    untold.state.pos[7] += jump;
    let err = untold
        .step(Integrator::Adams, 0.005, &Drive::Fixed, false)
        .unwrap_err();
    assert!(err.to_string().contains("System::touch"), "{err}");

    let mut told = sys.clone();
    told.state.pos[7] += jump;
    told.touch();
    let builds = told.nlist.builds;
    told.step(Integrator::Adams, 0.005, &Drive::Fixed, false)
        .unwrap();
    assert_eq!(
        told.nlist.builds,
        builds + 1,
        "the list is rebuilt for the move"
    );
}
