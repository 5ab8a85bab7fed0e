//! SSP 1.0 (System Structure and Parameterization): the closed loop of controller, plant and
//! reference FMUs as one archive any SSP tool runs, written from a scenario, and a master that
//! runs such an archive here.
//!
//! An archive holds `SystemStructure.ssd` (one system with the three components, every input
//! connector connected from another component's output — no system-level connectors, which some
//! tools reject), the FMUs under `resources/`, and the scenario's parameter set as
//! `resources/<Name>.ssv`, bound to the system (parameter names `component.variable`; only the
//! values that differ from the FMUs' start values are listed).
//!
//! Two masters, both at a fixed communication step h:
//! - [`Master::Jacobi`], exactly fmpy's `simulate_ssp`: every connector starts at 0.0 and no value
//!   moves at initialization; per step every component gets its inputs, steps from t, and gives
//!   its outputs, then values move along the connections; t is a running sum of h while
//!   t < stop. A command thus acts one step later than in the built-in run.
//! - [`Master::GaussSeidel`]: after initialization every connector holds its component's output;
//!   per step t_i = start + i·h the components step in the order of the SSD, each taking its
//!   inputs from the outputs as they are at that moment — with the order controller, plant,
//!   reference of the generated archives this is the built-in run's sequence (state at t →
//!   controller → command → plant over [t, t + h)).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::fmu::contract::StartValue;
use crate::fmu::{Fmu, FmuError, Instance, LogRouter, VarType};
use crate::scenario::{Reference, Scenario};
use quadrotor_plant::{FaultKind, InitialState, MotorModel, PlantConfig};

/// The SSD namespaces.
const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// Something went wrong reading, writing or running an SSP.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// The archive or its XML is not what this module reads.
    #[error("{path}: {message}")]
    Format {
        /// The archive or entry.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A component FMU failed.
    #[error("component `{component}`: {source}")]
    Fmu {
        /// Component name.
        component: String,
        /// The FMU error.
        source: FmuError,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// A scenario cannot be expressed with the three FMUs.
    #[error("{0}")]
    Scenario(String),
}

fn format_err(path: &str, message: impl Into<String>) -> SspError {
    SspError::Format {
        path: path.to_string(),
        message: message.into(),
    }
}

/// Direction of a connector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    /// Set by the master.
    Input,
    /// Read by the master.
    Output,
}

/// One connector of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// The FMU variable's name.
    pub name: String,
    /// Input or output.
    pub kind: ConnectorKind,
}

/// One component: an FMU inside the archive.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Element name.
    pub name: String,
    /// Path of the FMU inside the archive (`resources/X.fmu`).
    pub source: String,
    /// Its connectors, in file order.
    pub connectors: Vec<Connector>,
}

/// One connection from an output connector to an input connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Start element and connector.
    pub from: (String, String),
    /// End element and connector.
    pub to: (String, String),
}

/// A parameter of the bound parameter set: `component.variable` and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Full name, `component.variable`.
    pub name: String,
    /// Value.
    pub value: StartValue,
}

/// The parts of an SSD this module reads.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// `name` of the SSD.
    pub name: String,
    /// Components, in file order.
    pub components: Vec<Component>,
    /// Connections.
    pub connections: Vec<Connection>,
    /// The bound parameter set (inline or from an `.ssv` in the archive).
    pub parameters: Vec<Parameter>,
    /// `DefaultExperiment` start and stop time, s.
    pub start_time: f64,
    /// Stop time, s (None if the SSD sets none).
    pub stop_time: Option<f64>,
}

fn ssp_attr<'a>(
    node: roxmltree::Node<'a, '_>,
    name: &str,
    path: &str,
) -> Result<&'a str, SspError> {
    node.attribute(name).ok_or_else(|| {
        format_err(
            path,
            format!("<{}> has no `{name}` attribute", node.tag_name().name()),
        )
    })
}

fn children<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    ns: &'static str,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'input>> {
    node.children().filter(move |c| {
        c.is_element() && c.tag_name().name() == name && c.tag_name().namespace() == Some(ns)
    })
}

/// Reads a parameter set (`ssv:ParameterSet` element).
fn parse_parameter_set(
    node: roxmltree::Node<'_, '_>,
    path: &str,
) -> Result<Vec<Parameter>, SspError> {
    let mut out = Vec::new();
    for params in children(node, NS_SSV, "Parameters") {
        for p in children(params, NS_SSV, "Parameter") {
            let name = ssp_attr(p, "name", path)?.to_string();
            let Some(v) = p.children().find(|c| c.is_element()) else {
                return Err(format_err(
                    path,
                    format!("parameter `{name}` has no value element"),
                ));
            };
            let text = ssp_attr(v, "value", path)?;
            let bad = |ty: &str| {
                format_err(
                    path,
                    format!("parameter `{name}`: `{text}` is not a valid {ty}"),
                )
            };
            let value = match v.tag_name().name() {
                "Real" => StartValue::Real(text.trim().parse().map_err(|_| bad("Real"))?),
                "Integer" => StartValue::Integer(text.trim().parse().map_err(|_| bad("Integer"))?),
                "Boolean" => StartValue::Boolean(match text.trim() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(bad("Boolean (true, false, 1, 0)")),
                }),
                other => {
                    return Err(format_err(
                        path,
                        format!(
                            "parameter `{name}` has type {other}: allowed Real, Integer, Boolean"
                        ),
                    ))
                }
            };
            out.push(Parameter { name, value });
        }
    }
    Ok(out)
}

fn read_entry(
    zip: &mut zip::ZipArchive<std::fs::File>,
    archive: &str,
    entry: &str,
) -> Result<String, SspError> {
    let mut f = zip
        .by_name(entry)
        .map_err(|e| format_err(archive, format!("no entry `{entry}`: {e}")))?;
    let mut s = String::new();
    f.read_to_string(&mut s)
        .map_err(|e| format_err(archive, format!("cannot read `{entry}`: {e}")))?;
    Ok(s)
}

impl SystemStructure {
    /// Reads `SystemStructure.ssd` (and a bound `.ssv`) from an archive.
    pub fn read(ssp: &Path) -> Result<SystemStructure, SspError> {
        let archive = ssp.display().to_string();
        let file = std::fs::File::open(ssp).map_err(|source| SspError::Io {
            path: archive.clone(),
            source,
        })?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| format_err(&archive, format!("not a zip archive: {e}")))?;
        let ssd_text = read_entry(&mut zip, &archive, "SystemStructure.ssd")?;
        let path = format!("{archive}!SystemStructure.ssd");
        let doc =
            roxmltree::Document::parse(&ssd_text).map_err(|e| format_err(&path, e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "SystemStructureDescription"
            || root.tag_name().namespace() != Some(NS_SSD)
        {
            return Err(format_err(
                &path,
                "the root element is not ssd:SystemStructureDescription",
            ));
        }
        let name = ssp_attr(root, "name", &path)?.to_string();
        let system = children(root, NS_SSD, "System")
            .next()
            .ok_or_else(|| format_err(&path, "no ssd:System"))?;
        if children(system, NS_SSD, "Connectors").next().is_some() {
            return Err(format_err(
                &path,
                "system-level connectors are not supported: connect components to components",
            ));
        }
        let mut components = Vec::new();
        for elements in children(system, NS_SSD, "Elements") {
            for el in elements.children().filter(|c| c.is_element()) {
                if el.tag_name().name() != "Component" {
                    return Err(format_err(&path, format!("element <{}> is not supported: allowed ssd:Component (one flat system)", el.tag_name().name())));
                }
                let cname = ssp_attr(el, "name", &path)?.to_string();
                let ty = el
                    .attribute("type")
                    .unwrap_or("application/x-fmu-sharedlibrary");
                if ty != "application/x-fmu-sharedlibrary" {
                    return Err(format_err(&path, format!("component `{cname}` has type `{ty}`: allowed application/x-fmu-sharedlibrary")));
                }
                let source = ssp_attr(el, "source", &path)?.to_string();
                let mut connectors = Vec::new();
                for cs in children(el, NS_SSD, "Connectors") {
                    for c in children(cs, NS_SSD, "Connector") {
                        let n = ssp_attr(c, "name", &path)?.to_string();
                        let kind = match ssp_attr(c, "kind", &path)? {
                            "input" => ConnectorKind::Input,
                            "output" => ConnectorKind::Output,
                            k => {
                                return Err(format_err(
                                    &path,
                                    format!(
                                    "connector `{cname}.{n}` has kind `{k}`: allowed input, output"
                                ),
                                ))
                            }
                        };
                        connectors.push(Connector { name: n, kind });
                    }
                }
                components.push(Component {
                    name: cname,
                    source,
                    connectors,
                });
            }
        }
        let mut connections = Vec::new();
        for cs in children(system, NS_SSD, "Connections") {
            for c in children(cs, NS_SSD, "Connection") {
                let start = c.attribute("startElement");
                let end = c.attribute("endElement");
                let (Some(start), Some(end)) = (start, end) else {
                    return Err(format_err(&path, "a connection without startElement or endElement (system-level connectors are not supported)"));
                };
                connections.push(Connection {
                    from: (
                        start.to_string(),
                        ssp_attr(c, "startConnector", &path)?.to_string(),
                    ),
                    to: (
                        end.to_string(),
                        ssp_attr(c, "endConnector", &path)?.to_string(),
                    ),
                });
            }
        }
        let mut parameters = Vec::new();
        for pbs in children(system, NS_SSD, "ParameterBindings") {
            for pb in children(pbs, NS_SSD, "ParameterBinding") {
                if let Some(prefix) = pb.attribute("prefix") {
                    if !prefix.is_empty() {
                        return Err(format_err(
                            &path,
                            "parameter bindings with a prefix are not supported",
                        ));
                    }
                }
                if let Some(source) = pb.attribute("source") {
                    let ssv_path = format!("{archive}!{source}");
                    let text = read_entry(&mut zip, &archive, source)?;
                    let ssv = roxmltree::Document::parse(&text)
                        .map_err(|e| format_err(&ssv_path, e.to_string()))?;
                    parameters.extend(parse_parameter_set(ssv.root_element(), &ssv_path)?);
                }
                for pv in children(pb, NS_SSD, "ParameterValues") {
                    for set in children(pv, NS_SSV, "ParameterSet") {
                        parameters.extend(parse_parameter_set(set, &path)?);
                    }
                }
            }
        }
        let (mut start_time, mut stop_time) = (0.0, None);
        if let Some(de) = children(root, NS_SSD, "DefaultExperiment").next() {
            let num = |a: &str| -> Result<Option<f64>, SspError> {
                de.attribute(a)
                    .map(|s| {
                        s.trim().parse::<f64>().map_err(|_| {
                            format_err(
                                &path,
                                format!("DefaultExperiment {a} = `{s}` is not a number"),
                            )
                        })
                    })
                    .transpose()
            };
            start_time = num("startTime")?.unwrap_or(0.0);
            stop_time = num("stopTime")?;
        }
        let s = SystemStructure {
            name,
            components,
            connections,
            parameters,
            start_time,
            stop_time,
        };
        s.check(&path)?;
        Ok(s)
    }

    /// Every connection joins an existing output to an existing input; every input is fed by
    /// exactly one connection (fmpy needs that too); parameter names start with a component.
    fn check(&self, path: &str) -> Result<(), SspError> {
        let find = |(el, c): &(String, String)| {
            self.components
                .iter()
                .find(|x| &x.name == el)
                .and_then(|x| x.connectors.iter().find(|k| &k.name == c))
        };
        for con in &self.connections {
            match (find(&con.from), find(&con.to)) {
                (Some(a), Some(b)) if a.kind == ConnectorKind::Output && b.kind == ConnectorKind::Input => {}
                _ => {
                    return Err(format_err(path, format!(
                        "connection {}.{} -> {}.{} does not join a declared output to a declared input",
                        con.from.0, con.from.1, con.to.0, con.to.1
                    )))
                }
            }
        }
        for comp in &self.components {
            for c in comp
                .connectors
                .iter()
                .filter(|c| c.kind == ConnectorKind::Input)
            {
                let n = self
                    .connections
                    .iter()
                    .filter(|k| k.to.0 == comp.name && k.to.1 == c.name)
                    .count();
                if n != 1 {
                    return Err(format_err(
                        path,
                        format!(
                            "input `{}.{}` is fed by {n} connections: allowed exactly 1",
                            comp.name, c.name
                        ),
                    ));
                }
            }
        }
        for p in &self.parameters {
            if !self
                .components
                .iter()
                .any(|c| p.name.starts_with(&format!("{}.", c.name)))
            {
                return Err(format_err(
                    path,
                    format!("parameter `{}` names no component", p.name),
                ));
            }
        }
        Ok(())
    }
}

/// The master algorithm of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Master {
    /// fmpy's: all step, then values move (see the module docs).
    Jacobi,
    /// Components step in SSD order, each with the latest outputs.
    GaussSeidel,
}

impl std::str::FromStr for Parameter {
    type Err = String;
    /// `component.variable=value`: `true`/`false` a Boolean, a whole number an Integer (also
    /// accepted by a Real variable), any other number a Real.
    fn from_str(s: &str) -> Result<Self, String> {
        let Some((name, text)) = s.split_once('=') else {
            return Err(format!("`{s}` is not `component.variable=value`"));
        };
        let (name, text) = (name.trim(), text.trim());
        if !name.contains('.') {
            return Err(format!("`{name}` is not `component.variable`"));
        }
        let value = match text {
            "true" => StartValue::Boolean(true),
            "false" => StartValue::Boolean(false),
            _ => match text.parse::<i64>() {
                Ok(i) => StartValue::Integer(i),
                Err(_) => match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => StartValue::Real(x),
                    _ => {
                        return Err(format!(
                        "`{name}` = `{text}`: allowed true, false, an integer or a finite number"
                    ))
                    }
                },
            },
        };
        Ok(Parameter {
            name: name.to_string(),
            value,
        })
    }
}

impl std::str::FromStr for Master {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "jacobi" => Ok(Master::Jacobi),
            "gauss-seidel" | "gauss_seidel" | "gs" => Ok(Master::GaussSeidel),
            _ => Err(format!(
                "unknown master `{s}`: allowed jacobi, gauss-seidel"
            )),
        }
    }
}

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
    let mut structure = SystemStructure::read(ssp)?;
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
    let file = std::fs::File::open(ssp).map_err(|source| SspError::Io {
        path: archive.clone(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format_err(&archive, format!("not a zip archive: {e}")))?;
    let mut fmus = Vec::new();
    for (k, c) in structure.components.iter().enumerate() {
        let mut entry = zip.by_name(&c.source).map_err(|e| {
            format_err(
                &archive,
                format!("component `{}`: no entry `{}`: {e}", c.name, c.source),
            )
        })?;
        let path: PathBuf = dir.path().join(format!("{k}.fmu"));
        let mut bytes = Vec::new();
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| format_err(&archive, format!("cannot read `{}`: {e}", c.source)))?;
        std::fs::File::create(&path)
            .and_then(|mut f| f.write_all(&bytes))
            .map_err(|source| SspError::Io {
                path: path.display().to_string(),
                source,
            })?;
        fmus.push(Fmu::load(&path).map_err(fmu_err(&c.name))?);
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
    if !(stop.is_finite() && stop > start) {
        return Err(SspError::Scenario(format!(
            "stop time = {stop} is out of range: allowed ({start}, inf)"
        )));
    }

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
            crate::fmu::contract::set_start_value(&mut inst, &p.name[prefix.len()..], p.value)
                .map_err(fmu_err(&c.name))?;
        }
        inst.enter_initialization_mode().map_err(fmu_err(&c.name))?;
        inst.exit_initialization_mode().map_err(fmu_err(&c.name))?;
        instances.push(inst);
    }

    // Every row is recorded into one buffer reserved up front (no allocation per step for runs
    // up to `MAX_RESERVED_ROWS` steps; beyond, it grows by doubling) and cut into rows after the
    // timed loop.
    const MAX_RESERVED_ROWS: f64 = 131_072.0;
    let capacity = ((stop - start) / step).ceil().clamp(0.0, MAX_RESERVED_ROWS) as usize + 1;
    let mut time = Vec::with_capacity(capacity);
    let mut rows: Vec<f64> = Vec::with_capacity(capacity.saturating_mul(ports.len()));
    let wall = std::time::Instant::now();
    match options.master {
        Master::Jacobi => {
            // fmpy: connectors at 0.0, a running-sum clock, `while time < stop`.
            let mut t = start;
            while t < stop {
                for (k, inst) in instances.iter_mut().enumerate() {
                    let name = &structure.components[k].name;
                    let plan = &mut plans[k];
                    plan.set_inputs(inst, &mut values, false)
                        .map_err(fmu_err(name))?;
                    inst.do_step(t, step).map_err(fmu_err(name))?;
                    plan.get_outputs(inst, &mut values).map_err(fmu_err(name))?;
                }
                for &(to, from) in &moves {
                    values[to] = values[from];
                }
                time.push(t);
                rows.extend_from_slice(&values);
                t += step;
            }
        }
        Master::GaussSeidel => {
            for (k, inst) in instances.iter_mut().enumerate() {
                plans[k]
                    .get_outputs(inst, &mut values)
                    .map_err(fmu_err(&structure.components[k].name))?;
            }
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

/// An FMU to put into an archive: its file, its component name, and its variables as its
/// model description declares them.
pub struct ComponentSpec {
    /// Element name in the SSD.
    pub name: &'static str,
    /// The `.fmu` file.
    pub fmu: PathBuf,
    /// Its variables.
    pub variables: Vec<VariableSpec>,
    /// The scenario's parameter values for it, only those that differ from the start values.
    pub parameters: Vec<(String, StartValue)>,
}

/// What the writer needs of one FMU variable.
#[derive(Debug, Clone)]
pub struct VariableSpec {
    /// Name.
    pub name: String,
    /// Input, output, or neither (None: parameter).
    pub kind: Option<ConnectorKind>,
    /// Unit of a Real, empty for none or other types.
    pub unit: String,
    /// Type.
    pub var_type: VarType,
}

/// Escapes text for an XML attribute.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn value_xml(v: &StartValue) -> String {
    match v {
        StartValue::Real(x) => format!(r#"<ssv:Real value="{x:?}"/>"#),
        StartValue::Integer(i) => format!(r#"<ssv:Integer value="{i}"/>"#),
        StartValue::Boolean(b) => format!(r#"<ssv:Boolean value="{b}"/>"#),
    }
}

/// The wiring of a closed loop: every input of every component is fed by the output of the
/// same name of another component, or by `renames` (end name → start name, e.g. `k_ext[1]` ←
/// `k_true[1]`). Errors name an input nothing feeds, except the contract's optional position
/// references (`ref.x`, `ref.y` and their derivatives), which keep their start values when no
/// component produces them (a reference FMU with the attitude channels only), and the attitude
/// quaternion (`q.*`, read only with `attitude_input` = 1; the plant FMU gives Euler angles).
pub fn connections_by_name(
    components: &[ComponentSpec],
    renames: &[(&str, &str)],
) -> Result<Vec<Connection>, SspError> {
    let mut out = Vec::new();
    for end in components {
        for v in end
            .variables
            .iter()
            .filter(|v| v.kind == Some(ConnectorKind::Input))
        {
            let wanted = renames
                .iter()
                .find(|(e, _)| *e == v.name)
                .map(|(_, s)| *s)
                .unwrap_or(v.name.as_str());
            let start = components.iter().filter(|c| c.name != end.name).find(|c| {
                c.variables
                    .iter()
                    .any(|w| w.name == wanted && w.kind == Some(ConnectorKind::Output))
            });
            let Some(start) = start else {
                // The contract's optional inputs (the position references) may stay at their
                // start values: the paper's outer loop (`outer_loop` = 0) does not read them.
                let name = v.name.as_str();
                if crate::fmu::contract::HORIZONTAL_INPUT_NAMES.contains(&name)
                    || crate::fmu::contract::QUATERNION_INPUT_NAMES.contains(&name)
                {
                    continue;
                }
                return Err(SspError::Scenario(format!(
                    "input `{}.{}` has no output `{wanted}` in another component to connect from",
                    end.name, v.name
                )));
            };
            out.push(Connection {
                from: (start.name.to_string(), wanted.to_string()),
                to: (end.name.to_string(), v.name.clone()),
            });
        }
    }
    Ok(out)
}

/// A unit name with its SI base-unit exponents (kg, m, s, rad), from a model description.
pub type UnitExponents = (String, [i32; 4]);

/// Writes an SSP archive: `SystemStructure.ssd` with `components` (in this order: the
/// Gauss–Seidel order of [`run`]) and `connections`, the FMUs under `resources/`, and the
/// parameter set `resources/<name>.ssv` bound to the system.
pub fn write_archive(
    out: &Path,
    name: &str,
    description: &str,
    stop_time: f64,
    components: &[ComponentSpec],
    connections: &[Connection],
    units: &[UnitExponents],
) -> Result<(), SspError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| SspError::Io {
            path: path.clone(),
            source,
        }
    };
    let mut ssd = String::new();
    let _ = writeln!(ssd, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        ssd,
        r#"<ssd:SystemStructureDescription xmlns:ssc="{NS_SSC}" xmlns:ssd="{NS_SSD}" xmlns:ssv="{NS_SSV}" version="1.0" name="{}" generationTool="rapier-plant (cargo xtask fmu)">"#,
        xml_escape(name)
    );
    let _ = writeln!(
        ssd,
        r#"  <ssd:System name="{}" description="{}">"#,
        xml_escape(name),
        xml_escape(description)
    );
    let _ = writeln!(ssd, "    <ssd:ParameterBindings>");
    let _ = writeln!(
        ssd,
        r#"      <ssd:ParameterBinding source="resources/{}.ssv"/>"#,
        xml_escape(name)
    );
    let _ = writeln!(ssd, "    </ssd:ParameterBindings>");
    let _ = writeln!(ssd, "    <ssd:Elements>");
    let mut used_units: Vec<String> = Vec::new();
    for c in components {
        let file = c.fmu.file_name().and_then(|s| s.to_str()).ok_or_else(|| {
            SspError::Scenario(format!(
                "component `{}`: FMU path {} has no file name",
                c.name,
                c.fmu.display()
            ))
        })?;
        let _ = writeln!(
            ssd,
            r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
            xml_escape(c.name),
            xml_escape(file)
        );
        let _ = writeln!(ssd, "        <ssd:Connectors>");
        // Only the connected variables are connectors: fmpy sets every input connector each
        // step and needs a connection for each.
        for v in &c.variables {
            let Some(kind) = v.kind else { continue };
            let connected = connections.iter().any(|k| {
                (k.to.0 == c.name && k.to.1 == v.name) || (k.from.0 == c.name && k.from.1 == v.name)
            });
            if !connected {
                continue;
            }
            let kind = match kind {
                ConnectorKind::Input => "input",
                ConnectorKind::Output => "output",
            };
            let ty = match v.var_type {
                VarType::Real if !v.unit.is_empty() => {
                    if !used_units.contains(&v.unit) {
                        used_units.push(v.unit.clone());
                    }
                    format!(r#"<ssc:Real unit="{}"/>"#, xml_escape(&v.unit))
                }
                VarType::Real => "<ssc:Real/>".to_string(),
                VarType::Integer | VarType::Enumeration => "<ssc:Integer/>".to_string(),
                VarType::Boolean => "<ssc:Boolean/>".to_string(),
                VarType::String => "<ssc:String/>".to_string(),
            };
            let _ = writeln!(
                ssd,
                r#"          <ssd:Connector name="{}" kind="{kind}">{ty}</ssd:Connector>"#,
                xml_escape(&v.name)
            );
        }
        let _ = writeln!(ssd, "        </ssd:Connectors>");
        let _ = writeln!(ssd, "      </ssd:Component>");
    }
    let _ = writeln!(ssd, "    </ssd:Elements>");
    let _ = writeln!(ssd, "    <ssd:Connections>");
    for k in connections {
        let _ = writeln!(
            ssd,
            r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
            xml_escape(&k.from.0),
            xml_escape(&k.from.1),
            xml_escape(&k.to.0),
            xml_escape(&k.to.1)
        );
    }
    let _ = writeln!(ssd, "    </ssd:Connections>");
    let _ = writeln!(ssd, "  </ssd:System>");
    let _ = writeln!(ssd, "  <ssd:Units>");
    for u in &used_units {
        let Some((_, e)) = units.iter().find(|(n, _)| n == u) else {
            return Err(SspError::Scenario(format!(
                "unit `{u}` has no SI definition"
            )));
        };
        let mut base = String::new();
        for (attr, x) in ["kg", "m", "s", "rad"].iter().zip(e) {
            if *x != 0 {
                let _ = write!(base, r#" {attr}="{x}""#);
            }
        }
        let _ = writeln!(
            ssd,
            r#"    <ssc:Unit name="{}"><ssc:BaseUnit{base}/></ssc:Unit>"#,
            xml_escape(u)
        );
    }
    let _ = writeln!(ssd, "  </ssd:Units>");
    let _ = writeln!(
        ssd,
        r#"  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop_time:?}"/>"#
    );
    let _ = writeln!(ssd, "</ssd:SystemStructureDescription>");

    let mut ssv = String::new();
    let _ = writeln!(ssv, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        ssv,
        r#"<ssv:ParameterSet xmlns:ssc="{NS_SSC}" xmlns:ssv="{NS_SSV}" version="1.0" name="{}">"#,
        xml_escape(name)
    );
    let _ = writeln!(ssv, "  <ssv:Parameters>");
    for c in components {
        for (n, v) in &c.parameters {
            let _ = writeln!(
                ssv,
                r#"    <ssv:Parameter name="{}.{}">{}</ssv:Parameter>"#,
                xml_escape(c.name),
                xml_escape(n),
                value_xml(v)
            );
        }
    }
    let _ = writeln!(ssv, "  </ssv:Parameters>");
    let _ = writeln!(ssv, "</ssv:ParameterSet>");

    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let partial = out.with_extension("ssp.partial");
    let file = std::fs::File::create(&partial).map_err(io(&partial))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let zerr = |e: zip::result::ZipError| format_err(&out.display().to_string(), e.to_string());
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("SystemStructure.ssd".into(), ssd.into_bytes()),
        (format!("resources/{name}.ssv"), ssv.into_bytes()),
    ];
    for c in components {
        let bytes = std::fs::read(&c.fmu).map_err(io(&c.fmu))?;
        let file = c
            .fmu
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        entries.push((format!("resources/{file}"), bytes));
    }
    for (n, bytes) in entries {
        zip.start_file(n.as_str(), options).map_err(zerr)?;
        zip.write_all(&bytes).map_err(io(out))?;
    }
    zip.finish().map_err(zerr)?;
    std::fs::rename(&partial, out).map_err(io(out))?;
    Ok(())
}

/// Reads the variables and units an FMU declares (its `modelDescription.xml`).
pub fn describe_fmu(fmu: &Path) -> Result<(Vec<VariableSpec>, Vec<UnitExponents>), SspError> {
    let archive = fmu.display().to_string();
    let file = std::fs::File::open(fmu).map_err(|source| SspError::Io {
        path: archive.clone(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format_err(&archive, format!("not a zip archive: {e}")))?;
    let text = read_entry(&mut zip, &archive, "modelDescription.xml")?;
    let path = format!("{archive}!modelDescription.xml");
    let doc = roxmltree::Document::parse(&text).map_err(|e| format_err(&path, e.to_string()))?;
    let root = doc.root_element();
    fn element<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Vec<roxmltree::Node<'a, 'i>> {
        n.children()
            .filter(|c| c.is_element() && c.tag_name().name() == name)
            .collect()
    }
    let mut variables = Vec::new();
    for mv in element(root, "ModelVariables") {
        for v in element(mv, "ScalarVariable") {
            let name = ssp_attr(v, "name", &path)?.to_string();
            let kind = match v.attribute("causality") {
                Some("input") => Some(ConnectorKind::Input),
                Some("output") => Some(ConnectorKind::Output),
                _ => None,
            };
            let Some(t) = v.children().find(|c| c.is_element()) else {
                return Err(format_err(
                    &path,
                    format!("variable `{name}` has no type element"),
                ));
            };
            let var_type = match t.tag_name().name() {
                "Real" => VarType::Real,
                "Integer" => VarType::Integer,
                "Boolean" => VarType::Boolean,
                "Enumeration" => VarType::Enumeration,
                _ => VarType::String,
            };
            let unit = t.attribute("unit").unwrap_or_default().to_string();
            variables.push(VariableSpec {
                name,
                kind,
                unit,
                var_type,
            });
        }
    }
    let mut units = Vec::new();
    for ud in element(root, "UnitDefinitions") {
        for u in element(ud, "Unit") {
            let name = ssp_attr(u, "name", &path)?.to_string();
            let mut e = [0; 4];
            if let Some(b) = element(u, "BaseUnit").first() {
                for (k, attr) in ["kg", "m", "s", "rad"].iter().enumerate() {
                    if let Some(x) = b.attribute(*attr) {
                        e[k] = x.parse().map_err(|_| {
                            format_err(
                                &path,
                                format!("unit `{name}`: {attr} = `{x}` is not an integer"),
                            )
                        })?;
                    }
                }
            }
            units.push((name, e));
        }
    }
    Ok((variables, units))
}

/// The archive name of a scenario: its name in CamelCase (`paper-fault` → `PaperFault`).
pub fn archive_name(scenario: &Scenario) -> String {
    scenario
        .name
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut cs = w.chars();
            match cs.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + cs.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// Number of fault-event slots of QuadrotorPlant.fmu (`fault[1..=4].*`).
pub const PLANT_FAULT_SLOTS: usize = 4;

/// The QuadrotorPlant.fmu parameters of a plant configuration, initial state and noise seed,
/// under the FMU's names (see its documentation). Every parameter the configuration decides is
/// listed, except a Boolean that is false (its start value): fmpy 0.3 reads any Boolean value
/// text as true. Errors name what the FMU cannot hold.
pub fn plant_parameters(
    config: &PlantConfig,
    initial: &InitialState,
    seed: u64,
) -> Result<Vec<(String, StartValue)>, SspError> {
    if config.faults.len() > PLANT_FAULT_SLOTS {
        return Err(SspError::Scenario(format!(
            "plant option `faults` has {} events: QuadrotorPlant.fmu holds at most {PLANT_FAULT_SLOTS}",
            config.faults.len()
        )));
    }
    if config.disturbance.is_some() {
        return Err(SspError::Scenario(
            "plant option `disturbance` is not available in QuadrotorPlant.fmu: allowed none"
                .into(),
        ));
    }
    let seed = i32::try_from(seed).map_err(|_| {
        SspError::Scenario(format!(
            "`seed` = {seed} is out of range for QuadrotorPlant.fmu: allowed 0..=2147483647"
        ))
    })?;
    let real = |n: &str, v: f64| (n.to_string(), StartValue::Real(v));
    let int = |n: &str, v: i64| (n.to_string(), StartValue::Integer(v));
    let p = &config.params;
    let mut out = vec![
        real("mass", p.mass),
        real("arm_length", p.arm_length),
        real("rotor_inertia", p.rotor_inertia),
        real("inertia_x", p.inertia_x),
        real("inertia_y", p.inertia_y),
        real("inertia_z", p.inertia_z),
        real("thrust_coefficient", p.thrust_coefficient),
        real("drag_coefficient", p.drag_coefficient),
        real("omega_max", p.omega_max),
        real("gravity", p.gravity),
    ];
    match config.motor {
        MotorModel::Ideal => out.push(int("motor.kind", 0)),
        MotorModel::FirstOrder {
            time_constant,
            time_constant_down,
            slew_limit,
        } => {
            out.push(int("motor.kind", 1));
            out.push(real("motor.time_constant", time_constant));
            out.push(real(
                "motor.time_constant_down",
                time_constant_down.unwrap_or(0.0),
            ));
            out.push(real("motor.slew_limit", slew_limit.unwrap_or(0.0)));
        }
    }
    for (i, f) in config.faults.iter().enumerate() {
        let n = i + 1;
        let kind = match f.kind {
            FaultKind::Thrust => 0,
            FaultKind::Speed => 1,
            FaultKind::Stuck => 2,
            FaultKind::Loss => 3,
        };
        out.push(int(&format!("fault[{n}].rotor"), f.rotor as i64));
        out.push(real(&format!("fault[{n}].time"), f.time));
        out.push(int(&format!("fault[{n}].kind"), kind));
        if let Some(level) = f.level {
            out.push(real(&format!("fault[{n}].level"), level));
        }
    }
    let noise = &config.sensor_noise;
    out.extend([
        real("sensor_noise.position", noise.position),
        real("sensor_noise.velocity", noise.velocity),
        real("sensor_noise.euler", noise.euler),
        real("sensor_noise.body_rates", noise.body_rates),
        real("sensor_noise.rotor_speeds", noise.rotor_speeds),
        int("seed", i64::from(seed)),
        real("yaw_damping", config.yaw_damping),
        real("ground_height", config.ground_height),
        int("substeps", config.substeps as i64),
    ]);
    if config.ground {
        out.push(("ground".to_string(), StartValue::Boolean(true)));
    }
    for (name, v) in ["x", "y", "z"].iter().zip(initial.position) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["vx", "vy", "vz"].iter().zip(initial.velocity) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["phi", "theta", "psi"].iter().zip(initial.euler) {
        out.push(real(&format!("initial.{name}"), v));
    }
    for (name, v) in ["p", "q", "r"].iter().zip(initial.body_rates) {
        out.push(real(&format!("initial.{name}"), v));
    }
    Ok(out)
}

/// Largest number of samples of a Reference.fmu table.
pub const REFERENCE_TABLE_POINTS: usize = 16;

/// The Reference.fmu parameters of one channel (`z`, `phi`, `theta`, `psi`, `x`, `y`): its kind code
/// (0 constant, 1 step, 2 sine, 3 table) and the fields that kind uses.
pub fn reference_parameters(
    r: &Reference,
    channel: &str,
) -> Result<Vec<(String, StartValue)>, SspError> {
    let real = |f: &str, v: f64| (format!("{channel}.{f}"), StartValue::Real(v));
    let kind = |k: i64| (format!("{channel}.kind"), StartValue::Integer(k));
    Ok(match r {
        Reference::Constant(v) => vec![kind(0), real("value", *v)],
        Reference::Step { from, to, time } => vec![
            kind(1),
            real("from", *from),
            real("to", *to),
            real("time", *time),
        ],
        Reference::Sine {
            amplitude,
            omega,
            phase,
            offset,
        } => vec![
            kind(2),
            real("amplitude", *amplitude),
            real("angular_frequency", *omega),
            real("phase", *phase),
            real("offset", *offset),
        ],
        Reference::Table { t, v } => {
            if t.len() > REFERENCE_TABLE_POINTS {
                return Err(SspError::Scenario(format!(
                    "reference.{channel} is a table of {} samples: Reference.fmu holds at most {REFERENCE_TABLE_POINTS}",
                    t.len()
                )));
            }
            let mut out = vec![
                kind(3),
                (
                    format!("{channel}.table_points"),
                    StartValue::Integer(t.len() as i64),
                ),
            ];
            for (k, (tk, vk)) in t.iter().zip(v).enumerate() {
                out.push(real(&format!("table.t[{}]", k + 1), *tk));
                out.push(real(&format!("table.v[{}]", k + 1), *vk));
            }
            out
        }
    })
}

/// Element names of the three components.
pub const CONTROLLER: &str = "controller";
/// The plant component.
pub const PLANT: &str = "plant";
/// The reference component.
pub const REFERENCE: &str = "reference";

/// Checks each parameter against the component's variables (a parameter of that name and
/// type), converting an integer given for a Real.
fn typed_parameters(
    component: &str,
    variables: &[VariableSpec],
    params: Vec<(String, StartValue)>,
) -> Result<Vec<(String, StartValue)>, SspError> {
    params
        .into_iter()
        .map(|(n, v)| {
            let Some(spec) = variables.iter().find(|s| s.name == n && s.kind.is_none()) else {
                return Err(SspError::Scenario(format!(
                    "`{n}` is not a parameter of the {component} FMU"
                )));
            };
            let v = match (spec.var_type, v) {
                (VarType::Real, StartValue::Integer(i)) => StartValue::Real(i as f64),
                (VarType::Real, v @ StartValue::Real(_)) => v,
                (VarType::Integer | VarType::Enumeration, v @ StartValue::Integer(_)) => v,
                (VarType::Boolean, v @ StartValue::Boolean(_)) => v,
                (t, v) => {
                    return Err(SspError::Scenario(format!(
                        "{component} parameter `{n}` is {t:?} in the FMU but the scenario gives {v}"
                    )))
                }
            };
            Ok((n, v))
        })
        .collect()
}

/// Writes the closed loop of `scenario` as an SSP: the controller, plant and reference FMUs
/// of `fmu_dir` (`FtStaController.fmu`, `QuadrotorPlant.fmu`, `Reference.fmu`) in that order —
/// the Gauss–Seidel order of the built-in run — with every controller input connected (the
/// measured state and rotor speeds from the plant, `k_ext` from the plant's `k_true`, the
/// references from the reference FMU), the rotor commands to the plant, and the scenario as
/// the parameter set.
pub fn write_scenario_archive(
    scenario: &Scenario,
    fmu_dir: &Path,
    out: &Path,
) -> Result<(), SspError> {
    let mut units: Vec<UnitExponents> = Vec::new();
    let mut describe = |file: &str| -> Result<(PathBuf, Vec<VariableSpec>), SspError> {
        let path = fmu_dir.join(file);
        let (vars, us) = describe_fmu(&path)?;
        for u in us {
            if !units.iter().any(|(n, _)| *n == u.0) {
                units.push(u);
            }
        }
        Ok((path, vars))
    };
    let (controller_fmu, controller_vars) = describe("FtStaController.fmu")?;
    let (plant_fmu, plant_vars) = describe("QuadrotorPlant.fmu")?;
    let (reference_fmu, reference_vars) = describe("Reference.fmu")?;

    let controller_params: Vec<(String, StartValue)> = scenario
        .file
        .parameters
        .iter()
        .map(|(n, v)| (n.clone(), *v))
        .collect();
    let controller_params = typed_parameters(CONTROLLER, &controller_vars, controller_params)?;
    let plant_params = plant_parameters(
        &scenario.file.plant,
        &scenario.file.initial_state,
        scenario.file.seed,
    )?;
    let plant_params = typed_parameters(PLANT, &plant_vars, plant_params)?;
    let mut reference_params = Vec::new();
    // The attitude-loop references, then the horizontal position ones (Reference.fmu's channels
    // in table order).
    for (r, name) in scenario
        .references
        .iter()
        .chain(&scenario.horizontal)
        .zip(["z", "phi", "theta", "psi", "x", "y"])
    {
        reference_params.extend(reference_parameters(r, name)?);
    }
    let reference_params = typed_parameters(REFERENCE, &reference_vars, reference_params)?;

    let components = [
        ComponentSpec {
            name: CONTROLLER,
            fmu: controller_fmu,
            variables: controller_vars,
            parameters: controller_params,
        },
        ComponentSpec {
            name: PLANT,
            fmu: plant_fmu,
            variables: plant_vars,
            parameters: plant_params,
        },
        ComponentSpec {
            name: REFERENCE,
            fmu: reference_fmu,
            variables: reference_vars,
            parameters: reference_params,
        },
    ];
    let renames = [
        ("k_ext[1]", "k_true[1]"),
        ("k_ext[2]", "k_true[2]"),
        ("k_ext[3]", "k_true[3]"),
        ("k_ext[4]", "k_true[4]"),
    ];
    let connections = connections_by_name(&components, &renames)?;
    let description = scenario
        .file
        .description
        .clone()
        .unwrap_or_else(|| scenario.name.clone());
    write_archive(
        out,
        &archive_name(scenario),
        &description,
        scenario.file.duration,
        &components,
        &connections,
        &units,
    )
}
