/* wetjam — pair style wet/capillary: the contact law of SPEC §2 (lammps/wet_law.h).
 *
 *   pair_style wet/capillary k_n xi_n Gamma_s theta V_b [d_c VALUE] [convention paper|willett]
 *   pair_coeff * *
 *
 * Frictionless spheres (atom_style sphere, diameters per atom), linear spring, normal
 * damping on lab-frame velocities, and the irreversible capillary bridge. Gamma_s = 0 is
 * the dry law with no bridge bookkeeping, on a half neighbour list (each pair evaluated
 * once). The wet law needs a fix wet/bridges, which holds each atom's bridge partners.
 * Its forces come from a full neighbour list: each owner evaluates its side of a pair and
 * updates its own copy of the pair's flag, and both copies agree because the evaluation
 * is symmetric.
 *
 * compute pair wet/capillary gives a 4-vector: bridges, N_con, N_+, N_- (pairs counted
 * once each).
 */
#ifdef PAIR_CLASS
// clang-format off
PairStyle(wet/capillary,PairWetCapillary);
// clang-format on
#else

#ifndef WETJAM_PAIR_WET_CAPILLARY_H
#define WETJAM_PAIR_WET_CAPILLARY_H

#include "pair.h"
#include "../wet_law.h"

namespace LAMMPS_NS {

class PairWetCapillary : public Pair {
 public:
  PairWetCapillary(class LAMMPS *);
  ~PairWetCapillary() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void *extract(const char *, int &) override;

  enum Extra { BRIDGES = 0, NCON = 1, NPLUS = 2, NMINUS = 3 };

 protected:
  wetjam::ContactParams params;
  double d_c;        // rupture distance used (0 when dry)
  double maxrad;     // largest radius in the system, for the cutoff
  class FixWetBridges *bridges;
  int convention_int;

  void allocate();
  void eval_wet(int eflag);
  void eval_dry(int eflag);
};

}  // namespace LAMMPS_NS

#endif
#endif
