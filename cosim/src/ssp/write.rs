//! Writing an archive: the SSD of components and connections, the FMUs under `resources/`
//! and the bound parameter set; and what the writer reads of an FMU.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::contract::StartValue;
use fmi_import::VarType;

use super::read::{read_entry, ssp_attr};
use super::*;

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

/// Appends an `ssv:ParameterSet` named `set_name` of `params` (full names), each line indented by
/// `indent`; `namespaces` declares the SSV and SSC namespaces (a stand-alone `.ssv`; inline in
/// the SSD they are declared on its root).
fn parameter_set_xml<'a>(
    out: &mut String,
    indent: &str,
    set_name: &str,
    params: impl Iterator<Item = (String, &'a StartValue)>,
    namespaces: bool,
) {
    let ns = if namespaces {
        format!(r#" xmlns:ssc="{NS_SSC}" xmlns:ssv="{NS_SSV}""#)
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        r#"{indent}<ssv:ParameterSet{ns} version="1.0" name="{}">"#,
        xml_escape(set_name)
    );
    let _ = writeln!(out, "{indent}  <ssv:Parameters>");
    for (n, v) in params {
        let _ = writeln!(
            out,
            r#"{indent}    <ssv:Parameter name="{}">{}</ssv:Parameter>"#,
            xml_escape(&n),
            value_xml(v)
        );
    }
    let _ = writeln!(out, "{indent}  </ssv:Parameters>");
    let _ = writeln!(out, "{indent}</ssv:ParameterSet>");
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
                if crate::contract::HORIZONTAL_INPUT_NAMES.contains(&name)
                    || crate::contract::QUATERNION_INPUT_NAMES.contains(&name)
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
/// parameter set twice: `resources/<name>.ssv` bound to the system (names
/// `component.variable`, what fmpy is handed) and each component's part inline in its own
/// `ssd:ParameterBindings` (names relative to the component, what libcosim applies).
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
        // The component's own binding, names relative to it: what libcosim applies (it reads no
        // system-level binding). The same values as the system-level set, which fmpy is given.
        if !c.parameters.is_empty() {
            let _ = writeln!(ssd, "        <ssd:ParameterBindings>");
            let _ = writeln!(ssd, "          <ssd:ParameterBinding>");
            let _ = writeln!(ssd, "            <ssd:ParameterValues>");
            parameter_set_xml(
                &mut ssd,
                "              ",
                &format!("{name}.{}", c.name),
                c.parameters.iter().map(|(n, v)| (n.clone(), v)),
                false,
            );
            let _ = writeln!(ssd, "            </ssd:ParameterValues>");
            let _ = writeln!(ssd, "          </ssd:ParameterBinding>");
            let _ = writeln!(ssd, "        </ssd:ParameterBindings>");
        }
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
    parameter_set_xml(
        &mut ssv,
        "",
        name,
        components.iter().flat_map(|c| {
            c.parameters
                .iter()
                .map(move |(n, v)| (format!("{}.{n}", c.name), v))
        }),
        true,
    );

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
    // An FMU is a zip already: stored as it is (deflating it again gains nothing and costs
    // a quarter of a second per archive).
    let stored = options.compression_method(zip::CompressionMethod::Stored);
    for (n, bytes) in entries {
        let o = if n.ends_with(".fmu") { stored } else { options };
        zip.start_file(n.as_str(), o).map_err(zerr)?;
        zip.write_all(&bytes).map_err(io(out))?;
    }
    zip.finish().map_err(zerr)?;
    std::fs::rename(&partial, out).map_err(io(out))?;
    Ok(())
}

/// The text of an FMU's `modelDescription.xml`, with the name errors in it go by
/// (`<archive>!modelDescription.xml`).
fn model_description_text(fmu: &Path) -> Result<(String, String), SspError> {
    let archive = fmu.display().to_string();
    let file = std::fs::File::open(fmu).map_err(|source| SspError::Io {
        path: archive.clone(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format_err(&archive, format!("not a zip archive: {e}")))?;
    let text = read_entry(&mut zip, &archive, "modelDescription.xml")?;
    Ok((format!("{archive}!modelDescription.xml"), text))
}

/// Reads the variables and units an FMU declares (its `modelDescription.xml`).
pub fn describe_fmu(fmu: &Path) -> Result<(Vec<VariableSpec>, Vec<UnitExponents>), SspError> {
    let (path, text) = model_description_text(fmu)?;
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

/// The `DefaultExperiment` stepSize an FMU's model description declares, s, if any.
pub fn default_step(fmu: &Path) -> Result<Option<f64>, SspError> {
    let (path, text) = model_description_text(fmu)?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| format_err(&path, e.to_string()))?;
    let Some(de) = doc
        .root_element()
        .children()
        .find(|c| c.is_element() && c.tag_name().name() == "DefaultExperiment")
    else {
        return Ok(None);
    };
    de.attribute("stepSize")
        .map(|h| {
            h.trim().parse::<f64>().map_err(|_| {
                format_err(
                    &path,
                    format!("DefaultExperiment stepSize = `{h}` is not a number"),
                )
            })
        })
        .transpose()
}
