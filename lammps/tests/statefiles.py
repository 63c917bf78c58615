"""Writing a state the way `wetjam export-lammps` does: a LAMMPS data file (atom_style
sphere, triclinic box with the Lees–Edwards strain as the xy tilt, lab-frame velocities)
and a bridges file (one `id_i id_j` line per bridged pair, i < j)."""
import math
import random


def fcc_state(cells, phi, tilt_strain, jitter, seed):
    """Perturbed fcc of unit spheres at packing fraction phi in a cube of side L."""
    n = 4 * cells ** 3
    L = (n * math.pi / (6.0 * phi)) ** (1.0 / 3.0)
    a = L / cells
    rng = random.Random(seed)
    basis = [(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]
    pos = []
    for i in range(cells):
        for j in range(cells):
            for k in range(cells):
                for b in basis:
                    p = [(i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a]
                    p = [(c + 0.25 * a + rng.uniform(-jitter, jitter)) % L for c in p]
                    pos.append(p)
    vel = [[rng.gauss(0, 1e-3) for _ in range(3)] for _ in pos]
    return dict(L=L, xy=tilt_strain * L, pos=pos, vel=vel, diam=[1.0] * n)


def separation(state, i, j):
    """s = r_ij - sigma_ij with the Lees–Edwards minimum image (tilted box)."""
    L, xy = state["L"], state["xy"]
    d = [state["pos"][i][c] - state["pos"][j][c] for c in range(3)]
    d[2] -= round(d[2] / L) * L
    ny = round(d[1] / L)
    d[1] -= ny * L
    d[0] -= ny * xy
    d[0] -= round(d[0] / L) * L
    r = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    return r - 0.5 * (state["diam"][i] + state["diam"][j])


def write_data(state, path):
    L, xy = state["L"], state["xy"]
    n = len(state["pos"])
    with open(path, "w") as fh:
        fh.write("wetjam state (test)\n\n")
        fh.write(f"{n} atoms\n1 atom types\n\n")
        fh.write(f"0 {L!r} xlo xhi\n0 {L!r} ylo yhi\n0 {L!r} zlo zhi\n")
        fh.write(f"{xy!r} 0 0 xy xz yz\n\n")
        fh.write("Atoms # sphere\n\n")
        dens = 6.0 / math.pi
        for k, (p, d) in enumerate(zip(state["pos"], state["diam"])):
            fh.write(f"{k + 1} 1 {d!r} {dens!r} {p[0]!r} {p[1]!r} {p[2]!r}\n")
        fh.write("\nVelocities\n\n")
        for k, v in enumerate(state["vel"]):
            fh.write(f"{k + 1} {v[0]!r} {v[1]!r} {v[2]!r} 0 0 0\n")


def write_bridges(pairs, path):
    with open(path, "w") as fh:
        fh.write("# bridges: LAMMPS atom ids, i < j\n")
        for i, j in sorted(pairs):
            fh.write(f"{i} {j}\n")
