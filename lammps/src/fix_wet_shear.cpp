/* wetjam — Lees–Edwards shear of a triclinic box (steady or oscillatory), see fix_wet_shear.h. */

#include "fix_wet_shear.h"

#include "atom.h"
#include "atom_vec.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "modify.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixWetShear::FixWetShear(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), wiggle(false), rate(0.0), gamma0(0.0), omega(0.0)
{
  const char *usage =
      "Illegal fix wet/shear command: expected fix ID all wet/shear RATE, or "
      "fix ID all wet/shear wiggle GAMMA0 OMEGA";
  if (narg == 4) {
    rate = utils::numeric(FLERR, arg[3], false, lmp);
    if (!std::isfinite(rate))
      error->all(FLERR, "Fix wet/shear: RATE must be finite, not {}", arg[3]);
  } else if (narg == 6 && strcmp(arg[3], "wiggle") == 0) {
    wiggle = true;
    gamma0 = utils::numeric(FLERR, arg[4], false, lmp);
    omega = utils::numeric(FLERR, arg[5], false, lmp);
    if (!std::isfinite(gamma0))
      error->all(FLERR, "Fix wet/shear wiggle: GAMMA0 must be finite, not {}", arg[4]);
    if (!(std::isfinite(omega) && omega > 0.0))
      error->all(FLERR, "Fix wet/shear wiggle: OMEGA must be > 0, not {}", arg[5]);
  } else {
    error->all(FLERR, usage);
  }
  if (!domain->triclinic)
    error->all(FLERR, "Fix wet/shear needs a triclinic box (a data file with an xy tilt)");
  if (!domain->xperiodic || !domain->yperiodic)
    error->all(FLERR, "Fix wet/shear needs a box periodic in x and y");
  if (group->bitmask[igroup] != group->bitmask[0])
    error->all(FLERR, "Fix wet/shear must act on group all");
  box_change = BOX_CHANGE_XY;
  no_change_box = 1;
  step0 = update->ntimestep;
  xy0 = domain->xy;
}

int FixWetShear::setmask()
{
  return POST_INTEGRATE;
}

void FixWetShear::init()
{
  for (int i = 0; i < modify->nfix; i++)
    if (strcmp(modify->fix[i]->style, "deform") == 0)
      error->all(FLERR, "Fix wet/shear cannot be used with fix deform");
  if (update->ntimestep < step0) error->all(FLERR, "Fix wet/shear: the step went back (reset_timestep)");
  // Domain::init has cleared these (it looks for fix deform only); Domain::pbc remaps v_x
  // of an atom crossing y with them
  domain->deform_flag = 1;
  domain->deform_vremap = 1;
  domain->deform_groupbit = groupbit;
  for (int k = 0; k < 6; k++) domain->h_rate[k] = 0.0;
  set_tilt();
  // the atom style copied the flags in Atom::init, before the fixes' init: copy them again,
  // so that the ghost images across y carry the jump gammadot ly in v_x
  atom->avec->init();
}

void FixWetShear::post_integrate()
{
  set_tilt();
}

// the tilt and box rate of the current step's time
void FixWetShear::set_tilt()
{
  const double ly = domain->boxhi[1] - domain->boxlo[1];
  const double t = static_cast<double>(update->ntimestep - step0) * update->dt;
  if (wiggle) {
    domain->xy = xy0 + gamma0 * ly * std::sin(omega * t);
    domain->h_rate[5] = gamma0 * omega * ly * std::cos(omega * t);
  } else {
    domain->xy = xy0 + rate * ly * t;
    domain->h_rate[5] = rate * ly;
  }
  domain->set_global_box();
  domain->set_local_box();
}
