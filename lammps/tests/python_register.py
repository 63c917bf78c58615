#!/usr/bin/python3
"""python3-lammps with the styles registered through ctypes: a bridged pair apart by
s < d_c feels the tail force, and compute pair reports the bridge."""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import wetjam_lammps  # noqa: E402
from lammps import lammps  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--library", required=True)
a = ap.parse_args()

lmp = lammps(cmdargs=["-screen", "none", "-log", "none"])
wetjam_lammps.register(lmp, a.library)
theta, v_b, gamma_s = math.pi / 9, 1e-4, 1e-2
lmp.commands_string(f"""
units lj
atom_style sphere
atom_modify map array
region box block 0 10 0 10 0 10
create_box 1 box
create_atoms 1 single 5 5 5
create_atoms 1 single 5.99 5 5
set group all diameter 1.0 density 1.0
comm_modify vel yes
pair_style wet/capillary 1.0 1.0 {gamma_s!r} {theta!r} {v_b!r}
pair_coeff * *
fix br all wet/bridges
compute cp all pair wet/capillary
thermo_style custom step c_cp[1]
run 0
set atom 2 x 6.02
run 0
""")
lmp.command("variable fx1 equal fx[1]")
fx1 = lmp.extract_variable("fx1")
nb = lmp.extract_compute("cp", 0, 1)[0]
f0 = 2 * math.pi * gamma_s * 1.0 * math.cos(theta)
sh = 0.02 * math.sqrt(1.0 / v_b)
want = f0 / (1 + 1.05 * sh + 2.5 * sh * sh)  # attractive: atom 1 pulled towards +x
ok = abs(fx1 - want) < 1e-12 and nb == 1.0
print(f"{'ok  ' if ok else 'FAIL'} fx[1] = {fx1!r} (expected {want!r}), bridges = {nb}")
print(f"{int(ok)} passed, {int(not ok)} failed")
sys.exit(0 if ok else 1)
