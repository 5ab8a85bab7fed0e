//! The FMI 3.0 `modelDescription.xml`, `documentation/index.html` and interface contract, from
//! the same variable table as the FMI 2.0 ones ([`description`](crate::description)): the same
//! names, value references, units, causalities, variabilities, start values and ranges; Real,
//! Integer and Boolean rows become `<Float64>`, `<Int32>` and `<Boolean>`, plus the independent
//! variable `time` FMI 3 requires. A Real's unit is given by a `<Float64Type>` named after the
//! unit (`declaredType`).

use std::fmt::Write;

use crate::description::{
    base_units, check_generated, escape, generation_date, known_positions, space_separated,
    value_attributes, variable_attributes, write_capabilities, write_categories_and_experiment,
    write_description_start, write_markdown_capabilities, write_markdown_categories,
    write_markdown_heading, write_markdown_variables,
};
use crate::fmi3::{fmi3_type_name, TIME_VALUE_REFERENCE};
use crate::instance::COMMUNICATION_POINT_TOLERANCE;
use crate::variables::Causality;
use crate::Model;

/// Capability flags of `<CoSimulation>` in FMI 3, each backed by the layer's behaviour.
pub const CAPABILITIES: [(&str, &str); 13] = [
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "false"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "false"),
];

/// The unit of `time`.
const TIME_UNIT: &str = "s";

/// A log category's description with FMI 3's status names.
fn category_text(description: &str) -> String {
    description.replace("fmi2", "fmi3")
}

/// Value references of the named variables, sorted (FMI 3 dependencies name value references).
fn value_references<M: Model>(names: &[&str]) -> Result<String, String> {
    Ok(space_separated(known_positions::<M>(names)?.into_iter()))
}

/// The whole FMI 3.0 `modelDescription.xml` for `M`, stamped with `generation_date_and_time`.
pub fn model_description_xml<M: Model>(generation_date_and_time: &str) -> Result<String, String> {
    let table = M::variables();
    if table.len() >= TIME_VALUE_REFERENCE as usize {
        return Err(format!(
            "the table has {} rows: value references reach the one of `time`, {TIME_VALUE_REFERENCE}",
            table.len()
        ));
    }
    let model = M::new();
    let mut x = String::with_capacity(64 * 1024);
    // `write!` into a String cannot fail.
    write_description_start::<M>(
        &mut x,
        "3.0",
        "instantiationToken",
        generation_date_and_time,
        "",
    );
    write_capabilities(&mut x, &CAPABILITIES);

    let _ = writeln!(x, "  <UnitDefinitions>");
    let mut units = base_units::<M>()?;
    if !units.iter().any(|(name, _)| name == TIME_UNIT) {
        units.push((TIME_UNIT.to_string(), r#" s="1""#.to_string()));
    }
    for (name, base) in &units {
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(name)
        );
    }
    let _ = writeln!(x, "  </UnitDefinitions>");

    // One Float64 type per unit, named after it: the variables name their unit through
    // declaredType, the form importers of FMI 3 read most widely (some parsers know no unit
    // attribute on a variable).
    let _ = writeln!(x, "  <TypeDefinitions>");
    for (name, _) in &units {
        let _ = writeln!(
            x,
            r#"    <Float64Type name="{0}" unit="{0}"/>"#,
            escape(name)
        );
    }
    let _ = writeln!(x, "  </TypeDefinitions>");
    write_categories_and_experiment::<M>(&mut x, category_text);

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{TIME_VALUE_REFERENCE}" description="Simulation time: the end of the last step (the start time before the first)" causality="independent" variability="continuous" declaredType="{TIME_UNIT}"/>"#
    );
    for (i, v) in table.iter().enumerate() {
        let attributes = variable_attributes(i, v)?;
        let element = fmi3_type_name(v.value.var_type());
        let _ = write!(x, "    <{element}{attributes}");
        let _ = write!(x, "{}", value_attributes(v, &model, "declaredType")?);
        let _ = writeln!(x, "/>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    let _ = writeln!(x, "  <ModelStructure>");
    for (i, v) in table.iter().enumerate() {
        if v.causality == Causality::Output {
            // Sampled data: after fmi3DoStep an output is the command computed from the inputs of
            // the step's start; inputs set at the new communication point do not reach it.
            let _ = writeln!(x, r#"    <Output valueReference="{i}" dependencies=""/>"#);
        }
    }
    for (i, v) in table.iter().enumerate() {
        if v.causality == Causality::Output {
            let deps = value_references::<M>(v.initial_dependencies)?;
            let _ = writeln!(
                x,
                r#"    <InitialUnknown valueReference="{i}" dependencies="{deps}"/>"#
            );
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    Ok(x)
}

/// Checks that the committed FMI 3 description at `path` is exactly what `M`'s table generates
/// with the committed file's own date; the error says what to run.
pub fn check_committed<M: Model>(path: &std::path::Path) -> Result<(), String> {
    check_generated(path, |committed| {
        let date = generation_date(committed)
            .ok_or_else(|| format!("{}: no generationDateAndTime", path.display()))?;
        model_description_xml::<M>(date)
    })
}

/// The FMI 3 interface contract in Markdown: identity, capabilities, what the calls return, FMU
/// states, log categories and the variable table with FMI 3 types.
pub fn interface_markdown<M: Model>() -> String {
    let mut m = String::with_capacity(64 * 1024);
    write_markdown_heading::<M>(
        &mut m,
        "FMI 3.0 interface",
        &format!(
            "FMI 3.0 Co-Simulation, archive `{0}-fmi3.fmu`. `modelIdentifier` `{0}`, instantiationToken `{1}`, version {2}.",
            M::MODEL_IDENTIFIER,
            M::GUID,
            M::VERSION
        ),
        &format!(
            "The same variables (names, value references, units, causalities, ranges) as the FMI 2.0 \
             archive `{}.fmu`, whose binary is the same library.",
            M::MODEL_IDENTIFIER
        ),
    );
    write_markdown_capabilities(&mut m, &CAPABILITIES);
    let _ = writeln!(
        m,
        "\n## Calls and their statuses\n\n\
         - The Co-Simulation state machine of FMI 3.0 without event mode is enforced: instantiated → \
         `fmi3EnterInitializationMode` (which takes the experiment: tolerance, start and stop time) → \
         initialization mode → `fmi3ExitInitializationMode` → step mode → `fmi3Terminate` → terminated. A call \
         not allowed in the current state returns `fmi3Error` and logs \"illegal call sequence\" with the \
         function name; `fmi3EnterStepMode` is never allowed (there is no event mode to leave).\n\
         - A call that returns `fmi3Error` puts the instance into the *error* state: then only the getters, the \
         FMU-state functions, `fmi3SetDebugLogging`, `fmi3Reset` and `fmi3FreeInstance` are accepted.\n\
         - `fmi3Error`: unknown value reference, value reference of another type, `nValues` different from \
         `nValueReferences` (every variable is a scalar), NULL arrays with `nValueReferences > 0`, setting an \
         output or `time`, setting a fixed parameter after `fmi3ExitInitializationMode`, a parameter outside its \
         allowed range below (nothing of the call is applied), a Boolean byte other than 0 or 1, a step size \
         that is not positive and finite, a communication point that is not the end of the previous step \
         (relative tolerance {tol:e}), a step ending after a defined `stopTime`, NULL out-arguments of \
         `fmi3DoStep`, an inconsistent configuration at `fmi3ExitInitializationMode`, a damaged or crafted \
         serialized state, and every function of Model Exchange, Scheduled Execution, event mode, clocks, \
         configuration mode and derivatives (the message names the capability flag).\n\
         - `fmi3Discard`: an input outside its allowed range (NaN, ±Inf). Nothing of that call is applied.\n\
         - `fmi3InstantiateCoSimulation` returns NULL (logging why, when `logMessage` is given) for an empty \
         name, a wrong instantiationToken, `eventModeUsed = true` or required intermediate variables.\n\
         - `fmi3DoStep` always completes the step: `eventHandlingNeeded`, `terminateSimulation` and \
         `earlyReturn` are false, `lastSuccessfulTime` is the end of the step.\n\
         - Messages go through `logMessage` (which may be NULL: then nothing is logged). The categories \
         `logStatusDiscard`, `logStatusError` and `logStatusFatal` are always sent, the others only with debug \
         logging on. A panic inside the FMU is caught at the C boundary: `fmi3Fatal`, the instance accepts only \
         `fmi3FreeInstance`.\n\n\
         ## FMU states\n\n\
         The same states as FMI 2.0 (`fmi3GetFMUState`, `fmi3SetFMUState`, `fmi3FreeFMUState`, \
         `fmi3SerializedFMUStateSize`, `fmi3SerializeFMUState`, `fmi3DeserializeFMUState`): opaque tokens owned \
         by their instance, a serialized form with magic, format version, instantiationToken, length and CRC-32, \
         every restored value checked against the ranges below.\n",
        tol = COMMUNICATION_POINT_TOLERANCE
    );
    write_markdown_categories(&mut m, category_text);
    let _ = writeln!(
        m,
        "\n## Variables\n\nThe value reference is the row's index, `time` has {TIME_VALUE_REFERENCE}. \
         Ranges: `(`/`)` exclude the bound, `[`/`]` include it; every Float64 must also be finite.\n\n\
         | name | vr | causality | variability | type | unit | start | allowed | description |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n\
         | `time` | {TIME_VALUE_REFERENCE} | independent | continuous | Float64 | s | | | Simulation time |"
    );
    write_markdown_variables::<M>(&mut m, fmi3_type_name);
    m
}

/// `documentation/index.html` of the FMI 3 archive: the model's own notes, the interface
/// contract (as preformatted text) and `method_text` verbatim.
pub fn documentation_html<M: Model>(method_text: &str) -> String {
    let mut h = String::with_capacity(128 * 1024);
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto}}pre{{white-space:pre-wrap}}</style>\n\
         </head><body>\n<h1>{0} (FMI 3.0)</h1>\n<p>{1}</p>\n<h2>Sampling and stepping</h2>\n{2}\n\
         <h2>Interface</h2>\n<pre>{3}</pre>\n<h2>The method as implemented</h2>\n<pre>{4}</pre>\n</body></html>",
        escape(M::MODEL_NAME),
        escape(M::DESCRIPTION),
        M::documentation_html(),
        escape(&interface_markdown::<M>()),
        escape(method_text)
    );
    h
}

/// Checks that the committed FMI 3 interface contract at `path` is exactly what `M`'s table
/// generates; the error says what to run.
pub fn check_committed_interface<M: Model>(path: &std::path::Path) -> Result<(), String> {
    check_generated(path, |_| Ok(interface_markdown::<M>()))
}
