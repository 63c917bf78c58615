#!/usr/bin/env python3
"""Atom-steps per second of wet/capillary against the built-in gran/hooke (dry,
frictionless: Kt = 0, xmu = 0, gamma_n = 2 so that meff gamma_n = xi_n = 1), N = 2000,
phi = 0.66 (a jammed amorphous packing made by prepare.lmp), serial and mpirun -np 2. Prints the median of --repeats runs of each.
Not a test: timings depend on the machine and its load.

  python3 lammps/bench/bench.py --wetlmp build/lammps/wetlmp [--repeats 5] [--steps 2000]
"""
import argparse
import os
import re
import statistics
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")


def prepare(wetlmp, wd):
    data = os.path.join(wd, "bench_state.data")
    subprocess.run([wetlmp, "-in", os.path.join(HERE, "prepare.lmp"), "-var", "out", data,
                    "-log", os.path.join(wd, "prepare.log"), "-screen", "none"], check=True)
    return data


def one(wetlmp, data, style, np, steps, wd):
    pre = ["mpirun", "-np", str(np)] if np > 1 else []
    log = os.path.join(wd, f"{style}_{np}.log")
    subprocess.run(pre + [wetlmp, "-in", os.path.join(HERE, "bench.lmp"),
                          "-var", "data", data, "-var", "style", style, "-var", "steps", str(steps), "-log", log,
                          "-screen", "none"], check=True)
    text = open(log).read()
    loop = float(re.findall(r"Loop time of ([0-9.eE+-]+) on", text)[-1])
    natoms = int(re.search(r"BENCH (\d+)", text).group(1))
    return natoms * steps / loop, natoms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wetlmp", required=True)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--styles", default="granhooke,wetdry,wet")
    ap.add_argument("--ranks", default="1,2")
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} (other work on the cores skews -np 2)")
    with tempfile.TemporaryDirectory() as wd:
        data = prepare(a.wetlmp, wd)
        print(f"{'style':<34} {'ranks':>5} {'N':>5} {'atom-steps/s (median)':>22}  runs")
        for style, label in [("granhooke", "gran/hooke (dry, built-in)"),
                             ("wetdry", "wet/capillary Gamma_s = 0"),
                             ("wet", "wet/capillary Gamma_s = 3e-3")]:
            if style not in a.styles.split(","):
                continue
            for np in [int(r) for r in a.ranks.split(",")]:
                rates = []
                for _ in range(a.repeats):
                    r, n = one(a.wetlmp, data, style, np, a.steps, wd)
                    rates.append(r)
                runs = " ".join(f"{r:.3g}" for r in rates)
                print(f"{label:<34} {np:>5} {n:>5} {statistics.median(rates):>22.3e}  {runs}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
