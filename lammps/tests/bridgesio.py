"""Reading the bridges files and LAMMPS dumps used by the tests."""
import os

# OpenMPI refuses to start as root unless told; the tests run as root in CI
os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")


def read_bridges(path):
    pairs = []
    with open(path) as fh:
        for line in fh:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            pairs.append((int(t[0]), int(t[1])))
    return pairs


def read_dump(path):
    """Last snapshot of a text dump: {id: [floats]} and the column names."""
    lines = open(path).read().splitlines()
    starts = [k for k, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    block = lines[starts[-1]:]
    natoms = int(block[3])
    k = next(k for k, l in enumerate(block) if l.startswith("ITEM: ATOMS"))
    cols = block[k].split()[2:]
    rows = {}
    for l in block[k + 1:k + 1 + natoms]:
        t = l.split()
        rows[int(t[0])] = [float(v) for v in t[1:]]
    return rows, cols[1:]
