//! Helpers shared by the host tests: locating the FMU and scenarios, running a scenario.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use cosim::scenario::Scenario;
use cosim::RunRecord;
use fmi_import::{Fmu, Instance, LogRouter};
use quadrotor_plant::{build_plant, PlantKind};
use rapier_plant::metrics::{self, RunMetrics};

/// The workspace root.
pub fn root() -> PathBuf {
    cosim::paths::workspace_root()
}

/// `$FTSTA_FMU`, else target/fmu/FtStaController.fmu; panics with what to do if it is missing.
pub fn fmu_path() -> PathBuf {
    let p = cosim::paths::controller_fmu(None);
    assert!(
        p.is_file(),
        "no FMU at {}: run `cargo xtask fmu` first (or set FTSTA_FMU)",
        p.display()
    );
    p
}

/// The real FMU, loaded.
pub fn load_fmu() -> Fmu {
    Fmu::load(&fmu_path()).unwrap_or_else(|e| panic!("loading the FMU: {e}"))
}

/// An instance `name` of `fmu` logging to `router` (`logging`: fmi2 debug logging on), set up
/// at t = 0 and taken through initialization mode: ready for its first step.
pub fn initialized<'a>(
    fmu: &'a Fmu,
    name: &str,
    router: &Arc<LogRouter>,
    logging: bool,
) -> Instance<'a> {
    let mut inst = fmu.instantiate(name, router.clone(), logging).unwrap();
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// A shipped scenario by name.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&root().join("scenarios").join(format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `scenario` with `fmu` around a fresh plant of `kind`.
pub fn run(fmu: &Fmu, scenario: &Scenario, kind: PlantKind) -> (RunRecord, RunMetrics) {
    let mut plant = build_plant(kind, &scenario.file.plant, &scenario.file.initial_state).unwrap();
    let record = cosim::run(fmu, plant.as_mut(), scenario, cosim::Watch::default()).unwrap();
    let m = metrics::measure(scenario, kind.name(), &record);
    (record, m)
}

/// Runs `campaign` as `count` shards below `tmp` (one thread each), merges them, and asserts
/// that `runs.csv`, `report` and `campaign.json` of the merge equal those of the plain run in
/// `plain` byte for byte, and that no shard alone was complete. Returns the merged run count and
/// the shards' folders.
pub fn assert_shards_merge_to_plain(
    campaign: &rapier_plant::campaign::Campaign,
    fmu: &Fmu,
    plain: &std::path::Path,
    tmp: &std::path::Path,
    count: usize,
    report: &str,
) -> (usize, Vec<PathBuf>) {
    use rapier_plant::campaign::{merge, sweep, Shard};
    let dirs: Vec<PathBuf> = (1..=count)
        .map(|index| {
            let d = tmp.join(format!("shard{index}"));
            let s = sweep(
                campaign,
                fmu,
                &d,
                Some(1),
                Some(Shard { index, count }),
                false,
            )
            .unwrap();
            assert!(!s.complete, "shard {index}/{count} alone complete");
            d
        })
        .collect();
    let merged = tmp.join("merged");
    let runs = merge(&dirs, &merged).unwrap();
    for f in ["runs.csv", report, "campaign.json"] {
        assert!(
            std::fs::read(plain.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "{f} of {} differs between the plain run and {count} shards merged",
            campaign.name
        );
    }
    (runs, dirs)
}
