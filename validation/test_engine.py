"""The LAMMPS engine (report section 7): `wetjam run --engine lammps --np 2` removes each
unit's overlaps on LAMMPS (lammps/inputs/prepare.lmp, from wetjam's random placement) and
compresses it there (lammps/inputs/compress.lmp through the scene's phi), imports each state,
measures its quasi-static G on LAMMPS too (lammps/inputs/quasistatic.lmp) and the rest with
wetjam's own code. On a tiny scene (N = 128, dry and wet, FIRE relaxation)
it must write the files a Rust run of the scene writes, with the engine recorded; every
state it saved must be the state LAMMPS reached (wetjam's evaluation of the imported state
against LAMMPS's own branch row at that phi); the G of every row must be the G wetjam's
quasi-static method measures on the same saved state; and a resumed run that adds a phi compresses
again on LAMMPS from the saved state below it.

The two engines follow different branches (their FIRE minimisers differ in details; see
validation/REPORT-full.md), so their values are not compared here; their distributions are
the full mode's."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import time

import numpy as np

import wj

SETS = ["system.n=128", "system.seeds=[1]", "contact.gamma_s=[0.0, 3e-3]",
        "protocol.phi_ini=0.45", "protocol.phi=[0.64, 0.68]", "protocol.dphi=5e-3",
        "observe.figures=false", "observe.configs=false", 'shear.g_method="quasistatic"']
RANKS = 2


def run(out, sets, *extra):
    args = ["run", wj.VALIDATION / "scene_ci.toml", "--out", out, "--quiet", *extra]
    for s in sets:
        args += ["--set", s]
    return wj.wetjam(*args)


def files(d):
    """Every file of a run folder but the LAMMPS engine's work folders."""
    return sorted(str(p.relative_to(d)) for p in d.rglob("*")
                  if p.is_file() and "lammps" not in p.relative_to(d).parts)


def atoms(data):
    """{id: (x, y, z)} of the Atoms section of a LAMMPS data file (atom_style sphere)."""
    lines = data.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms"))
    out = {}
    for ln in lines[start + 2:]:
        w = ln.split()
        if not w:
            break
        out[int(w[0])] = tuple(float(x) for x in w[4:7])
    return out


def summary(d):
    with open(d / "summary.csv") as fh:
        r = csv.DictReader(fh)
        return r.fieldnames, list(r)


def test_lammps_engine():
    d = wj.fresh_dir(wj.WORK / "engine")
    rust, lmp = d / "rust", d / "lammps"
    run(rust, SETS)
    run(lmp, SETS, "--engine", "lammps", "--np", RANKS)
    fr, fl = files(rust), files(lmp)
    wj.record("engine", "the files of the run folder, Rust engine vs LAMMPS engine", "the same",
              f"{len(fl)} / {len(fr)} files" + ("" if fl == fr else
                                                 f"; differ: {sorted(set(fl) ^ set(fr))}"),
              fl == fr, value=len(fl))
    (cr, rr), (cl, rl) = summary(rust), summary(lmp)
    keys = lambda rows: [(r["gamma_s"], r["phi"], r["seed"]) for r in rows]  # noqa: E731
    engines = sorted({r["engine"] for r in rl}), sorted({r["engine"] for r in rr})
    ok = cr == cl and keys(rr) == keys(rl) and engines == ([f"lammps-np{RANKS}"], ["wetjam"])
    wj.record("engine", "summary.csv: columns, states and the engine column", "the same, engine "
              f"lammps-np{RANKS} against wetjam", f"{len(rl)} / {len(rr)} rows, engines "
              f"{engines[0]} / {engines[1]}", ok)
    # the preparation ran on LAMMPS, and the compression started from its state
    prepared, same_start = 0, True
    for unit in sorted((lmp / "units").iterdir()):
        prep = unit / "lammps" / "preparation"
        line = next((ln for ln in (prep / "log.lammps").read_text().splitlines()
                     if ln.startswith("PREPARED ")), "")
        prepared += " converged 1 " in line
        same_start &= atoms(prep / "prepared.data") == atoms(
            unit / "lammps" / "from_preparation" / "start.data")
    wj.record("engine", "overlap removal on LAMMPS (prepare.lmp): units converged, and the "
              "compression's start is its state", "every unit; positions bit for bit",
              f"{prepared} of 2 units; positions " + ("equal" if same_start else "differ"),
              prepared == 2 and same_start)
    # every saved state is the state LAMMPS reached at that phi
    worst, counts_ok, n = 0.0, True, 0
    for unit in sorted((lmp / "states").iterdir()):
        work = lmp / "units" / unit.name / "lammps" / "from_preparation"
        branch = np.loadtxt(work / "lmp.csv", comments="#", ndmin=2)
        for state in sorted(unit.glob("*.state")):
            ev = wj.csv_rows(wj.wetjam("evaluate", state, "--threads", "1"))[0]
            row = branch[np.argmin(np.abs(branch[:, 0] - float(ev["phi"])))]
            worst = max(worst, abs(float(ev["P"]) - row[1]) / abs(row[1]))
            counts_ok &= int(ev["n_con"]) == int(row[4]) and int(ev["bridges"]) == int(row[3])
            n += 1
    wj.record("engine", f"the {n} saved states against LAMMPS's branch rows: P, n_con, bridges",
              "P to 1e-9 (printed with 10 digits), counts equal",
              f"P {wj.e(worst)}, counts " + ("equal" if counts_ok else "differ"),
              worst <= 1e-9 and counts_ok and n == 4, value=worst)
    # the G of each row, measured by quasistatic.lmp, against wetjam's quasi-static method on
    # the same saved state (the FIRE minimisers differ in details: to 1e-4, as section 3c).
    # The scale of that 1e-4 is the state's |G|, but not below the median |G| of the rows: a
    # packing of N = 128 can be unstable to shear at finite pressure (G < 0 with a positive
    # definite Hessian; Dagois-Bohy et al., PRL 109, 095703 (2012)), and a G near 0 has no
    # relative scale of its own (one such state, on a branch that started an ulp away from
    # this one: dry, phi = 0.68, G = -7.6e-4 against 0.03-0.14 for the others, its two
    # one-sided slopes 5e-6 apart, the two codes' G 1.1e-7 apart)
    g_rows = {(float(r["gamma_s"]), round(float(r["phi"]), 6)): float(r["G"]) for r in rl}
    pairs, lammps_qs = [], 0
    for unit in sorted((lmp / "states").iterdir()):
        gs = float(unit.name.removeprefix("gs").split("_seed")[0])
        for state in sorted(unit.glob("*.state")):
            phi = round(float(state.stem.removeprefix("phi")), 6)
            g = float(wj.csv_rows(wj.wetjam("shear", state, "--method", "quasistatic",
                                            "--threads", "1"))[0]["G"])
            pairs.append((g_rows[(gs, phi)], g))
        lammps_qs += len(list((lmp / "units" / unit.name / "lammps").glob("qs_*/log.lammps")))
    n_g = len(pairs)
    g_scale = float(np.median([abs(g) for _, g in pairs]))
    worst_g = max(abs(lg - g) / max(abs(g), g_scale) for lg, g in pairs)
    soft = sum(abs(g) < 0.1 * g_scale for _, g in pairs)
    ok_g = worst_g <= 1e-4 and n_g == 4 and lammps_qs == n_g
    wj.record("engine", f"G of the {n_g} rows (quasistatic.lmp, {lammps_qs} LAMMPS runs) vs "
              "wetjam's quasi-static G of the same saved states", "difference <= 1e-4 of "
              "max(|G|, median |G| of the rows)", f"{wj.e(worst_g)} ({soft} of {n_g} rows with "
              f"|G| below 0.1 of the median {g_scale:.3g})", ok_g, value=worst_g)
    # resume with an added phi: compressed again on LAMMPS from the saved state below it
    run(lmp, SETS[:4] + ["protocol.phi=[0.64, 0.66, 0.68]"] + SETS[5:], "--engine", "lammps",
        "--np", RANKS, "--resume")
    _, rl2 = summary(lmp)
    refined = sorted((lmp / "units").glob("*/lammps/refine_*"))
    ok = len(rl2) == 6 and len(refined) == 2 and {r["engine"] for r in rl2} == {f"lammps-np{RANKS}"}
    wj.record("engine", "--resume adding phi = 0.66: compressed again on LAMMPS from 0.64",
              "6 rows, 2 refinements on LAMMPS", f"{len(rl2)} rows, {len(refined)} refinements",
              ok)
    assert fl == fr and ok and worst <= 1e-9 and counts_ok and ok_g
    assert prepared == 2 and same_start


def test_lammps_engine_preparation_options():
    """`--prepare wetjam` keeps the overlap removal in wetjam, and the engine column says so.
    (What overlap a LAMMPS preparation may leave is judged by wetjam's rule,
    `prepare::check_removed`, tested in src/protocol/prepare.rs.)"""
    d = wj.fresh_dir(wj.WORK / "engine-prepare")
    one = [s for s in SETS if not s.startswith("contact.gamma_s")] + ["contact.gamma_s=[3e-3]"]
    run(d / "by-wetjam", one, "--engine", "lammps", "--np", RANKS, "--prepare", "wetjam")
    _, rows = summary(d / "by-wetjam")
    engines = {r["engine"] for r in rows}
    no_prep = not list((d / "by-wetjam" / "units").glob("*/lammps/preparation"))
    ok_w = engines == {f"lammps-np{RANKS}-prepared-by-wetjam"} and no_prep
    wj.record("engine", "--prepare wetjam: the overlap removal in wetjam, and recorded",
              f"engine lammps-np{RANKS}-prepared-by-wetjam, no LAMMPS preparation",
              f"engine {sorted(engines)}, LAMMPS preparation " + ("none" if no_prep else "run"),
              ok_w)
    assert ok_w


# a dry unit above its phi_c, whose FIRE steps need more than K iterations each: several
# chunks per step (the dry branch of N = 128 from 0.59: 5-40 thousand iterations a step)
CHUNK_SETS = ["system.n=128", "system.seeds=[1]", "contact.gamma_s=[0.0]",
              "protocol.phi_ini=0.59", "protocol.phi=[0.64, 0.66]", "protocol.dphi=5e-3",
              "observe.figures=false", "observe.configs=false", "observe.voronoi=false",
              "observe.gr=false"]
CHUNK = 3000


def _descendants(pid):
    """Every process below `pid` (from /proc's parent ids)."""
    children = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _run_until(out, stop, *extra, chunk=CHUNK):
    """Start `wetjam run` on CHUNK_SETS (with `--checkpoint-every chunk`, unless None) and
    kill its whole process group (wetjam, mpirun, the ranks) as soon as `stop()` holds;
    returns whether it was killed before the end."""
    args = [str(wj.wetjam_bin()), "run", str(wj.VALIDATION / "scene_ci.toml"), "--out",
            str(out), "--quiet", "--engine", "lammps", "--np", str(RANKS), *extra]
    if chunk is not None:
        args += ["--checkpoint-every", str(chunk)]
    for s in CHUNK_SETS:
        args += ["--set", s]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.Popen(args, env=env, start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    while p.poll() is None:
        if stop():
            # the ranks run in process groups of their own: kill the whole tree, as a batch
            # system ends a job, lest they go on writing to the work folder
            tree = _descendants(p.pid)
            os.killpg(p.pid, signal.SIGKILL)
            for pid in tree:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            p.wait()
            return True
        time.sleep(0.05)
    assert p.returncode == 0, p.stderr.read().decode()[-3000:]
    return False


def _chunk_rows(path):
    if not path.exists():
        return []
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _without(rows, *cols):
    return [{k: v for k, v in r.items() if k not in cols} for r in rows]


def test_lammps_engine_checkpoints():
    """`--checkpoint-every K`: each FIRE compression step on LAMMPS is a chain of chunks of at
    most K iterations (lammps/inputs/fire_chunk.lmp), each from the checkpoint the one
    before wrote. A run killed in the middle of a step, and one killed after its first
    target was saved (it then resumes from that state, in a new work folder), must end
    with the very files of a run that was not killed: states, branch and rows byte for
    byte but for their wall times. The engine column records K."""
    d = wj.fresh_dir(wj.WORK / "engine-checkpoints")
    unit = "gs0e0_seed1"
    assert not _run_until(d / "whole", lambda: False)
    log = d / "whole" / "units" / unit / "lammps" / "from_preparation" / "chunks.csv"
    chunks = _chunk_rows(log)
    steps = {r["step"] for r in chunks}
    chained = len(chunks) > len(steps) > 0 and all(r["limit"] == str(CHUNK) for r in chunks
                                                   if r["rescale"] == "true")
    wj.record("engine", f"--checkpoint-every {CHUNK}: FIRE steps as chains of chunks",
              "more chunks than steps", f"{len(chunks)} chunks for {len(steps)} steps", chained)

    mid = d / "killed-mid-step"
    mid_log = mid / "units" / unit / "lammps" / "from_preparation" / "chunks.csv"
    killed_mid = _run_until(mid, lambda: any(r["rescale"] == "false"
                                             for r in _chunk_rows(mid_log)))
    at_kill = len(_chunk_rows(mid_log))
    assert not _run_until(mid, lambda: False, "--resume")

    after = d / "killed-after-target"
    first = after / "states" / unit / "phi0.64000.state"
    killed_after = _run_until(after, lambda: first.exists())
    assert not _run_until(after, lambda: False, "--resume")
    new_folder = (after / "units" / unit / "lammps" / "from_phi0.64000").is_dir()

    def same(a, b):
        diffs = []
        for f in sorted((a / "states").rglob("*.state")):
            g = b / f.relative_to(a)
            if not g.exists() or f.read_bytes() != g.read_bytes():
                diffs.append(str(f.relative_to(a)))
        for name in [f"units/{unit}/compression.csv"]:
            if _without(_chunk_rows(a / name), "seconds") != \
                    _without(_chunk_rows(b / name), "seconds"):
                diffs.append(name)
        if _without(summary(a)[1], "run_seconds") != _without(summary(b)[1], "run_seconds"):
            diffs.append("summary.csv")
        return diffs

    d_mid, d_after = same(d / "whole", mid), same(d / "whole", after)
    resumed_log = _chunk_rows(mid_log)
    replayed = _without(resumed_log[:at_kill], "seconds") == \
        _without(chunks[:at_kill], "seconds")
    engines = {r["engine"] for r in summary(d / "whole")[1]}
    ok_mid = killed_mid and not d_mid and replayed
    ok_after = killed_after and new_folder and not d_after
    ok_engine = engines == {f"lammps-np{RANKS}-checkpoint-every-{CHUNK}"}
    wj.record("engine", "killed in the middle of a step, resumed from its last chunk",
              "states, branch, summary identical to the run not killed",
              f"killed after {at_kill} chunks; differing: {d_mid or 'none'}", ok_mid)
    wj.record("engine", "killed after the first target, resumed from its saved state",
              "states, branch, summary identical to the run not killed",
              f"new work folder {new_folder}; differing: {d_after or 'none'}", ok_after)
    wj.record("engine", "the engine column records the chunk size",
              f"lammps-np{RANKS}-checkpoint-every-{CHUNK}", ", ".join(sorted(engines)),
              ok_engine)
    assert chained and ok_mid and ok_after and ok_engine


def test_lammps_engine_recovers_killed_compression():
    """Without chunks, one `compress.lmp` run makes a unit's whole compression, and its
    states are imported when it ends. A run killed after LAMMPS wrote its first target
    (`lmp_t0.64.data`, `.bridges`) but before wetjam saved it must, resumed, recover that
    state from the work folder without running LAMMPS there again: the very state and
    branch rows of the run that was not killed (but for wall times). It then goes on from
    that state in a new work folder, as a run resumed from a saved state does."""
    d = wj.fresh_dir(wj.WORK / "engine-recover")
    unit = "gs0e0_seed1"
    assert not _run_until(d / "whole", lambda: False, chunk=None)
    k = d / "killed"
    work = k / "units" / unit / "lammps" / "from_preparation"
    first = work / "lmp_t0.64.bridges"
    saved = k / "states" / unit / "phi0.64000.state"
    killed = _run_until(k, lambda: first.exists() and first.read_text().endswith("\n"),
                        chunk=None)
    unsaved = killed and not saved.exists()
    # LAMMPS run again in that folder would export its start anew and write the second
    # target there (the ranks may still write to its log for a moment after the kill)
    started = (work / "start.data").stat().st_mtime_ns if killed else None
    assert not _run_until(k, lambda: False, "--resume", chunk=None)
    untouched = (work / "start.data").stat().st_mtime_ns == started and \
        not (work / "lmp_t0.66.data").exists()
    new_folder = (k / "units" / unit / "lammps" / "from_phi0.64000").is_dir()
    whole_state = d / "whole" / "states" / unit / "phi0.64000.state"
    same_state = saved.exists() and saved.read_bytes() == whole_state.read_bytes()
    branch = f"units/{unit}/compression.csv"

    def upto(rows, phi):
        return [r for r in _without(rows, "seconds") if float(r["phi"]) <= phi * (1 + 1e-9)]
    a, b = _chunk_rows(d / "whole" / branch), _chunk_rows(k / branch)
    same_rows = len(upto(a, 0.64)) > 0 and upto(a, 0.64) == upto(b, 0.64)
    # past the recovered state the resumed run starts LAMMPS again from the state as saved,
    # the uninterrupted one went on in memory: the same state to round-off, other summation
    # orders from there, so the later states are not compared byte for byte
    p_whole = {r["phi"]: float(r["P"]) for r in summary(d / "whole")[1]}
    p_killed = {r["phi"]: float(r["P"]) for r in summary(k)[1]}
    complete = sorted(p_whole) == sorted(p_killed)
    later = ", ".join(f"phi {phi}: P {p_killed[phi]:.6g} against {p_whole[phi]:.6g}"
                      for phi in sorted(p_whole) if phi in p_killed)
    ok = unsaved and untouched and new_folder and same_state and same_rows and complete
    wj.record("engine", "killed after LAMMPS wrote its first target, before wetjam saved it",
              "resumed: that state recovered from the work folder without running LAMMPS "
              "there again; state and branch rows identical to the run not killed",
              f"killed before the save {unsaved}; work folder untouched {untouched}; state "
              f"identical {same_state}; rows identical {same_rows}; then in a new folder "
              f"{new_folder}; {later}", ok)
    assert ok
