/* wetjam — Lees–Edwards shear of a triclinic box, timed as the Rust integrator.
 *
 *   fix ID all wet/shear RATE                  steady:      gamma = gamma(t0) + RATE (t - t0)
 *   fix ID all wet/shear wiggle GAMMA0 OMEGA   oscillatory: gamma = gamma(t0) + GAMMA0 sin(OMEGA (t - t0))
 *
 * The box tilt follows xy(t) = ly gamma(t), t0 the step at which the fix is defined, and the
 * box rate h_rate[5] = ly dgamma/dt. Both are set after the drift of every step
 * (post_integrate), so that the forces of
 * step n+1 see the images at gamma(t_{n+1}), as in src/engine/integrate.rs (velocity Verlet,
 * SPEC §1). `fix deform` sets the box at the end of a step instead, and its forces see the
 * images one step late (an offset RATE ly dt in x of the images above and below).
 *
 * Velocities are lab-frame, as `fix deform ... remap v`: the box rate is what Domain::pbc
 * adds to v_x of an atom crossing y and the ghost communication (comm_modify vel yes) to the
 * images across y. Integrate with `fix nve`; SPEC §1 in lab velocities is
 * dv/dt = F/m + (d gammadot/dt) y e_x, whose last term is `fix addforce` (oscillate.lmp) and
 * vanishes at a steady rate. The tilt is not flipped: a steady run should keep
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
  bool wiggle;      // oscillatory (else steady)
  double rate;      // steady: gammadot
  double gamma0;    // wiggle: amplitude
  double omega;     // wiggle: angular frequency
  double xy0;       // tilt at step0
  bigint step0;     // the step at which the fix was defined
};

}  // namespace LAMMPS_NS

#endif
#endif
