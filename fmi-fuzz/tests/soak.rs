//! Soak: 10^6 steps of one instance through the C ABI, with a state get / serialize /
//! deserialize / set / free round trip every 1,000 steps; resident memory must stay flat.
//!
//! Alone in its test binary so no other test allocates in the process while it measures.

mod common;

use common::drive::Loop;
use fmi_fuzz::direct::Instance;

const STEPS: u64 = 1_000_000;
const ROUND_TRIP_EVERY: u64 = 1_000;
/// Memory is compared from this step on: by then every buffer the loop and the FMU use has
/// reached its working size.
const WARM_UP: u64 = 50_000;
/// Allowed growth of the resident set after warm-up. A leak of one state per round trip
/// (~800 bytes x 950 round trips) would be ~0.75 MiB, of one 24-byte object per step 23 MiB;
/// 256 KiB is far below the first yet well above the allocator's page-level noise (a few pages).
const MAX_GROWTH_BYTES: i64 = 256 * 1024;

/// Resident set size from /proc/self/statm (pages × page size), bytes.
fn resident_bytes() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: i64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("resident field of statm");
    // SAFETY: sysconf has no preconditions.
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as i64
}

#[test]
fn a_million_steps_with_state_round_trips_keep_resident_memory_flat() {
    let fmu = common::fmu();
    let mut inst = Instance::new(fmu, "soak").expect("instantiate");
    let mut lp = Loop::start(&mut inst, 3, 0.001).expect("initialize");
    let started = std::time::Instant::now();
    let mut after_warm_up = 0;
    let mut peak = 0;
    let mut size = 0;
    for k in 1..=STEPS {
        lp.step(&mut inst).expect("step");
        if k % ROUND_TRIP_EVERY == 0 {
            size = inst.state_round_trip().expect("state round trip");
            assert!(
                lp.out.iter().all(|x| x.is_finite()),
                "non-finite output at step {k}: {:?}",
                lp.out
            );
            let rss = resident_bytes();
            if k == WARM_UP {
                after_warm_up = rss;
            }
            if k >= WARM_UP {
                peak = peak.max(rss);
            }
        }
    }
    let end = resident_bytes();
    let growth = peak - after_warm_up;
    println!(
        "soak: {STEPS} steps, {} state round trips of {size} bytes in {:.1} s; resident memory \
         {:.2} MiB after {WARM_UP} steps, peak {:.2} MiB, {:.2} MiB at the end: growth {} KiB \
         (bound {} KiB)",
        STEPS / ROUND_TRIP_EVERY,
        started.elapsed().as_secs_f64(),
        after_warm_up as f64 / 1048576.0,
        peak as f64 / 1048576.0,
        end as f64 / 1048576.0,
        growth / 1024,
        MAX_GROWTH_BYTES / 1024
    );
    assert!(
        growth < MAX_GROWTH_BYTES,
        "resident memory grew by {growth} bytes after warm-up (bound {MAX_GROWTH_BYTES})"
    );
}
