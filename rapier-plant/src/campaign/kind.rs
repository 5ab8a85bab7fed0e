//! The campaign file of any kind: `kind = "sweep"` (the default when absent), `"total-loss"`
//! or `"detection"` selects the schema of the rest of the file; every kind is run by the one
//! loop of [`super::sweep`], shards, writes a manifest and merges alike.

use std::path::Path;

use serde::Serialize;

use super::detection::Detection;
use super::manifest::{Details, Manifest};
use super::spec::{from_table, FaultSweep};
use super::total_loss::TotalLoss;
use super::{csv_line, err, run_one, CampaignError, Shard};
use fmi_import::Fmu;
use quadrotor_plant::PlantKind;

/// The kinds of campaign, as the `kind` field names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindName {
    /// Loss of effectiveness swept over rotor × level × fault kind × allocation × … (the
    /// default).
    Sweep,
    /// One rotor (or an opposing pair) lost completely.
    TotalLoss,
    /// Detection time and false alarms of the thrust-fault detector.
    Detection,
}

impl KindName {
    /// The name the `kind` field takes.
    pub fn as_str(self) -> &'static str {
        match self {
            KindName::Sweep => "sweep",
            KindName::TotalLoss => "total-loss",
            KindName::Detection => "detection",
        }
    }

    fn parse(s: &str) -> Option<KindName> {
        [KindName::Sweep, KindName::TotalLoss, KindName::Detection]
            .into_iter()
            .find(|k| k.as_str() == s)
    }
}

impl std::fmt::Display for KindName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A loaded campaign of one of the kinds (boxed: each holds its base scenario).
#[derive(Debug, Clone)]
pub enum Kind {
    /// `kind = "sweep"`.
    Sweep(Box<FaultSweep>),
    /// `kind = "total-loss"`.
    TotalLoss(Box<TotalLoss>),
    /// `kind = "detection"`.
    Detection(Box<Detection>),
}

/// A loaded, validated campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Short name: the file's `name`, else its stem.
    pub name: String,
    /// The kind and its runs.
    pub kind: Kind,
}

/// One run done: its CSV record and the two counts the command line reports.
pub(crate) struct Record {
    /// The row of runs.csv, with its line end.
    pub line: String,
    /// Ran its whole duration.
    pub survived: bool,
    /// Met the kind's target (sweep: tracking kept; total loss: every target; detection: no
    /// false alarm).
    pub passed: bool,
}

impl Record {
    /// The record of a serialisable row whose run ended with `outcome` and `passed`.
    fn of_row<R: Serialize>(row: &R, outcome: &str, passed: bool) -> Record {
        Record {
            line: super::rows::record(row),
            survived: outcome == "completed",
            passed,
        }
    }
}

impl Campaign {
    /// Reads and validates a campaign file of any kind (no `kind`: a sweep).
    pub fn load(path: &Path, plant_override: Option<PlantKind>) -> Result<Campaign, CampaignError> {
        Campaign::load_as(path, KindName::Sweep, None, plant_override)
    }

    /// Reads and validates a campaign file whose `kind`, when absent, is `default`; with
    /// `only`, a file of another kind is refused (the `total-loss` and `detection` commands).
    pub fn load_as(
        path: &Path,
        default: KindName,
        only: Option<KindName>,
        plant_override: Option<PlantKind>,
    ) -> Result<Campaign, CampaignError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CampaignError(format!("{}: cannot read: {e}", path.display())))?;
        Campaign::parse_as(&text, path, default, only, plant_override)
    }

    /// Parses and validates campaign text of any kind; `path` resolves `base` and names errors.
    pub fn parse(
        text: &str,
        path: &Path,
        plant_override: Option<PlantKind>,
    ) -> Result<Campaign, CampaignError> {
        Campaign::parse_as(text, path, KindName::Sweep, None, plant_override)
    }

    /// [`Campaign::parse`] with the default kind and the kind required (see
    /// [`Campaign::load_as`]).
    pub fn parse_as(
        text: &str,
        path: &Path,
        default: KindName,
        only: Option<KindName>,
        plant_override: Option<PlantKind>,
    ) -> Result<Campaign, CampaignError> {
        let where_ = path.display().to_string();
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            CampaignError(format!("{where_}: not valid TOML: {}", e.message()))
        })?;
        let kind = match table.remove("kind") {
            None => default,
            Some(toml::Value::String(s)) => KindName::parse(&s).ok_or_else(|| {
                CampaignError(format!(
                    "{where_}: field `kind`: `{s}`: allowed sweep, total-loss, detection"
                ))
            })?,
            Some(other) => {
                return err(format!(
                "{where_}: field `kind`: {other}: allowed \"sweep\", \"total-loss\", \"detection\""
            ))
            }
        };
        if let Some(only) = only.filter(|&o| o != kind) {
            return err(format!(
                "{where_}: a {kind} campaign, not a {only} one: run it with `rapier-plant sweep`"
            ));
        }
        let stem = path
            .file_stem()
            .map_or("campaign".into(), |s| s.to_string_lossy().into_owned());
        let (name, kind) = match kind {
            KindName::Sweep => {
                let c = FaultSweep::new(from_table(table, &where_)?, path, plant_override)?;
                (c.name.clone(), Kind::Sweep(Box::new(c)))
            }
            KindName::TotalLoss => {
                let c = TotalLoss::new(from_table(table, &where_)?, path, plant_override)?;
                (
                    c.file.name.clone().unwrap_or(stem),
                    Kind::TotalLoss(Box::new(c)),
                )
            }
            KindName::Detection => {
                let c = Detection::new(from_table(table, &where_)?, path, plant_override)?;
                (
                    c.file.name.clone().unwrap_or(stem),
                    Kind::Detection(Box::new(c)),
                )
            }
        };
        Ok(Campaign { name, kind })
    }

    /// The kind.
    pub fn kind_name(&self) -> KindName {
        match self.kind {
            Kind::Sweep(_) => KindName::Sweep,
            Kind::TotalLoss(_) => KindName::TotalLoss,
            Kind::Detection(_) => KindName::Detection,
        }
    }

    /// The sweep, for a campaign of that kind.
    pub fn as_sweep(&self) -> Option<&FaultSweep> {
        match &self.kind {
            Kind::Sweep(c) => Some(c.as_ref()),
            _ => None,
        }
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        match &self.kind {
            Kind::Sweep(c) => c.len(),
            Kind::TotalLoss(c) => c.len(),
            Kind::Detection(c) => c.len(),
        }
    }

    /// Whether the campaign has no run (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Fingerprint of the definition, to check shards belong together.
    pub fn hash(&self) -> &str {
        match &self.kind {
            Kind::Sweep(c) => &c.hash,
            Kind::TotalLoss(c) => &c.hash,
            Kind::Detection(c) => &c.hash,
        }
    }

    /// The plant(s) the runs use, in words.
    pub fn plants(&self) -> String {
        match &self.kind {
            Kind::Sweep(c) => c.plant.name().to_string(),
            Kind::TotalLoss(c) => {
                let names: Vec<&str> = c.file.sweep.plants.iter().map(|p| p.name()).collect();
                names.join(" and ")
            }
            Kind::Detection(c) => c.plant.name().to_string(),
        }
    }

    /// What [`Record::passed`] counts, in words.
    pub fn passed_means(&self) -> &'static str {
        match self.kind {
            Kind::Sweep(_) => "kept tracking",
            Kind::TotalLoss(_) => "met every target",
            Kind::Detection(_) => "had no false alarm",
        }
    }

    /// Checks what the campaign sets on the FMU against its variables, before any run.
    pub(crate) fn check_against(&self, fmu: &Fmu) -> Result<(), CampaignError> {
        match &self.kind {
            Kind::Sweep(c) => c.check_against(fmu),
            Kind::TotalLoss(_) | Kind::Detection(_) => Ok(()),
        }
    }

    /// The header line of runs.csv.
    pub(crate) fn csv_header(&self) -> &'static str {
        match &self.kind {
            Kind::Sweep(c) => c.csv_header(),
            Kind::TotalLoss(_) => super::total_loss::TOTAL_LOSS_HEADER,
            Kind::Detection(_) => super::detection::DETECTION_HEADER,
        }
    }

    /// Runs member `index` and returns its record. Never fails: whatever goes wrong is in the
    /// row.
    pub(crate) fn run(&self, fmu: &Fmu, index: usize) -> Record {
        match &self.kind {
            Kind::Sweep(c) => {
                let row = run_one(c, fmu, &c.params(index));
                Record {
                    line: csv_line(&row),
                    survived: row.survived(),
                    passed: row.tracking_kept,
                }
            }
            Kind::TotalLoss(c) => {
                let row = c.run(fmu, index);
                Record::of_row(&row, &row.outcome, row.pass)
            }
            Kind::Detection(c) => {
                let row = c.run(fmu, index);
                Record::of_row(&row, &row.outcome, row.false_alarm_samples == 0)
            }
        }
    }

    /// `campaign.json` of a folder holding `shard` (`None`: the whole campaign).
    pub(crate) fn manifest(&self, shard: Option<Shard>) -> Manifest {
        let description = match &self.kind {
            Kind::Sweep(c) => c.file.description.clone(),
            Kind::TotalLoss(c) => c.file.description.clone(),
            Kind::Detection(c) => c.file.description.clone(),
        };
        let details = match &self.kind {
            Kind::Sweep(c) => Details::Sweep(c.details()),
            Kind::TotalLoss(c) => Details::TotalLoss {
                total_loss: c.file.clone(),
            },
            Kind::Detection(c) => Details::Detection {
                detection: c.file.clone(),
            },
        };
        Manifest {
            name: self.name.clone(),
            description,
            definition_hash: self.hash().to_string(),
            total_runs: self.len(),
            shard: shard.filter(|s| s.count > 1).map(|s| s.to_string()),
            details,
            shard_runs: None,
            rows_checksum: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::detection::DetectionRow;
    use super::super::total_loss::TotalLossRow;
    use super::*;

    /// The header constants are what the csv crate writes for the row structs' field names.
    #[test]
    fn headers_are_the_row_field_names() {
        fn header_of<R: Serialize>(row: &R) -> String {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.serialize(row).unwrap();
            let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
            text.lines().next().unwrap().to_string()
        }
        let tl = TotalLossRow {
            rotor: 1,
            fault_time: 2.0,
            detection: "speeds".into(),
            motor_time_constant: 0.0,
            yaw_damping: 0.0,
            outer_loop: 1,
            plant: "ode".into(),
            outcome: "completed".into(),
            detection_time: f64::NAN,
            altitude_error: 0.0,
            max_excursion: 0.0,
            late_excursion: 0.0,
            max_spin: 0.0,
            final_spin: 0.0,
            commands_in_range: true,
            pass: true,
            saturated_fraction: 0.0,
        };
        assert_eq!(header_of(&tl), super::super::total_loss::TOTAL_LOSS_HEADER);
        let det = DetectionRow {
            rotor: 0,
            loss_pct: 0.0,
            motor_time_constant: 0.0,
            mismatch: 1.0,
            seed: 1,
            outcome: "completed".into(),
            detection_time: f64::NAN,
            mode_time: f64::NAN,
            false_alarm_samples: 0,
            first_false_alarm: f64::NAN,
            min_healthy_k: 1.0,
            saturated_fraction: 0.0,
        };
        assert_eq!(header_of(&det), super::super::detection::DETECTION_HEADER);
    }

    #[test]
    fn an_unknown_kind_is_refused_with_the_allowed_ones() {
        let e = Campaign::parse("kind = \"storm\"\n", Path::new("c.toml"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("field `kind`") && e.contains("total-loss"),
            "{e}"
        );
    }
}
