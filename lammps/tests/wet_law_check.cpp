// wetjam — checks of lammps/wet_law.h on its own against hand values of SPEC §2.
#include "wet_law.h"

#include <cmath>
#include <cstdio>

using namespace wetjam;

static int failures = 0, passes = 0;

static void check(bool ok, const char *what)
{
  if (ok) {
    passes++;
  } else {
    failures++;
    std::printf("FAIL: %s\n", what);
  }
}

static bool close(double a, double b, double rel = 1e-12)
{
  return std::fabs(a - b) <= rel * std::fmax(std::fabs(a), std::fabs(b)) + 1e-300;
}

int main()
{
  ContactParams p;    // paper parameters: theta = pi/9, V_b = 7.5e-11
  p.gamma_s = 3e-3;
  // d_c = (1 + theta/2) V_b^(1/3) = 4.953e-4, within 1 % of the paper's 5e-4
  check(std::fabs(p.rupture_distance() - 4.953e-4) < 1e-6, "d_c from V_b and theta");
  // f0 = 2 pi Gamma_s d cos(theta) for equal spheres, paper convention
  const double f0 = 2.0 * M_PI * 3e-3 * std::cos(M_PI / 9.0);
  PairCoeffs c = pair_coeffs(p, 1.0, 1.0);
  check(close(c.f0, f0), "f0 paper, equal spheres");
  check(close(c.sh_scale, std::sqrt(1.0 / 7.5e-11)), "sh scale paper");
  check(close(c.range, 1.0 + p.rupture_distance()), "range sigma + d_c");
  // tail stiffness at s = 0+: 1.05 f0 sqrt(d/V_b) ~ 2150 k_n for Gamma_s = 3e-3
  check(std::fabs(1.05 * c.f0 * c.sh_scale - 2150.0) < 10.0, "tail stiffness ~2150");
  // Willett: half the force, sh smaller by sqrt(2)
  ContactParams w = p;
  w.convention = Convention::Willett;
  PairCoeffs cw = pair_coeffs(w, 1.0, 1.0);
  check(close(cw.f0, 0.5 * f0), "f0 willett = f0 paper / 2");
  check(close(cw.sh_scale * std::sqrt(2.0), c.sh_scale), "sh willett = sh paper / sqrt 2");
  // unequal spheres: R* = 2 a_i a_j / (a_i + a_j)
  PairCoeffs cu = pair_coeffs(w, 1.0, 0.8);
  check(close(cu.f0, 2.0 * M_PI * 3e-3 * (2.0 * 0.5 * 0.4 / 0.9) * std::cos(M_PI / 9.0)),
        "f0 willett unequal spheres");
  check(close(cu.sigma, 0.9), "sigma unequal spheres");

  bool b;
  // contact at D = 0 exactly forms a bridge and gives -f0
  check(wet_static_force(1.0, c, 0.0, false, b) == -c.f0 && b, "D = 0 is contact");
  // approaching, not yet touching: no force, no bridge
  check(wet_static_force(1.0, c, -1e-5, false, b) == 0.0 && !b, "approach feels nothing");
  // stretched bridge
  const double s = 1e-4, sh = s * c.sh_scale;
  check(close(wet_static_force(1.0, c, -s, true, b), -c.f0 / (1 + 1.05 * sh + 2.5 * sh * sh)) &&
            b,
        "stretched bridge tail");
  // at s = d_c the bridge holds, beyond it ruptures
  check(wet_static_force(1.0, c, -c.d_c, true, b) < 0.0 && b, "s = d_c keeps the bridge");
  check(wet_static_force(1.0, c, -std::nextafter(c.d_c, 1.0), true, b) == 0.0 && !b,
        "s > d_c ruptures");
  // elastic part
  check(close(wet_static_force(1.0, c, 0.01, false, b), 0.01 - c.f0), "k_n D - f0");
  // damping only in contact, sign: approaching (v_n < 0) is repulsive
  check(damping_force(0.5, 0.01, -2.0) == 1.0, "damping in contact");
  check(damping_force(0.5, -0.01, -2.0) == 0.0, "no damping apart");
  // dry law
  ContactParams dry;
  PairCoeffs cd = pair_coeffs(dry, 1.0, 1.0);
  check(cd.range == 1.0 && cd.f0 == 0.0 && cd.d_c == 0.0, "dry coefficients");
  check(dry_static_force(1.0, 0.02) == 0.02 && dry_static_force(1.0, -0.02) == 0.0, "dry law");
  // d_c override
  ContactParams o = p;
  o.d_c_override = 0.02;
  check(pair_coeffs(o, 1.0, 1.0).d_c == 0.02, "d_c override");

  std::printf("%d passed, %d failed\n", passes, failures);
  return failures == 0 ? 0 : 1;
}
