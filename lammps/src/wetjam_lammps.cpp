/* wetjam — registration of the wet/capillary styles, see wetjam_lammps.h. */

#include "wetjam_lammps.h"

#include "fix_wet_bridges.h"
#include "fix_wet_shear.h"
#include "pair_wet_capillary.h"

#include "force.h"
#include "lammps.h"
#include "modify.h"

using namespace LAMMPS_NS;

namespace {
Pair *create_pair_wet_capillary(LAMMPS *lmp)
{
  return new PairWetCapillary(lmp);
}
Fix *create_fix_wet_bridges(LAMMPS *lmp, int narg, char **arg)
{
  return new FixWetBridges(lmp, narg, arg);
}
Fix *create_fix_wet_shear(LAMMPS *lmp, int narg, char **arg)
{
  return new FixWetShear(lmp, narg, arg);
}
}    // namespace

void wetjam::register_styles(LAMMPS *lmp)
{
  (*lmp->force->pair_map)["wet/capillary"] = &create_pair_wet_capillary;
  (*lmp->modify->fix_map)["wet/bridges"] = &create_fix_wet_bridges;
  (*lmp->modify->fix_map)["wet/shear"] = &create_fix_wet_shear;
}

extern "C" void wetjam_lammps_register(void *lammps_handle)
{
  wetjam::register_styles(static_cast<LAMMPS *>(lammps_handle));
}
