//! Contact statistics of a state (SPEC §3.4): `Z = 2 N_con / N`, `N_±`, `Psi_± = N_± / N_con`,
//! and the coordination number with rattlers removed.
//!
//! Rattler rule. A particle is a rattler when it has fewer than `d + 1 = 4` contacts, the
//! minimum for a frictionless sphere in 3D to be held in mechanical equilibrium by normal
//! forces. Every pair with `F_s != 0` counts as a contact, attractive stretched bridges
//! included, since a bridge constrains the pair as much as a repulsive contact does.
//! Removing a rattler removes its contacts, which may turn a neighbour into a rattler, so
//! the removal is repeated until every remaining particle has at least 4 contacts among the
//! remaining ones (the k-core of the contact graph with k = 4). The result does not depend
//! on the order of removal.

use crate::engine::force::Contact;

/// Fewest contacts of a non-rattler: `d + 1` in `d = 3` dimensions.
pub const MIN_CONTACTS: usize = 4;

/// Contact counts and their ratios for one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStats {
    /// Pairs with `F_s != 0` (bridged pairs apart included).
    pub n_con: usize,
    /// Pairs with `F_s > 0` (net repulsive).
    pub n_plus: usize,
    /// Pairs with `F_s < 0` (net attractive).
    pub n_minus: usize,
    /// `Z = 2 N_con / N`.
    pub z: f64,
    /// `2 N_con' / N'` over the `N'` non-rattlers and the `N_con'` contacts among them;
    /// 0 when every particle is a rattler.
    pub z_no_rattlers: f64,
    pub n_rattlers: usize,
    /// `N_+ / N_con` (0 when `N_con = 0`).
    pub psi_plus: f64,
    /// `N_- / N_con` (0 when `N_con = 0`).
    pub psi_minus: f64,
}

/// The rattlers of `n` particles with the given contacts, by the rule of the module doc:
/// `true` for a rattler. Pairs with `F_s = 0` are ignored.
///
/// # Panics
/// If a contact names a particle `>= n`.
pub fn rattlers(n: usize, contacts: &[Contact]) -> Vec<bool> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for c in contacts.iter().filter(|c| c.f_static != 0.0) {
        let (i, j) = (c.i as usize, c.j as usize);
        assert!(
            i < n && j < n,
            "contact ({i}, {j}) names a particle >= n = {n}"
        );
        adj[i].push(j);
        adj[j].push(i);
    }
    let mut degree: Vec<usize> = adj.iter().map(Vec::len).collect();
    let mut removed = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| degree[i] < MIN_CONTACTS).collect();
    for &i in &stack {
        removed[i] = true;
    }
    while let Some(i) = stack.pop() {
        for &j in &adj[i] {
            if !removed[j] {
                degree[j] -= 1;
                if degree[j] < MIN_CONTACTS {
                    removed[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    removed
}

/// Contact statistics of `n` particles from a contact list such as
/// [`crate::System::contacts`] returns (SPEC §3.4; rattler rule in the module doc).
///
/// # Panics
/// If a contact names a particle `>= n`.
pub fn contact_stats(n: usize, contacts: &[Contact]) -> ContactStats {
    let active = || contacts.iter().filter(|c| c.f_static != 0.0);
    let n_con = active().count();
    let n_plus = active().filter(|c| c.f_static > 0.0).count();
    let n_minus = n_con - n_plus;
    let rattler = rattlers(n, contacts);
    let n_rattlers = rattler.iter().filter(|&&r| r).count();
    let n_con_kept = active()
        .filter(|c| !rattler[c.i as usize] && !rattler[c.j as usize])
        .count();
    let n_kept = n - n_rattlers;
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    ContactStats {
        n_con,
        n_plus,
        n_minus,
        z: 2.0 * ratio(n_con, n),
        z_no_rattlers: 2.0 * ratio(n_con_kept, n_kept),
        n_rattlers,
        psi_plus: ratio(n_plus, n_con),
        psi_minus: ratio(n_minus, n_con),
    }
}
