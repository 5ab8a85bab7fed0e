//! State campaign: serialize -> mutate -> deserialize -> set -> step -> read, on each FMU, in
//! child processes (crash and hang caught), every call checked by the FMI 2.0.4 oracle: no
//! fatal status, no status the state machine forbids, every Real read with fmi2OK finite.
//!
//! The mutations ([`fmi_fuzz::gen::state_mutation`]) keep the frame valid (payload length and
//! CRC recomputed), so the model's own loader is what must refuse: mostly one CBOR value of the
//! model data replaced by an extreme one (NaN, ±inf, 1e308, -1, 0, 2^63, a 64 KiB string, 300
//! nested maps), which on the controller and the reference (not CBOR) is one damaged byte.
//!
//! Mutations per FMU: `FMI_FUZZ_STATE_MUTATIONS` (default 60, a few seconds; the documented
//! campaign runs 10,000), seed `FMI_FUZZ_SEED`, timeout per child `FMI_FUZZ_TIMEOUT`.

mod common;

use std::time::Instant;

use fmi_fuzz::calls::{Call, Mutation, Record, Sequence};
use fmi_fuzz::gen::{
    mutated_round, prologue_with, save_state_of_instance_0, state_sequence, Names,
};
use fmi_fuzz::oracle::Oracle;
use proptest::collection::vec;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[test]
fn mutated_states_of_the_controller_are_refused_or_run_finite() {
    campaign("FtStaController");
}

#[test]
fn mutated_states_of_the_plant_are_refused_or_run_finite() {
    campaign("QuadrotorPlant");
}

#[test]
fn mutated_states_of_the_reference_are_refused_or_run_finite() {
    campaign("Reference");
}

/// Statuses by code (OK, Warning, Discard, Error, Fatal, Pending).
type Tally = [usize; 6];

fn add(t: &mut Tally, r: &Record) {
    if let Some(s) = r.status {
        t[(s as usize).min(5)] += 1;
    }
}

fn show(t: &Tally) -> String {
    format!(
        "OK {} / Warning {} / Discard {} / Error {} / Fatal {}",
        t[0], t[1], t[2], t[3], t[4]
    )
}

fn campaign(model_identifier: &str) {
    let fmu = common::fmu_of(model_identifier);
    let target = common::env_number("FMI_FUZZ_STATE_MUTATIONS", 60) as usize;
    let seed = common::env_number("FMI_FUZZ_SEED", 0x7374_6174_6573_3031);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let names = Names::of(&fmu.md);
    let strategy = vec(state_sequence(&names, 1..=25), 1..=4);
    let started = Instant::now();
    let (mut mutations, mut children, mut calls) = (0usize, 0usize, 0usize);
    let (mut deserialized, mut stepped, mut all) =
        (Tally::default(), Tally::default(), Tally::default());
    let mut finite_reads = 0usize;
    while mutations < target {
        let seqs: Vec<Sequence> = strategy
            .new_tree(&mut runner)
            .expect("the strategy always yields")
            .current();
        let fail = |why: String, culprit: Vec<&Sequence>| -> ! {
            let json = serde_json::to_string_pretty(&culprit).expect("serializes");
            panic!(
                "{model_identifier}: {why}\nreproducer (save as fmi-fuzz/corpus/<name>.json \
                 and replay with `fmi-fuzz-run --fmu DIR FILE`):\n{json}"
            )
        };
        let records =
            common::run_child_on(fmu, &seqs).unwrap_or_else(|why| fail(why, seqs.iter().collect()));
        children += 1;
        for (k, seq) in seqs.iter().enumerate() {
            let mine: Vec<Record> = records.iter().filter(|r| r.seq == k).cloned().collect();
            if let Err(why) = Oracle::check(&fmu.md, seq, &mine) {
                fail(why, vec![seq]);
            }
            // Steps of the warm-up (before the first deserialization) are not counted.
            let first_round = seq
                .calls
                .iter()
                .position(|c| matches!(c, Call::DeSerializeFMUstate { .. }))
                .unwrap_or(seq.calls.len());
            for r in mine.iter().filter(|r| !r.cleanup && !r.done) {
                calls += 1;
                add(&mut all, r);
                match seq.calls.get(r.index) {
                    Some(Call::DeSerializeFMUstate { mutation, .. })
                        if *mutation != Mutation::None =>
                    {
                        mutations += 1;
                        add(&mut deserialized, r);
                    }
                    Some(Call::DoStep { .. }) if r.index > first_round => add(&mut stepped, r),
                    Some(Call::GetReal { .. }) if r.status == Some(0) => {
                        finite_reads += r.reals.len()
                    }
                    _ => {}
                }
            }
        }
    }
    println!(
        "state campaign {model_identifier}: {mutations} mutated states in {children} child \
         processes, {calls} calls in {:.1} s; deserialize: {}; steps after a mutation (or the refusal): {}; all calls: \
         {}; {finite_reads} Reals read with fmi2OK, all finite; 0 hangs (timeout {:?})",
        started.elapsed().as_secs_f64(),
        show(&deserialized),
        show(&stepped),
        show(&all),
        common::timeout()
    );
    assert_eq!(
        all[4], 0,
        "fmi2Fatal seen (the oracle should have caught it)"
    );
}

/// The flown plant of the sweep: integrator `kind`, 1.5 m up, a 40 % thrust fault on rotor 4
/// at 5 ms, 1 mm position noise, 10 steps of 1 ms at 400 rad/s, so the fault has happened and
/// every part of the state is in use.
fn flown_plant(kind: i32) -> Vec<Call> {
    use fmi_fuzz::calls::{Real, Time, Var};
    let name = |n: &str| Var::Name(n.into());
    let parameters = vec![
        Call::SetInteger {
            c: 0,
            vars: ["plant", "fault[1].rotor", "fault[1].kind"]
                .map(name)
                .to_vec(),
            values: vec![kind, 4, 0],
            null_arrays: false,
        },
        Call::SetReal {
            c: 0,
            vars: [
                "initial.z",
                "fault[1].time",
                "fault[1].level",
                "sensor_noise.position",
            ]
            .map(name)
            .to_vec(),
            values: [1.5, 0.005, 0.4, 0.001].map(Real).to_vec(),
            null_arrays: false,
        },
    ];
    let mut calls = prologue_with(0, 0.0, parameters);
    for _ in 0..10 {
        calls.push(Call::SetReal {
            c: 0,
            vars: (1..=4).map(|r| name(&format!("omega_cmd[{r}]"))).collect(),
            values: vec![Real(400.0)],
            null_arrays: false,
        });
        calls.push(Call::DoStep {
            c: 0,
            t: Time::Next,
            h: Real(1e-3),
            no_set_prior: false,
        });
    }
    calls
}

/// The serialized state after `setup`, made in this process through the C ABI (the sweep
/// needs its leaves; the child makes the same state from the same calls).
fn state_after(fmu: &fmi_fuzz::fmu::Fmu, setup: &[Call]) -> Vec<u8> {
    use fmi_fuzz::calls::Var;
    let mut inst = fmi_fuzz::direct::Instance::new(fmu, "sweep").expect("instantiates");
    let vrs = |inst: &fmi_fuzz::direct::Instance, vars: &[Var]| -> Vec<u32> {
        vars.iter()
            .map(|v| match v {
                Var::Name(n) => inst.vr(n).expect("known"),
                Var::Vr(vr) => *vr,
            })
            .collect()
    };
    let (mut ints, mut reals, mut steps) = (Vec::new(), Vec::new(), Vec::new());
    let mut initialized = false;
    for call in setup {
        match call {
            Call::SetInteger { vars, values, .. } => ints.push((vrs(&inst, vars), values.clone())),
            Call::SetReal { vars, values, .. } if !initialized => reals.push((
                vrs(&inst, vars),
                values.iter().map(|r| r.0).collect::<Vec<f64>>(),
            )),
            Call::ExitInitializationMode { .. } => initialized = true,
            Call::SetReal { vars, values, .. } => steps.push((vrs(&inst, vars), values[0].0)),
            _ => {}
        }
    }
    inst.initialize(0.0, |i| {
        for (vr, v) in &ints {
            i.set_integer(vr, v)?;
        }
        for (vr, v) in &reals {
            i.set_real(vr, v)?;
        }
        Ok(())
    })
    .expect("initializes");
    for (k, (vr, v)) in steps.iter().enumerate() {
        inst.set_real(vr, &vec![*v; vr.len()]).expect("sets");
        inst.do_step(k as f64 * 1e-3, 1e-3).expect("steps");
    }
    inst.serialized_state().expect("serializes")
}

/// Rounds per child process of the sweep (each round a few ms in a debug build: well inside
/// the child's timeout).
const SWEEP_ROUNDS_PER_CHILD: usize = 400;

/// Calls per round of the sweep: deserialize, set, read, step, read, set the clean state back.
const ROUND_CALLS: usize = 6;

#[test]
fn every_value_of_a_flown_plant_state_replaced_by_every_extreme() {
    // Not random: every leaf of the plant's model data (both integrators) times every named
    // extreme value, each deserialized, set, stepped and read, checked by the oracle; the
    // admitted ones are listed (each must have run finite or been refused by the step).
    use fmi_fuzz::calls::{Extreme, Mutation, Var};
    use fmi_fuzz::model_data;
    let fmu = common::fmu_of("QuadrotorPlant");
    let outputs: Vec<Var> = Names::of(&fmu.md)
        .outputs()
        .iter()
        .cloned()
        .map(Var::Name)
        .collect();
    let extremes = [
        Extreme::Nan,
        Extreme::Inf,
        Extreme::NegInf,
        Extreme::Huge,
        Extreme::MinusOne,
        Extreme::Zero,
        Extreme::TwoPow63,
        Extreme::LongString,
        Extreme::DeepMap,
    ];
    for kind in [0, 1] {
        let setup = flown_plant(kind);
        let blob = state_after(fmu, &setup);
        let layout = model_data::StateLayout::of(&blob).expect("a well-formed state");
        let tree = model_data::decode(layout.payload).expect("the plant's model data is CBOR");
        let paths = model_data::leaf_paths(&tree);
        assert_eq!(paths.len(), model_data::leaf_count(&tree));
        let rounds: Vec<(usize, Extreme)> = (0..paths.len())
            .flat_map(|at| extremes.map(|e| (at, e)))
            .collect();
        let (mut refused, mut admitted) = (0usize, Vec::new());
        for chunk in rounds.chunks(SWEEP_ROUNDS_PER_CHILD) {
            let mut calls = setup.clone();
            // The serialization is the second of the two calls that save the state.
            let serialize_at = calls.len() + 1;
            calls.extend(save_state_of_instance_0());
            for &(at, value) in chunk {
                // What the restored state shows before it steps is the blob's own: read it too.
                let mutation = Mutation::ModelValue { at, value };
                calls.extend(mutated_round(mutation, &outputs, true));
            }
            let seq = Sequence {
                name: format!("plant-{kind}-sweep"),
                description: String::new(),
                calls,
            };
            let records = common::run_child_on(fmu, std::slice::from_ref(&seq))
                .unwrap_or_else(|e| panic!("plant {kind}: {e}"));
            if let Err(e) = Oracle::check(&fmu.md, &seq, &records) {
                panic!("plant {kind}: {e}");
            }
            let status_at = |i: usize| {
                records
                    .iter()
                    .find(|r| r.index == i && !r.cleanup)
                    .and_then(|r| r.status)
            };
            // The child's state is the one whose leaves are named here.
            let size = records
                .iter()
                .find(|r| r.index == serialize_at && !r.cleanup)
                .and_then(|r| r.size);
            assert_eq!(
                size,
                Some(blob.len()),
                "plant {kind}: the child made another state"
            );
            for (j, &(at, value)) in chunk.iter().enumerate() {
                let first = serialize_at + 1 + ROUND_CALLS * j;
                if status_at(first) == Some(0) {
                    admitted.push(format!(
                        "{} = {value:?}: read {:?}, step {:?}, read {:?}",
                        paths[at],
                        status_at(first + 2),
                        status_at(first + 3),
                        status_at(first + 4)
                    ));
                } else {
                    refused += 1;
                }
            }
        }
        println!(
            "plant {kind}: {} leaves x {} extremes = {} states, {refused} refused, {} admitted:\n  {}",
            paths.len(),
            extremes.len(),
            rounds.len(),
            admitted.len(),
            admitted.join("\n  ")
        );
    }
}
