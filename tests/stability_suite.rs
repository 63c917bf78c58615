//! The quick stability suite: the measured limits it finds against the analytic ones and
//! the preflight check.

use wetjam::bench::stability_suite::{cases, dt_grid, run_suite};
use wetjam::Integrator;

#[test]
fn quick_suite_limits_agree_with_the_analysis_and_the_preflight_is_conservative() {
    let dir = tempfile::tempdir().unwrap();
    let res = run_suite(dir.path(), true, |_| {}).unwrap();
    let n_runs = cases(true).len() * 2 * dt_grid(true).len();
    assert_eq!(res.runs.len(), n_runs);
    let csv = std::fs::read_to_string(dir.path().join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), n_runs + 1);
    assert!(dir.path().join("safe_dt.png").exists() && dir.path().join("cases.md").exists());

    let get = |case: &str, integ: Integrator| {
        res.summaries
            .iter()
            .find(|s| s.case == case && s.integrator == integ)
            .unwrap_or_else(|| panic!("no summary for {case}"))
    };
    // undamped two-particle contact oscillator: velocity Verlet's limit is w dt = 2,
    // w = sqrt(2 k_n / m); the measurement stops where the (bounded) energy error of the
    // scheme, 1 / (1 - (w dt / 2)^2), passes 10: w dt = 1.90
    let w = 2f64.sqrt();
    let v = get("bound_xi0", Integrator::VelocityVerlet);
    assert!(
        v.dt_limit > 0.9 * 2.0 / w && v.dt_limit < 1.02 * 2.0 / w,
        "measured {} vs 2/w = {}",
        v.dt_limit,
        2.0 / w
    );
    // undamped Adams is weakly unstable: its measured limit is well below Verlet's
    let a = get("bound_xi0", Integrator::Adams);
    assert!(
        a.dt_limit < 0.5 * v.dt_limit,
        "{} vs {}",
        a.dt_limit,
        v.dt_limit
    );
    for s in &res.summaries {
        // the preflight never accepts a dt at which a run of the suite was unstable, nor
        // one at or above the measured stability limit
        assert!(!s.preflight_permissive, "{s:?}");
        assert!(!s.preflight_above_limit, "{s:?}");
        // where the preflight has a contact limit, it lies below the measured one; not at
        // Gamma_s = 0.1, where delta_0 = 0.59 d packs ~twice the neighbours into contact
        // (the bridge tail's limit, 150 times smaller, governs there)
        let case = res.cases.iter().find(|c| c.name == s.case).unwrap();
        if s.dt_contact_max > 0.0 && s.dt_limit.is_finite() && case.gamma_s <= 3e-2 {
            assert!(s.dt_contact_max <= s.dt_limit, "{s:?}");
        }
    }
}
