//! The rapier3d plant against the independent RK4 Newton–Euler plant, each closed around the
//! same FMU on paper-nominal and paper-fault: the two trajectories must agree over the whole
//! 10 s (needs `cargo xtask fmu`).
//!
//! Bound: 1e-7 rad on every Euler angle and 1e-7 m on altitude. Measured (10 s, 1 ms, one
//! substep): paper-nominal 3.4e-8 rad / 1.8e-8 m, paper-fault 3.8e-8 rad / 1.8e-8 m,
//! realistic-fault (first-order motors with spin-up torque, one step of delay, sensor noise,
//! model mismatch) 2.9e-8 rad / 4.3e-8 m. Both plants integrate the same rigid-body equations
//! with different second-order schemes; closed-loop feedback keeps their differences from
//! growing, and the bound leaves 2.3× over the largest measured gap while a first-order error
//! in either plant (~1e-4, see quadrotor-plant's accuracy table) would exceed it by 1000×.

mod host_common;

use quadrotor_plant::PlantKind;
use rapier_plant::metrics::response;

fn max_differences(name: &str) -> (f64, f64) {
    let fmu = host_common::load_fmu();
    let s = host_common::scenario(name);
    let (a, ma) = host_common::run(&fmu, &s, PlantKind::Rapier);
    let (b, mb) = host_common::run(&fmu, &s, PlantKind::Ode);
    assert_eq!(
        ma.outcome,
        cosim::Outcome::Completed,
        "rapier: {:?}",
        ma.outcome
    );
    assert_eq!(
        mb.outcome,
        cosim::Outcome::Completed,
        "ode: {:?}",
        mb.outcome
    );
    assert_eq!(a.samples.len(), b.samples.len());
    let (mut d_angle, mut d_z) = (0.0f64, 0.0f64);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        d_z = d_z.max((response(x, 0) - response(y, 0)).abs());
        for i in 1..4 {
            d_angle = d_angle.max((response(x, i) - response(y, i)).abs());
        }
    }
    println!(
        "{name}: rapier vs RK4 over 10 s: max |Δangle| = {d_angle:.3e} rad, max |Δz| = {d_z:.3e} m"
    );
    (d_angle, d_z)
}

#[test]
fn rapier_and_rk4_agree_on_paper_nominal() {
    let (da, dz) = max_differences("paper-nominal");
    assert!(da < 1e-7, "max |Δangle| = {da:.3e} rad ≥ 1e-7 rad");
    assert!(dz < 1e-7, "max |Δz| = {dz:.3e} m ≥ 1e-7 m");
}

#[test]
fn rapier_and_rk4_agree_on_paper_fault() {
    let (da, dz) = max_differences("paper-fault");
    assert!(da < 1e-7, "max |Δangle| = {da:.3e} rad ≥ 1e-7 rad");
    assert!(dz < 1e-7, "max |Δz| = {dz:.3e} m ≥ 1e-7 m");
}

#[test]
fn rapier_and_rk4_agree_on_realistic_fault() {
    // First-order motors with spin-up torque, one step of delay, seeded sensor noise (the same
    // stream for both plants), model mismatch.
    let (da, dz) = max_differences("realistic-fault");
    assert!(da < 1e-7, "max |Δangle| = {da:.3e} rad ≥ 1e-7 rad");
    assert!(dz < 1e-7, "max |Δz| = {dz:.3e} m ≥ 1e-7 m");
}
