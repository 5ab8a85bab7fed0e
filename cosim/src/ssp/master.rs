//! The masters that run an archive (Jacobi as fmpy, initialized Jacobi as libcosim,
//! Gauss–Seidel as the built-in run).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fmi_import::{Fmu, FmuError, Instance, LogRouter, UnpackLimits, VarType};

use super::read::Entries;
use super::*;

/// What [`run`] is asked to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Master algorithm.
    pub master: Master,
    /// Stop time, s [default: the SSD's DefaultExperiment stopTime].
    pub stop_time: Option<f64>,
    /// Communication step, s [default: the smallest DefaultExperiment stepSize of the FMUs].
    pub step: Option<f64>,
}

/// A finished run: one row per communication step.
#[derive(Debug, Clone, PartialEq)]
pub struct SspRun {
    /// `component.connector` of every connector, in SSD order.
    pub columns: Vec<String>,
    /// Start time of each step, s.
    pub time: Vec<f64>,
    /// Per step, every connector's value after the step (outputs as read after it, inputs as
    /// set for it; Jacobi: after the values moved, as fmpy records them).
    pub values: Vec<Vec<f64>>,
    /// Communication step, s.
    pub step: f64,
    /// Wall-clock time of the stepping loop (instantiation excluded), s.
    pub wall_seconds: f64,
}

impl SspRun {
    /// The column of `component.connector`, if any.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.values.iter().map(|row| row[i]).collect())
    }

    /// Peak |reference − measured| of z, φ, θ, ψ as % of each reference's half range
    /// ((max − min)/2 over the run), from the `reference.ref.<c>` and `plant.<c>` outputs (both
    /// after the same step); channels without those columns or with a constant reference are
    /// left out.
    pub fn peak_errors_pct(&self) -> Vec<(&'static str, f64)> {
        let mut out = Vec::new();
        for c in ["z", "phi", "theta", "psi"] {
            let (Some(r), Some(m)) = (
                self.column(&format!("{REFERENCE}.ref.{c}")),
                self.column(&format!("{PLANT}.{c}")),
            ) else {
                continue;
            };
            let hi = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
            let half = (hi - lo) / 2.0;
            if half > 0.0 {
                let peak = r
                    .iter()
                    .zip(&m)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                out.push((c, 100.0 * peak / half));
            }
        }
        out
    }

    /// Simulated seconds per wall-clock second.
    pub fn real_time_factor(&self) -> f64 {
        self.time.len() as f64 * self.step / self.wall_seconds
    }

    /// CSV: `time` then the columns.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("time");
        for c in &self.columns {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        for (t, row) in self.time.iter().zip(&self.values) {
            let _ = write!(s, "{t:?}");
            for v in row {
                let _ = write!(s, ",{v:?}");
            }
            s.push('\n');
        }
        s
    }
}

/// One connector bound to its FMU variable.
struct Port {
    component: usize,
    vr: u32,
    var_type: VarType,
    kind: ConnectorKind,
    /// Index of the connector feeding it (inputs only).
    source: Option<usize>,
}

fn fmu_err(component: &str) -> impl Fn(FmuError) -> SspError + '_ {
    move |source| SspError::Fmu {
        component: component.to_string(),
        source,
    }
}

/// Every component's outputs into `values`: what the masters' first step reads.
fn read_outputs(
    instances: &mut [Instance<'_>],
    plans: &mut [Plan],
    components: &[Component],
    values: &mut [f64],
) -> Result<(), SspError> {
    for (k, inst) in instances.iter_mut().enumerate() {
        plans[k]
            .get_outputs(inst, values)
            .map_err(fmu_err(&components[k].name))?;
    }
    Ok(())
}

/// Copies each connected input's source value into it.
fn move_values(moves: &[(usize, usize)], values: &mut [f64]) {
    for &(to, from) in moves {
        values[to] = values[from];
    }
}

/// One Jacobi step from `t`: every component takes the inputs of the previous step, steps and
/// gives its outputs; then the values move along the connections.
#[allow(clippy::too_many_arguments)]
fn jacobi_step(
    instances: &mut [Instance<'_>],
    plans: &mut [Plan],
    components: &[Component],
    values: &mut [f64],
    moves: &[(usize, usize)],
    t: f64,
    step: f64,
) -> Result<(), SspError> {
    for (k, inst) in instances.iter_mut().enumerate() {
        let name = &components[k].name;
        let plan = &mut plans[k];
        plan.set_inputs(inst, values, false)
            .map_err(fmu_err(name))?;
        inst.do_step(t, step).map_err(fmu_err(name))?;
        plan.get_outputs(inst, values).map_err(fmu_err(name))?;
    }
    move_values(moves, values);
    Ok(())
}

/// The connectors of one component of one FMI type in one direction, ascending by value
/// reference (the FMU then walks contiguous runs in one piece), with their value buffer: one
/// `fmi2Set*` / `fmi2Get*` call moves them all.
struct Batch<T> {
    vrs: Vec<u32>,
    /// The connector (index into the per-connector values) of each value reference.
    ports: Vec<usize>,
    /// Inputs: the connector each takes its value from (itself when unconnected, so it keeps
    /// its value).
    sources: Vec<usize>,
    buf: Vec<T>,
}

impl<T: Copy + Default> Batch<T> {
    fn new(ports: &[Port], mut mine: Vec<usize>) -> Self {
        mine.sort_by_key(|&i| ports[i].vr);
        Batch {
            vrs: mine.iter().map(|&i| ports[i].vr).collect(),
            sources: mine.iter().map(|&i| ports[i].source.unwrap_or(i)).collect(),
            buf: vec![T::default(); mine.len()],
            ports: mine,
        }
    }

    /// Fills the buffer from `values`; with `pull`, first moves every input's value from its
    /// source connector (so `values` shows what was set).
    #[inline]
    fn gather(&mut self, values: &mut [f64], pull: bool, to: impl Fn(f64) -> T) {
        if pull {
            for ((slot, &p), &s) in self.buf.iter_mut().zip(&self.ports).zip(&self.sources) {
                let v = values[s];
                values[p] = v;
                *slot = to(v);
            }
        } else {
            for (slot, &p) in self.buf.iter_mut().zip(&self.ports) {
                *slot = to(values[p]);
            }
        }
    }

    /// Writes the buffer back to the connectors' values.
    #[inline]
    fn scatter(&self, values: &mut [f64], from: impl Fn(T) -> f64) {
        for (&p, &v) in self.ports.iter().zip(&self.buf) {
            values[p] = from(v);
        }
    }
}

/// What the master exchanges with one component per step, planned once before the first step,
/// so that a step allocates nothing and looks nothing up: one `fmi2SetReal` and one
/// `fmi2GetReal`, Integer and Boolean calls only when the component has such connectors
/// (String connectors carry no value here and stay 0.0).
struct Plan {
    real_in: Batch<f64>,
    real_out: Batch<f64>,
    int_in: Batch<i32>,
    int_out: Batch<i32>,
    bool_in: Batch<bool>,
    bool_out: Batch<bool>,
}

impl Plan {
    fn new(ports: &[Port], k: usize) -> Plan {
        let mine = |kind: ConnectorKind, types: &[VarType]| -> Vec<usize> {
            (0..ports.len())
                .filter(|&i| {
                    ports[i].component == k
                        && ports[i].kind == kind
                        && types.contains(&ports[i].var_type)
                })
                .collect()
        };
        let ints = [VarType::Integer, VarType::Enumeration];
        Plan {
            real_in: Batch::new(ports, mine(ConnectorKind::Input, &[VarType::Real])),
            real_out: Batch::new(ports, mine(ConnectorKind::Output, &[VarType::Real])),
            int_in: Batch::new(ports, mine(ConnectorKind::Input, &ints)),
            int_out: Batch::new(ports, mine(ConnectorKind::Output, &ints)),
            bool_in: Batch::new(ports, mine(ConnectorKind::Input, &[VarType::Boolean])),
            bool_out: Batch::new(ports, mine(ConnectorKind::Output, &[VarType::Boolean])),
        }
    }

    /// Sets the component's inputs from `values`; with `pull` (Gauss–Seidel) each connected
    /// input first takes its source's current value.
    fn set_inputs(
        &mut self,
        inst: &mut Instance<'_>,
        values: &mut [f64],
        pull: bool,
    ) -> Result<(), FmuError> {
        if !self.real_in.vrs.is_empty() {
            self.real_in.gather(values, pull, |v| v);
            inst.set_real(&self.real_in.vrs, &self.real_in.buf)?;
        }
        if !self.int_in.vrs.is_empty() {
            self.int_in.gather(values, pull, |v| v as i32);
            inst.set_integer(&self.int_in.vrs, &self.int_in.buf)?;
        }
        if !self.bool_in.vrs.is_empty() {
            self.bool_in.gather(values, pull, |v| v != 0.0);
            inst.set_boolean(&self.bool_in.vrs, &self.bool_in.buf)?;
        }
        Ok(())
    }

    /// Reads the component's outputs into `values`.
    fn get_outputs(&mut self, inst: &mut Instance<'_>, values: &mut [f64]) -> Result<(), FmuError> {
        if !self.real_out.vrs.is_empty() {
            inst.get_real(&self.real_out.vrs, &mut self.real_out.buf)?;
            self.real_out.scatter(values, |v| v);
        }
        if !self.int_out.vrs.is_empty() {
            inst.get_integer(&self.int_out.vrs, &mut self.int_out.buf)?;
            self.int_out.scatter(values, f64::from);
        }
        if !self.bool_out.vrs.is_empty() {
            inst.get_boolean(&self.bool_out.vrs, &mut self.bool_out.buf)?;
            self.bool_out.scatter(values, |b| f64::from(u8::from(b)));
        }
        Ok(())
    }
}
/// Runs the archive `ssp` with `options`. FMU messages at error level are collected into the
/// error of a failing call.
pub fn run(ssp: &Path, options: &RunOptions) -> Result<SspRun, SspError> {
    run_with(ssp, options, &[])
}

/// [`run`] with `overrides` (`component.variable` and a value) set after the bound parameter
/// set, so they win over it.
pub fn run_with(
    ssp: &Path,
    options: &RunOptions,
    overrides: &[Parameter],
) -> Result<SspRun, SspError> {
    run_with_limits(ssp, options, overrides, UnpackLimits::default())
}

/// [`run_with`], every archive entry (SSD, parameter sets, FMUs) read under `limits`, the
/// same limits as FMU import applies to each FMU's own entries.
pub fn run_with_limits(
    ssp: &Path,
    options: &RunOptions,
    overrides: &[Parameter],
    limits: UnpackLimits,
) -> Result<SspRun, SspError> {
    let mut entries = Entries::open(ssp, limits)?;
    let mut structure = SystemStructure::read_from(&mut entries)?;
    let archive = ssp.display().to_string();
    for p in overrides {
        if !structure
            .components
            .iter()
            .any(|c| p.name.starts_with(&format!("{}.", c.name)))
        {
            return Err(SspError::Scenario(format!(
                "override `{}` names no component: allowed {}",
                p.name,
                structure
                    .components
                    .iter()
                    .map(|c| format!("{}.<variable>", c.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    structure.parameters.extend_from_slice(overrides);
    let dir = tempfile::tempdir().map_err(|source| SspError::Io {
        path: "temporary folder".into(),
        source,
    })?;
    let mut fmus = Vec::new();
    for (k, c) in structure.components.iter().enumerate() {
        let path: PathBuf = dir.path().join(format!("{k}.fmu"));
        entries.extract(&c.source, &path).map_err(|e| match e {
            SspError::Format { path, message } => SspError::Format {
                path,
                message: format!("component `{}`: {message}", c.name),
            },
            e => e,
        })?;
        fmus.push(Fmu::load_with_limits(&path, limits).map_err(fmu_err(&c.name))?);
        // The FMU is unpacked into a folder of its own: the copy of the archive can go.
        let _ = std::fs::remove_file(&path);
    }

    // Ports, bound to value references.
    let mut ports: Vec<Port> = Vec::new();
    let mut columns = Vec::new();
    let mut index: BTreeMap<(String, String), usize> = BTreeMap::new();
    for (k, c) in structure.components.iter().enumerate() {
        for conn in &c.connectors {
            let Some(v) = fmus[k].info().variable(&conn.name) else {
                return Err(format_err(
                    &archive,
                    format!(
                        "component `{}` ({}) has no variable `{}`",
                        c.name, c.source, conn.name
                    ),
                ));
            };
            index.insert((c.name.clone(), conn.name.clone()), ports.len());
            columns.push(format!("{}.{}", c.name, conn.name));
            ports.push(Port {
                component: k,
                vr: v.value_reference,
                var_type: v.var_type,
                kind: conn.kind,
                source: None,
            });
        }
    }
    for con in &structure.connections {
        let from = index[&con.from];
        let to = index[&con.to];
        ports[to].source = Some(from);
    }
    // Jacobi: (input, source) of every connected input, moved after all components stepped.
    let moves: Vec<(usize, usize)> = (0..ports.len())
        .filter(|&i| ports[i].kind == ConnectorKind::Input)
        .filter_map(|i| ports[i].source.map(|s| (i, s)))
        .collect();
    let mut plans: Vec<Plan> = (0..fmus.len()).map(|k| Plan::new(&ports, k)).collect();
    let mut values = vec![0.0; ports.len()];

    let start = structure.start_time;
    let stop = options.stop_time.or(structure.stop_time).ok_or_else(|| {
        format_err(
            &archive,
            "no stop time: the SSD has no DefaultExperiment stopTime and none was given",
        )
    })?;
    let step = match options.step {
        Some(h) => h,
        None => fmus
            .iter()
            .filter_map(|f| f.info().default_step)
            .fold(None, |m: Option<f64>, h| Some(m.map_or(h, |m| m.min(h))))
            .ok_or_else(|| {
                format_err(
                    &archive,
                    "no step size given and no FMU declares a DefaultExperiment stepSize",
                )
            })?,
    };
    if !(step.is_finite() && step > 0.0) {
        return Err(SspError::Scenario(format!(
            "step = {step} is out of range: allowed (0, inf)"
        )));
    }
    if !start.is_finite() {
        return Err(SspError::Scenario(format!(
            "start time = {start} s is out of range: allowed a finite number"
        )));
    }
    if !(stop.is_finite() && stop > start) {
        return Err(SspError::Scenario(format!(
            "stop time = {stop} is out of range: allowed ({start}, inf)"
        )));
    }
    check_step_count(
        start,
        stop,
        step,
        structure
            .components
            .iter()
            .map(|c| c.connectors.len())
            .sum(),
    )?;

    // Instantiate and initialize like fmpy: setup, parameters, enter and exit initialization.
    let router = Arc::new(LogRouter::new(None));
    let mut instances = Vec::new();
    for (k, c) in structure.components.iter().enumerate() {
        let mut inst = fmus[k]
            .instantiate(&c.name, router.clone(), false)
            .map_err(fmu_err(&c.name))?;
        // No stop time, as fmpy: its running-sum clock may take one step past it.
        inst.setup_experiment(start, None)
            .map_err(fmu_err(&c.name))?;
        let prefix = format!("{}.", c.name);
        for p in structure
            .parameters
            .iter()
            .filter(|p| p.name.starts_with(&prefix))
        {
            crate::contract::set_start_value(&mut inst, &p.name[prefix.len()..], p.value)
                .map_err(fmu_err(&c.name))?;
        }
        inst.enter_initialization_mode().map_err(fmu_err(&c.name))?;
        if options.master != Master::InitializedJacobi {
            inst.exit_initialization_mode().map_err(fmu_err(&c.name))?;
        }
        instances.push(inst);
    }
    if options.master == Master::InitializedJacobi {
        // libcosim: in initialization mode, as many rounds as there are components of every
        // component taking its inputs and giving its outputs, values moving after each round
        // (so an output computed from another component's output reaches every input); then
        // every component leaves initialization mode and its outputs move once more.
        for _ in 0..instances.len() {
            for (k, inst) in instances.iter_mut().enumerate() {
                let name = &structure.components[k].name;
                plans[k]
                    .set_inputs(inst, &mut values, false)
                    .map_err(fmu_err(name))?;
                plans[k]
                    .get_outputs(inst, &mut values)
                    .map_err(fmu_err(name))?;
            }
            move_values(&moves, &mut values);
        }
        for (k, inst) in instances.iter_mut().enumerate() {
            let name = &structure.components[k].name;
            inst.exit_initialization_mode().map_err(fmu_err(name))?;
        }
    }

    // Every row is recorded into one buffer reserved up front (no allocation per step for runs
    // up to `MAX_RESERVED_ROWS` steps; beyond, it grows by doubling) and cut into rows after the
    // timed loop.
    const MAX_RESERVED_ROWS: f64 = 131_072.0;
    let capacity = ((stop - start) / step).ceil().clamp(0.0, MAX_RESERVED_ROWS) as usize + 1;
    let mut time = Vec::with_capacity(capacity);
    let mut rows: Vec<f64> = Vec::with_capacity(capacity.saturating_mul(ports.len()));
    let components = &structure.components[..];
    let wall = std::time::Instant::now();
    match options.master {
        Master::Jacobi | Master::InitializedJacobi => {
            // fmpy (Jacobi): connectors at 0.0, a running-sum clock, `while time < stop`.
            // libcosim (initialized Jacobi): the inputs hold the values moved in
            // initialization, the outputs after it move; t = start + i·step for n steps.
            let times: Box<dyn Iterator<Item = f64>> = if options.master == Master::Jacobi {
                Box::new(
                    std::iter::successors(Some(start), move |t| Some(t + step))
                        .take_while(move |&t| t < stop),
                )
            } else {
                read_outputs(&mut instances, &mut plans, components, &mut values)?;
                move_values(&moves, &mut values);
                let n = ((stop - start) / step).round() as usize;
                Box::new((0..n).map(move |i| start + i as f64 * step))
            };
            for t in times {
                jacobi_step(
                    &mut instances,
                    &mut plans,
                    components,
                    &mut values,
                    &moves,
                    t,
                    step,
                )?;
                time.push(t);
                rows.extend_from_slice(&values);
            }
        }
        Master::GaussSeidel => {
            read_outputs(&mut instances, &mut plans, components, &mut values)?;
            let n = ((stop - start) / step).round() as usize;
            for i in 0..n {
                let t = start + i as f64 * step;
                for (k, inst) in instances.iter_mut().enumerate() {
                    let name = &structure.components[k].name;
                    let plan = &mut plans[k];
                    plan.set_inputs(inst, &mut values, true)
                        .map_err(fmu_err(name))?;
                    inst.do_step(t, step).map_err(fmu_err(name))?;
                    plan.get_outputs(inst, &mut values).map_err(fmu_err(name))?;
                }
                time.push(t);
                rows.extend_from_slice(&values);
            }
        }
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    for (k, inst) in instances.iter_mut().enumerate() {
        if inst.is_usable() {
            inst.terminate()
                .map_err(fmu_err(&structure.components[k].name))?;
        }
    }
    let values = if ports.is_empty() {
        vec![Vec::new(); time.len()]
    } else {
        rows.chunks(ports.len()).map(<[f64]>::to_vec).collect()
    };
    Ok(SspRun {
        columns,
        time,
        values,
        step,
        wall_seconds,
    })
}

/// Largest number of communication steps of a run: the scenarios' own bound.
pub const MAX_RUN_STEPS: u64 = crate::scenario::MAX_STEPS as u64;
/// Largest number of values a run records (steps × connectors, 8 bytes each): 4 GiB.
pub const MAX_RECORDED_VALUES: u64 = 1 << 29;

/// Refuses, before the loop, a step that does not advance the clock at the run's largest time
/// (`t + step == t` in binary64: both masters would loop forever) and a run of more steps or
/// recorded values than the bounds above, with the figures.
fn check_step_count(start: f64, stop: f64, step: f64, columns: usize) -> Result<(), SspError> {
    // The clock's spacing grows with |t|: if the step moves the largest |t| of the run, it
    // moves every t of it.
    for t in [start, stop] {
        if t + step == t {
            return Err(SspError::Scenario(format!(
                "step = {step:e} s does not advance the time t = {t:e} s (t + step == t in \
                 binary64): allowed a step above the spacing of the times between start = \
                 {start:e} s and stop = {stop:e} s"
            )));
        }
    }
    let steps = ((stop - start) / step).ceil();
    let values = steps * (columns as f64 + 1.0);
    if !(steps <= MAX_RUN_STEPS as f64 && values <= MAX_RECORDED_VALUES as f64) {
        return Err(SspError::Scenario(format!(
            "(stop - start) / step = ({stop:e} - {start:e}) s / {step:e} s = {steps:e} steps of \
             {columns} connectors: allowed at most {MAX_RUN_STEPS} steps and \
             {MAX_RECORDED_VALUES} recorded values"
        )));
    }
    Ok(())
}
