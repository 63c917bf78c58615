"""branch_modulus.py: B = phi dP/dphi along the compression branch, on branches with known B."""

from __future__ import annotations

import math

import branch_modulus as bm


def write_run(root, gamma_s, seeds, pressure, phi_c, phis):
    """A run folder with one compression.csv per seed (P = pressure(phi, seed)) and phi_c.csv."""
    for seed in seeds:
        unit = root / "units" / f"gs{gamma_s}_seed{seed}"
        unit.mkdir(parents=True)
        lines = ["phi,P,Z,n_con,bridges,relaxation,relax_steps,T,seconds"]
        lines += [f"{p!r},{pressure(p, seed)!r},6,0,0,fire,1,0,0" for p in phis]
        (unit / "compression.csv").write_text("\n".join(lines) + "\n")
    (root / "phi_c.csv").write_text(f"gamma_s,seed,phi_c,phi_c_stable\n{gamma_s},mean,{phi_c},{phi_c}\n")


def test_linear_pressure_gives_phi_times_slope(tmp_path):
    # P = a (phi - phi_c) above phi_c, 0 below: B = a phi above phi_c + the window's reach
    a, pc = 0.5, 0.6
    phis = [0.55 + 1e-3 * k for k in range(100)]
    write_run(tmp_path, "0e0", [1, 2], lambda p, s: a * max(p - pc, 0.0), pc, phis)
    (phi_c, rows, low, high) = bm.analyse(str(tmp_path), below=0.005, above=0.03, window=3)[0.0]
    assert phi_c == pc
    inside = [r for r in rows if r[0] >= pc + 0.0025]
    assert inside, rows
    for p, b, se, n in inside:
        assert math.isclose(b, a * p, rel_tol=1e-9), (p, b)
        assert se < 1e-12 and n == 2
    # below phi_c - window reach, B = 0
    assert all(abs(r[1]) < 1e-12 for r in rows if r[0] <= pc - 0.0025)
    # monotonic above phi_c: the smallest B is at phi_c, no rise towards it
    assert high is None and math.isclose(low[0], pc, abs_tol=1e-9)


def test_a_rise_towards_phi_c_is_found(tmp_path):
    # P = sqrt(phi - phi_c) / 10 + (phi - phi_c)^2: B falls from phi_c, then rises again
    pc = 0.5
    phis = [0.45 + 1e-3 * k for k in range(120)]

    def pressure(p, seed):
        x = max(p - pc, 0.0)
        return 0.1 * math.sqrt(x) + 20.0 * x * x + 1e-7 * seed

    write_run(tmp_path, "3e-3", [1, 2, 3], pressure, pc, phis)
    (phi_c, rows, low, high) = bm.analyse(str(tmp_path), below=0.0, above=0.05, window=1)[0.003]
    assert high is not None and low is not None
    assert high[0] < low[0] and high[1] > 2.0 * low[1]
    # the minimum of B = phi (0.05 / sqrt(x) + 40 x) is near x = (0.05 / 80)^(2/3) = 0.0073
    assert abs((low[0] - pc) - 0.0073) < 0.002, low


def test_onset_chords_tell_a_linear_onset_from_a_steep_one():
    phis = [0.55 + 1e-3 * k for k in range(60)]
    pc = 0.5605  # between two compression steps, as a real onset is
    linear = [(p, 0.3 * max(p - pc, 0.0)) for p in phis]
    on, b_near, b_next = bm.onset_chords(linear, p_frac=1e-4, near=0.005, nxt=0.02)
    assert math.isclose(on, 0.561, abs_tol=1e-9)
    # P linear in phi - phi_c: each chord is phi times the slope, the ratio their phi's
    assert math.isclose(b_near, 0.3 * (on + 0.0025), rel_tol=1e-9)
    assert math.isclose(b_next, 0.3 * (on + 0.0125), rel_tol=1e-9)
    steep = [(p, 0.01 * math.sqrt(max(p - pc, 0.0))) for p in phis]
    on, b_near, b_next = bm.onset_chords(steep, p_frac=1e-4, near=0.005, nxt=0.02)
    assert b_near / b_next > 2.0
    # a branch whose P never becomes positive has no onset
    assert bm.onset_chords([(p, -1e-6) for p in phis]) is None
