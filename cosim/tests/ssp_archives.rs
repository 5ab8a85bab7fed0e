//! The SSP reader and runner on archives built here (needs `cargo xtask fmu` for
//! target/fmu/Reference.fmu, the one component of these archives: it has no inputs, so an SSD
//! of it alone needs no connection):
//!
//! - parameter bindings on a component (names relative to it), inline or from an `.ssv`, are
//!   applied; a parameter bound at both levels to different values is refused;
//! - hostile archives: an SSD or a component entry inflating beyond the unpack limits is refused
//!   before it is read (peak memory stays far below the entry's size), an entry whose header
//!   understates its size is refused, a start and step where
//!   start + step == start and an absurd step count are refused before the loop, a symbolic
//!   link is neither read nor listed as found.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use cosim::ssp::{self, Master, RunOptions, SspError, SystemStructure};
use fmi_import::UnpackLimits;

pub mod ssp_common;
use ssp_common::*;

fn ssd_with_binding(binding: &str, experiment: &str) -> String {
    ssd_of_reference(binding, experiment, "")
}

/// An SSD `ParameterBindings` of one inline parameter set `set` holding `parameters`.
fn inline_binding(set: &str, parameters: &str) -> String {
    format!(
        r#"<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
        <ssv:ParameterSet version="1.0" name="{set}"><ssv:Parameters>{parameters}</ssv:Parameters>
        </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"#
    )
}

/// One SSV parameter `name` of `type_` (`Real`, `Integer`) and `value`.
fn parameter(name: &str, type_: &str, value: &str) -> String {
    format!(r#"<ssv:Parameter name="{name}"><ssv:{type_} value="{value}"/></ssv:Parameter>"#)
}

/// Writes an archive at `path`: `ssd` as SystemStructure.ssd, the `extra` entries, and `fmu`
/// as its one component, resources/Reference.fmu.
fn reference_ssp(path: &Path, ssd: Content, extra: Vec<(&str, Content)>, fmu: Content) {
    let mut entries = vec![("SystemStructure.ssd", ssd)];
    entries.extend(extra);
    entries.push(("resources/Reference.fmu", fmu));
    write_zip(path, entries);
}

/// [`reference_ssp`] of the SSD text `ssd` alone with the built Reference.fmu.
fn plain_ssp(path: &Path, ssd: String) {
    let fmu = Content::File(reference_fmu());
    reference_ssp(path, Content::Text(ssd), Vec::new(), fmu);
}

/// A [`plain_ssp`] in `dir` whose DefaultExperiment runs from `start` to `stop` s.
fn experiment_ssp(dir: &Path, start: &str, stop: &str) -> PathBuf {
    let path = dir.join("experiment.ssp");
    let experiment = format!(r#"<ssd:DefaultExperiment startTime="{start}" stopTime="{stop}"/>"#);
    plain_ssp(&path, ssd_with_binding("", &experiment));
    path
}

/// The error of running `path` with `master` and `step` to the SSD's stop time, which must
/// come within 60 s: a refusal takes milliseconds (the FMU load included).
fn refused_quickly(path: &Path, master: Master, step: Option<f64>) -> String {
    let p = path.to_path_buf();
    let options = RunOptions {
        master,
        stop_time: None,
        step,
    };
    within(60, move || ssp::run(&p, &options))
        .unwrap_err()
        .to_string()
}

/// Gauss–Seidel to `stop` s in steps of 1 ms.
fn gauss_seidel(stop: f64) -> RunOptions {
    RunOptions {
        master: Master::GaussSeidel,
        stop_time: Some(stop),
        step: Some(1e-3),
    }
}

fn run_gs(path: &Path, stop: f64) -> Result<ssp::SspRun, SspError> {
    ssp::run(path, &gauss_seidel(stop))
}

#[test]
fn a_component_binding_inline_is_applied_with_names_relative_to_the_component() {
    let dir = tempfile::tempdir().unwrap();
    let parameters = [
        parameter("z.kind", "Integer", "0"),
        parameter("z.value", "Real", "1.5"),
    ];
    let binding = inline_binding("set", &parameters.concat());
    let path = dir.path().join("a.ssp");
    plain_ssp(&path, ssd_with_binding(&binding, ""));
    let s = SystemStructure::read(&path).unwrap();
    assert!(
        s.parameters.iter().any(|p| p.name == "reference.z.value"),
        "{:?}",
        s.parameters
    );
    let run = run_gs(&path, 0.003).unwrap();
    // The value bound, not the FMU's start value (0): exact, the reference FMU returns the
    // constant it holds.
    assert_eq!(run.column("reference.ref.z").unwrap(), vec![1.5; 3]);
}

#[test]
fn a_component_binding_from_an_ssv_is_applied() {
    let dir = tempfile::tempdir().unwrap();
    let ssv = format!(
        r#"<?xml version="1.0"?><ssv:ParameterSet xmlns:ssv="{NS_SSV}" version="1.0" name="s">
        <ssv:Parameters><ssv:Parameter name="z.kind"><ssv:Integer value="0"/></ssv:Parameter>
        <ssv:Parameter name="z.value"><ssv:Real value="-2.25"/></ssv:Parameter></ssv:Parameters>
        </ssv:ParameterSet>"#
    );
    let binding = r#"<ssd:ParameterBindings><ssd:ParameterBinding source="resources/r.ssv"/></ssd:ParameterBindings>"#;
    let path = dir.path().join("a.ssp");
    reference_ssp(
        &path,
        Content::Text(ssd_with_binding(binding, "")),
        vec![("resources/r.ssv", Content::Text(ssv))],
        Content::File(reference_fmu()),
    );
    let run = run_gs(&path, 0.002).unwrap();
    assert_eq!(run.column("reference.ref.z").unwrap(), vec![-2.25; 2]);
}

#[test]
fn bindings_that_disagree_between_system_and_component_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let component = inline_binding("c", &parameter("z.value", "Real", "1.5"));
    let system = |v: &str| inline_binding("s", &parameter("reference.z.value", "Real", v));
    let path = dir.path().join("a.ssp");
    let write = |v: &str| {
        write_zip(
            &path,
            vec![(
                "SystemStructure.ssd",
                Content::Text(ssd_of_reference(&component, "", &system(v))),
            )],
        )
    };
    write("1.0");
    let e = SystemStructure::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("`reference.z.value`") && e.contains("same value"),
        "{e}"
    );
    // The same value at both levels (what `ssp-write` writes) is one binding.
    write("1.5");
    let s = SystemStructure::read(&path).unwrap();
    assert_eq!(
        s.parameters
            .iter()
            .filter(|p| p.name == "reference.z.value")
            .count(),
        1
    );
}

/// Peak resident memory of this process since the last reset, bytes (Linux: VmHWM; the reset
/// by writing 5 to /proc/self/clear_refs).
fn reset_peak_memory() {
    std::fs::write("/proc/self/clear_refs", "5").expect("resetting VmHWM");
}

fn peak_memory() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

/// Just past the default per-entry limit: the smallest bomb the limits must stop.
fn bomb_bytes() -> u64 {
    UnpackLimits::default().max_entry_bytes + (1 << 20)
}

/// The two inflation rows in one test, one after the other, so that the peak-memory figure of
/// each is its own (the other tests of this binary hold a few MiB at most).
#[test]
fn entries_inflating_beyond_the_limits_are_refused_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let limit = UnpackLimits::default().max_entry_bytes;
    // 64 MiB margin over the memory before the run: a run that reads the 257 MiB entry whole
    // (as before the limits) exceeds it by 190 MiB, a refused one adds nothing near it.
    let margin = 64 << 20;

    let ssd_bomb = dir.path().join("ssd-bomb.ssp");
    reference_ssp(
        &ssd_bomb,
        Content::Zeros(bomb_bytes()),
        Vec::new(),
        Content::File(reference_fmu()),
    );
    let fmu_bomb = dir.path().join("fmu-bomb.ssp");
    reference_ssp(
        &fmu_bomb,
        Content::Text(ssd_with_binding("", "")),
        Vec::new(),
        Content::Zeros(bomb_bytes()),
    );
    for (path, entry) in [
        (&ssd_bomb, "SystemStructure.ssd"),
        (&fmu_bomb, "resources/Reference.fmu"),
    ] {
        // A small archive: the bomb's share is under 2 MiB (beside Reference.fmu, stored).
        let small = std::fs::metadata(path).unwrap().len();
        let fmu_size = std::fs::metadata(reference_fmu()).unwrap().len();
        assert!(small < fmu_size + (2 << 20), "{small}");
        reset_peak_memory();
        let before = peak_memory();
        let e = run_gs(path, 0.002).unwrap_err().to_string();
        let peak = peak_memory();
        println!(
            "{entry}: {small} B archive, {} B entry: refused, peak memory {} MiB -> {} MiB: {e}",
            bomb_bytes(),
            before >> 20,
            peak >> 20
        );
        assert!(
            e.contains(entry) && e.contains(&format!("max_entry_bytes = {limit}")),
            "{e}"
        );
        assert!(peak < before + margin, "{before} -> {peak}");
    }
}

#[test]
fn an_entry_past_the_limits_given_is_refused_while_streaming() {
    // Limits below the entry's size: refused, naming the limit (the same path whatever the
    // declared size says).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.ssp");
    plain_ssp(&path, ssd_with_binding("", ""));
    let entry = UnpackLimits {
        max_entry_bytes: 1024,
        max_total_bytes: 1 << 30,
    };
    let total = UnpackLimits {
        max_entry_bytes: 1 << 30,
        max_total_bytes: 2048,
    };
    let cases: [(UnpackLimits, &[&str]); 2] = [
        (
            entry,
            &["resources/Reference.fmu", "max_entry_bytes = 1024"],
        ),
        (total, &["max_total_bytes = 2048"]),
    ];
    for (limits, words) in cases {
        let e = ssp::run_with_limits(&path, &gauss_seidel(0.002), &[], limits)
            .unwrap_err()
            .to_string();
        for w in words {
            assert!(e.contains(w), "{w}: {e}");
        }
    }
}

/// Runs `f` on a thread and waits at most `seconds` for it.
fn within<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(seconds))
        .unwrap_or_else(|_| panic!("no answer within {seconds} s"))
}

#[test]
fn a_step_that_does_not_advance_time_is_refused_before_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let path = experiment_ssp(dir.path(), "1e20", "2e20");
    for master in [Master::Jacobi, Master::GaussSeidel] {
        // Before the check both masters looped forever (t + h == t at 1e20 s).
        let e = refused_quickly(&path, master, None);
        assert!(
            e.contains("1e20") && e.contains("1e-3") && e.contains("t + step == t"),
            "{e}"
        );
    }
}

#[test]
fn an_absurd_step_count_is_refused_before_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let path = experiment_ssp(dir.path(), "0", "1e5");
    // 1e14 steps: before the check this ran for days, recording 3 values per step.
    let e = refused_quickly(&path, Master::GaussSeidel, Some(1e-9));
    assert!(e.contains("1e14 steps") && e.contains("1e-9"), "{e}");
}

#[test]
fn a_symbolic_link_is_neither_read_nor_listed_as_found() {
    let dir = tempfile::tempdir().unwrap();
    // The FMU's binary replaced by a link to a system library.
    let fmu = dir.path().join("Reference.fmu");
    let binary = format!(
        "binaries/{}/Reference.so",
        fmi_import::platform_folder().unwrap()
    );
    {
        let mut src = zip::ZipArchive::new(std::fs::File::open(reference_fmu()).unwrap()).unwrap();
        let mut out = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
        for i in 0..src.len() {
            let f = src.by_index_raw(i).unwrap();
            if f.name().is_ok_and(|n| n == binary) {
                continue;
            }
            out.raw_copy_file(f).unwrap();
        }
        out.add_symlink(
            &binary,
            "/lib/x86_64-linux-gnu/libc.so.6",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        out.finish().unwrap();
    }
    let path = dir.path().join("link.ssp");
    reference_ssp(
        &path,
        Content::Text(ssd_with_binding("", "")),
        Vec::new(),
        Content::File(fmu),
    );
    let e = run_gs(&path, 0.002).unwrap_err().to_string();
    assert!(e.contains("symbolic link"), "{e}");
    let found = e.split("found:").nth(1).unwrap_or_default();
    assert!(
        !found.split([',', ';', ')']).any(|n| n.trim() == binary),
        "the link is listed as found: {e}"
    );

    // The SSD itself as a link.
    let path = dir.path().join("ssd-link.ssp");
    reference_ssp(
        &path,
        Content::Symlink("/etc/passwd".into()),
        Vec::new(),
        Content::File(reference_fmu()),
    );
    let e = SystemStructure::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("`SystemStructure.ssd` is a symbolic link"),
        "{e}"
    );
}

/// Rewrites the uncompressed size that the local and central headers of `entry` declare.
fn declare_size(archive: &Path, entry: &str, size: u32) {
    let mut b = std::fs::read(archive).unwrap();
    let name = entry.as_bytes();
    let mut patched = 0;
    for i in 0..b.len().saturating_sub(46) {
        // Local file header: signature, name length at 26, name at 30, size at 22.
        if b[i..i + 4] == [0x50, 0x4b, 0x03, 0x04]
            && u16::from_le_bytes([b[i + 26], b[i + 27]]) as usize == name.len()
            && b.get(i + 30..i + 30 + name.len()) == Some(name)
        {
            b[i + 22..i + 26].copy_from_slice(&size.to_le_bytes());
            patched += 1;
        }
        // Central directory header: signature, name length at 28, name at 46, size at 24.
        if b[i..i + 4] == [0x50, 0x4b, 0x01, 0x02]
            && u16::from_le_bytes([b[i + 28], b[i + 29]]) as usize == name.len()
            && b.get(i + 46..i + 46 + name.len()) == Some(name)
        {
            b[i + 24..i + 28].copy_from_slice(&size.to_le_bytes());
            patched += 1;
        }
    }
    assert_eq!(patched, 2, "{entry}");
    std::fs::write(archive, b).unwrap();
}

#[test]
fn an_entry_whose_header_understates_its_size_is_refused() {
    // A stored SSD of 4 MiB whose headers declare 100 bytes: the declared size passes the
    // check; the bytes as they come do not. The zip reader stops at the declared size itself
    // (its error is passed on); the cap one byte past the limit is the guard behind it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("liar.ssp");
    let mut ssd = ssd_with_binding("", "");
    ssd.push_str(&" ".repeat(4 << 20));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("SystemStructure.ssd", stored).unwrap();
    std::io::Write::write_all(&mut zip, ssd.as_bytes()).unwrap();
    zip.finish().unwrap();
    declare_size(&path, "SystemStructure.ssd", 100);
    let limits = UnpackLimits {
        max_entry_bytes: 1 << 20,
        max_total_bytes: 2 << 20,
    };
    let e = SystemStructure::read_with_limits(&path, limits)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`SystemStructure.ssd`")
            && (e.contains("larger than its declared") || e.contains("more than 1048576")),
        "{e}"
    );
}
