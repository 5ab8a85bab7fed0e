//! Criterion benchmarks of the plant side: one plant step (rapier and RK4) and the whole
//! closed loop (the host's master loop, the FMU through its C ABI, the plant) on the
//! paper-fault scenario. The closed-loop groups report throughput in communication steps per
//! second; at 1 kHz the real-time factor (simulated s per wall s) is that number / 1000.
//!
//! `cargo bench -p rapier-plant --bench plant` (run `cargo xtask fmu` first for the closed
//! loop; `FTSTA_FMU` overrides the FMU path).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ftsta_control::VehicleParams;
use quadrotor_plant::{build_plant, FaultEvent, FaultKind, InitialState, PlantConfig, PlantKind};

use cosim::scenario::Scenario;
use fmi_import::Fmu;

const KINDS: [PlantKind; 2] = [PlantKind::Rapier, PlantKind::Ode];

fn repo() -> PathBuf {
    cosim::paths::workspace_root()
}

fn plant_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_step");
    let config = PlantConfig {
        faults: vec![FaultEvent {
            time: 0.0,
            rotor: 4,
            kind: FaultKind::Speed,
            level: Some(0.4),
        }],
        ..PlantConfig::default()
    };
    let initial = InitialState {
        position: [0.0, 0.0, 2.0],
        ..InitialState::default()
    };
    let hover = VehicleParams::default().hover_speed_squared().sqrt();
    // Rotor 4 commanded up to make its thrust: the body stays near hover, so the step costs
    // what it costs in flight.
    let cmd = [hover, hover, hover, hover / 0.4f64.sqrt()];
    for kind in KINDS {
        let mut plant = build_plant(kind, &config, &initial).unwrap();
        plant.set_rotor_commands(&cmd);
        g.bench_function(BenchmarkId::from_parameter(kind.name()), |b| {
            b.iter(|| {
                plant.step(black_box(1e-3));
                black_box(plant.state())
            })
        });
    }
    g.finish();
}

fn closed_loop(c: &mut Criterion) {
    let path = cosim::paths::controller_fmu(None);
    let fmu = match Fmu::load(&path) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("skipping closed_loop: {e} (run `cargo xtask fmu` first)");
            return;
        }
    };
    let mut sc = Scenario::load(&repo().join("scenarios/paper-fault.toml")).unwrap();
    // The first simulated second of the paper's fault scenario (the fault transient included).
    sc.file.duration = 1.0;
    sc.steps = (sc.file.duration / sc.file.step).round() as usize;
    let mut g = c.benchmark_group("closed_loop_paper_fault_1s");
    g.sample_size(20);
    g.throughput(Throughput::Elements(sc.steps as u64));
    for kind in KINDS {
        g.bench_function(BenchmarkId::from_parameter(kind.name()), |b| {
            b.iter(|| {
                let mut plant = build_plant(kind, &sc.file.plant, &sc.file.initial_state).unwrap();
                let record =
                    cosim::run(&fmu, plant.as_mut(), &sc, cosim::Watch::default()).unwrap();
                assert_eq!(record.outcome, cosim::Outcome::Completed);
                black_box(record.samples.len())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, plant_step, closed_loop);
criterion_main!(benches);
