//! What the fuzzer needs of `modelDescription.xml`: GUID, capability flags, log categories and
//! every variable with its value reference, type, causality, variability and declared range.
//!
//! Parsed here with roxmltree rather than taken from the FMU's code, so the generator and the
//! oracle know the variables only the way any importer does.

use std::collections::BTreeMap;

/// Type of a scalar variable (the child element of `<ScalarVariable>`; FMI 3.0's `<Float64>`,
/// `<Int32>`, `<Boolean>` and `<String>` are read as Real, Integer, Boolean and String).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum VarType {
    /// `<Real>`.
    Real,
    /// `<Integer>`.
    Integer,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>` (accessed through the Integer functions).
    Enumeration,
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// `name`.
    pub name: String,
    /// `valueReference` (unique per type).
    pub vr: u32,
    /// Type element.
    pub ty: VarType,
    /// `causality` (default `local`).
    pub causality: String,
    /// `variability` (default `continuous`).
    pub variability: String,
    /// `initial`, if given.
    pub initial: Option<String>,
    /// `start` of the type element, as written.
    pub start: Option<String>,
    /// `min`, if declared.
    pub min: Option<f64>,
    /// `max`, if declared.
    pub max: Option<f64>,
}

impl Variable {
    /// `start` as a number, when it is one.
    pub fn start_number(&self) -> Option<f64> {
        match self.start.as_deref()? {
            "true" => Some(1.0),
            "false" => Some(0.0),
            s => s.parse().ok(),
        }
    }
}

/// Co-Simulation capability flags (defaults of the standard when absent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Capabilities {
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (the standard's spelling).
    pub can_run_asynchronuously: bool,
}

/// The parts of the model description the fuzzer uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `guid`.
    pub guid: String,
    /// `CoSimulation/@modelIdentifier`.
    pub model_identifier: String,
    /// Capability flags of `<CoSimulation>`.
    pub capabilities: Capabilities,
    /// Names of `<LogCategories>`.
    pub log_categories: Vec<String>,
    /// Variables in document order.
    pub variables: Vec<Variable>,
    by_name: BTreeMap<String, usize>,
}

fn flag(node: roxmltree::Node, name: &str) -> Result<bool, String> {
    match node.attribute(name) {
        None => Ok(false),
        Some("true") => Ok(true),
        Some("false") => Ok(false),
        Some(other) => Err(format!(
            "CoSimulation/@{name} = \"{other}\" is not a boolean"
        )),
    }
}

fn number(node: roxmltree::Node, name: &str, what: &str) -> Result<Option<f64>, String> {
    node.attribute(name)
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("{what}/@{name} = \"{s}\" is not a number"))
        })
        .transpose()
}

impl ModelDescription {
    /// Parses the XML text of a model description; refuses one without `<CoSimulation>`.
    pub fn parse(xml: &str) -> Result<Self, String> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| format!("modelDescription.xml is not XML: {e}"))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(format!(
                "root element is <{}>, not <fmiModelDescription>",
                root.tag_name().name()
            ));
        }
        // FMI 3.0 calls the GUID the instantiation token.
        let guid = root
            .attribute("guid")
            .or_else(|| root.attribute("instantiationToken"))
            .ok_or("fmiModelDescription/@guid (FMI 3: @instantiationToken) is missing")?
            .to_string();
        let fmi3 = root
            .attribute("fmiVersion")
            .is_some_and(|v| v.starts_with('3'));
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .ok_or("no <CoSimulation> element")?;
        let model_identifier = cs
            .attribute("modelIdentifier")
            .ok_or("CoSimulation/@modelIdentifier is missing")?
            .to_string();
        // FMI 3.0 spells the state flags with a capital S.
        let state_flag =
            |fmi2: &str, fmi3_name: &str| flag(cs, if fmi3 { fmi3_name } else { fmi2 });
        let capabilities = Capabilities {
            can_get_and_set_fmu_state: state_flag("canGetAndSetFMUstate", "canGetAndSetFMUState")?,
            can_serialize_fmu_state: state_flag("canSerializeFMUstate", "canSerializeFMUState")?,
            provides_directional_derivative: flag(cs, "providesDirectionalDerivative")?,
            can_interpolate_inputs: flag(cs, "canInterpolateInputs")?,
            max_output_derivative_order: number(cs, "maxOutputDerivativeOrder", "CoSimulation")?
                .unwrap_or(0.0) as u32,
            can_run_asynchronuously: flag(cs, "canRunAsynchronuously")?,
        };
        let log_categories = root
            .children()
            .filter(|n| n.has_tag_name("LogCategories"))
            .flat_map(|n| n.children().filter(|c| c.has_tag_name("Category")))
            .filter_map(|c| c.attribute("name").map(str::to_string))
            .collect();
        let mut variables = Vec::new();
        let mv = root
            .children()
            .find(|n| n.has_tag_name("ModelVariables"))
            .ok_or("no <ModelVariables> element")?;
        // FMI 2 wraps each variable in <ScalarVariable> with a type child; FMI 3 names the
        // type by the element itself (<Float64 name=... start=.../>).
        let elements = mv
            .children()
            .filter(|n| n.is_element() && (fmi3 || n.has_tag_name("ScalarVariable")));
        for sv in elements {
            let name = sv
                .attribute("name")
                .ok_or("a ScalarVariable has no name")?
                .to_string();
            let vr: u32 = sv
                .attribute("valueReference")
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("`{name}` has no valid valueReference"))?;
            let elem = if fmi3 {
                sv
            } else {
                sv.children()
                    .find(|n| n.is_element())
                    .ok_or_else(|| format!("`{name}` has no type element"))?
            };
            let ty = match elem.tag_name().name() {
                "Real" | "Float64" => VarType::Real,
                "Integer" | "Int32" => VarType::Integer,
                "Boolean" => VarType::Boolean,
                "String" => VarType::String,
                "Enumeration" => VarType::Enumeration,
                other => return Err(format!("`{name}` has an unknown type element <{other}>")),
            };
            variables.push(Variable {
                vr,
                ty,
                causality: sv.attribute("causality").unwrap_or("local").to_string(),
                variability: sv
                    .attribute("variability")
                    .unwrap_or("continuous")
                    .to_string(),
                initial: sv.attribute("initial").map(str::to_string),
                start: elem.attribute("start").map(str::to_string),
                min: number(elem, "min", &name)?,
                max: number(elem, "max", &name)?,
                name,
            });
        }
        let mut by_name = BTreeMap::new();
        for (i, v) in variables.iter().enumerate() {
            if by_name.insert(v.name.clone(), i).is_some() {
                return Err(format!("variable name `{}` appears twice", v.name));
            }
        }
        Ok(ModelDescription {
            guid,
            model_identifier,
            capabilities,
            log_categories,
            variables,
            by_name,
        })
    }

    /// The variable called `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// The variable of type `ty` (Enumeration counts as Integer) with value reference `vr`.
    pub fn by_vr(&self, ty: VarType, vr: u32) -> Option<&Variable> {
        let family = |t: VarType| match t {
            VarType::Enumeration => VarType::Integer,
            t => t,
        };
        self.variables
            .iter()
            .find(|v| v.vr == vr && family(v.ty) == family(ty))
    }

    /// Variables of one causality, in document order.
    pub fn with_causality<'a>(&'a self, causality: &'a str) -> impl Iterator<Item = &'a Variable> {
        self.variables
            .iter()
            .filter(move |v| v.causality == causality)
    }
}
