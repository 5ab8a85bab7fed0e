//! The bulk Real path of the setters and getters: the variable table resolved once per
//! instance into dense arrays (setting rule, accessors, closed bounds, blocks), so a host's
//! per-step call is checked and copied without walking the table. Version-free: FMI 2's
//! `fmi2SetReal` and FMI 3's `fmi3SetFloat64` both run through it.

use crate::abi::fmi2ValueReference;
use crate::variables::{Causality, RealRange, Value, Variability, Variable};
use crate::Model;

/// When a Real variable may be set, from its causality and variability (FMI 2.0.4 §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum RealRule {
    #[default]
    /// Not a Real variable, or an output: the full check names the problem.
    Refused,
    /// Input or tunable parameter: in every state `mask::SET` admits.
    AnySetState,
    /// Fixed parameter: only before `fmi2ExitInitializationMode`.
    BeforeStepping,
}

/// One value reference as the bulk Real path needs it: the variable table resolved once per
/// instance into a dense array (no enum match, no row of names and descriptions to walk).
struct RealEntry<M> {
    rule: RealRule,
    /// Index into [`RealDispatch::blocks`] of the block holding this variable, or [`NO_BLOCK`].
    block: u32,
    set: Option<fn(&mut M, f64)>,
    get: Option<fn(&M) -> f64>,
}

impl<M> Clone for RealEntry<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for RealEntry<M> {}

/// [`RealEntry::block`] of a variable in no block.
const NO_BLOCK: u32 = u32::MAX;

/// A [`RealBlock`](crate::RealBlock) of the model that passed the checks of [`RealDispatch::build`]: inside the
/// table, Real rows only, one setting rule for all of them, overlapping no earlier block.
pub(crate) struct BlockEntry<M> {
    first: u32,
    len: u32,
    values: fn(&M) -> &[f64],
    values_mut: Option<fn(&mut M) -> &mut [f64]>,
    changed: fn(&mut M),
    /// Every row of the block allows any finite value (the closed bounds are ±`f64::MAX`), so
    /// the range check of a run is the finiteness of its values: one test per value without
    /// loading two bounds.
    finite_only: bool,
}

impl<M> Clone for BlockEntry<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for BlockEntry<M> {}

/// Runs recorded by [`RealDispatch::check`]: enough for the calls a host makes per step (one
/// run per block); a call with more runs is walked twice.
const MAX_RUNS: usize = 8;

/// The runs of one `fmi2SetReal` call: (start in `vr[]`, length), the first [`MAX_RUNS`] of
/// `count`.
pub(crate) struct Runs {
    count: usize,
    runs: [(usize, usize); MAX_RUNS],
}

/// The Real dispatch of a model, by value reference.
pub(crate) struct RealDispatch<M> {
    entries: Box<[RealEntry<M>]>,
    /// Per value reference, the smallest and largest value allowed: open ends moved to the next
    /// float inwards, infinite ends to ±`f64::MAX`, so `lo ≤ v ≤ hi` is exactly
    /// [`RealRange::contains`] (finiteness included; NaN fails both comparisons). Non-Real rows
    /// get an empty interval. Kept apart from the entries so a run of values is checked against
    /// two plain slices (a loop the compiler vectorises).
    lo: Box<[f64]>,
    hi: Box<[f64]>,
    blocks: Box<[BlockEntry<M>]>,
    /// The runs of the last call [`RealDispatch::set_whole_block`] planned: a host sets the
    /// same value references on every step, so the next call compares its `vr[]` with these
    /// (one `memcmp`) instead of finding the runs again.
    plan: SetPlan,
}

/// Value references a [`SetPlan`] remembers: a host's per-step call (the controller's 38).
const PLAN_MAX_VRS: usize = 64;

/// One run of a [`SetPlan`]: a contiguous, ascending stretch of `vr[]` inside one settable block.
#[derive(Clone, Copy, Default)]
struct PlannedRun {
    /// Start in the call's `vr[]` / `value[]`.
    at: usize,
    len: usize,
    /// Index into [`RealDispatch::blocks`].
    block: usize,
    /// Start in the block's slice.
    start: usize,
    /// The first value reference (for the bounds).
    vr: usize,
    /// The setting rule of the block's rows.
    rule: RealRule,
}

/// The runs of one `vr[]` array that [`RealDispatch::set_whole_block`] takes; only the value
/// references and the table decide them, so a plan stays right for the instance's life.
struct SetPlan {
    vrs: [fmi2ValueReference; PLAN_MAX_VRS],
    /// Number of value references; `usize::MAX` before the first plan (matches no call).
    len: usize,
    runs: [PlannedRun; MAX_RUNS],
    count: usize,
}

impl SetPlan {
    fn empty() -> Self {
        SetPlan {
            vrs: [0; PLAN_MAX_VRS],
            len: usize::MAX,
            runs: [PlannedRun::default(); MAX_RUNS],
            count: 0,
        }
    }

    /// Whether this plan is that of `vrs`.
    #[inline(always)]
    fn is_for(&self, vrs: &[fmi2ValueReference]) -> bool {
        self.len == vrs.len() && self.vrs.get(..vrs.len()) == Some(vrs)
    }
}

/// `lo`, `hi` of [`RealDispatch`] for `range`.
fn closed_bounds(range: &RealRange) -> (f64, f64) {
    let lo = if range.min_open {
        range.min.next_up()
    } else {
        range.min
    };
    let hi = if range.max_open {
        range.max.next_down()
    } else {
        range.max
    };
    (lo.max(-f64::MAX), hi.min(f64::MAX))
}

fn real_rule<M>(var: &Variable<M>) -> RealRule {
    match (&var.value, var.causality, var.variability) {
        (Value::Real { .. }, Causality::Output, _) => RealRule::Refused,
        (Value::Real { .. }, Causality::Parameter, Variability::Fixed) => RealRule::BeforeStepping,
        (Value::Real { .. }, _, _) => RealRule::AnySetState,
        _ => RealRule::Refused,
    }
}

impl<M: Model> RealDispatch<M> {
    pub(crate) fn build() -> Self {
        let table = M::variables();
        let mut entries: Vec<RealEntry<M>> = Vec::with_capacity(table.len());
        let mut lo = Vec::with_capacity(table.len());
        let mut hi = Vec::with_capacity(table.len());
        for var in table {
            let (entry, bounds) = match &var.value {
                Value::Real {
                    range, get, set, ..
                } => (
                    RealEntry {
                        rule: real_rule(var),
                        block: NO_BLOCK,
                        set: *set,
                        get: Some(*get),
                    },
                    closed_bounds(range),
                ),
                _ => (
                    RealEntry {
                        rule: RealRule::Refused,
                        block: NO_BLOCK,
                        set: None,
                        get: None,
                    },
                    (f64::INFINITY, f64::NEG_INFINITY),
                ),
            };
            entries.push(entry);
            lo.push(bounds.0);
            hi.push(bounds.1);
        }
        let mut blocks = Vec::new();
        for b in M::real_blocks() {
            let rows = (b.first as usize)..(b.first as usize).saturating_add(b.len as usize);
            // A block that breaks the rules is not used: its values go through the rows'
            // accessors, which are always right.
            let Some(vars) = table.get(rows.clone()) else {
                continue;
            };
            let Some(first) = vars.first() else {
                continue;
            };
            let rule = real_rule(first);
            let uniform = vars.iter().all(|v| {
                matches!(v.value, Value::Real { .. }) && real_rule(v) == rule && {
                    // A settable block must have somewhere to write, an output block must not.
                    (rule == RealRule::Refused) == b.values_mut.is_none()
                }
            });
            let free = entries[rows.clone()].iter().all(|e| e.block == NO_BLOCK);
            if !(uniform && free) || blocks.len() >= NO_BLOCK as usize {
                continue;
            }
            let index = blocks.len() as u32;
            for e in &mut entries[rows.clone()] {
                e.block = index;
            }
            let finite_only = lo[rows.clone()].iter().all(|&l| l == -f64::MAX)
                && hi[rows].iter().all(|&h| h == f64::MAX);
            blocks.push(BlockEntry {
                first: b.first,
                len: b.len,
                values: b.values,
                values_mut: b.values_mut,
                changed: b.changed,
                finite_only,
            });
        }
        RealDispatch {
            entries: entries.into(),
            lo: lo.into(),
            hi: hi.into(),
            blocks: blocks.into(),
            plan: SetPlan::empty(),
        }
    }

    /// The length of the run of `vrs` starting at its first element that the bulk path takes in
    /// one piece: the ascending, contiguous value references from `vrs[0]` that stay inside
    /// `vrs[0]`'s block; 1 outside blocks. `vrs` is non-empty and `vrs[0]` a valid reference.
    #[inline(always)]
    fn run_len(&self, vrs: &[fmi2ValueReference]) -> usize {
        let r = vrs[0];
        let block = self.entries[r as usize].block;
        let Some(b) = self.blocks.get(block as usize) else {
            return 1;
        };
        let max = ((b.first + b.len - r) as usize).min(vrs.len());
        // The common case, the whole rest of the block in order, in one branch-free pass (the
        // compiler vectorises it); only a broken run is measured value by value.
        let whole = vrs[..max]
            .iter()
            .zip(r..)
            .fold(true, |ok, (&v, expected)| ok & (v == expected));
        if whole {
            return max;
        }
        let mut k = 1;
        while k < max && vrs[k] == r + k as u32 {
            k += 1;
        }
        k
    }

    /// Whether setting `values` at `vrs` passes every check of [`check_set`] in a state that
    /// `mask::SET` admits (`before_stepping`: instantiated or initialization mode).
    #[cfg(test)]
    fn settable(&self, vrs: &[fmi2ValueReference], values: &[f64], before_stepping: bool) -> bool {
        self.check(vrs, values, before_stepping).is_some()
    }

    /// [`RealDispatch::settable`], returning the runs it walked (for
    /// [`RealDispatch::apply_runs`], so the apply pass does not look for them again), `None`
    /// if a value is refused.
    pub(crate) fn check(
        &self,
        vrs: &[fmi2ValueReference],
        values: &[f64],
        before_stepping: bool,
    ) -> Option<Runs> {
        let n = vrs.len().min(values.len());
        let mut runs = Runs {
            count: 0,
            runs: [(0, 0); MAX_RUNS],
        };
        let mut i = 0;
        while i < n {
            let r = vrs[i] as usize;
            let e = self.entries.get(r)?;
            let state_ok = match e.rule {
                RealRule::AnySetState => true,
                RealRule::BeforeStepping => before_stepping,
                RealRule::Refused => false,
            };
            // One rule for a whole block, so the run's first entry speaks for the run.
            let k = self.run_len(&vrs[i..n]);
            let in_range = values[i..i + k]
                .iter()
                .zip(&self.lo[r..r + k])
                .zip(&self.hi[r..r + k])
                .fold(true, |ok, ((&v, &lo), &hi)| ok & (v >= lo) & (v <= hi));
            if !(state_ok && in_range) {
                return None;
            }
            if let Some(slot) = runs.runs.get_mut(runs.count) {
                *slot = (i, k);
            }
            runs.count += 1;
            i += k;
        }
        Some(runs)
    }

    /// Applies values that [`RealDispatch::check`] accepted, along the runs it found.
    pub(crate) fn apply_runs(
        &self,
        model: &mut M,
        vrs: &[fmi2ValueReference],
        values: &[f64],
        runs: &Runs,
    ) {
        match runs.runs.get(..runs.count) {
            Some(found) => {
                for &(i, k) in found {
                    self.apply_run(model, vrs[i], &values[i..i + k]);
                }
            }
            // More runs than recorded: walk them again.
            None => self.apply(model, vrs, values),
        }
    }

    /// Applies values that [`RealDispatch::check`] accepted: a run inside a block as one copy
    /// (then the block's `changed`), anything else through the rows' setters.
    fn apply(&self, model: &mut M, vrs: &[fmi2ValueReference], values: &[f64]) {
        let n = vrs.len().min(values.len());
        let mut i = 0;
        while i < n {
            let k = self.run_len(&vrs[i..n]);
            self.apply_run(model, vrs[i], &values[i..i + k]);
            i += k;
        }
    }

    /// Applies `src` to the run of value references starting at `r` (a run as
    /// [`RealDispatch::run_len`] finds them).
    #[inline(always)]
    fn apply_run(&self, model: &mut M, r: fmi2ValueReference, src: &[f64]) {
        let k = src.len();
        let block = self.blocks.get(self.entries[r as usize].block as usize);
        let copied = match block {
            Some(b) => match b.values_mut {
                Some(values_mut) => {
                    let start = (r - b.first) as usize;
                    match values_mut(model).get_mut(start..start + k) {
                        Some(dst) => {
                            dst.copy_from_slice(src);
                            (b.changed)(model);
                            true
                        }
                        None => false,
                    }
                }
                None => false,
            },
            None => false,
        };
        if !copied {
            for (j, &v) in src.iter().enumerate() {
                if let Some(set) = self.entries[r as usize + j].set {
                    set(model, v);
                }
            }
        }
    }

    /// The block and place in it of a call whose value references are one ascending,
    /// contiguous run inside a single block (the call a host makes per step for a block), with
    /// the start of the run in the block; `None` for any other call (then the general path
    /// runs, which also names what is wrong).
    #[inline(always)]
    fn whole_block_run(&self, vrs: &[fmi2ValueReference]) -> Option<(&BlockEntry<M>, usize)> {
        let &r = vrs.first()?;
        let b = self
            .blocks
            .get(self.entries.get(r as usize)?.block as usize)?;
        let start = (r - b.first) as usize;
        if vrs.len() > b.len as usize - start {
            return None;
        }
        // Branch-free, so the compiler vectorises it.
        let contiguous = vrs
            .iter()
            .zip(r..)
            .fold(true, |ok, (&v, expected)| ok & (v == expected));
        contiguous.then_some((b, start))
    }

    /// The runs of `vrs` for [`RealDispatch::set_whole_block`]: at most [`MAX_RUNS`], each
    /// ascending and contiguous inside one settable block; `None` for any other call (or more
    /// than [`PLAN_MAX_VRS`] references).
    fn plan_for(&self, vrs: &[fmi2ValueReference]) -> Option<SetPlan> {
        let n = vrs.len();
        if n > PLAN_MAX_VRS {
            return None;
        }
        let mut plan = SetPlan::empty();
        plan.vrs[..n].copy_from_slice(vrs);
        plan.len = n;
        let mut i = 0;
        while i < n {
            let slot = plan.runs.get_mut(plan.count)?;
            let r = vrs[i];
            let e = self.entries.get(r as usize)?;
            let b = self.blocks.get(e.block as usize)?;
            b.values_mut?;
            let k = self.run_len(&vrs[i..]);
            *slot = PlannedRun {
                at: i,
                len: k,
                block: e.block as usize,
                start: (r - b.first) as usize,
                vr: r as usize,
                // One rule for a whole block, so the run's first entry speaks for the run.
                rule: e.rule,
            };
            plan.count += 1;
            i += k;
        }
        Some(plan)
    }

    /// The fused fast path of `fmi2SetReal` for a call made of at most [`MAX_RUNS`] runs, each
    /// ascending and contiguous inside one settable block (a host's per-step call, which may
    /// span several blocks): per run the setting rule once and the range of every value
    /// against the precomputed bounds; only when every run passes, one copy per run into the
    /// model's slice and that block's `changed`. `false` (nothing applied) for any other call
    /// or any refused value: then the general path runs and refuses with its own message.
    /// The runs are planned once per `vr[]` array and reused while the calls repeat it.
    #[inline(always)]
    pub(crate) fn set_whole_block(
        &mut self,
        model: &mut M,
        vrs: &[fmi2ValueReference],
        values: &[f64],
        before_stepping: bool,
    ) -> bool {
        if vrs.len() != values.len() {
            return false;
        }
        if !self.plan.is_for(vrs) {
            match self.plan_for(vrs) {
                Some(plan) => self.plan = plan,
                None => return false,
            }
        }
        let plan = &self.plan;
        let runs = &plan.runs[..plan.count.min(MAX_RUNS)];
        for run in runs {
            let Some(b) = self.blocks.get(run.block) else {
                return false;
            };
            let state_ok = match run.rule {
                RealRule::AnySetState => true,
                RealRule::BeforeStepping => before_stepping,
                RealRule::Refused => false,
            };
            let Some(vals) = values.get(run.at..run.at + run.len) else {
                return false;
            };
            let in_range = if b.finite_only {
                // Bounds ±f64::MAX: `lo ≤ v ≤ hi` is exactly `v` finite.
                crate::finite::all_finite(vals)
            } else {
                let (Some(lo), Some(hi)) = (
                    self.lo.get(run.vr..run.vr + run.len),
                    self.hi.get(run.vr..run.vr + run.len),
                ) else {
                    return false;
                };
                vals.iter()
                    .zip(lo)
                    .zip(hi)
                    .fold(true, |ok, ((&v, &lo), &hi)| ok & (v >= lo) & (v <= hi))
            };
            // The slice must hold the run, checked before anything is stored.
            if !(state_ok && in_range && (b.values)(model).len() >= run.start + run.len) {
                return false;
            }
        }
        for run in runs {
            let b = &self.blocks[run.block];
            if let Some(values_mut) = b.values_mut {
                values_mut(model)[run.start..run.start + run.len]
                    .copy_from_slice(&values[run.at..run.at + run.len]);
                (b.changed)(model);
            }
        }
        true
    }

    /// The fast path of `fmi2GetReal` for a call that is one run inside a block: one copy out
    /// of the model's slice. `false` (nothing written) for any other call.
    #[inline(always)]
    pub(crate) fn get_whole_block(
        &self,
        model: &M,
        vrs: &[fmi2ValueReference],
        out: &mut [f64],
    ) -> bool {
        if vrs.len() != out.len() {
            return false;
        }
        let Some((b, start)) = self.whole_block_run(vrs) else {
            return false;
        };
        match (b.values)(model).get(start..start + vrs.len()) {
            Some(src) => {
                out.copy_from_slice(src);
                true
            }
            None => false,
        }
    }

    /// Whether every reference names a Real variable.
    pub(crate) fn all_real(&self, vrs: &[fmi2ValueReference]) -> bool {
        vrs.iter().all(|&r| {
            self.entries
                .get(r as usize)
                .is_some_and(|e| e.get.is_some())
        })
    }

    /// Reads the values of references that [`RealDispatch::all_real`] accepted.
    pub(crate) fn read(&self, model: &M, vrs: &[fmi2ValueReference], out: &mut [f64]) {
        let n = vrs.len().min(out.len());
        let mut i = 0;
        while i < n {
            let r = vrs[i];
            let k = self.run_len(&vrs[i..n]);
            let dst = &mut out[i..i + k];
            let block = self.blocks.get(self.entries[r as usize].block as usize);
            let src = block.and_then(|b| {
                let start = (r - b.first) as usize;
                (b.values)(model).get(start..start + k)
            });
            match src {
                Some(src) => dst.copy_from_slice(src),
                None => {
                    for (j, o) in dst.iter_mut().enumerate() {
                        if let Some(get) = self.entries[r as usize + j].get {
                            *o = get(model);
                        }
                    }
                }
            }
            i += k;
        }
    }
}

/// Checks that every [`RealBlock`](crate::RealBlock) of `M` holds, in `model` as it is now,
/// its rows' values: each slice `len` long and each element bit for bit what its row's getter
/// reads. For a model's tests, after the steps, loads and setters that write the blocks (a block
/// copied at the wrong place, or left behind by one of the model's writers, shows).
pub fn check_real_blocks_match_rows<M: Model>(model: &M) -> Result<(), String> {
    let table = M::variables();
    for b in M::real_blocks() {
        let values = (b.values)(model);
        if values.len() != b.len as usize {
            return Err(format!(
                "the block at value reference {} has {} values, not its len {}",
                b.first,
                values.len(),
                b.len
            ));
        }
        for (i, &slice) in values.iter().enumerate() {
            let var = &table[b.first as usize + i];
            let row = match &var.value {
                Value::Real { get, .. } => get(model),
                _ => f64::NAN,
            };
            if row.to_bits() != slice.to_bits() {
                return Err(format!(
                    "`{}`: the row reads {row}, its place in the block {slice}",
                    var.name
                ));
            }
        }
    }
    Ok(())
}

/// Checks that the [`RealBlock`](crate::RealBlock)s of `M` are usable and say the same as the rows: every block
/// inside the table, of Real rows with one setting rule, not overlapping another, its slice
/// `len` long; on a fresh model every element equal to its row's getter, and after setting each
/// settable row through its setter (to a value distinct from all others) the slice holding that
/// value at that place and the block's `changed` leaving the rows' values as they are. For a
/// model's tests: a block that fails is not used by the wrapper (its values go through the
/// rows), so it would cost speed, not correctness.
pub fn check_real_blocks<M: Model>() -> Result<(), String> {
    let table = M::variables();
    let dispatch = RealDispatch::<M>::build();
    let declared = M::real_blocks();
    if dispatch.blocks.len() != declared.len() {
        return Err(format!(
            "{} of the {} Real blocks are refused (outside the table, not all Real, mixed causality or variability, settable without values_mut or an output with it, or overlapping)",
            declared.len() - dispatch.blocks.len(),
            declared.len()
        ));
    }
    check_real_blocks_match_rows(&M::new())?;
    for b in declared {
        let name = |i: usize| table[b.first as usize + i].name;
        let mut model = M::new();
        let get = |m: &M, i: usize| match &table[b.first as usize + i].value {
            Value::Real { get, .. } => get(m),
            _ => f64::NAN,
        };
        let Some(values_mut) = b.values_mut else {
            continue;
        };
        for i in 0..b.len as usize {
            let Value::Real { set: Some(set), .. } = &table[b.first as usize + i].value else {
                return Err(format!(
                    "`{}` is in a settable block without a setter",
                    name(i)
                ));
            };
            // Distinct from every start value a table is likely to hold.
            let marker = 1234.5 + i as f64 / 64.0;
            set(&mut model, marker);
            let slice = (b.values)(&model);
            if slice[i] != marker || slice.iter().filter(|&&v| v == marker).count() != 1 {
                return Err(format!(
                    "setting `{}` through its row does not store it at place {i} of the block (alone)",
                    name(i)
                ));
            }
        }
        // Writes through the slice, then `changed`: the rows must read what was written.
        for (i, v) in values_mut(&mut model).iter_mut().enumerate() {
            *v = -4321.25 - i as f64 / 64.0;
        }
        (b.changed)(&mut model);
        for i in 0..b.len as usize {
            let expected = -4321.25 - i as f64 / 64.0;
            if get(&model, i) != expected {
                return Err(format!(
                    "`{}` reads {} after the block wrote {expected} and called changed",
                    name(i),
                    get(&model, i)
                ));
            }
        }
    }
    Ok(())
}
#[cfg(test)]
#[path = "dispatch_tests.rs"]
mod tests;
