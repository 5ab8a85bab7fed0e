//! What the campaign kinds share: the header the total-loss and detection files start with, errors
//! naming the file and the field, the base scenario resolved against the file, the checks of
//! sweep values, the definition's fingerprint, and one run streamed through a meter (with
//! panics caught).

use std::fmt::Display;
use std::path::Path;

use super::CampaignError;
use cosim::scenario::Scenario;
use cosim::{Outcome, Sample};
use fmi_import::Fmu;
use quadrotor_plant::PlantKind;

/// Declares a struct of a campaign file's schema: (de)serialised, an unknown field refused.
macro_rules! schema {
    ($(#[$meta:meta])* pub struct $name:ident { $($fields:tt)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($fields)*
        }
    };
}
pub(crate) use schema;

/// Declares the file struct of one campaign kind: `name`, `description` and `base` (the header
/// every kind's file starts with), then the kind's own fields, in one flat struct, because
/// serde's `flatten` cannot be combined with `deny_unknown_fields` (which names a misspelt
/// field). The fields keep their written order, so `campaign.json` and the definition hash
/// read as before.
macro_rules! campaign_file {
    ($(#[$meta:meta])* pub struct $name:ident { $($fields:tt)* }) => {
        schema! {
        $(#[$meta])*
        pub struct $name {
            /// Name.
            #[serde(default)]
            pub name: Option<String>,
            /// What it studies.
            #[serde(default)]
            pub description: Option<String>,
            /// Base scenario, relative to this file.
            pub base: std::path::PathBuf,
            $($fields)*
        }
        }
    };
}
pub(crate) use campaign_file;

/// The error maker of a campaign file at `path`: `<path>: field `<field>`: <message>`.
pub(crate) fn field_errors(path: &Path) -> impl Fn(&str, String) -> CampaignError + '_ {
    move |field, msg| CampaignError(format!("{}: field `{field}`: {msg}", path.display()))
}

/// The base scenario `base` names, relative to the campaign file at `path`; an error is the
/// `base` field's.
pub(crate) fn load_base(
    path: &Path,
    base: &Path,
    bad: &impl Fn(&str, String) -> CampaignError,
) -> Result<Scenario, CampaignError> {
    let base_path = path.parent().unwrap_or(Path::new(".")).join(base);
    Scenario::load(&base_path).map_err(|e| bad("base", e.to_string()))
}

/// The plant of every run: `--plant` if given, else the file's `plant` field, else the RK4
/// plant.
pub(crate) fn resolve_plant(
    plant_override: Option<PlantKind>,
    written: Option<&str>,
    bad: &impl Fn(&str, String) -> CampaignError,
) -> Result<PlantKind, CampaignError> {
    match (plant_override, written) {
        (Some(kind), _) => Ok(kind),
        (None, Some(name)) => name
            .parse::<PlantKind>()
            .map_err(|e| bad("plant", e.to_string())),
        (None, None) => Ok(PlantKind::Ode),
    }
}

/// [`require_values`] of the fields of sweep `$sweep` listed, each named as it is spelt:
/// `require_fields!(s, &bad; rotors, fault_times)`.
macro_rules! require_fields {
    ($sweep:expr, $bad:expr; $($field:ident),+ $(,)?) => {
        $crate::campaign::common::require_values(
            &[$((stringify!($field), $sweep.$field.len())),+],
            $bad,
        )
    };
}
pub(crate) use require_fields;

/// Refuses the first sweep dimension of `(name, length)` without a value.
pub(crate) fn require_values(
    dimensions: &[(&str, usize)],
    bad: &impl Fn(&str, String) -> CampaignError,
) -> Result<(), CampaignError> {
    match dimensions.iter().find(|(_, len)| *len == 0) {
        Some((name, _)) => Err(bad(
            &format!("sweep.{name}"),
            "is empty: give at least one value".into(),
        )),
        None => Ok(()),
    }
}

/// Checks of a campaign file's sweep values, naming the field `sweep.<name>`.
pub(crate) struct SweepCheck<'a, F: Fn(&str, String) -> CampaignError> {
    /// The file's error maker ([`field_errors`]).
    pub bad: &'a F,
    /// Whether an error names the element (`sweep.<name>[<index>]`), not only the field.
    pub indexed: bool,
}

impl<F: Fn(&str, String) -> CampaignError> SweepCheck<'_, F> {
    /// Refuses the first of `values` that `ok` does not allow, as `<value><allowed>`
    /// (`allowed` holds the unit and range, e.g. `" s: allowed [0, 1] s"`), naming the field
    /// `sweep.<name>`, or with `indexed` set the element, `sweep.<name>[<index>]`.
    pub(crate) fn each<T: Copy + Display>(
        &self,
        name: &str,
        values: &[T],
        ok: impl Fn(T) -> bool,
        allowed: &str,
    ) -> Result<(), CampaignError> {
        match values.iter().position(|&v| !ok(v)) {
            Some(i) => {
                let field = if self.indexed {
                    format!("sweep.{name}[{i}]")
                } else {
                    format!("sweep.{name}")
                };
                Err((self.bad)(&field, format!("{}{allowed}", values[i])))
            }
            None => Ok(()),
        }
    }
}

/// FNV-1a, 64 bit: a stable fingerprint (not a security measure).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The fingerprint of a campaign's resolved definition, to check shards belong together.
pub(crate) fn fingerprint(definition: &serde_json::Value) -> String {
    format!("{:016x}", fnv1a(definition.to_string().as_bytes()))
}

/// The share of a run's steps with the FMU's `saturated` output true (a rotor speed limit hit
/// or an axis given up).
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Saturation {
    steps: usize,
    saturated: usize,
}

impl Saturation {
    /// Counts one step.
    pub(crate) fn add(&mut self, s: &Sample) {
        self.steps += 1;
        self.saturated += s.outputs.saturated as usize;
    }

    /// The number of saturated steps.
    pub(crate) fn saturated_steps(&self) -> usize {
        self.saturated
    }

    /// Saturated steps over all steps (0 before any step).
    pub(crate) fn fraction(&self) -> f64 {
        self.saturated as f64 / self.steps.max(1) as f64
    }
}

/// Runs `sc` on a new plant of `kind` with an instance of `fmu`, each sample to `on_sample`,
/// and says how it ended: `completed`, `crashed at <t> s: <why>` or `error: <what>` (a panic
/// included). Never fails, so one bad run becomes its row and the campaign goes on.
pub(crate) fn streamed_outcome(
    fmu: &Fmu,
    kind: PlantKind,
    sc: &Scenario,
    on_sample: &mut dyn FnMut(&Sample),
) -> String {
    let end = guarded(|| {
        let mut plant = quadrotor_plant::build_plant(kind, &sc.file.plant, &sc.file.initial_state)
            .map_err(|e| e.to_string())?;
        cosim::run_streaming(fmu, plant.as_mut(), sc, cosim::Watch::default(), on_sample)
            .map_err(|e| e.to_string())
    });
    match end {
        Ok(end) => match end.outcome {
            Outcome::Completed => "completed".to_string(),
            Outcome::Crashed { time, reason } => format!("crashed at {time:.3} s: {reason}"),
        },
        Err(e) => format!("error: {e}"),
    }
}

/// Runs `f`, turning a panic into an error carrying its message, so one run that panics
/// becomes that run's row and the campaign goes on.
pub(crate) fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(panic) => Err(format!(
            "panic: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    }
}
