//! Reading an archive: `SystemStructure.ssd` and its bound parameter sets (`.ssv`), with an
//! XML parser; every error names the file and the element.

use std::io::{Read, Write};
use std::path::Path;

use fmi_import::UnpackLimits;

use crate::contract::StartValue;

use super::*;

pub(super) fn ssp_attr<'a>(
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

pub(super) fn children<'a, 'input>(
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

/// The entries of an archive, each read under the FMU import's unpack limits
/// ([`UnpackLimits`]): an archive is untrusted input, and a few kilobytes of zip can inflate to
/// gigabytes. An entry is streamed through a cap (one byte past the limit, then refused), never
/// read whole first, and only regular files are read (no symbolic links).
pub(super) struct Entries {
    zip: zip::ZipArchive<std::fs::File>,
    /// The archive's path, for messages.
    pub(super) archive: String,
    limits: UnpackLimits,
    /// Bytes read so far, over all entries.
    total: u64,
}

impl Entries {
    /// Opens the archive `path`.
    pub(super) fn open(path: &Path, limits: UnpackLimits) -> Result<Entries, SspError> {
        let archive = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|source| SspError::Io {
            path: archive.clone(),
            source,
        })?;
        let zip = zip::ZipArchive::new(file)
            .map_err(|e| format_err(&archive, format!("not a zip archive: {e}")))?;
        Ok(Entries {
            zip,
            archive,
            limits,
            total: 0,
        })
    }

    /// Copies regular file `entry` into `sink`, within the limits; returns the bytes copied.
    fn copy(&mut self, entry: &str, sink: &mut impl Write) -> Result<u64, SspError> {
        let archive = self.archive.clone();
        let mut f = self
            .zip
            .by_name(entry)
            .map_err(|e| format_err(&archive, format!("no entry `{entry}`: {e}")))?;
        if !f.is_file() {
            let what = if f.is_symlink() {
                "a symbolic link"
            } else {
                "a folder"
            };
            return Err(format_err(
                &archive,
                format!("entry `{entry}` is {what}: allowed a regular file"),
            ));
        }
        let entry_limit = self.limits.max_entry_bytes;
        let remaining = self.limits.max_total_bytes.saturating_sub(self.total);
        let too_large = |size: String| {
            format_err(
                &archive,
                format!(
                    "entry `{entry}` inflates to {size}: allowed at most max_entry_bytes = \
                     {entry_limit} bytes per entry and max_total_bytes = {} bytes in all \
                     ({} already read)",
                    self.limits.max_total_bytes, self.total
                ),
            )
        };
        // The declared size first (refused before a byte is inflated), then the bytes as they
        // come: a header may lie.
        let cap = entry_limit.min(remaining);
        if f.size() > cap {
            return Err(too_large(format!("{} bytes (declared)", f.size())));
        }
        let n = std::io::copy(&mut (&mut f).take(cap.saturating_add(1)), sink)
            .map_err(|e| format_err(&archive, format!("cannot read `{entry}`: {e}")))?;
        if n > cap {
            return Err(too_large(format!("more than {cap} bytes")));
        }
        self.total += n;
        Ok(n)
    }

    /// The text of regular file `entry` (UTF-8), within the limits.
    pub(super) fn read_text(&mut self, entry: &str) -> Result<String, SspError> {
        let mut bytes = Vec::new();
        self.copy(entry, &mut bytes)?;
        String::from_utf8(bytes)
            .map_err(|e| format_err(&self.archive, format!("`{entry}` is not UTF-8: {e}")))
    }

    /// Unpacks regular file `entry` into the file `dest`, streaming, within the limits.
    pub(super) fn extract(&mut self, entry: &str, dest: &Path) -> Result<(), SspError> {
        let io = |source| SspError::Io {
            path: dest.display().to_string(),
            source,
        };
        let mut out = std::io::BufWriter::new(std::fs::File::create(dest).map_err(io)?);
        let copied = self.copy(entry, &mut out);
        if copied.is_err() {
            // Nothing half-written stays behind.
            drop(out);
            let _ = std::fs::remove_file(dest);
            return copied.map(|_| ());
        }
        out.flush().map_err(io)
    }
}

/// The text of `entry` of an archive already open (an FMU's model description), within the
/// default unpack limits.
pub(super) fn read_entry(
    zip: &mut zip::ZipArchive<std::fs::File>,
    archive: &str,
    entry: &str,
) -> Result<String, SspError> {
    let limit = UnpackLimits::default().max_entry_bytes;
    let f = zip
        .by_name(entry)
        .map_err(|e| format_err(archive, format!("no entry `{entry}`: {e}")))?;
    if !f.is_file() {
        return Err(format_err(
            archive,
            format!("entry `{entry}` is not a regular file"),
        ));
    }
    let mut s = String::new();
    f.take(limit + 1)
        .read_to_string(&mut s)
        .map_err(|e| format_err(archive, format!("cannot read `{entry}`: {e}")))?;
    if s.len() as u64 > limit {
        return Err(format_err(
            archive,
            format!("entry `{entry}` inflates beyond max_entry_bytes = {limit} bytes"),
        ));
    }
    Ok(s)
}

/// Reads the `ssd:ParameterBindings` under `node` (the system or a component) into `out`,
/// names prefixed by `prefix` (`component.` for a component's binding, whose names are
/// relative to it; empty for the system's).
fn read_bindings(
    node: roxmltree::Node<'_, '_>,
    prefix: &str,
    entries: &mut Entries,
    path: &str,
    out: &mut Vec<Parameter>,
) -> Result<(), SspError> {
    let archive = entries.archive.clone();
    for pbs in children(node, NS_SSD, "ParameterBindings") {
        for pb in children(pbs, NS_SSD, "ParameterBinding") {
            if let Some(p) = pb.attribute("prefix") {
                if !p.is_empty() {
                    return Err(format_err(
                        path,
                        "parameter bindings with a prefix are not supported",
                    ));
                }
            }
            let mut sets = Vec::new();
            if let Some(source) = pb.attribute("source") {
                let ssv_path = format!("{archive}!{source}");
                let text = entries.read_text(source)?;
                let ssv = parse_rooted(&text, &ssv_path, (NS_SSV, "ssv", "ParameterSet"))?;
                let root = ssv.root_element();
                sets.extend(parse_parameter_set(root, &ssv_path)?);
            }
            for pv in children(pb, NS_SSD, "ParameterValues") {
                for set in children(pv, NS_SSV, "ParameterSet") {
                    sets.extend(parse_parameter_set(set, path)?);
                }
            }
            out.extend(sets.into_iter().map(|p| Parameter {
                name: format!("{prefix}{}", p.name),
                value: p.value,
            }));
        }
    }
    Ok(())
}

impl SystemStructure {
    /// Reads `SystemStructure.ssd` (and its bound `.ssv` files) from an archive, each entry
    /// under the default unpack limits of FMU import.
    pub fn read(ssp: &Path) -> Result<SystemStructure, SspError> {
        SystemStructure::read_with_limits(ssp, UnpackLimits::default())
    }

    /// [`SystemStructure::read`] under `limits`.
    pub fn read_with_limits(ssp: &Path, limits: UnpackLimits) -> Result<SystemStructure, SspError> {
        SystemStructure::read_from(&mut Entries::open(ssp, limits)?)
    }

    /// Reads the SSD and its parameter sets from `entries` (which keeps counting the bytes).
    pub(super) fn read_from(entries: &mut Entries) -> Result<SystemStructure, SspError> {
        let archive = entries.archive.clone();
        let ssd_text = entries.read_text("SystemStructure.ssd")?;
        let path = format!("{archive}!SystemStructure.ssd");
        let root_name = (NS_SSD, "ssd", "SystemStructureDescription");
        let doc = parse_rooted(&ssd_text, &path, root_name)?;
        let root = doc.root_element();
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
        let mut component_parameters = Vec::new();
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
                read_bindings(
                    el,
                    &format!("{cname}."),
                    entries,
                    &path,
                    &mut component_parameters,
                )?;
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
        read_bindings(system, "", entries, &path, &mut parameters)?;
        merge_bindings(&mut parameters, component_parameters, &path)?;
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

/// Adds the component-level bindings to the system-level ones. A parameter bound at both
/// levels must have the same value there: the archives this module writes repeat the set at
/// both levels (one for each kind of tool), and an archive whose levels disagree has no single
/// reading here.
fn merge_bindings(
    system: &mut Vec<Parameter>,
    component: Vec<Parameter>,
    path: &str,
) -> Result<(), SspError> {
    for p in component {
        match system.iter().find(|s| s.name == p.name) {
            Some(s) if s.value == p.value => {}
            Some(s) => {
                return Err(format_err(
                    path,
                    format!(
                        "parameter `{}` is bound to {} at system level and to {} on its \
                         component: allowed the same value at both levels",
                        p.name, s.value, p.value
                    ),
                ))
            }
            None => system.push(p),
        }
    }
    Ok(())
}

/// `text` (the file `path`, which errors name) parsed as XML whose root element is `name` in
/// namespace `ns`, written `prefix:name` in the error otherwise.
fn parse_rooted<'t>(
    text: &'t str,
    path: &str,
    (ns, prefix, name): (&str, &str, &str),
) -> Result<roxmltree::Document<'t>, SspError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format_err(path, e.to_string()))?;
    let tag = doc.root_element().tag_name();
    if tag.name() != name || tag.namespace() != Some(ns) {
        return Err(format_err(
            path,
            format!("the root element is not {prefix}:{name}"),
        ));
    }
    Ok(doc)
}
