//! Building SSP archives for the tests: a zip of given entries, an SSD of Reference.fmu alone.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// The SSD namespace.
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// The SSV namespace.
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// The SSC namespace.
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";

/// target/fmu/Reference.fmu; panics with what to do if it is missing.
pub fn reference_fmu() -> PathBuf {
    let p = cosim::paths::workspace_root().join("target/fmu/Reference.fmu");
    assert!(
        p.is_file(),
        "no {}: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

/// What an entry of a test archive holds.
pub enum Content {
    /// Text, deflated.
    Text(String),
    /// Raw bytes, deflated.
    Bytes(Vec<u8>),
    /// This many zero bytes, deflated while streamed (a bomb: about 1 MiB per GiB).
    Zeros(u64),
    /// A file's bytes, stored.
    File(PathBuf),
    /// A symbolic link to this target.
    Symlink(String),
    /// A folder entry.
    Folder,
}

/// Writes a zip of `entries`, in this order.
pub fn write_zip(path: &Path, entries: Vec<(&str, Content)>) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(9))
        .large_file(true);
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, content) in entries {
        match content {
            Content::Text(t) => {
                zip.start_file(name, deflated).unwrap();
                zip.write_all(t.as_bytes()).unwrap();
            }
            Content::Bytes(b) => {
                zip.start_file(name, deflated).unwrap();
                zip.write_all(&b).unwrap();
            }
            Content::Zeros(n) => {
                zip.start_file(name, deflated).unwrap();
                let block = vec![0u8; 1 << 20];
                let mut left = n;
                while left > 0 {
                    let k = left.min(block.len() as u64) as usize;
                    zip.write_all(&block[..k]).unwrap();
                    left -= k as u64;
                }
            }
            Content::File(p) => {
                zip.start_file(name, stored).unwrap();
                zip.write_all(&std::fs::read(p).unwrap()).unwrap();
            }
            Content::Symlink(target) => {
                zip.add_symlink(name, target, stored).unwrap();
            }
            Content::Folder => {
                zip.add_directory(name, stored).unwrap();
            }
        }
    }
    zip.finish().unwrap();
}

/// An SSD with one component `reference` (resources/Reference.fmu, connectors `ref.z` and
/// `ref.phi`, no inputs), `component_binding` inside the component, `system_binding` on the
/// system, and `experiment` (a DefaultExperiment element, or empty).
pub fn ssd_of_reference(component_binding: &str, experiment: &str, system_binding: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="{NS_SSC}" xmlns:ssd="{NS_SSD}" xmlns:ssv="{NS_SSV}" version="1.0" name="T">
  <ssd:System name="T">
    {system_binding}
    <ssd:Elements>
      <ssd:Component name="reference" type="application/x-fmu-sharedlibrary" source="resources/Reference.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ref.z" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="ref.phi" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        {component_binding}
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  {experiment}
</ssd:SystemStructureDescription>
"#
    )
}
