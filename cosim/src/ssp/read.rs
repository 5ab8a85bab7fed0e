//! Reading an archive: `SystemStructure.ssd` and its bound parameter sets (`.ssv`), with an
//! XML parser; every error names the file and the element.

use std::io::Read;
use std::path::Path;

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

pub(super) fn read_entry(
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
