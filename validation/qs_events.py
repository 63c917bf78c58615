#!/usr/bin/env python3
"""Rearrangements inside the quasi-static shear steps of a run, and what they do to the
paper's claims.

The quasi-static G of a state is the central difference (sigma(+d) - sigma(-d)) / (2 d) of
two strained copies, each relaxed with FIRE (src/protocol/quasistatic.rs). When one strain
step carries the state over a barrier, that side's stress drops and the central difference
measures the drop, not the modulus: G can come out negative in a state that is a stable
minimum. This script measures every jammed state of a finished run again with
`wetjam shear --method quasistatic` (the same FIRE settings, the same result bit for bit),
which also prints the one-sided slopes G_- = (sigma_0 - sigma_-)/d, G_+ = (sigma_+ -
sigma_0)/d and the static linear-response G of the relaxed state (Hessian, rattlers removed).
A state has an event when asymmetry = |G_+ - G_-| / (|G_+| + |G_-|) > --threshold and the
larger one-sided slope exceeds the run's G_th (observe.g_th: below it a state counts as
unjammed whatever its slopes, and their asymmetry is the FIRE residual's).
Its elastic G is then the one-sided slope nearer to the static linear-response G of the same
state (the limit of a vanishing strain step, in which nothing rearranges): the side that did
not rearrange. An event can lower its side's slope (a stress drop) or raise it (a contact
or bridge closing), so neither the larger nor the smaller slope is the elastic one in
general; the distance of the chosen slope from the linear G is reported. When neither slope
is within 20 % of the linear G (both sides rearranged), the linear G itself is taken. This
is the rule of `shear.qs_events = "elastic"` (QuasiStaticResult::elastic_g), applied here
to a run measured with "central".

It then makes a view of the run with G replaced by the elastic G at the event states
(every other file shared by link), joins it with `wetjam merge`, and tests the paper's
claims on it with `wetjam paper-report`, beside the claims of the run as measured.

    validation/.venv/bin/python validation/qs_events.py RUN --out DIR [--work WORK] [--jobs 2]
        [--as-measured REPORT]

Writes DIR/qs_events.csv (one row per jammed state), DIR/report-elastic/ (the paper report
of the view) and DIR/README.md, and prints the README; the view itself is WORK/run-elastic
(default WORK = DIR). The verdicts as measured are REPORT/claims.csv (the run's own paper
report) or, without --as-measured, a paper report of RUN written to WORK/report-as-measured.
"""
import argparse
import concurrent.futures as cf
import csv
import io
import math
import os
import shutil
import subprocess
import sys
import tomllib

from wj import write_text_atomic

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WETJAM = os.path.join(ROOT, "target", "release", "wetjam")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_csv(path, header, rows):
    out = io.StringIO(newline="")
    w = csv.writer(out)
    w.writerow(header)
    w.writerows(rows)
    write_text_atomic(path, out.getvalue())


def phi_tag(phi):
    return f"phi{phi:.5f}"


def unit_tag(gamma_s, seed):
    return f"gs{gamma_s}_seed{seed}"


def measure(state, spec, gamma_s):
    fire_dt = spec["fire_dt"]
    if isinstance(fire_dt, list):  # one per contact.gamma_s
        fire_dt = fire_dt[[float(g) for g in spec["gamma_s"]].index(float(gamma_s))]
    cmd = [WETJAM, "--threads", "1", "shear", state, "--method", "quasistatic",
           "--qs-strain", repr(spec["strain"]), "--qs-f-tol", repr(spec["f_tol"]),
           "--qs-fire-dt", repr(fire_dt)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {out.stderr.strip()}")
    return next(csv.DictReader(out.stdout.splitlines()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--out", required=True)
    ap.add_argument("--work", help="where the view of the run goes (default: --out)")
    ap.add_argument("--as-measured", help="the run's paper report (its claims.csv is read)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--threshold", type=float, default=0.5,
                    help="asymmetry above which a state has an event (default 0.5)")
    ap.add_argument("--reuse", action="store_true",
                    help="read the measurements from DIR/qs_events.csv of an earlier call")
    ap.add_argument("--gamma-s", nargs="*", default=None,
                    help="only these Gamma_s (as summary.csv writes them, e.g. 0e0 3e-4)")
    a = ap.parse_args()
    if not 0 < a.threshold < 1:
        sys.exit(f"qs_events: --threshold must be in (0, 1), not {a.threshold}")
    if a.jobs < 1:
        sys.exit(f"qs_events: --jobs must be >= 1, not {a.jobs}")
    run = os.path.abspath(a.run)
    with open(os.path.join(run, "scene.toml"), "rb") as f:
        scene = tomllib.load(f)
    sh, pr = scene["shear"], scene["protocol"]
    if sh.get("g_method") != "quasistatic":
        sys.exit(f"qs_events: {run} measured G by {sh.get('g_method')}, not quasistatic")
    spec = {
        "strain": sh.get("qs_strain", sh.get("gamma_0")),
        "f_tol": sh.get("qs_f_tol", pr.get("f_tol")),
        "fire_dt": sh.get("qs_fire_dt", 0.05),
        "gamma_s": scene["contact"]["gamma_s"],
    }
    g_th = scene.get("observe", {}).get("g_th", 1e-4)
    summary = read_csv(os.path.join(run, "summary.csv"))
    jammed = [r for r in summary if float(r["P"]) > 0 and float(r["Z_no_rattlers"]) > 0
              and (a.gamma_s is None or r["gamma_s"] in a.gamma_s)]
    os.makedirs(a.out, exist_ok=True)
    print(f"qs_events: {len(jammed)} jammed states of {run} on {a.jobs} cores", file=sys.stderr)

    def one(r):
        st = os.path.join(run, "states", unit_tag(r["gamma_s"], r["seed"]),
                          phi_tag(float(r["phi"])) + ".state")
        return r, measure(st, spec, r["gamma_s"])

    def classify(r, m):
        gm, gp, asym = float(m["G_minus"]), float(m["G_plus"]), float(m["asymmetry"])
        event = asym > a.threshold and max(gm, gp) > g_th
        g_lin = float(m["G_linear"])
        g_el = float(m["G"])
        if event:
            g_el = min((gm, gp), key=lambda g1: abs(g1 - g_lin))
            if abs(g_el - g_lin) > 0.2 * abs(g_lin):  # both sides rearranged
                g_el = g_lin
        return [r["gamma_s"], r["phi"], r["seed"], r["G"], m["G"], m["G_minus"],
                m["G_plus"], m["asymmetry"], m["G_linear"], m["positive_definite"],
                int(event), repr(g_el), m["bridges_formed"], m["bridges_broken"]]

    rows = []
    if a.reuse:
        old = {(x["gamma_s"], x["phi"], x["seed"]): x
               for x in read_csv(os.path.join(a.out, "qs_events.csv"))}
        rows = [classify(r, old[(r["gamma_s"], r["phi"], r["seed"])]) for r in jammed]
    else:
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            for k, (r, m) in enumerate(ex.map(one, jammed)):
                rows.append(classify(r, m))
                if (k + 1) % 50 == 0:
                    print(f"qs_events: {k + 1} of {len(jammed)}", file=sys.stderr)
    header = ["gamma_s", "phi", "seed", "G_run", "G", "G_minus", "G_plus", "asymmetry",
              "G_linear", "positive_definite", "event", "G_elastic", "bridges_formed",
              "bridges_broken"]
    write_csv(os.path.join(a.out, "qs_events.csv"), header, rows)
    same = sum(1 for x in rows if float(x[3]) == float(x[4]))

    # the view with the elastic G at the event states
    work = a.work or a.out
    os.makedirs(work, exist_ok=True)
    view = os.path.join(work, "run-elastic")
    shutil.rmtree(view, ignore_errors=True)
    os.makedirs(view)
    for name in ("states", "gr", "voronoi"):
        if os.path.exists(os.path.join(run, name)):
            os.symlink(os.path.join(run, name), os.path.join(view, name))
    shutil.copy(os.path.join(run, "scene.toml"), view)
    shutil.copytree(os.path.join(run, "units"), os.path.join(view, "units"))
    replaced = 0
    for x in rows:
        if not x[10]:
            continue
        gamma_s, phi, seed = x[0], float(x[1]), x[2]
        path = os.path.join(view, "units", unit_tag(gamma_s, seed), "rows", phi_tag(phi) + ".csv")
        with open(path, newline="") as f:
            t = list(csv.reader(f))
        c = t[0].index("G")
        t[1][c] = x[11]
        write_csv(path, t[0], t[1:])
        replaced += 1
    subprocess.run([WETJAM, "merge", view, "--quiet"], check=True)
    rep = os.path.join(a.out, "report-elastic")
    subprocess.run([WETJAM, "paper-report", view, "--out", rep], check=True,
                   stdout=subprocess.DEVNULL)
    if a.as_measured:
        orig = a.as_measured
    else:
        orig = os.path.join(work, "report-as-measured")
        subprocess.run([WETJAM, "paper-report", run, "--out", orig], check=True,
                       stdout=subprocess.DEVNULL)
    verdict = lambda d: {r["id"]: r["verdict"] for r in read_csv(os.path.join(d, "claims.csv"))}
    v0, v1 = verdict(orig), verdict(rep)

    # README
    ev = [x for x in rows if x[10]]
    by_gs = {}
    for x in rows:
        n, e = by_gs.get(x[0], (0, 0))
        by_gs[x[0]] = (n + 1, e + x[10])
    asyms = sorted(float(x[7]) for x in rows if not math.isnan(float(x[7])))
    lines = [
        "# Rearrangements inside the quasi-static shear steps",
        "",
        f"Run: `{os.path.relpath(run, ROOT)}`; command: `validation/.venv/bin/python "
        f"validation/qs_events.py {' '.join(x for x in sys.argv[1:] if x != '--reuse')}`. "
        f"Strain step {spec['strain']:g}, FIRE to max|F| < {spec['f_tol']:g}, base step "
        f"{spec['fire_dt']} (the run's). An event: asymmetry |G+ − G−| / (|G+| + |G−|) > "
        f"{a.threshold:g} with the larger slope above G_th = {g_th:g}; its elastic G is the "
        "one-sided slope nearer to the static linear-response G of the state (the side that did "
        "not rearrange), or that linear G when neither slope is within 20 % of it (both sides "
        "rearranged).",
        "",
        f"- {len(rows)} jammed states (P > 0) measured again; G reproduced bit for bit in "
        f"{same} of {len(rows)}.",
        f"- asymmetry: median {asyms[len(asyms) // 2]:.2e}, 99th percentile "
        f"{asyms[min(len(asyms) - 1, int(0.99 * len(asyms)))]:.2e}, largest {asyms[-1]:.2e}."
        if asyms else "- no asymmetry measured.",
        f"- events: {len(ev)} of {len(rows)} states; per Γs: "
        + ", ".join(f"{g}: {e} of {n}" for g, (n, e) in sorted(by_gs.items(), key=lambda t: float(t[0]))),
        "",
        "| Γs | φ | seed | G (run) | G− | G+ | asymmetry | G linear | Hessian positive definite | elastic G |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in ev:
        lines.append(f"| {x[0]} | {float(x[1]):.3f} | {x[2]} | {float(x[3]):.4g} | {float(x[5]):.4g} | "
                     f"{float(x[6]):.4g} | {float(x[7]):.3f} | {float(x[8]):.4g} | {x[9]} | {float(x[11]):.4g} |")
    if ev:
        rel = [abs(float(x[11]) - float(x[8])) / abs(float(x[8])) for x in ev
               if float(x[8]) != 0 and x[9] == "true"]
        if rel:
            rel.sort()
            lines += ["", f"The elastic G against the linear-response G of the same state (positive "
                      f"definite Hessian, {len(rel)} states; 0 would mean the slope of the side that "
                      "did not rearrange is the linear one): median "
                      f"relative difference {rel[len(rel) // 2]:.2e}, largest {rel[-1]:.2e}."]
    changed = [k for k in v0 if v1.get(k) != v0[k]]
    lines += [
        "",
        f"## The claims with the elastic G ({len(changed)} of {len(v0)} verdicts change)",
        "",
        "| claim | as measured | with the elastic G at the event states |",
        "| --- | --- | --- |",
    ]
    for k in v0:
        mark = " (changed)" if k in changed else ""
        lines.append(f"| {k} | {v0[k]} | {v1.get(k, '—')}{mark} |")
    rel_orig = os.path.relpath(os.path.join(orig, "README.md"), a.out)
    lines += ["", f"Reports: as measured [`{rel_orig}`]({rel_orig}), with the elastic G "
              f"[`report-elastic/README.md`](report-elastic/README.md)."]
    text = "\n".join(lines) + "\n"
    write_text_atomic(os.path.join(a.out, "README.md"), text)
    print(text)
    print(f"qs_events: replaced G at {replaced} states", file=sys.stderr)


if __name__ == "__main__":
    main()
