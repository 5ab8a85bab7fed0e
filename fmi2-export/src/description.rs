//! `modelDescription.xml` and `documentation/index.html`, both generated from the model's one
//! variable table, so the binary, the description and the documentation cannot disagree.

use std::fmt::Write;

use super::instance::COMMUNICATION_POINT_TOLERANCE;
use super::logging::CATEGORIES;
use super::variables::{Causality, Value, VarType, Variable};
use super::Model;

/// Capability flags of `<CoSimulation>`, each backed by a test.
pub const CAPABILITIES: [(&str, &str); 10] = [
    ("needsExecutionTool", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("canInterpolateInputs", "false"),
    ("maxOutputDerivativeOrder", "0"),
    ("canRunAsynchronuously", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("canGetAndSetFMUstate", "true"),
    ("canSerializeFMUstate", "true"),
    ("providesDirectionalDerivative", "false"),
];

/// Escapes text for an XML/HTML attribute or element.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A Real as written in the description: the shortest text that reads back to the same f64.
fn real(v: f64) -> String {
    format!("{v:?}")
}

/// The start value of `var` in the freshly instantiated model, as text (None for outputs,
/// which are calculated and carry no start value).
pub fn start_text<M: Model>(var: &Variable<M>, model: &M) -> Option<String> {
    if var.causality == Causality::Output {
        return None;
    }
    Some(match &var.value {
        Value::Real { get, .. } => real(get(model)),
        Value::Integer { get, .. } => get(model).to_string(),
        Value::Boolean { get, .. } => get(model).to_string(),
    })
}

/// Positions in the table of the named variables, sorted, each checked to be a known (an input
/// or a parameter): the dependencies of an output, which each FMI version numbers its own way.
pub(crate) fn known_positions<M: Model>(names: &[&str]) -> Result<Vec<usize>, String> {
    let table = M::variables();
    let mut positions = Vec::with_capacity(names.len());
    for name in names {
        let i = table
            .iter()
            .position(|v| v.name == *name)
            .ok_or_else(|| format!("dependency `{name}` is not a variable of the table"))?;
        if table[i].causality == Causality::Output {
            return Err(format!("dependency `{name}` is an output, not a known"));
        }
        positions.push(i);
    }
    positions.sort_unstable();
    positions.dedup();
    Ok(positions)
}

/// Numbers separated by spaces, as a `dependencies` attribute lists them.
pub(crate) fn space_separated(numbers: impl Iterator<Item = usize>) -> String {
    numbers.map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
}

/// One-based indices (in `<ModelVariables>`) of the named variables, sorted.
fn indices<M: Model>(names: &[&str]) -> Result<String, String> {
    Ok(space_separated(
        known_positions::<M>(names)?.into_iter().map(|i| i + 1),
    ))
}

/// The `generationDateAndTime` attribute of a model description, if it has one.
pub fn generation_date(xml: &str) -> Option<&str> {
    let key = "generationDateAndTime=\"";
    let start = xml.find(key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// Checks that the committed description at `path` is exactly what `M`'s table generates with
/// the committed file's own date; the error says what to run.
pub fn check_committed<M: Model>(path: &std::path::Path) -> Result<(), String> {
    check_generated(path, |committed| {
        let date = generation_date(committed)
            .ok_or_else(|| format!("{}: no generationDateAndTime", path.display()))?;
        model_description_xml::<M>(date)
    })
}

/// Checks that the committed file at `path` is exactly what `generate` makes of it (given the
/// committed text, for its date); the error says what to run.
pub(crate) fn check_generated(
    path: &std::path::Path,
    generate: impl FnOnce(&str) -> Result<String, String>,
) -> Result<(), String> {
    let committed = std::fs::read_to_string(path).map_err(|e| {
        format!(
            "{}: {e} (run `cargo xtask model-description`)",
            path.display()
        )
    })?;
    if generate(&committed)? != committed {
        return Err(format!(
            "{} differs from the variable table: run `cargo xtask model-description` and commit it",
            path.display()
        ));
    }
    Ok(())
}

/// Opens `<fmiModelDescription>` with the model's identity: `fmi_version`, the GUID under the
/// attribute name `token` (FMI 3 calls it the instantiation token) and the attributes `tail`
/// after the naming convention.
pub(crate) fn write_description_start<M: Model>(
    x: &mut String,
    fmi_version: &str,
    token: &str,
    generation_date_and_time: &str,
    tail: &str,
) {
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="{fmi_version}" modelName="{}" {token}="{}" description="{}" author="{}" version="{}" license="{}" generationTool="fmi2-export (cargo xtask model-description)" generationDateAndTime="{}" variableNamingConvention="structured"{tail}>"#,
        escape(M::MODEL_NAME),
        escape(M::GUID),
        escape(M::DESCRIPTION),
        escape(M::AUTHOR),
        escape(M::VERSION),
        escape(M::LICENSE),
        escape(generation_date_and_time)
    );
    let _ = write!(
        x,
        r#"  <CoSimulation modelIdentifier="{}""#,
        escape(M::MODEL_IDENTIFIER)
    );
}

/// The capability flags of `<CoSimulation>`, closing it.
pub(crate) fn write_capabilities(x: &mut String, capabilities: &[(&str, &str)]) {
    for (name, value) in capabilities {
        let _ = write!(x, "\n    {name}=\"{value}\"");
    }
    let _ = writeln!(x, "/>");
}

/// Each declared unit with its base-unit attributes (` kg="1" m="2"`), refusing one that no
/// variable uses.
pub(crate) fn base_units<M: Model>() -> Result<Vec<(String, String)>, String> {
    let table = M::variables();
    let mut units = Vec::new();
    for u in M::units() {
        if !table
            .iter()
            .any(|v| matches!(v.value, Value::Real { unit, .. } if unit == u.name))
        {
            return Err(format!(
                "unit `{}` is declared but no variable uses it",
                u.name
            ));
        }
        let mut base = String::new();
        for (attr, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if e != 0 {
                let _ = write!(base, r#" {attr}="{e}""#);
            }
        }
        units.push((u.name.to_string(), base));
    }
    Ok(units)
}

/// `<LogCategories>` with each category's description as `text` gives it, and
/// `<DefaultExperiment>`.
pub(crate) fn write_categories_and_experiment<M: Model>(
    x: &mut String,
    text: impl Fn(&str) -> String,
) {
    let _ = writeln!(x, "  <LogCategories>");
    for c in CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name.to_string_lossy(),
            escape(&text(c.description))
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let (start, stop, step) = M::DEFAULT_EXPERIMENT;
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        real(start),
        real(stop),
        real(step)
    );
}

/// The attributes every version's variable element starts with (name to `initial`), for row
/// `i`; refuses a row without a description.
pub(crate) fn variable_attributes<M>(i: usize, v: &Variable<M>) -> Result<String, String> {
    if v.description.is_empty() {
        return Err(format!("variable `{}` has no description", v.name));
    }
    let initial = if v.causality == Causality::Parameter {
        r#" initial="exact""#
    } else {
        ""
    };
    Ok(format!(
        r#" name="{}" valueReference="{i}" description="{}" causality="{}" variability="{}"{initial}"#,
        escape(v.name),
        escape(v.description),
        v.causality.as_str(),
        v.variability.as_str()
    ))
}

/// The attributes of a variable's value: its unit under the attribute name `unit_attribute`
/// (FMI 2 `unit`, FMI 3 `declaredType`), its start value and the finite bounds of its range;
/// refuses a unit that `M` does not declare.
pub(crate) fn value_attributes<M: Model>(
    v: &Variable<M>,
    model: &M,
    unit_attribute: &str,
) -> Result<String, String> {
    let mut a = String::new();
    let start = start_text(v, model)
        .map(|s| format!(r#" start="{s}""#))
        .unwrap_or_default();
    match &v.value {
        Value::Real { unit, range, .. } => {
            if !unit.is_empty() {
                if !M::units().iter().any(|u| u.name == *unit) {
                    return Err(format!("unit `{unit}` of `{}` is not declared", v.name));
                }
                let _ = write!(a, r#" {unit_attribute}="{}""#, escape(unit));
            }
            let _ = write!(a, "{start}");
            if range.min.is_finite() {
                let _ = write!(a, r#" min="{}""#, real(range.min));
            }
            if range.max.is_finite() {
                let _ = write!(a, r#" max="{}""#, real(range.max));
            }
        }
        Value::Integer { range, .. } => {
            let _ = write!(a, r#"{start} min="{}" max="{}""#, range.min, range.max);
        }
        Value::Boolean { .. } => {
            let _ = write!(a, "{start}");
        }
    }
    Ok(a)
}

/// The whole `modelDescription.xml` for `M`, stamped with `generation_date_and_time`
/// (`YYYY-MM-DDThh:mm:ssZ`).
pub fn model_description_xml<M: Model>(generation_date_and_time: &str) -> Result<String, String> {
    let table = M::variables();
    let model = M::new();
    let mut x = String::with_capacity(64 * 1024);
    // `write!` into a String cannot fail.
    write_description_start::<M>(
        &mut x,
        "2.0",
        "guid",
        generation_date_and_time,
        r#" numberOfEventIndicators="0""#,
    );
    write_capabilities(&mut x, &CAPABILITIES);

    let _ = writeln!(x, "  <UnitDefinitions>");
    for (name, base) in base_units::<M>()? {
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(&name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    write_categories_and_experiment::<M>(&mut x, str::to_string);

    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in table.iter().enumerate() {
        let attributes = variable_attributes(i, v)?;
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let _ = write!(x, "    <ScalarVariable{attributes}>");
        let _ = write!(
            x,
            "<{}{}/>",
            v.value.var_type().as_str(),
            value_attributes(v, &model, "unit")?
        );
        let _ = writeln!(x, "</ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for (i, v) in table.iter().enumerate() {
        if v.causality == Causality::Output {
            // Sampled data: after fmi2DoStep an output is the command computed from the inputs of
            // the step's start; inputs set at the new communication point do not reach it.
            let _ = writeln!(x, r#"      <Unknown index="{}" dependencies=""/>"#, i + 1);
        }
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for (i, v) in table.iter().enumerate() {
        if v.causality == Causality::Output {
            let deps = indices::<M>(v.initial_dependencies)?;
            let _ = writeln!(
                x,
                r#"      <Unknown index="{}" dependencies="{deps}"/>"#,
                i + 1
            );
        }
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    Ok(x)
}

/// `documentation/index.html`: the model's own notes, the wrapper's behaviour, the variable
/// table, and `method_text` (the crate docs: the method and the equations as resolved) verbatim.
pub fn documentation_html<M: Model>(method_text: &str) -> String {
    let table = M::variables();
    let model = M::new();
    let mut h = String::with_capacity(128 * 1024);
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #999;padding:2px 6px;vertical-align:top}}pre{{white-space:pre-wrap}}</style>\n\
         </head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{2}</code>, GUID <code>{3}</code>, version {4}.</p>",
        escape(M::MODEL_NAME),
        escape(M::DESCRIPTION),
        escape(M::MODEL_IDENTIFIER),
        escape(M::GUID),
        escape(M::VERSION)
    );
    let _ = writeln!(
        h,
        "<h2>Sampling and stepping</h2>\n{}",
        M::documentation_html()
    );
    let _ = writeln!(
        h,
        "<h2>Behaviour of the FMI layer</h2><ul>\
         <li>The state machine of FMI 2.0.4 §4.2.4 (Co-Simulation) is enforced: a call not allowed in the \
         current state returns <code>fmi2Error</code> and logs “illegal call sequence” with the function name.</li>\
         <li>Any call that returns <code>fmi2Error</code> puts the instance into the <em>error</em> state: then only \
         <code>fmi2Get*</code> (diagnostics), the FMU-state functions (restore a saved state), \
         <code>fmi2SetDebugLogging</code>, <code>fmi2Reset</code> and <code>fmi2FreeInstance</code> are accepted.</li>\
         <li><code>fmi2Error</code>: unknown value reference, value reference of another type, NULL array with \
         nvr &gt; 0, setting an output, setting a fixed parameter after <code>fmi2ExitInitializationMode</code>, \
         a parameter outside the range listed below (NaN and ±Inf included; nothing of the call is applied), \
         a step size ≤ 0, a communication point that is not the end of the previous step (relative tolerance {tol:e}), \
         a step whose end overflows or passes a defined <code>stopTime</code> (same tolerance), a defined \
         <code>tolerance</code> that is not finite and positive, \
         an inconsistent configuration at <code>fmi2ExitInitializationMode</code>, a truncated, corrupted or out-of-range \
         serialized state (every length checked, every restored value checked against the ranges below), an FMU state \
         that is not a live state of this instance (freed, of another instance, or never made), a call into an instance \
         from its own logger callback, \
         and the unsupported functions (<code>fmi2GetDirectionalDerivative</code>, <code>fmi2SetRealInputDerivatives</code>, \
         <code>fmi2GetRealOutputDerivatives</code>, <code>fmi2CancelStep</code>).</li>\
         <li><code>fmi2Discard</code>: NaN or ±Inf on an input. Nothing of that call is applied, the instance keeps \
         the previous sample and stays in its state, usable.</li>\
         <li><code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the end of the last step and \
         <code>fmi2GetBooleanStatus(fmi2Terminated)</code> gives false; the other status queries return \
         <code>fmi2Discard</code> (steps are synchronous, nothing is ever pending).</li>\
         <li>Log messages go through the importer's logger with the format <code>\"%s\"</code>. Messages of the categories \
         <code>logStatusDiscard</code>, <code>logStatusError</code> and <code>logStatusFatal</code> are always sent; the others only with debug logging on \
         (<code>loggingOn</code> of <code>fmi2Instantiate</code> or <code>fmi2SetDebugLogging</code>).</li>\
         <li>A panic inside the FMU is caught at the C boundary: the call returns <code>fmi2Fatal</code>, the instance \
         becomes unusable (only <code>fmi2FreeInstance</code>), other instances are unaffected. There is no global state.</li>\
         <li>FMU states hold the state machine, the time, the stop time and the whole model; the serialized form carries a \
         magic, a format version, the GUID, its length and a CRC-32. An FMU state is an opaque token owned by its \
         instance: <code>fmi2FreeInstance</code> frees the states the importer did not free.</li>\
         <li><code>allocateMemory</code>/<code>freeMemory</code> may be NULL (<code>canNotUseMemoryManagementFunctions</code>: \
         the FMU never calls them).</li></ul>",
        tol = COMMUNICATION_POINT_TOLERANCE
    );
    let _ = writeln!(
        h,
        "<h2>Capabilities</h2><table><tr><th>flag</th><th>value</th></tr>"
    );
    for (name, value) in CAPABILITIES {
        let _ = writeln!(h, "<tr><td><code>{name}</code></td><td>{value}</td></tr>");
    }
    let _ = writeln!(
        h,
        "</table>\n<h2>Log categories</h2><table><tr><th>name</th><th>meaning</th></tr>"
    );
    for c in CATEGORIES {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            c.name.to_string_lossy(),
            escape(c.description)
        );
    }
    let _ = writeln!(
        h,
        "</table>\n<h2>Variables</h2><table><tr><th>name</th><th>vr</th><th>causality</th><th>variability</th>\
         <th>type</th><th>unit</th><th>start</th><th>allowed</th><th>description</th></tr>"
    );
    for (i, v) in table.iter().enumerate() {
        let [name, rest @ ..] = variable_cells(i, v, &model, VarType::as_str);
        let rest: Vec<String> = rest.iter().map(|c| escape(c)).collect();
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(&name),
            rest.join("</td><td>")
        );
    }
    let _ = writeln!(h, "</table>");
    let _ = writeln!(
        h,
        "<h2>The method as implemented</h2>\n<p>The crate documentation of the controller library \
         (the method, and the paper's equations as resolved), verbatim:</p>\n<pre>{}</pre>\n</body></html>",
        escape(method_text)
    );
    h
}

/// Escapes text for a cell of a Markdown table (`|` and line breaks would end the cell).
pub(crate) fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The interface contract's title (`# model: title`), the note that it is generated, the
/// model's description, then `identity` (version and identifiers), the default experiment and
/// `tail`.
pub(crate) fn write_markdown_heading<M: Model>(
    m: &mut String,
    title: &str,
    identity: &str,
    tail: &str,
) {
    let (start, stop, step) = M::DEFAULT_EXPERIMENT;
    let tail = if tail.is_empty() {
        String::new()
    } else {
        format!(" {tail}")
    };
    let _ = writeln!(
        m,
        "# {}: {title}\n\n\
         <!-- Generated from the variable table by `cargo xtask model-description`; do not edit. -->\n\n\
         {}\n\n{identity} Default experiment: start {start} s, stop {stop} s, step {step} s.{tail}\n",
        M::MODEL_NAME,
        M::DESCRIPTION
    );
}

/// The interface contract's capability table.
pub(crate) fn write_markdown_capabilities(m: &mut String, capabilities: &[(&str, &str)]) {
    let _ = writeln!(m, "## Capabilities\n\n| flag | value |\n| --- | --- |");
    for (name, value) in capabilities {
        let _ = writeln!(m, "| `{name}` | {value} |");
    }
}

/// The interface contract's log categories, each description as `text` gives it.
pub(crate) fn write_markdown_categories(m: &mut String, text: impl Fn(&str) -> String) {
    let _ = writeln!(m, "## Log categories\n\n| name | meaning |\n| --- | --- |");
    for c in CATEGORIES {
        let _ = writeln!(
            m,
            "| `{}` | {} |",
            c.name.to_string_lossy(),
            md_cell(&text(c.description))
        );
    }
}

/// The cells of a documentation table's row for variable `i` (name, value reference,
/// causality, variability, type as `type_name` of the version names it, unit, start, allowed
/// values, description), not yet escaped.
pub(crate) fn variable_cells<M: Model>(
    i: usize,
    v: &Variable<M>,
    model: &M,
    type_name: impl Fn(VarType) -> &'static str,
) -> [String; 9] {
    let unit = match &v.value {
        Value::Real { unit, .. } => *unit,
        _ => "",
    };
    [
        v.name.to_string(),
        i.to_string(),
        v.causality.as_str().to_string(),
        v.variability.as_str().to_string(),
        type_name(v.value.var_type()).to_string(),
        unit.to_string(),
        start_text(v, model).unwrap_or_else(|| "(calculated)".into()),
        v.value.allowed(),
        v.description.to_string(),
    ]
}

/// One row of the interface contract's variable table per variable (see [`variable_cells`]).
pub(crate) fn write_markdown_variables<M: Model>(
    m: &mut String,
    type_name: impl Fn(VarType) -> &'static str,
) {
    let model = M::new();
    for (i, v) in M::variables().iter().enumerate() {
        let [name, rest @ ..] = variable_cells(i, v, &model, &type_name);
        let rest: Vec<String> = rest.iter().map(|c| md_cell(c)).collect();
        let _ = writeln!(m, "| `{name}` | {} |", rest.join(" | "));
    }
}

/// `docs/fmu-interface.md`: the interface contract of the FMU as an importer needs it (identity,
/// capabilities, what every kind of call returns and why, FMU-state guarantees, log categories,
/// and the variable table with value references, units, start values and allowed ranges),
/// generated from the same table as `modelDescription.xml`, so the two cannot disagree.
pub fn interface_markdown<M: Model>() -> String {
    let mut m = String::with_capacity(64 * 1024);
    write_markdown_heading::<M>(
        &mut m,
        "FMU interface",
        &format!(
            "FMI 2.0 Co-Simulation. `modelIdentifier` `{}`, GUID `{}`, version {}.",
            M::MODEL_IDENTIFIER,
            M::GUID,
            M::VERSION
        ),
        "",
    );
    write_markdown_capabilities(&mut m, &CAPABILITIES);
    let _ = writeln!(
        m,
        "\n## Calls and their statuses\n\n\
         - The state machine of FMI 2.0.4 §4.2.4 (Co-Simulation) is enforced: a call not allowed in the current \
         state returns `fmi2Error` and logs \"illegal call sequence\" with the function name.\n\
         - A call that returns `fmi2Error` puts the instance into the *error* state: then only `fmi2Get*`, the \
         FMU-state functions, `fmi2SetDebugLogging`, `fmi2Reset` and `fmi2FreeInstance` are accepted.\n\
         - `fmi2Error`: unknown value reference, value reference of another type, NULL array with nvr > 0, \
         setting an output, setting a fixed parameter after `fmi2ExitInitializationMode`, a parameter outside \
         its allowed range below (NaN and ±Inf included; nothing of the call is applied), a step size that is \
         not positive and finite, a communication point that is not the end of the previous step (relative \
         tolerance {tol:e}), a step whose end `t + h` overflows or, with `stopTimeDefined`, lies after \
         `stopTime` by more than the same relative tolerance, a defined `tolerance` that is not positive and \
         finite, an inconsistent configuration at `fmi2ExitInitializationMode`, a serialized state that is \
         truncated, corrupted or inconsistent, and the unsupported functions (`fmi2GetDirectionalDerivative`, \
         `fmi2SetRealInputDerivatives`, `fmi2GetRealOutputDerivatives`, `fmi2CancelStep`).\n\
         - `fmi2Discard`: an input outside its allowed range (NaN, ±Inf). Nothing of that call is applied; the \
         instance keeps the previous sample and its state.\n\
         - `fmi2GetRealStatus(fmi2LastSuccessfulTime)` gives the end of the last step, \
         `fmi2GetBooleanStatus(fmi2Terminated)` gives false; the other status queries return `fmi2Discard`.\n\
         - `allocateMemory` and `freeMemory` may be NULL: the FMU never calls them \
         (`canNotUseMemoryManagementFunctions`). The logger must not be NULL.\n\
         - Messages go through the importer's logger with the format `\"%s\"`. The categories \
         `logStatusDiscard`, `logStatusError` and `logStatusFatal` are always sent, the others only with debug \
         logging on.\n\
         - The logger may call back into the FMU. A call into the instance whose call is logging returns \
         `fmi2Error` without touching it or logging (that would call the logger again); calls into other \
         instances work as usual. The FMU holds no reference into the instance while the logger runs.\n\
         - A panic inside the FMU is caught at the C boundary: the call returns `fmi2Fatal`, the instance \
         accepts only `fmi2FreeInstance`, other instances are unaffected. There is no global state besides the \
         counter that numbers FMU states.\n",
        tol = COMMUNICATION_POINT_TOLERANCE
    );
    let _ = writeln!(
        m,
        "## FMU states\n\n\
         - A state holds the state machine, the start and stop times, the time and the whole model; \
         `fmi2SetFMUstate` continues exactly from it.\n\
         - A state belongs to the instance that created it. The `fmi2FMUstate` value is an opaque token the \
         instance looks up in its own registry, never a pointer the FMU reads through: freeing a state twice, \
         passing a state of another instance, of a freed instance, or any other value returns `fmi2Error` \
         naming the problem, and nothing is read or freed. Tokens are not reused within a process.\n\
         - `fmi2FreeInstance` frees the states of the instance the importer did not free.\n\
         - A state moves to another instance (or process) only serialized: `fmi2SerializeFMUstate`, then \
         `fmi2DeSerializeFMUstate` on the other instance. The serialized form is little-endian without \
         pointers: magic `FMI2STAT`, format version, GUID, payload length, payload, CRC-32. Every length is \
         checked against the bytes given, and the restored values against the allowed ranges below, so a \
         crafted blob with a correct CRC is refused with `fmi2Error` like a damaged one, and the instance \
         keeps its model and time.\n\
         - The C component pointer itself must be one `fmi2Instantiate` returned and not yet freed (FMI 2.0.4); \
         the FMU recognises NULL and, as a diagnostic only, most stale pointers.\n"
    );
    write_markdown_categories(&mut m, str::to_string);
    let _ = writeln!(
        m,
        "\n## Variables\n\nThe value reference is the row's index. Ranges: `(`/`)` exclude the bound, \
         `[`/`]` include it; every Real must also be finite.\n\n\
         | name | vr | causality | variability | type | unit | start | allowed | description |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    write_markdown_variables::<M>(&mut m, VarType::as_str);
    m
}
