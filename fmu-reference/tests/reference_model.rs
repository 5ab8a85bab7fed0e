//! Reference.fmu's model through its variable table (by name, as an importer sees it).
//!
//! - Derivatives: `ref.c_dot` and `ref.c_ddot` of a sine match central finite differences of
//!   the FMU's own `ref.c` (and of `ref.c_dot`) sampled at t ± 1e-4 s: an independent check of
//!   the analytic derivatives, to 1e-6 relative (the O(δ²) error of the difference, δ = 1e-4,
//!   on ω = 3 rad/s is ≈ ω²δ²/6 ≈ 1.5e-8, far inside);
//! - Time: outputs after `fmi2DoStep(t, h)` are for t + h; a step at 0.5 s switches on the step
//!   that ends at 0.5 s whether t is a running sum (fmpy) or an index times h;
//! - Table: linear interpolation between samples, held outside, the slope as the rate;
//! - Refusals: a table whose times do not increase, or a kind out of range, is refused at
//!   fmi2ExitInitializationMode naming the parameter.
//! - Descriptions: the committed `modelDescription/Reference/modelDescription.xml`, its FMI 3.0
//!   counterpart and the FMI 3.0 interface contract are what the variable table generates (with
//!   the committed files' own dates): a table change without `cargo xtask model-description`
//!   fails here.

use fmi2_export::{Model, Value};
use fmu_reference::ReferenceGenerator;

type M = ReferenceGenerator;

fn row(name: &str) -> &'static fmi2_export::Variable<M> {
    fmi2_export::variables::find(M::variables(), name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn set(m: &mut M, name: &str, v: f64) {
    assert!(row(name).value.set_number(m, v), "{name} is not settable");
}

fn get(m: &M, name: &str) -> f64 {
    let Value::Real { get, .. } = &row(name).value else {
        panic!("{name} is not Real")
    };
    get(m)
}

/// The outputs of a fresh copy of `m` stepped once from `t - h` to `t`.
fn at(m: &M, t: f64) -> M {
    let mut c = m.clone();
    c.do_step(t - 1e-3, 1e-3).unwrap();
    c
}

#[test]
fn sine_derivatives_match_finite_differences() {
    let mut m = M::new();
    for (n, v) in [
        ("phi.kind", 2.0),
        ("phi.amplitude", 0.4),
        ("phi.angular_frequency", 3.0),
        ("phi.phase", 0.7),
        ("phi.offset", -0.1),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    let d = 1e-4;
    for t in [0.3, 1.1, 2.9] {
        let (lo, mid, hi) = (at(&m, t - d), at(&m, t), at(&m, t + d));
        let rate = (get(&hi, "ref.phi") - get(&lo, "ref.phi")) / (2.0 * d);
        let accel = (get(&hi, "ref.phi_dot") - get(&lo, "ref.phi_dot")) / (2.0 * d);
        let scale = 0.4 * 9.0;
        assert!(
            (get(&mid, "ref.phi_dot") - rate).abs() <= 1e-6 * scale,
            "t = {t}"
        );
        assert!(
            (get(&mid, "ref.phi_ddot") - accel).abs() <= 1e-6 * scale,
            "t = {t}"
        );
        // Value: offset + amplitude sin(ω t + phase).
        assert!((get(&mid, "ref.phi") - (-0.1 + 0.4 * (3.0 * t + 0.7).sin())).abs() < 1e-15);
    }
}

#[test]
fn outputs_are_for_the_end_of_the_step_and_steps_switch_on_the_grid() {
    let mut m = M::new();
    for (n, v) in [
        ("z.kind", 1.0),
        ("z.from", 1.0),
        ("z.to", 3.0),
        ("z.time", 0.5),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    assert_eq!(get(&m, "ref.z"), 1.0);
    // A running-sum clock, as fmpy's: t after 499 additions of 1e-3 is not exactly 0.499.
    let mut t = 0.0;
    let mut summed = m.clone();
    for _ in 0..499 {
        summed.do_step(t, 1e-3).unwrap();
        t += 1e-3;
    }
    assert_eq!(
        get(&summed, "ref.z"),
        1.0,
        "before the step ends at 0.499 + h"
    );
    summed.do_step(t, 1e-3).unwrap();
    assert_eq!(
        get(&summed, "ref.z"),
        3.0,
        "the step ending at 0.5 s reads the switched value"
    );
    let mut indexed = m.clone();
    indexed.do_step(499.0 * 1e-3, 1e-3).unwrap();
    assert_eq!(get(&indexed, "ref.z"), 3.0);
    assert_eq!(get(&indexed, "ref.z_dot"), 0.0);
}

#[test]
fn table_interpolates_and_holds() {
    let mut m = M::new();
    set(&mut m, "psi.kind", 3.0);
    set(&mut m, "psi.table_points", 3.0);
    for (k, (t, v)) in [(1.0, 0.0), (2.0, 0.5), (4.0, -0.5)].iter().enumerate() {
        set(&mut m, &format!("psi.table.t[{}]", k + 1), *t);
        set(&mut m, &format!("psi.table.v[{}]", k + 1), *v);
    }
    m.exit_initialization().unwrap();
    for (t, value, rate) in [
        (0.5, 0.0, 0.0),
        (1.5, 0.25, 0.5),
        (3.0, 0.0, -0.5),
        (5.0, -0.5, 0.0),
    ] {
        let s = at(&m, t);
        assert!(
            (get(&s, "ref.psi") - value).abs() < 1e-12,
            "t = {t}: {}",
            get(&s, "ref.psi")
        );
        assert_eq!(get(&s, "ref.psi_dot"), rate, "t = {t}");
        assert_eq!(get(&s, "ref.psi_ddot"), 0.0);
    }
}

#[test]
fn invalid_tables_and_kinds_are_refused_by_name() {
    let mut m = M::new();
    set(&mut m, "theta.kind", 3.0);
    set(&mut m, "theta.table_points", 2.0);
    set(&mut m, "theta.table.t[1]", 1.0);
    set(&mut m, "theta.table.t[2]", 1.0);
    let e = m.exit_initialization().unwrap_err();
    assert!(
        e.contains("theta.table.t[2]") && e.contains("strictly"),
        "{e}"
    );
    // Kinds beyond the table range cannot be set through the C ABI (the wrapper checks the
    // row's range); the model refuses them too, for a state restored from bytes.
    let mut m = M::new();
    set(&mut m, "z.kind", 7.0);
    let e = m.exit_initialization().unwrap_err();
    assert!(e.contains("z.kind"), "{e}");
}

/// The FMI layer's bulk path reads the model's Real blocks instead of the rows: every block
/// element must be its row's value to the bit (a block at the wrong place or left behind by one
/// of the model's writers shows), and no block may be ignored by the layer.
fn assert_blocks_are_rows(m: &M, at: &str) {
    fmi2_export::instance::check_real_blocks::<M>().unwrap();
    assert_eq!(M::real_blocks().len(), 6, "one per channel");
    if let Err(e) = fmi2_export::instance::check_real_blocks_match_rows(m) {
        panic!("{at}: {e}");
    }
}

#[test]
fn real_blocks_hold_the_outputs_at_every_step() {
    let mut m = M::new();
    assert_blocks_are_rows(&m, "new");
    // Every channel moving, each of a different kind, so a block mixed up between channels or
    // fields shows.
    for (n, v) in [
        ("z.kind", 2.0),
        ("z.amplitude", 1.0),
        ("z.angular_frequency", 0.5),
        ("phi.kind", 1.0),
        ("phi.to", 0.1),
        ("phi.time", 0.02),
        ("theta.kind", 2.0),
        ("theta.amplitude", 0.2),
        ("theta.angular_frequency", 3.0),
        ("theta.phase", 0.4),
        ("psi.value", -0.3),
        ("x.kind", 2.0),
        ("x.amplitude", 2.0),
        ("x.angular_frequency", 1.5),
        ("y.kind", 3.0),
        ("y.table_points", 2.0),
        ("y.table.t[2]", 1.0),
        ("y.table.v[2]", 4.0),
    ] {
        set(&mut m, n, v);
    }
    m.update_outputs().unwrap();
    assert_blocks_are_rows(&m, "before initialization");
    m.exit_initialization().unwrap();
    for i in 0..50 {
        m.do_step(i as f64 * 0.01, 0.01).unwrap();
        assert_blocks_are_rows(&m, &format!("step {i}"));
    }
}

#[test]
fn state_round_trips() {
    let mut m = M::new();
    set(&mut m, "z.kind", 2.0);
    set(&mut m, "z.amplitude", 1.0);
    set(&mut m, "z.angular_frequency", 0.5);
    m.exit_initialization().unwrap();
    m.do_step(0.0, 0.01).unwrap();
    let mut bytes = Vec::new();
    m.save(&mut bytes);
    let back = M::load(&bytes).unwrap();
    assert_eq!(back, m);
    assert_blocks_are_rows(&back, "loaded");
    assert!(M::load(&bytes[..bytes.len() - 1]).is_err());
}

/// A sine whose rate a·ω overflows (found by fmi-fuzz: `ref.psi_dot` read as inf with fmi2OK):
/// refused naming the output, at initialization and at a step, and the outputs stay finite.
#[test]
fn overflowing_outputs_are_refused_by_name() {
    let mut m = M::new();
    for (n, v) in [
        ("psi.kind", 2.0),
        ("psi.amplitude", 1e300),
        ("psi.angular_frequency", 1e300),
    ] {
        set(&mut m, n, v);
    }
    let e = m.exit_initialization().unwrap_err();
    assert!(e.contains("`ref.psi_dot`") && e.contains("psi"), "{e}");
    // Position channel: a table whose slope overflows between two nearly equal times, met only
    // once the run reaches them.
    let mut m = M::new();
    for (n, v) in [
        ("x.kind", 3.0),
        ("x.table_points", 2.0),
        ("x.table.t[1]", 0.001),
        ("x.table.t[2]", 0.001 + 1e-15),
        ("x.table.v[2]", 1e300),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    let e = m.do_step(0.0, 0.001 + 5e-16).unwrap_err();
    assert!(e.contains("`ref.x") && e.contains("channel `x`"), "{e}");
    for name in ["ref.x", "ref.x_dot", "ref.x_ddot"] {
        assert!(get(&m, name).is_finite(), "{name} = {}", get(&m, name));
    }
}

/// The horizontal position channels appended after the attitude-loop ones: a sine on x and a
/// step on y give the controller's position references with their derivatives, and the four
/// original channels keep their value references 0..=179.
#[test]
fn position_channels_follow_the_attitude_channels() {
    assert_eq!(
        M::variables()
            .iter()
            .position(|v| v.name == "ref.x")
            .unwrap(),
        180
    );
    let mut m = M::new();
    for (n, v) in [
        ("x.kind", 2.0),
        ("x.amplitude", 2.0),
        ("x.angular_frequency", 0.5),
        ("y.kind", 1.0),
        ("y.from", -1.0),
        ("y.to", 3.0),
        ("y.time", 0.5),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    let s = at(&m, 1.0);
    // Analytic: x = 2 sin(0.5 t), x' = cos(0.5 t), x'' = -0.5 sin(0.5 t); y after the switch.
    let t: f64 = 1.0;
    assert!((get(&s, "ref.x") - 2.0 * (0.5 * t).sin()).abs() < 1e-15);
    assert!((get(&s, "ref.x_dot") - (0.5 * t).cos()).abs() < 1e-15);
    assert!((get(&s, "ref.x_ddot") + 0.5 * (0.5 * t).sin()).abs() < 1e-15);
    assert_eq!(get(&s, "ref.y"), 3.0);
    assert_eq!(get(&s, "ref.y_dot"), 0.0);
}

#[test]
fn committed_descriptions_and_interface_match_the_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let fmi2 = "modelDescription/Reference/modelDescription.xml";
    if let Err(e) =
        fmi2_export::describe::check_committed::<fmu_reference::ReferenceGenerator>(&root, fmi2)
    {
        panic!("{e}");
    }
}
