//! 16 instances stepped concurrently on 8 threads through the C ABI of the real `.so` (same
//! process) give results bit-identical to the same 16 runs one after another.

mod common;

use std::sync::Barrier;

use common::drive::Loop;
use fmi_fuzz::direct::Instance;

const INSTANCES: usize = 16;
const THREADS: usize = 8;
/// Steps per instance: 10 s of flight at 2 ms, enough for the estimator and the integrals to
/// move far from their initial values.
const STEPS: usize = 5_000;
const H: f64 = 0.002;

/// The bits of every output after every step of instance `i` run alone on this thread.
fn run_alone(i: usize) -> Vec<u64> {
    let fmu = common::fmu();
    let mut inst = Instance::new(fmu, &format!("seq{i}")).expect("instantiate");
    let mut lp = Loop::start(&mut inst, i, H).expect("initialize");
    let mut bits = Vec::with_capacity(STEPS * 16);
    for _ in 0..STEPS {
        lp.step(&mut inst).expect("step");
        bits.extend(lp.out.iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn sixteen_instances_on_eight_threads_match_sequential_runs_bit_for_bit() {
    let fmu = common::fmu();
    let sequential: Vec<Vec<u64>> = (0..INSTANCES).map(run_alone).collect();
    // Different instances must not give the same trajectory, or the comparison proves little.
    assert_ne!(sequential[0], sequential[1]);

    let barrier = Barrier::new(THREADS);
    let concurrent: Vec<(usize, Vec<u64>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|th| {
                let barrier = &barrier;
                scope.spawn(move || {
                    // Each thread owns two instances and alternates between them step by step,
                    // so instances interleave on a thread as well as across threads.
                    let ids = [th, th + THREADS];
                    let mut insts: Vec<Instance> = ids
                        .iter()
                        .map(|i| Instance::new(fmu, &format!("par{i}")).expect("instantiate"))
                        .collect();
                    let mut loops: Vec<Loop> = ids
                        .iter()
                        .zip(insts.iter_mut())
                        .map(|(&i, inst)| Loop::start(inst, i, H).expect("initialize"))
                        .collect();
                    let mut bits: Vec<Vec<u64>> =
                        (0..2).map(|_| Vec::with_capacity(STEPS * 16)).collect();
                    barrier.wait();
                    for _ in 0..STEPS {
                        for j in 0..2 {
                            loops[j].step(&mut insts[j]).expect("step");
                            bits[j].extend(loops[j].out.iter().map(|x| x.to_bits()));
                        }
                    }
                    ids.into_iter().zip(bits).collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("thread"))
            .collect()
    });
    assert_eq!(concurrent.len(), INSTANCES);
    for (i, bits) in concurrent {
        // Bit-identical, no tolerance: the same arithmetic on the same inputs, so any
        // difference is shared state between instances or a data race.
        if let Some(k) = (0..bits.len()).find(|&k| bits[k] != sequential[i][k]) {
            panic!(
                "instance {i}: output {} at step {} differs: {} concurrently vs {} alone",
                common::drive::outputs(&fmu.md)[k % 16],
                k / 16,
                f64::from_bits(bits[k]),
                f64::from_bits(sequential[i][k])
            );
        }
    }
    println!(
        "concurrency: {INSTANCES} instances x {STEPS} steps on {THREADS} threads, {} output values bit-identical to the sequential runs",
        INSTANCES * STEPS * 16
    );
}
