/* wetjam — the scalar contact law of SPEC §2, read side by side with src/engine/law.rs.
 *
 * Reduced units: d = m = k_n = 1 (SPEC.md, preamble).
 *
 * Per pair: overlap D = sigma_ij - r_ij (positive when touching), separation s = -D.
 * The scalar force F is positive when repulsive; the force on i is F n_ij,
 * n_ij = r_ij / |r_ij|, r_ij = r_i - r_j.
 *
 *   elastic   F_e   = k_n D                          if D >= 0      (paper Eq. 5)
 *   damping   F_d   = -xi_n v_n                      if D >= 0      (paper Eq. 3)
 *   bridge    flag  <- true if D >= 0, false if s > d_c, else kept  (paper Eq. 6)
 *   capillary F_cap = -f0                            if D >= 0
 *                   = -f0 / (1 + 1.05 sh + 2.5 sh^2) if bridged and s <= d_c
 *                   = 0                              otherwise      (paper Eqs. 6-7)
 *   f0 = 2 pi Gamma_s ell cos(theta),  sh = s sqrt(ell / V_b),
 *   d_c = (1 + theta/2) V_b^(1/3) unless given.
 *
 * Length convention (SPEC §2): with radii a = d/2 and R* = 2 a_i a_j / (a_i + a_j),
 *   paper   ell = 2 R*   (= d for equal spheres; the default)
 *   willett ell = R*     (MercuryDPM / Willett 2000)
 *
 * The comparisons (D >= 0 for contact, s > d_c for rupture) and the order of the
 * arithmetic are those of src/engine/law.rs, so that both codes take the same branch for the
 * same pair. Pure inline functions, no LAMMPS dependency: the tests include this
 * header on its own.
 */
#ifndef WETJAM_WET_LAW_H
#define WETJAM_WET_LAW_H

#include <cmath>

namespace wetjam {

/// Length-scale convention of f0 and sh (SPEC §2).
enum class Convention { Paper, Willett };

/// Parameters of the law; mirrors `ContactParams` in src/engine/params.rs.
struct ContactParams {
  double k_n = 1.0;
  double xi_n = 1.0;
  double gamma_s = 0.0;              // surface tension Gamma_s; 0 means dry
  double theta = M_PI / 9.0;         // contact angle
  double v_b = 7.5e-11;              // bridge volume V_b
  double d_c_override = -1.0;        // < 0: use (1 + theta/2) V_b^(1/3)
  Convention convention = Convention::Paper;

  bool is_wet() const { return gamma_s > 0.0; }

  /// Rupture distance d_c (SPEC §2, Lian/Willett).
  double rupture_distance() const {
    return d_c_override >= 0.0 ? d_c_override : (1.0 + 0.5 * theta) * std::cbrt(v_b);
  }

  /// ell for spheres of diameters d_i, d_j (SPEC §2, length-scale convention).
  double length_scale(double d_i, double d_j) const {
    const double a_i = 0.5 * d_i, a_j = 0.5 * d_j;
    const double r_star = 2.0 * a_i * a_j / (a_i + a_j);
    return convention == Convention::Paper ? 2.0 * r_star : r_star;
  }

  /// Capillary force at contact f0 = 2 pi Gamma_s ell cos(theta).
  double f0(double d_i, double d_j) const {
    return 2.0 * M_PI * gamma_s * length_scale(d_i, d_j) * std::cos(theta);
  }
};

/// Coefficients of one pair; mirrors `PairCoeffs` in src/engine/law.rs.
struct PairCoeffs {
  double sigma;     // contact distance (d_i + d_j) / 2
  double range;     // sigma + d_c when wet, sigma when dry
  double f0;        // 2 pi Gamma_s ell cos(theta)
  double sh_scale;  // sqrt(ell / V_b), so that sh = s * sh_scale
  double d_c;       // rupture distance (0 when dry)
};

inline PairCoeffs pair_coeffs(const ContactParams &p, double d_i, double d_j) {
  const bool wet = p.is_wet();
  const double d_c = wet ? p.rupture_distance() : 0.0;
  const double sigma = 0.5 * (d_i + d_j);
  PairCoeffs c;
  c.sigma = sigma;
  c.range = sigma + d_c;
  c.f0 = wet ? p.f0(d_i, d_j) : 0.0;
  c.sh_scale = wet ? std::sqrt(p.length_scale(d_i, d_j) / p.v_b) : 0.0;
  c.d_c = d_c;
  return c;
}

/// Result of one evaluation: F_s = F_e + F_cap, F_d, and the flag after it.
struct PairForce {
  double f_static;
  double f_damp;
  bool bridge;
};

/// Dry law, `Dry::static_force` in src/engine/law.rs (paper Eq. 5 with Gamma_s = 0).
inline double dry_static_force(double k_n, double delta) {
  if (delta >= 0.0) return k_n * delta;
  return 0.0;
}

/// Wet law, `Wet::static_force` in src/engine/law.rs: static force and new bridge flag.
inline double wet_static_force(double k_n, const PairCoeffs &c, double delta, bool bridge,
                               bool &bridge_new) {
  if (delta >= 0.0) {
    // in contact: F_e + F_cap = k_n D - f0, and the bridge forms (Eq. 6, first case)
    bridge_new = true;
    return k_n * delta - c.f0;
  } else if (bridge && -delta <= c.d_c) {
    // stretched bridge, s <= d_c (Eqs. 6-7, second case)
    const double sh = -delta * c.sh_scale;
    bridge_new = true;
    return -c.f0 / (1.0 + 1.05 * sh + 2.5 * sh * sh);
  } else {
    // apart and unbridged, or s > d_c: the bridge (if any) ruptures (Eq. 6, third case)
    bridge_new = false;
    return 0.0;
  }
}

/// Viscous force F_d = -xi_n v_n while in contact (D >= 0), paper Eq. 3;
/// `ContactLaw::damping_force` in src/engine/law.rs.
inline double damping_force(double xi_n, double delta, double v_n) {
  if (delta >= 0.0) return -xi_n * v_n;
  return 0.0;
}

/// Elastic energy k_n D^2 / 2 (the capillary work is path dependent and not counted).
inline double elastic_energy(double k_n, double delta) {
  if (delta >= 0.0) return 0.5 * k_n * delta * delta;
  return 0.0;
}

/// The whole pair, `Wet::pair(delta, vn, bridge)` shape: (F_s, F_d, new flag).
inline PairForce wet_pair(double k_n, double xi_n, const PairCoeffs &c, double delta,
                          double v_n, bool bridge) {
  PairForce r;
  r.f_static = wet_static_force(k_n, c, delta, bridge, r.bridge);
  r.f_damp = damping_force(xi_n, delta, v_n);
  return r;
}

inline PairForce dry_pair(double k_n, double xi_n, double delta, double v_n) {
  PairForce r;
  r.f_static = dry_static_force(k_n, delta);
  r.f_damp = damping_force(xi_n, delta, v_n);
  r.bridge = false;
  return r;
}

}  // namespace wetjam

#endif
