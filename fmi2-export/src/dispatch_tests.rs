//! The bulk Real path against the rows: a small model with blocks of inputs, tunable and
//! fixed parameters and outputs beside rows in no block, driven with value-reference lists
//! from a fixed pseudo-random sequence (runs, gaps, descending and repeated references, bad
//! values). The reference is the rows alone: `RealRange::contains`, the causality rules of
//! `check_settable` and the rows' setters and getters, one value at a time.
use super::*;
use crate::call::{check_set, Version};
use crate::machine::MachineState;
use crate::variables::RealBlock;
use crate::variables::VarType;

#[derive(Clone, Debug, PartialEq)]
struct Toy {
    inputs: [f64; 4],
    loose: f64,
    params: [f64; 3],
    fixed: [f64; 2],
    out: [f64; 3],
    /// What `changed` of the input block mirrors, as a model's struct would.
    mirror: [f64; 4],
    stale: bool,
}

macro_rules! row {
    // A Real row whose setter marks the model stale (and, for the input block, keeps the mirror
    // too, as `changed` does).
    ($name:literal, $c:ident, $v:ident, $range:expr, $($f:tt)+) => {
        real_row!($name, $c, $v, $range, |m| m.$($f)+, Some(|m, v| {
            m.$($f)+ = v;
            m.stale = true;
        }))
    };
}

macro_rules! input {
    ($name:literal, $range:expr, $i:literal) => {
        real_row!(
            $name,
            Input,
            Continuous,
            $range,
            |m| m.inputs[$i],
            Some(|m, v| {
                m.inputs[$i] = v;
                m.mirror[$i] = v;
                m.stale = true;
            })
        )
    };
}

macro_rules! real_row {
    ($name:literal, $c:ident, $v:ident, $range:expr, $get:expr, $set:expr) => {
        Variable::<Toy>::real(
            $name,
            "",
            Causality::$c,
            Variability::$v,
            "",
            $range,
            $get,
            $set,
        )
    };
}

static TABLE: &[Variable<Toy>] = &[
    // 0..3: input block.
    input!("in[1]", RealRange::FINITE, 0),
    input!("in[2]", RealRange::NON_NEGATIVE, 1),
    input!("in[3]", RealRange::open(-1.0, 1.0), 2),
    input!("in[4]", RealRange::closed(-2.0, 2.0), 3),
    // 4: an input in no block.
    row!("loose", Input, Continuous, RealRange::POSITIVE, loose),
    // 5..7: tunable parameters, a block.
    row!(
        "p[1]",
        Parameter,
        Tunable,
        RealRange::closed(0.0, 1.0),
        params[0]
    ),
    row!(
        "p[2]",
        Parameter,
        Tunable,
        RealRange::open(0.0, 10.0),
        params[1]
    ),
    row!("p[3]", Parameter, Tunable, RealRange::FINITE, params[2]),
    // 8: an Integer between the blocks.
    Variable::integer(
        "n",
        "",
        Causality::Parameter,
        Variability::Tunable,
        crate::variables::IntRange {
            min: 0,
            max: 3,
            even: false,
        },
        |_| 0,
        Some(|_, _| {}),
    ),
    // 9..10: fixed parameters, a block.
    row!("f[1]", Parameter, Fixed, RealRange::POSITIVE, fixed[0]),
    row!("f[2]", Parameter, Fixed, RealRange::FINITE, fixed[1]),
    // 11..13: outputs, a block.
    real_row!(
        "o[1]",
        Output,
        Discrete,
        RealRange::FINITE,
        |m| m.out[0],
        None
    ),
    real_row!(
        "o[2]",
        Output,
        Discrete,
        RealRange::FINITE,
        |m| m.out[1],
        None
    ),
    real_row!(
        "o[3]",
        Output,
        Discrete,
        RealRange::FINITE,
        |m| m.out[2],
        None
    ),
];

static BLOCKS: &[RealBlock<Toy>] = &[
    RealBlock {
        first: 0,
        len: 4,
        values: |m| &m.inputs,
        values_mut: Some(|m| &mut m.inputs),
        changed: |m| {
            m.mirror = m.inputs;
            m.stale = true;
        },
    },
    RealBlock {
        first: 5,
        len: 3,
        values: |m| &m.params,
        values_mut: Some(|m| &mut m.params),
        changed: |m| m.stale = true,
    },
    RealBlock {
        first: 9,
        len: 2,
        values: |m| &m.fixed,
        values_mut: Some(|m| &mut m.fixed),
        changed: |m| m.stale = true,
    },
    RealBlock::outputs(11, 3, |m| &m.out),
];

impl Model for Toy {
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const GUID: &'static str = "{00000000-0000-0000-0000-000000000000}";
    const VERSION: &'static str = "0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 0.1);
    fn variables() -> &'static [Variable<Self>] {
        TABLE
    }
    fn new() -> Self {
        Toy {
            inputs: [0.0; 4],
            loose: 1.0,
            params: [0.5, 1.0, 0.0],
            fixed: [1.0, 0.0],
            out: [7.0, 8.0, 9.0],
            mirror: [0.0; 4],
            stale: false,
        }
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        Ok(())
    }
    fn save(&self, _out: &mut Vec<u8>) {}
    fn load(_bytes: &[u8]) -> Result<Self, String> {
        Err("not saved".into())
    }
    fn real_blocks() -> &'static [RealBlock<Self>] {
        BLOCKS
    }
}

/// The rows' verdict on setting `vrs` = `values` in `state` (a state `mask::SET` admits):
/// whether every value passes, one at a time.
fn rows_accept(vrs: &[u32], values: &[f64], state: MachineState) -> bool {
    vrs.iter().zip(values).all(|(&r, &v)| {
        check_set::<Toy>((Version::Fmi2, state), r, VarType::Real, |val| match val {
            Value::Real { range, .. } if !range.contains(v) => Some(String::new()),
            _ => None,
        })
        .is_ok()
    })
}

/// The rows applying `values` one at a time (the mirror kept by the setters).
fn rows_apply(model: &mut Toy, vrs: &[u32], values: &[f64]) {
    for (&r, &v) in vrs.iter().zip(values) {
        if let Value::Real { set: Some(set), .. } = &TABLE[r as usize].value {
            set(model, v);
        }
    }
}

/// A fixed pseudo-random sequence (64-bit LCG, Knuth's constants).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// `n` values: one of [`PROBES`] one time in `one_probe_in`, else a good value in
    /// [0.25, 0.745] (inside every range of the table), so that whole calls get through.
    fn values(&mut self, n: usize, one_probe_in: u64) -> Vec<f64> {
        (0..n)
            .map(|_| {
                if self.below(one_probe_in) == 0 {
                    PROBES[self.below(PROBES.len() as u64) as usize]
                } else {
                    0.25 + self.below(100) as f64 / 200.0
                }
            })
            .collect()
    }
}

/// Values around every bound of the table: inside, on, just outside, huge, ±inf, NaN.
const PROBES: [f64; 14] = [
    0.0,
    -0.0,
    0.5,
    -0.5,
    1.0,
    -1.0,
    2.0,
    -2.0,
    10.0,
    1e300,
    -1e300,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

#[test]
fn every_block_is_accepted_and_is_its_rows_storage() {
    check_real_blocks::<Toy>().unwrap();
    assert_eq!(RealDispatch::<Toy>::build().blocks.len(), BLOCKS.len());
}

#[test]
fn bulk_set_and_get_agree_with_the_rows_one_value_at_a_time() {
    let mut dispatch = RealDispatch::<Toy>::build();
    let mut rng = Lcg(20_261_216);
    let n_rows = TABLE.len() as u64;
    let mut accepted = 0;
    let mut long_calls = 0;
    let (mut fast_sets, mut fast_reads) = (0, 0);
    for case in 0..20_000 {
        let n = 1 + rng.below(9) as usize;
        // Mostly runs from a random start (the case the bulk path is for), with jumps,
        // repeats, steps back and references beyond the table mixed in.
        let mut vrs = Vec::with_capacity(n);
        let mut r = rng.below(n_rows + 1) as u32;
        for _ in 0..n {
            vrs.push(r);
            r = match rng.below(8) {
                0 => rng.below(n_rows + 2) as u32,
                1 => r,
                2 => r.saturating_sub(1),
                _ => r + 1,
            };
        }
        let values = rng.values(n, 4);
        for state in [
            MachineState::Instantiated,
            MachineState::InitializationMode,
            MachineState::StepComplete,
        ] {
            let before = matches!(
                state,
                MachineState::Instantiated | MachineState::InitializationMode
            );
            let expected = rows_accept(&vrs, &values, state);
            assert_eq!(
                dispatch.settable(&vrs, &values, before),
                expected,
                "case {case}: {vrs:?} = {values:?} in {state:?}"
            );
            // The fused whole-block path: when it applies, the rows accept and it stores
            // what they store; when it does not, it has stored nothing.
            let mut fast = Toy::new();
            if dispatch.set_whole_block(&mut fast, &vrs, &values, before) {
                fast_sets += 1;
                assert!(expected, "case {case}: {vrs:?} = {values:?} in {state:?}");
                let mut rows = Toy::new();
                rows_apply(&mut rows, &vrs, &values);
                assert_eq!(fast, rows, "case {case}: {vrs:?} = {values:?} fused");
            } else {
                assert_eq!(fast, Toy::new(), "case {case}: {vrs:?} refused, yet stored");
            }
            if !expected {
                continue;
            }
            accepted += 1;
            let mut bulk = Toy::new();
            let mut rows = Toy::new();
            dispatch.apply(&mut bulk, &vrs, &values);
            rows_apply(&mut rows, &vrs, &values);
            assert_eq!(bulk, rows, "case {case}: {vrs:?} = {values:?}");
            // Along the runs the check recorded (all of them, or too many and walked again).
            let runs = dispatch
                .check(&vrs, &values, before)
                .expect("accepted above");
            long_calls += usize::from(runs.count > MAX_RUNS);
            let mut along = Toy::new();
            dispatch.apply_runs(&mut along, &vrs, &values, &runs);
            assert_eq!(
                along, rows,
                "case {case}: {vrs:?} = {values:?} along the runs"
            );
        }
        // Reading: every reference a Real row, then the rows' getters.
        let all_real = vrs.iter().all(|&r| {
            TABLE
                .get(r as usize)
                .is_some_and(|v| matches!(v.value, Value::Real { .. }))
        });
        assert_eq!(dispatch.all_real(&vrs), all_real, "case {case}: {vrs:?}");
        let mut model = Toy::new();
        rows_apply(&mut model, &[0, 1, 5, 9, 10], &[0.1, 0.2, 0.3, 0.4, 0.5]);
        let mut fast_out = vec![f64::NAN; n];
        let fast_read = dispatch.get_whole_block(&model, &vrs, &mut fast_out);
        // The whole-block read only takes calls of Real rows.
        assert!(all_real || !fast_read, "case {case}: {vrs:?}");
        if all_real {
            let mut out = vec![f64::NAN; n];
            dispatch.read(&model, &vrs, &mut out);
            for (o, &r) in out.iter().zip(&vrs) {
                let Value::Real { get, .. } = &TABLE[r as usize].value else {
                    unreachable!()
                };
                assert_eq!(o.to_bits(), get(&model).to_bits(), "case {case}: {vrs:?}");
            }
            if fast_read {
                fast_reads += 1;
                for (f, o) in fast_out.iter().zip(&out) {
                    assert_eq!(f.to_bits(), o.to_bits(), "case {case}: {vrs:?} fused read");
                }
            }
        }
    }
    // The sequence must have exercised the accepting path, not only refusals.
    assert!(accepted > 5_000, "only {accepted} accepted calls");
    // And the fused whole-block paths, both ways.
    assert!(
        fast_sets > 1_000 && fast_reads > 1_000,
        "fused paths taken: {fast_sets} sets, {fast_reads} reads"
    );
    // Calls of up to 9 values mostly form fewer than MAX_RUNS runs; a few must not.
    assert!(
        long_calls > 0,
        "no accepted call had more than {MAX_RUNS} runs"
    );
}

#[test]
fn closed_bounds_are_exactly_the_ranges() {
    let ranges = [
        RealRange::FINITE,
        RealRange::POSITIVE,
        RealRange::NON_NEGATIVE,
        RealRange::open(-1.0, 1.0),
        RealRange::closed(-2.0, 2.0),
        RealRange {
            min: f64::NEG_INFINITY,
            min_open: false,
            max: f64::INFINITY,
            max_open: false,
        },
    ];
    let mut probes: Vec<f64> = PROBES.to_vec();
    for x in [0.0f64, 1.0, -1.0, 2.0, -2.0, f64::MAX, -f64::MAX] {
        probes.extend([x.next_up(), x.next_down()]);
    }
    for range in ranges {
        let (lo, hi) = closed_bounds(&range);
        for &v in &probes {
            assert_eq!(v >= lo && v <= hi, range.contains(v), "{range} at {v:e}");
        }
    }
}

/// A host's per-step call: the same `vr[]` (two blocks) again and again, its values now and then
/// refused, the state moving from initialization to stepping, and now and then another array in
/// between. The planned runs must give what the rows give on every call, and a refused call must
/// store nothing, whatever plan the previous calls left.
#[test]
fn a_repeated_reference_list_is_checked_and_stored_as_the_rows_do_on_every_call() {
    let mut dispatch = RealDispatch::<Toy>::build();
    let mut rng = Lcg(7_042_031);
    let per_step: [u32; 6] = [0, 1, 2, 3, 5, 6];
    let other: [u32; 3] = [9, 10, 0];
    let (mut stored, mut refused) = (0, 0);
    for step in 0..3_000 {
        let state = if step < 100 {
            MachineState::InitializationMode
        } else {
            MachineState::StepComplete
        };
        let before = state == MachineState::InitializationMode;
        let vrs: &[u32] = if rng.below(10) == 0 {
            &other
        } else {
            &per_step
        };
        let values = rng.values(vrs.len(), 16);
        let expected = rows_accept(vrs, &values, state);
        let mut fast = Toy::new();
        if dispatch.set_whole_block(&mut fast, vrs, &values, before) {
            stored += 1;
            assert!(expected, "step {step}: {vrs:?} = {values:?} in {state:?}");
            let mut rows = Toy::new();
            rows_apply(&mut rows, vrs, &values);
            assert_eq!(fast, rows, "step {step}: {vrs:?} = {values:?}");
        } else {
            refused += 1;
            assert_eq!(fast, Toy::new(), "step {step}: {vrs:?} refused, yet stored");
            // The plan only ever refuses what the rows refuse, for the per-step list (all in
            // blocks); the other list is one the fast path may leave to the general one.
            if vrs == per_step {
                assert!(!expected, "step {step}: {vrs:?} = {values:?} refused");
            }
        }
    }
    // Both outcomes occurred, so the test could fail either way.
    assert!(
        stored > 2_000 && refused > 100,
        "{stored} stored, {refused} refused"
    );
}
