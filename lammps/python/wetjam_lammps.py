"""Use pair style wet/capillary and fix wet/bridges from python3-lammps.

    from lammps import lammps
    import wetjam_lammps
    lmp = lammps(cmdargs=["-screen", "none"])
    wetjam_lammps.register(lmp, "build/lammps/libwetjam_lammps.so")
    lmp.file("input.lmp")

Debian's LAMMPS has no `plugin load`; this calls the library's C entry point
`wetjam_lammps_register`, which inserts the styles into the instance's creator maps.
Use the system interpreter (/usr/bin/python3), where python3-lammps is installed.
"""
import ctypes
import os

_DEFAULT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "build",
                        "lammps", "libwetjam_lammps.so")


def register(lmp, library=None):
    """Make wet/capillary and wet/bridges known to the python3-lammps instance `lmp`."""
    path = library or os.environ.get("WETJAM_LAMMPS_LIBRARY", _DEFAULT)
    lib = ctypes.CDLL(os.path.abspath(path), mode=ctypes.RTLD_GLOBAL)
    lib.wetjam_lammps_register.argtypes = [ctypes.c_void_p]
    lib.wetjam_lammps_register.restype = None
    lib.wetjam_lammps_register(lmp.lmp)
    return lib
