//! The command line of an FMU crate's `describe` binary: writes the model's
//! `modelDescription.xml`, `documentation/index.html` and `fmu-interface.md` (the interface
//! contract in Markdown), and the same three for FMI 3.0 under `fmi3/`, generated from its
//! variable table, so
//! that packaging tools never link the FMU's exported symbols themselves.
//!
//! ```text
//! <describe-bin> --date RFC3339 --out DIR
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::description::{documentation_html, interface_markdown, model_description_xml};
use crate::description3;
use crate::Model;

/// Parses `--date` and `--out`, writes `DIR/modelDescription.xml`,
/// `DIR/documentation/index.html` and `DIR/fmu-interface.md` for `M` (with `method_text` as the documentation's method
/// section) and prints the model identifier. Errors go to stderr with a non-zero exit.
pub fn main<M: Model>(method_text: &str) -> ExitCode {
    match run::<M>(method_text, std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}: {e}", M::MODEL_IDENTIFIER);
            ExitCode::FAILURE
        }
    }
}

fn run<M: Model>(method_text: &str, args: Vec<String>) -> Result<(), String> {
    let usage = "usage: --date RFC3339 --out DIR";
    let (mut date, mut out) = (None, None);
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--date" => date = Some(it.next().ok_or(usage)?),
            "--out" => out = Some(PathBuf::from(it.next().ok_or(usage)?)),
            other => return Err(format!("unexpected argument `{other}`; {usage}")),
        }
    }
    let (date, out) = (date.ok_or(usage)?, out.ok_or(usage)?);
    let xml = model_description_xml::<M>(&date)?;
    let docs = out.join("documentation");
    std::fs::create_dir_all(&docs).map_err(|e| format!("cannot create {}: {e}", docs.display()))?;
    let md = out.join("modelDescription.xml");
    std::fs::write(&md, xml).map_err(|e| format!("cannot write {}: {e}", md.display()))?;
    let html = docs.join("index.html");
    std::fs::write(&html, documentation_html::<M>(method_text))
        .map_err(|e| format!("cannot write {}: {e}", html.display()))?;
    let interface = out.join("fmu-interface.md");
    std::fs::write(&interface, interface_markdown::<M>())
        .map_err(|e| format!("cannot write {}: {e}", interface.display()))?;
    // The FMI 3.0 archive's files, from the same table, under DIR/fmi3.
    let out3 = out.join("fmi3");
    let docs3 = out3.join("documentation");
    std::fs::create_dir_all(&docs3)
        .map_err(|e| format!("cannot create {}: {e}", docs3.display()))?;
    for (path, text) in [
        (
            out3.join("modelDescription.xml"),
            description3::model_description_xml::<M>(&date)?,
        ),
        (
            docs3.join("index.html"),
            description3::documentation_html::<M>(method_text),
        ),
        (
            out3.join("fmu-interface.md"),
            description3::interface_markdown::<M>(),
        ),
    ] {
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    println!("{}", M::MODEL_IDENTIFIER);
    Ok(())
}

/// Checks the committed FMI 2.0 description at `root/fmi2_description`, and the FMI 3.0
/// description and interface contract ([`check_committed_fmi3`]), against what `M`'s table
/// generates, `root` being the repository's; the error says what to run.
pub fn check_committed<M: Model>(root: &Path, fmi2_description: &str) -> Result<(), String> {
    crate::description::check_committed::<M>(&root.join(fmi2_description))?;
    check_committed_fmi3::<M>(root)
}

/// Checks the committed FMI 3.0 description (`modelDescription/fmi3/<id>/modelDescription.xml`)
/// and interface contract (`docs/fmu-interface-fmi3-<id>.md`) below the repository root `root`
/// against what `M`'s table generates; the error says what to run.
pub fn check_committed_fmi3<M: Model>(root: &Path) -> Result<(), String> {
    let id = M::MODEL_IDENTIFIER;
    description3::check_committed::<M>(
        &root.join(format!("modelDescription/fmi3/{id}/modelDescription.xml")),
    )?;
    description3::check_committed_interface::<M>(
        &root.join(format!("docs/fmu-interface-fmi3-{id}.md")),
    )
}
