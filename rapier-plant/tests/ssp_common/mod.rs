//! What the SSP tests share: the workspace's built files, the masters' options and the plant
//! FMU's state outputs as fields of the plant library's state.

use std::path::PathBuf;

use cosim::ssp::{Master, RunOptions};
use quadrotor_plant::PlantState;

/// The workspace root.
pub fn root() -> PathBuf {
    cosim::paths::workspace_root()
}

/// `p`, which `cargo xtask fmu` writes.
pub fn need(p: PathBuf) -> PathBuf {
    assert!(
        p.is_file(),
        "no {}: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

/// `master` to `stop` s in steps of `step` s.
pub fn options(master: Master, stop: f64, step: f64) -> RunOptions {
    RunOptions {
        master,
        stop_time: Some(stop),
        step: Some(step),
    }
}

/// A field of the plant library's state.
pub type Field = fn(&PlantState) -> f64;

/// The plant FMU's state outputs (world frame position and velocity, ZYX Euler angles, body
/// rates) and the field of [`PlantState`] each one is.
pub const STATE_COLUMNS: [(&str, Field); 10] = [
    ("plant.x", |s| s.position[0]),
    ("plant.y", |s| s.position[1]),
    ("plant.z", |s| s.position[2]),
    ("plant.vz", |s| s.velocity[2]),
    ("plant.phi", |s| s.euler[0]),
    ("plant.theta", |s| s.euler[1]),
    ("plant.psi", |s| s.euler[2]),
    ("plant.p", |s| s.body_rates[0]),
    ("plant.q", |s| s.body_rates[1]),
    ("plant.r", |s| s.body_rates[2]),
];

/// The columns of [`STATE_COLUMNS`] `plant.<name>` for the space-separated `names`, in that
/// order.
pub fn state_columns(names: &str) -> Vec<(String, Field)> {
    names
        .split_whitespace()
        .map(|n| {
            let column = format!("plant.{n}");
            let (_, of) = STATE_COLUMNS
                .iter()
                .find(|(c, _)| *c == column)
                .unwrap_or_else(|| panic!("no state column {column}"));
            (column, *of)
        })
        .collect()
}
