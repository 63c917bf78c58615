"""Helpers of the validation harness: paths, the two codes, file formats, results.

Everything here is plain file handling; the physics is in the Rust code (`wetjam`) and in
the LAMMPS pair style (`build/lammps/wetlmp`), which the harness runs as programs.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
VALIDATION = ROOT / "validation"
WORK = Path(os.environ.get("WETJAM_VALIDATION_WORK", VALIDATION / "work"))
RESULTS = WORK / "results"
LAMMPS_INPUTS = ROOT / "lammps" / "inputs"
OWN_INPUTS = VALIDATION / "lammps"


def write_text_atomic(path, text: str) -> None:
    """Write `text` to `path` through a temporary file and a rename, so that a reader never
    sees a half-written file and an interrupted write leaves the old one."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as f:
        f.write(text)
    os.replace(tmp, path)


def wetjam_bin() -> Path:
    return Path(os.environ.get("WETJAM", ROOT / "target" / "release" / "wetjam"))


def wetlmp_bin() -> Path:
    return Path(os.environ.get("WETLMP", ROOT / "build" / "lammps" / "wetlmp"))


def run(cmd, cwd=None, capture=True) -> str:
    """Run a program; raise with its output when it fails."""
    cmd = [str(c) for c in cmd]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(
            f"command failed ({p.returncode}): {' '.join(cmd)}\n--- stdout\n{p.stdout[-4000:]}"
            f"\n--- stderr\n{p.stderr[-4000:]}"
        )
    return p.stdout


def wetjam(*args) -> str:
    return run([wetjam_bin(), *args])


def lammps(inp: Path, cwd: Path, ranks: int = 1, **var) -> str:
    """Run `wetlmp -in inp` with `-var k v` for every keyword: serially, or on `ranks` MPI
    ranks (`mpirun -np ranks`)."""
    cmd = [wetlmp_bin(), "-in", inp, "-log", "log.lammps", "-screen", "none",
           "-var", "wetjam_inputs", LAMMPS_INPUTS]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd
    for k, v in var.items():
        cmd += ["-var", k, v]
    return run(cmd, cwd=cwd)


def csv_rows(text: str) -> list[dict]:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    head = lines[0].split(",")
    return [dict(zip(head, ln.split(","))) for ln in lines[1:]]


STRESS = ("P", "sxx", "syy", "szz", "sxy")
COUNTS = ("n_con", "n_plus", "n_minus", "bridges")


def read_csv(path) -> list[dict]:
    """The rows of a CSV file with a header, as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def evaluate_pair(a, b) -> tuple[float, bool, list[dict]]:
    """`wetjam evaluate` of two state files (one thread): the largest difference of the
    stress components relative to a's P, whether the contact and bridge counts are equal,
    and the two rows (a's, b's). The check of a state imported from LAMMPS against the one
    it should be."""
    ev = [csv_rows(wetjam("evaluate", p, "--threads", "1"))[0] for p in (a, b)]
    rel = max(abs(float(ev[1][q]) - float(ev[0][q])) for q in STRESS) / abs(float(ev[0]["P"]))
    return rel, all(ev[0][q] == ev[1][q] for q in COUNTS), ev


# ---------------------------------------------------------------------------------------
# wetjam state files (src/io/state_file.rs)


@dataclass
class State:
    header: list[tuple[str, str]]  # (key, rest of line) in file order up to `atoms`
    species: list[tuple[str, str]]
    contact: str
    ids: np.ndarray  # int
    spc: np.ndarray  # int
    pos: np.ndarray  # (n, 3)
    vel: np.ndarray  # peculiar
    acc: np.ndarray
    bridges: set = field(default_factory=set)  # 0-based (i, j), i < j

    def get(self, key: str) -> str:
        return dict(self.header)[key]

    def set(self, key: str, value: str) -> None:
        self.header = [(k, value if k == key else v) for k, v in self.header]

    @property
    def n(self) -> int:
        return len(self.ids)

    @property
    def L(self) -> float:
        return float(self.get("box_l"))

    @property
    def gamma(self) -> float:
        return float(self.get("gamma"))

    @property
    def contact_params(self) -> dict:
        f = self.contact.split()
        return dict(k_n=float(f[0]), xi_n=float(f[1]), gamma_s=float(f[2]), theta=float(f[3]),
                    v_b=float(f[4]), d_c=None if f[5] == "none" else float(f[5]), convention=f[6])

    def sorted_by_id(self) -> "State":
        o = np.argsort(self.ids)
        return State(self.header, self.species, self.contact, self.ids[o], self.spc[o],
                     self.pos[o], self.vel[o], self.acc[o], set(self.bridges))


def fmt(x: float) -> str:
    return repr(float(x))


def read_state(path: Path) -> State:
    lines = Path(path).read_text().splitlines()
    body = []
    for ln in lines:
        b = ln.split("#", 1)[0].strip()
        if b:
            body.append(b)
    k = 0
    header = []
    while not body[k].startswith("species"):
        key, _, rest = body[k].partition(" ")
        header.append((key, rest.strip()))
        k += 1
    nsp = int(body[k].split()[1])
    k += 1
    species = []
    for _ in range(nsp):
        a, b = body[k].split()
        species.append((a, b))
        k += 1
    assert body[k].startswith("contact")
    contact = body[k].partition(" ")[2]
    k += 1
    assert body[k] == "atoms"
    k += 1
    n = int(dict(header)["n"])
    tab = np.array([body[k + i].split() for i in range(n)], dtype=float)
    k += n
    assert body[k].startswith("bridges")
    nb = int(body[k].split()[1])
    k += 1
    bridges = set()
    for i in range(nb):
        a, b = map(int, body[k + i].split())
        bridges.add((min(a, b), max(a, b)))
    header.append(("species", str(nsp)))
    return State(header, species, contact, tab[:, 0].astype(int), tab[:, 1].astype(int),
                 tab[:, 2:5].copy(), tab[:, 5:8].copy(), tab[:, 8:11].copy(), bridges)


def write_state(st: State, path: Path) -> None:
    out = ["# wetjam state (reduced units d = m = k_n = 1)"]
    for k, v in st.header:
        if k == "species":
            continue
        out.append(f"{k} {v}")
    out.append(f"species {len(st.species)}")
    out += [f"{a} {b}" for a, b in st.species]
    out.append(f"contact {st.contact}")
    out.append("atoms")
    for i in range(st.n):
        vals = [*st.pos[i], *st.vel[i], *st.acc[i]]
        out.append(f"{st.ids[i]} {st.spc[i]} " + " ".join(fmt(x) for x in vals))
    out.append(f"bridges {len(st.bridges)}")
    out += [f"{a} {b}" for a, b in sorted(st.bridges)]
    Path(path).write_text("\n".join(out) + "\n")


# ---------------------------------------------------------------------------------------
# the contact law in float64 (SPEC §2), for the independent neighbour query


def law_constants(cp: dict, d=1.0) -> dict:
    """f0, d_c and sqrt(ell / V_b) of SPEC §2 for pairs of `d = 2 R*` (the diameter of a
    monodisperse pair; 2 d_i d_j / (d_i + d_j) in general; a float or an array)."""
    ell = np.asarray(d, float) * (1.0 if cp["convention"] == "paper" else 0.5)
    f0 = 2.0 * math.pi * cp["gamma_s"] * ell * math.cos(cp["theta"])
    d_c = cp["d_c"] if cp["d_c"] is not None else (1.0 + cp["theta"] / 2.0) * cp["v_b"] ** (1 / 3)
    return dict(f0=f0, d_c=d_c, sq=np.sqrt(ell / cp["v_b"]) if cp["v_b"] > 0 else 0.0 * ell)


def static_force(delta: np.ndarray, bridged: np.ndarray, cp: dict, d=1.0) -> np.ndarray:
    """Scalar static force F_s of SPEC §2 for overlaps `delta` and old bridge flags (pairs
    of `d = 2 R*`, as law_constants)."""
    c = law_constants(cp, d)
    k_n = cp["k_n"]
    if cp["gamma_s"] == 0.0:
        return np.where(delta >= 0.0, k_n * delta, 0.0)
    s = -delta
    sh = s * c["sq"]
    tail = -c["f0"] / (1.0 + 1.05 * sh + 2.5 * sh * sh)
    return np.where(delta >= 0.0, k_n * delta - c["f0"],
                    np.where(bridged & (s <= c["d_c"]), tail, 0.0))


# ---------------------------------------------------------------------------------------
# LAMMPS files


def read_dump(path: Path) -> dict:
    """Last frame of a LAMMPS text dump: box bounds, columns by name (sorted by id)."""
    lines = Path(path).read_text().splitlines()
    k = max(i for i, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP"))
    n = int(lines[k + 3])
    bounds = [list(map(float, lines[k + 5 + i].split())) for i in range(3)]
    cols = lines[k + 8].split()[2:]
    tab = np.array([lines[k + 9 + i].split() for i in range(n)], dtype=float)
    tab = tab[np.argsort(tab[:, cols.index("id")])]
    out = {c: tab[:, j] for j, c in enumerate(cols)}
    out["bounds"] = bounds
    out["step"] = int(lines[k + 1])
    return out


def read_bridges(path: Path, one_based=True) -> set:
    s = set()
    for ln in Path(path).read_text().splitlines():
        ln = ln.split("#", 1)[0].strip()
        if not ln:
            continue
        a, b = map(int, ln.split()[:2])
        if one_based:
            a, b = a - 1, b - 1
        s.add((min(a, b), max(a, b)))
    return s


# ---------------------------------------------------------------------------------------
# results: one JSON file per comparison, read by report.py


def record(group: str, name: str, tolerance: str, reached: str, passed: bool, *,
           uncounted: str = "", **extra) -> None:
    """Store one comparison row (`group` is a table of the report).

    `uncounted`: why the row, shown in the report, is not counted as a comparison that
    passed (e.g. "zero = zero": both codes give 0 bridges to a dry state, which tests
    nothing). A failing uncounted row still fails the harness."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in f"{group}__{name}")
    row = dict(group=group, name=name, tolerance=tolerance, reached=reached,
               passed=bool(passed), uncounted=uncounted, time=time.time(), **extra)
    (RESULTS / f"{safe}.json").write_text(json.dumps(row, indent=1, default=float))


ZERO = "zero = zero"


def zero_if(*values) -> str:
    """`uncounted` for a row comparing counts or sets: "zero = zero" when all are empty."""
    return ZERO if all((len(v) if hasattr(v, "__len__") else v) == 0 for v in values) else ""


def require(group: str, name: str, value, minimum, what: str) -> bool:
    """A precondition of the comparisons of `group`: the case must exercise what they claim
    to test (`value >= minimum`, e.g. at least 20 stretched bridges). Recorded in the
    report's preconditions table; a missing one fails the harness. Returns whether it holds."""
    ok = value >= minimum
    record("preconditions", f"{group}: {name}", f">= {minimum}", str(value), ok, of=group,
           what=what)
    return bool(ok)


def rel_max(a: np.ndarray, b: np.ndarray, scale: float | None = None) -> float:
    """max |a - b| / scale, scale = max |b| by default (0 when both vanish)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    s = scale if scale is not None else float(np.max(np.abs(b))) if b.size else 0.0
    d = float(np.max(np.abs(a - b))) if a.size else 0.0
    return 0.0 if d == 0.0 else d / s if s > 0 else math.inf


def e(x: float) -> str:
    return f"{x:.2e}"


def fresh_dir(p: Path) -> Path:
    shutil.rmtree(p, ignore_errors=True)
    p.mkdir(parents=True)
    return p
