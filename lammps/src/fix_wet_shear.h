/* wetjam — steady Lees–Edwards shear of a triclinic box, timed as the Rust integrator.
 *
 *   fix ID all wet/shear RATE
 *
 * The box tilt follows xy(t) = xy(t0) + RATE ly (t - t0), t0 the step at which the fix is
 * defined. It is set after the drift of every step (post_integrate), so that the forces of
 * step n+1 see the images at gamma(t_{n+1}), as in src/engine/integrate.rs (velocity Verlet,
 * SPEC §1). `fix deform` sets the box at the end of a step instead, and its forces see the
 * images one step late (an offset RATE ly dt in x of the images above and below).
 *
 * Velocities are lab-frame, as `fix deform ... remap v`: the box rate h_rate[5] = RATE ly is
 * what Domain::pbc adds to v_x of an atom crossing y and the ghost communication
 * (comm_modify vel yes) to the images across y. Integrate with `fix nve`; at a steady rate
 * SPEC §1 in lab velocities is dv/dt = F/m. The tilt is not flipped: the run must keep
 * |xy| <= ly/2 (start at xy = -RATE ly T/2 for a run of length T).
 */
#ifdef FIX_CLASS
// clang-format off
FixStyle(wet/shear,FixWetShear);
// clang-format on
#else

#ifndef WETJAM_FIX_WET_SHEAR_H
#define WETJAM_FIX_WET_SHEAR_H

#include "fix.h"

namespace LAMMPS_NS {

class FixWetShear : public Fix {
 public:
  FixWetShear(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void post_integrate() override;

 private:
  void set_tilt();
  double rate;      // gammadot
  double xy0;       // tilt at step0
  bigint step0;     // the step at which the fix was defined
};

}  // namespace LAMMPS_NS

#endif
#endif
