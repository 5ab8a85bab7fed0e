//! The FMU in the loop around the rapier plant (needs `cargo xtask fmu`).
//!
//! - paper-fault with the fault-aware allocation (mode 1): the peak tracking error of every
//!   channel, as % of the reference amplitude, must stay below the overshoot the paper reports
//!   in Table 3 (z 4.80 %, φ 5.70 %, θ 5.72 %, ψ 15.2 %) — the paper's own figure of merit used
//!   as the acceptance bound;
//! - the fault-unaware allocation (mode 0) on the same fault must be measurably worse: its mean
//!   normalised RMS error at least twice the fault-aware one (or the run crashes);
//! - the FMU's error path: a NaN input is refused (fmi2Discard or worse) with the FMU's own
//!   message, naming the input, routed through the host's logger.

mod host_common;

use std::sync::Arc;

use cosim::scenario::PaperTable;
use cosim::Outcome;
use fmi_import::{FmuError, LogRouter};
use quadrotor_plant::PlantKind;
use rapier_plant::metrics::{paper_values, RunMetrics};

fn table(m: &RunMetrics) -> String {
    let mut s = format!("{} ({:?}):\n", m.scenario, m.outcome);
    for c in &m.channels {
        s.push_str(&format!(
            "  {:>5}: peak |e| = {:8.3} % of amplitude, RMS = {:.3e} {}\n",
            c.channel,
            c.tracking.peak_error_pct.unwrap_or(f64::NAN),
            c.tracking.rms_error,
            c.unit
        ));
    }
    s
}

/// Mean over channels of RMS error / reference amplitude.
fn normalised_rms(m: &RunMetrics) -> f64 {
    m.channels
        .iter()
        .map(|c| c.tracking.rms_error / c.tracking.scale.unwrap())
        .sum::<f64>()
        / 4.0
}

#[test]
fn paper_fault_aware_allocation_meets_table3_and_unaware_is_worse() {
    let fmu = host_common::load_fmu();
    let aware = host_common::scenario("paper-fault");
    let unaware = host_common::scenario("paper-fault-unaware");
    let (_, ma) = host_common::run(&fmu, &aware, PlantKind::Rapier);
    let (_, mu) = host_common::run(&fmu, &unaware, PlantKind::Rapier);
    let report = format!("{}{}", table(&ma), table(&mu));
    println!("{report}");

    assert_eq!(ma.outcome, Outcome::Completed, "{report}");
    let paper = paper_values(PaperTable::Table3);
    let mut failures = Vec::new();
    for (i, c) in ma.channels.iter().enumerate() {
        let peak = c.tracking.peak_error_pct.unwrap();
        let bound = paper[i].1;
        if peak >= bound {
            failures.push(format!(
                "{}: peak |e| {peak:.3} % ≥ Table 3 overshoot {bound} %",
                c.channel
            ));
        }
    }
    assert!(failures.is_empty(), "{}\n{report}", failures.join("\n"));

    let (ra, ru) = (normalised_rms(&ma), normalised_rms(&mu));
    let crashed = matches!(mu.outcome, Outcome::Crashed { .. });
    assert!(
        crashed || ru >= 2.0 * ra,
        "fault-unaware not measurably worse: normalised RMS {ru:.3e} vs {ra:.3e}\n{report}"
    );
}

#[test]
fn the_nominal_run_tracks_within_two_percent_of_amplitude() {
    // Without a fault the paper reports near-perfect tracking; 2 % of the amplitude is the
    // paper's own settling band, and the start (vehicle at rest, reference already moving)
    // is the only place the error can approach it.
    let fmu = host_common::load_fmu();
    let s = host_common::scenario("paper-nominal");
    let (_, m) = host_common::run(&fmu, &s, PlantKind::Rapier);
    println!("{}", table(&m));
    assert_eq!(m.outcome, Outcome::Completed);
    for c in &m.channels {
        // After 1 s the error must have settled inside the band for good.
        let last = c.tracking.last_outside_2pct.unwrap_or(0.0);
        assert!(
            last < 1.0,
            "{}: |e| > 2 % of amplitude until {last} s",
            c.channel
        );
    }
}

#[test]
fn a_nan_input_fails_the_step_with_the_fmus_message_routed_by_the_host() {
    let fmu = host_common::load_fmu();
    let router = Arc::new(LogRouter::new(None));
    let mut inst = host_common::initialized(&fmu, "nan-probe", &router, true);
    let phi = fmu.info().variable("phi").unwrap().value_reference;
    // Setting NaN may itself be refused; either way the step must not succeed silently.
    let set = inst.set_real(&[phi], &[f64::NAN]);
    let step = set.and_then(|_| inst.do_step(0.0, 1e-3));
    match step {
        Err(FmuError::Call { .. }) => {}
        other => panic!("a NaN input was accepted: {other:?}"),
    }
    let messages = router.messages();
    assert!(
        // fmi2Discard (2) or worse, naming the offending input, from this instance.
        messages
            .iter()
            .any(|m| m.instance == "nan-probe" && m.status >= 2 && m.message.contains("phi")),
        "no error message from the FMU reached the host's logger: {messages:?}"
    );
}

#[test]
fn losing_every_rotor_ends_the_run_as_a_crash_at_the_free_fall_time() {
    let losses: String = (1..=4)
        .map(|r| format!("[[plant.faults]]\ntime = 0.5\nrotor = {r}\nkind = \"loss\"\n"))
        .collect();
    let text = format!(
        "duration = 3.0\n[initial_state]\nposition = [0.0, 0.0, 2.0]\n[plant]\nground = true\n{losses}"
    );
    let s = cosim::scenario::Scenario::parse(&text, std::path::Path::new("drop.toml")).unwrap();
    let fmu = host_common::load_fmu();
    // Hovering at 2 m until 0.5 s, then free fall until the airframe's lowest point (1 cm
    // below the centre when level) touches z = 0: t = 0.5 + √(2·1.99/9.81) = 1.1370 s.
    let expected = 0.5 + (2.0f64 * 1.99 / 9.81).sqrt();
    for kind in [PlantKind::Rapier, PlantKind::Ode] {
        let (record, m) = host_common::run(&fmu, &s, kind);
        let Outcome::Crashed { time, reason } = &m.outcome else {
            panic!("{kind}: no crash: {:?}", m.outcome);
        };
        // Impact speed ≈ 6.2 m/s, so the 1 ms step moves the touchdown by ≈ 6 mm ≈ 1 ms;
        // 5 ms also covers contact detection one substep late.
        assert!(
            (time - expected).abs() < 5e-3,
            "{kind}: crash at {time} s, expected {expected}"
        );
        assert!(reason.contains("ground"), "{reason}");
        let last = record.samples.last().unwrap().t;
        assert!(
            last <= time + 1e-3 + 1e-9,
            "{kind}: run went on to {last} s"
        );
    }
}

#[test]
fn problem_only_echo_restricts_the_fmu_to_its_status_categories() {
    // With echo at warning, the master asks the FMU for its logStatus* categories only: a
    // whole run then produces no per-call messages (the FMU declares logCalls).
    let fmu = host_common::load_fmu();
    assert!(fmu.info().log_categories.iter().any(|c| c == "logCalls"));
    let router = Arc::new(LogRouter::new(None));
    let mut inst = fmu.instantiate("quiet", router.clone(), true).unwrap();
    inst.set_debug_logging(false, &[]).unwrap();
    inst.set_debug_logging(true, &["logStatusWarning", "logStatusError"])
        .unwrap();
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 1e-3).unwrap();
    let calls: Vec<_> = router
        .messages()
        .into_iter()
        // The switch-off call itself may be logged before it takes effect.
        .filter(|m| {
            m.category.as_deref() == Some("logCalls")
                && !m.message.starts_with("fmi2SetDebugLogging")
        })
        .collect();
    assert!(calls.is_empty(), "{calls:?}");
}

fn short_scenario(extra_parameters: &str, plant_extra: &str) -> cosim::scenario::Scenario {
    let text = format!(
        "duration = 0.2\n[initial_state]\nposition = [0.0, 0.0, 2.0]\n\
         [reference.phi]\nkind = \"sine\"\namplitude = 0.5\nangular_frequency = 0.5\n\
         [parameters]\n{extra_parameters}\n[plant]\n{plant_extra}\n"
    );
    cosim::scenario::Scenario::parse(&text, std::path::Path::new("short.toml")).unwrap()
}

fn start_error(s: &cosim::scenario::Scenario) -> String {
    let fmu = host_common::load_fmu();
    let mut plant =
        quadrotor_plant::build_plant(PlantKind::Ode, &s.file.plant, &s.file.initial_state).unwrap();
    cosim::run(&fmu, plant.as_mut(), s, cosim::Watch::default())
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_parameter_overrides_are_named_before_the_run_starts() {
    let e = start_error(&short_scenario("\"gains.phi.lamda\" = 3.0", ""));
    assert!(
        e.contains("gains.phi.lamda") && e.contains("no such variable"),
        "{e}"
    );
    assert!(
        e.contains("gains.phi.lambda"),
        "the message lists the real names: {e}"
    );
    let e = start_error(&short_scenario("allocation = 1.5", ""));
    assert!(e.contains("allocation") && e.contains("Integer"), "{e}");
    // A value the FMU itself refuses (gains must be positive) comes back with its message.
    let e = start_error(&short_scenario("\"gains.phi.lambda\" = -1.0", ""));
    assert!(
        e.contains("fmi2SetReal") && e.contains("gains.phi.lambda") && e.contains("allowed"),
        "{e}"
    );
}

#[test]
fn sensor_noise_is_reproducible_from_the_seed() {
    let noisy = "[plant.sensor_noise]\neuler = 0.001\nrotor_speeds = 1.0";
    let fmu = host_common::load_fmu();
    let mut a = short_scenario("", noisy);
    let b = a.clone();
    let (ra, _) = host_common::run(&fmu, &a, PlantKind::Ode);
    let (rb, _) = host_common::run(&fmu, &b, PlantKind::Ode);
    a.file.seed = 7;
    let (rc, _) = host_common::run(&fmu, &a, PlantKind::Ode);
    let (clean, _) = host_common::run(&fmu, &short_scenario("", ""), PlantKind::Ode);
    let omega1 = |r: &cosim::RunRecord| -> Vec<f64> {
        r.samples.iter().map(|s| s.outputs.omega_cmd[0]).collect()
    };
    // Same seed: bit-identical commands. Another seed, or no noise: different.
    assert_eq!(omega1(&ra), omega1(&rb));
    assert_ne!(omega1(&ra), omega1(&rc));
    assert_ne!(omega1(&ra), omega1(&clean));
}
