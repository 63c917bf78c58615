/* wetjam — registration of the wet/capillary styles in a LAMMPS instance.
 *
 * Debian's LAMMPS 20220106 has no PLUGIN package, so the styles are inserted into the
 * instance's creator maps (Force::pair_map, Modify::fix_map) before the input runs.
 * The C entry point serves ctypes callers (python3-lammps: lmp.lmp is the handle).
 */
#ifndef WETJAM_LAMMPS_H
#define WETJAM_LAMMPS_H

namespace LAMMPS_NS {
class LAMMPS;
}

namespace wetjam {
/// Make pair_style wet/capillary and fix wet/bridges known to this instance.
void register_styles(LAMMPS_NS::LAMMPS *lmp);
}  // namespace wetjam

extern "C" void wetjam_lammps_register(void *lammps_handle);

#endif
