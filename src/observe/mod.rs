//! Observables of a state (SPEC §3.4): contacts and rattlers, Psi±, g(r), Voronoi volumes,
//! the modulus projection, phi_c and inflection points.
