"""The LAMMPS engine at N = 1e5 against the Rust engine (scenes/engine-demo.toml).

Reads up to three run folders of the same scene and writes validation/engine-demo/:
  --lammps   `wetjam run --engine lammps --np K` at the scene's N (1e5)
  --rust     `wetjam run` (the Rust engine) at the same N, the same seeds
  --spread   `wetjam run --set system.n=10000 --set system.seeds=[...]`: several seeds at a
             tenth of N, which give the sample-to-sample spread

For every (Gamma_s, phi) and observable the table gives the LAMMPS-engine value, the
mean and standard deviation over the seeds of the Rust engine at N / 10, and the verdict
(`compare`); a Rust-engine run at N, when given, starts from the same prepared state (the
preparation is wetjam's) and parts from the LAMMPS one only through the FIRE minimisers
(LAMMPS's FIRE 2.0 and wetjam's differ in details: validation/REPORT-full.md). Wall time
and memory come from the runs' units.csv, the LAMMPS logs (per-rank memory) and the
`/usr/bin/time -v` logs that scripts/engine-demo.sh writes.
"""
import argparse
import csv
import glob
import math
import os
import re
import statistics
import sys

OBS = [("P", "P"), ("Z", "Z"), ("Z_no_rattlers", "Z without rattlers"), ("G", "G"),
       ("B", "B (linear response)"), ("B_branch", "B (branch, φ dP/dφ)"), ("psi_plus", "Ψ+"),
       ("voronoi_var", "Var(V*)")]
K = 3.0  # agreement within K sample spreads


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def key(r):
    return (float(r["gamma_s"]), round(float(r["phi"]), 6))


def rows_by_state(run):
    """{(gamma_s, phi): [rows]} of a run folder: its summary.csv, or, for a run of which some
    units are still to run (`wetjam merge` refuses it), the finished units' per-state rows,
    which lack the columns computed along a whole branch (B, B_branch)."""
    if not run:
        return {}
    path = os.path.join(run, "summary.csv")
    files = [path] if os.path.exists(path) else sorted(
        glob.glob(os.path.join(run, "units", "*", "rows", "*.csv")))
    out = {}
    for f in files:
        for r in read(f):
            out.setdefault(key(r), []).append(r)
    return out


def value(r, col):
    x = r.get(col, "") if r else ""
    return float(x) if x not in ("", None) else float("nan")


def units(run):
    path = os.path.join(run, "units.csv") if run else ""
    return read(path) if path and os.path.exists(path) else []


def time_log(path):
    """(wall seconds, max RSS MiB) from a `/usr/bin/time -v` log, or (nan, nan)."""
    if not path or not os.path.exists(path):
        return float("nan"), float("nan")
    t = open(path).read()
    wall = rss = float("nan")
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", t)
    if m:
        parts = [float(x) for x in m.group(1).split(":")]
        wall = sum(p * 60 ** k for k, p in enumerate(reversed(parts)))
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", t)
    if m:
        rss = int(m.group(1)) / 1024
    return wall, rss


def lammps_memory(run):
    """{unit: largest 'Per MPI rank memory allocation' max (MiB) over its LAMMPS logs}."""
    out = {}
    for log in glob.glob(os.path.join(run, "units", "*", "lammps", "*", "log.lammps")):
        unit = log.split(os.sep)[-4]
        for m in re.finditer(r"Per MPI rank memory allocation \(min/avg/max\) = "
                             r"[\d.eE+-]+ \| [\d.eE+-]+ \| ([\d.eE+-]+) Mbytes", open(log).read()):
            out[unit] = max(out.get(unit, 0.0), float(m.group(1)))
    return out


def fmt(x):
    return "—" if x is None or x != x else f"{x:.4g}"


def compare(lmp, rust, spread, n_ratio):
    """One row per (Gamma_s, phi, observable) present in the LAMMPS run.

    The LAMMPS value x_L (one sample at N) against the mean m of the n seeds at N' = n_ratio N
    (standard deviation sd): the difference has the standard deviation
    sqrt(s_N^2 + sd^2 / n), s_N = sd sqrt(n_ratio) the spread expected at N of an observable
    that self-averages, and the row agrees when |x_L - m| is within K of it. With a Rust run
    at N as well, |x_L - x_R| against sqrt(2) s_N is printed beside it."""
    out = []
    for st in sorted(lmp):
        lv = lmp[st][0]
        rv = rust.get(st, [None])[0]
        sp = spread.get(st, [])
        for col, name in OBS:
            # "B" is the scene's b_method: compared here when that is the linear response
            # (with "branch" it repeats B_branch)
            if col == "B" and (lv or {}).get("b_method") != "linear":
                continue
            x_l = value(lv, col)
            x_r = value(rv, col)
            vals = [value(r, col) for r in sp]
            vals = [v for v in vals if v == v]
            mean = statistics.mean(vals) if vals else float("nan")
            sd = statistics.stdev(vals) if len(vals) >= 2 else float("nan")
            s_n = sd * math.sqrt(n_ratio)
            s_diff = math.sqrt(s_n ** 2 + sd ** 2 / len(vals)) if len(vals) >= 2 else float("nan")
            diff = x_l - mean
            if s_diff != s_diff or x_l != x_l:
                verdict = "not compared"
            elif s_diff == 0.0:
                verdict = "agree" if diff == 0.0 else "differ"
            else:
                verdict = "agree" if abs(diff) <= K * s_diff else "differ"
            same_n = abs(x_l - x_r) / (math.sqrt(2) * s_n) if rv and s_n > 0 else float("nan")
            out.append(dict(gamma_s=st[0], phi=st[1], observable=col, name=name, lammps=x_l,
                            spread_mean=mean, spread_sd=sd, spread_n=len(vals), scaled_sd=s_n,
                            diff=diff, diff_in_sd=abs(diff) / s_diff if s_diff > 0
                            else float("nan"),
                            rust=x_r, rust_diff_in_sd=same_n, verdict=verdict))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lammps", required=True, help="run folder of the LAMMPS engine at N")
    ap.add_argument("--rust", help="run folder of the Rust engine at N")
    ap.add_argument("--spread", help="run folder of several seeds at a smaller N")
    ap.add_argument("--time-dir", help="folder of the /usr/bin/time -v logs (*.time)")
    ap.add_argument("--coarse", nargs=2, metavar=("LAMMPS", "RUST"),
                    help="the same two runs at N measured with another shear.qs_strain: G "
                         "of both steps side by side")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "engine-demo"))
    a = ap.parse_args(argv)

    def scene_n(run):
        t = open(os.path.join(run, "scene.toml")).read()
        return int(re.search(r"^n = (\d+)", t, re.M).group(1))

    lmp, rust, spread = rows_by_state(a.lammps), rows_by_state(a.rust), rows_by_state(a.spread)
    if not lmp:
        sys.exit(f"engine_demo: no summary.csv rows in {a.lammps}")
    n = scene_n(a.lammps)
    n_sp = scene_n(a.spread) if a.spread else n
    rows = compare(lmp, rust, spread, n_sp / n)
    os.makedirs(a.out, exist_ok=True)
    tmp = os.path.join(a.out, "comparison.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(a.out, "comparison.csv"))

    engines = sorted({r["engine"] for v in lmp.values() for r in v})
    # the spread is the Rust engine's, or (to part the engines from the size) LAMMPS's own
    sp_engines = sorted({r["engine"] for v in spread.values() for r in v})
    sp_short = "Rust" if set(sp_engines) <= {"wetjam"} else "LAMMPS"
    sp_name = (f"the {sp_short} engine" if sp_short == "Rust"
               else f"the LAMMPS engine ({', '.join(sp_engines)})")
    seeds_sp = sorted({int(r["seed"]) for v in spread.values() for r in v})
    compared = [r for r in rows if r["verdict"] != "not compared"]
    agree = [r for r in compared if r["verdict"] == "agree"]
    md = [f"# The LAMMPS engine at N = {n:g}, against {sp_name if spread else 'the Rust engine'}\n",
          f"Generated by `validation/engine_demo.py` from `scripts/engine-demo.sh` "
          f"(scene `scenes/engine-demo.toml`; reduced units d = m = k_n = 1).\n",
          "## Runs\n",
          "Per unit: the compression (FIRE iterations and seconds, from `compression.csv`; on "
          "LAMMPS each step carries the run's share of the `mpirun` wall time) and the "
          "measurement of its states by wetjam (the sum of `run_seconds`); LAMMPS's own "
          "memory per rank from its log.\n",
          "| run | engine | N | unit | status | FIRE iterations | compression s | "
          "measurement s | LAMMPS memory per rank MiB |",
          "| --- | --- | ---: | --- | --- | ---: | ---: | ---: | ---: |"]
    mem = lammps_memory(a.lammps)
    for label, run, eng in (("lammps", a.lammps, ", ".join(engines)), ("rust", a.rust, "wetjam"),
                            ("spread", a.spread, ", ".join(sp_engines))):
        if not run:
            continue
        for u in units(run):
            name = f"gs{u['gamma_s']}_seed{u['seed']}"
            comp = os.path.join(run, "units", name, "compression.csv")
            cr = read(comp) if os.path.exists(comp) else []
            meas = [r for rs in rows_by_state(run).values() for r in rs
                    if r["gamma_s"] == u["gamma_s"] and r["seed"] == u["seed"]]
            it = sum(int(float(r["relax_steps"])) for r in cr)
            cs = sum(float(r["seconds"]) for r in cr)
            ms = sum(float(r["run_seconds"]) for r in meas)
            md.append(f"| `{os.path.basename(run.rstrip('/'))}` | {eng} | {scene_n(run):g} | "
                      f"Γs = {u['gamma_s']}, seed {u['seed']} | {u['status']} | "
                      f"{it if cr else '—'} | {fmt(cs) if cr else '—'} | "
                      f"{fmt(ms) if meas else '—'} | "
                      f"{fmt(mem.get(name)) if label == 'lammps' else '—'} |")
    md.append("")
    if a.time_dir:
        logs = sorted(glob.glob(os.path.join(a.time_dir, "*.time")))
        if logs:
            md.append("Processes (`/usr/bin/time -v`): " + "; ".join(
                f"`{os.path.basename(t)}` {fmt(time_log(t)[0])} s wall, peak RSS "
                f"{fmt(time_log(t)[1])} MiB" for t in logs) + ".\n")
    md.append("## Observables\n")
    md.append(f"{len(agree)} of {len(compared)} compared rows agree: the LAMMPS engine's value "
              f"at N = {n:g} (one sample) against the mean over the {len(seeds_sp)} seeds of "
              f"{sp_name} at N = {n_sp:g}, within {K:g} standard deviations of their "
              f"difference, sqrt(s² + sd²/{len(seeds_sp)}) with sd the spread over the seeds and "
              f"s = sd √({n_sp:g}/{n:g}) the spread expected at N = {n:g} of an observable that "
              f"self-averages. A Rust run at N = {n:g}, where present, starts from the same "
              f"prepared state as the LAMMPS one and parts from it through the minimisers; its "
              f"difference is given in units of √2 s.\n")
    md.append(f"| Γs | φ | observable | LAMMPS (N = {n:g}) | {sp_short}, N = {n_sp:g}: mean ± sd "
              f"({len(seeds_sp)} seeds) | \\|diff\\| / sd(diff) | verdict | Rust (N = {n:g}) | "
              f"\\|LAMMPS − Rust\\| / (√2 s) |")
    md.append("| --- | --- | --- | ---: | ---: | ---: | --- | ---: | ---: |")
    for r in rows:
        md.append(f"| {r['gamma_s']:g} | {r['phi']:.3f} | {r['name']} | {fmt(r['lammps'])} | "
                  f"{fmt(r['spread_mean'])} ± {fmt(r['spread_sd'])} | {fmt(r['diff_in_sd'])} | "
                  f"{r['verdict']} | {fmt(r['rust'])} | {fmt(r['rust_diff_in_sd'])} |")
    if a.coarse:
        def qs(run):
            t = open(os.path.join(run, "scene.toml")).read()
            return float(re.search(r"^qs_strain = (\S+)", t, re.M).group(1))
        cl, cr = rows_by_state(a.coarse[0]), rows_by_state(a.coarse[1])
        d_f, d_c = qs(a.lammps), qs(a.coarse[0])
        md += ["", f"### G by the quasi-static method at strain steps {d_c:g} and {d_f:g}\n",
               f"The same saved states of both engines at N = {n:g}, measured with `shear.qs_strain` "
               f"= {d_c:g} (the reproduction scene's) and {d_f:g}; `g_method` says whether the "
               f"asymmetry rule saw a rearrangement.\n",
               f"| Γs | φ | LAMMPS state, {d_c:g} | LAMMPS state, {d_f:g} | Rust state, {d_c:g} | "
               f"Rust state, {d_f:g} | LAMMPS / Rust − 1 at {d_c:g} | at {d_f:g} |",
               "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for st in sorted(lmp):
            g = [value(x.get(st, [None])[0], "G") for x in (cl, lmp, cr, rust)]
            ev = [x.get(st, [{}])[0].get("g_method", "") for x in (cl, lmp, cr, rust)]
            cells = [f"{fmt(v)}" + ("" if e == "quasistatic" else f" ({e})") for v, e in zip(g, ev)]
            md.append(f"| {st[0]:g} | {st[1]:.3f} | " + " | ".join(cells) +
                      f" | {100 * (g[0] / g[2] - 1):+.2f} % | {100 * (g[1] / g[3] - 1):+.2f} % |")
    missing = sorted({st[0] for st in spread} - {st[0] for st in lmp})
    if missing:
        md.append("")
        md.append("Not run on the LAMMPS engine at this N: Γs = "
                  + ", ".join(f"{g:g}" for g in missing) + " (see the notes below).")
    md.append("")
    text = "\n".join(md)
    notes = os.path.join(a.out, "NOTES.md")
    if os.path.exists(notes):
        text += "\n" + open(notes).read()
    tmp = os.path.join(a.out, "README.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(a.out, "README.md"))
    print(f"engine_demo: {len(agree)} of {len(compared)} rows agree; {a.out}/README.md")
    return 0 if len(agree) == len(compared) else 1


if __name__ == "__main__":
    sys.exit(main())
