/* wetjam — wetlmp: the LAMMPS executable with the wet/capillary styles registered.
 *
 *   wetlmp -in input.lmp [-var name value ...] [other LAMMPS command-line switches]
 *   mpirun -np 2 wetlmp -in input.lmp
 */
#include "wetjam_lammps.h"

#include "input.h"
#include "lammps.h"

#include <mpi.h>

using namespace LAMMPS_NS;

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  auto *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  wetjam::register_styles(lmp);
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
