//! Fuzzing the SSP reader and runner (proptest): SSD and SSV text from a grammar of the
//! elements the reader knows, filled with good, absent and hostile attribute values, then
//! byte-mutated; archives with the SSD, parameter sets and the component FMU present, absent,
//! garbage, a folder or a symbolic link; run options with hostile stop times and steps. Whatever
//! the input, reading and running return (no panic, no hang: a run the step guard lets through
//! is capped at `MAX_FUZZ_STEPS` here), an error says something, and a run that succeeds
//! gives finite values only.
//!
//! The normal test run makes `SSP_FUZZ_CASES` cases (default 64, under 1 s: each case writes
//! an archive, a few load Reference.fmu and run); a longer campaign is documented in
//! docs/ssp.md.
//! Needs `cargo xtask fmu` (target/fmu/Reference.fmu).

use proptest::prelude::*;

use cosim::ssp::{self, Master, RunOptions, SystemStructure};

pub mod ssp_common;
use ssp_common::*;

/// Runs longer than this many steps are not run here (the guard's own bound is tested in
/// ssp_archives.rs); they would only cost time.
const MAX_FUZZ_STEPS: f64 = 2000.0;

fn one_of(items: &'static [&'static str]) -> impl Strategy<Value = String> {
    proptest::sample::select(items).prop_map(str::to_string)
}

/// ` name="value"`: mostly the first (good) value, sometimes another, sometimes absent.
fn attr(name: &'static str, values: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        1 => Just(String::new()),
        6 => Just(format!(r#" {name}="{}""#, values[0])),
        3 => one_of(values).prop_map(move |v| format!(r#" {name}="{v}""#)),
    ]
}

const STARTS: &[&str] = &["0", "1.5", "-1", "1e20", "nan", "-inf", "x", "1e-300"];
const STOPS: &[&str] = &["0.003", "0", "1.504", "2e20", "nan", "inf", "", "1e5"];
const NUMBERS: &[&str] = &[
    "0.002",
    "0",
    "1.5",
    "-1",
    "1e20",
    "2e20",
    "1e-300",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "abc",
    "",
    " 3 ",
    "0x10",
    "2147483648",
    "true",
];
const NAMES: &[&str] = &[
    "reference",
    "r2",
    "",
    "a.b",
    "reference.",
    "controller",
    "plant",
];
const VARIABLES: &[&str] = &[
    "ref.z",
    "ref.phi",
    "nope",
    "z.kind",
    "z.value",
    "ref.z_dot",
    "",
    "z.table.t[1]",
];
const PARAMETERS: &[&str] = &[
    "z.kind",
    "z.value",
    "z.amplitude",
    "z.angular_frequency",
    "z.table_points",
    "phi.kind",
    "reference.z.value",
    "reference.z.kind",
    "nope",
    "",
    "reference.",
    "r2.z.value",
];
const SSV_SOURCES: &[&str] = &[
    "resources/r.ssv",
    "resources/missing.ssv",
    "SystemStructure.ssd",
    "resources/Reference.fmu",
    "resources/link",
    "/etc/passwd",
];
const SOURCES: &[&str] = &[
    "resources/Reference.fmu",
    "resources/missing.fmu",
    "../x.fmu",
    "/etc/passwd",
    "SystemStructure.ssd",
    "resources/",
    "resources/r.ssv",
    "resources/link",
];

fn parameter() -> impl Strategy<Value = String> {
    let wild = (
        one_of(PARAMETERS),
        one_of(&["Real", "Integer", "Boolean", "String", "Enumeration", "Foo"]),
        one_of(NUMBERS),
    );
    // Well-typed values of Reference.fmu's parameters, in and out of their ranges.
    let typed = prop_oneof![
        (one_of(&["z.kind", "phi.kind", "z.table_points"]), -2i64..6).prop_map(|(n, v)| (
            n,
            "Integer".to_string(),
            v.to_string()
        )),
        (
            one_of(&[
                "z.value",
                "z.amplitude",
                "z.angular_frequency",
                "z.time",
                "phi.offset",
                "z.table.t[2]"
            ]),
            prop_oneof![-1e3..1e3f64, Just(1e300), Just(-0.0), Just(f64::MAX)],
        )
            .prop_map(|(n, v)| (n, "Real".to_string(), format!("{v:?}"))),
    ];
    prop_oneof![3 => typed, 1 => wild].prop_map(|(n, t, v)| {
        format!(r#"<ssv:Parameter name="{n}"><ssv:{t} value="{v}"/></ssv:Parameter>"#)
    })
}

fn parameter_set() -> impl Strategy<Value = String> {
    (attr("name", &["s", ""]), proptest::collection::vec(parameter(), 0..4)).prop_map(
        |(name, ps)| {
            format!(
                r#"<ssv:ParameterSet version="1.0"{name}><ssv:Parameters>{}</ssv:Parameters></ssv:ParameterSet>"#,
                ps.concat()
            )
        },
    )
}

fn bindings() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => Just(String::new()),
        2 => parameter_set().prop_map(|s| format!(
            "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>{s}</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"
        )),
        1 => (attr("source", SSV_SOURCES), attr("prefix", &["", "x."])).prop_map(|(s, p)| format!(
            "<ssd:ParameterBindings><ssd:ParameterBinding{s}{p}/></ssd:ParameterBindings>"
        )),
    ]
}

fn component() -> impl Strategy<Value = String> {
    (
        attr("name", NAMES),
        prop_oneof![
            2 => Just(String::new()),
            8 => Just(r#" type="application/x-fmu-sharedlibrary""#.to_string()),
            1 => Just(r#" type="application/x-ssp-package""#.to_string()),
        ],
        attr("source", SOURCES),
        proptest::collection::vec(
            (attr("name", VARIABLES), attr("kind", &["output", "input", "parameter", ""])),
            0..4,
        ),
        bindings(),
        prop_oneof![12 => Just("Component"), 1 => Just("System"), 1 => Just("SignalDictionaryReference")],
    )
        .prop_map(|(name, ty, source, connectors, bindings, tag)| {
            let cs: String = connectors
                .iter()
                .map(|(n, k)| format!("<ssd:Connector{n}{k}><ssc:Real/></ssd:Connector>"))
                .collect();
            format!(
                "<ssd:{tag}{name}{ty}{source}><ssd:Connectors>{cs}</ssd:Connectors>{bindings}</ssd:{tag}>"
            )
        })
}

fn connection() -> impl Strategy<Value = String> {
    (
        attr("startElement", NAMES),
        attr("startConnector", VARIABLES),
        attr("endElement", NAMES),
        attr("endConnector", VARIABLES),
    )
        .prop_map(|(a, b, c, d)| format!("<ssd:Connection{a}{b}{c}{d}/>"))
}

fn ssd() -> impl Strategy<Value = String> {
    (
        prop_oneof![
            8 => Just("ssd:SystemStructureDescription".to_string()),
            1 => Just("ssd:SystemStructure".to_string()),
            1 => Just("ssv:SystemStructureDescription".to_string()),
        ],
        attr("name", &["T", ""]),
        bindings(),
        proptest::collection::vec(component(), 1..3),
        prop_oneof![3 => Just(Vec::new()), 1 => proptest::collection::vec(connection(), 1..3)],
        prop::bool::weighted(0.05),
        (attr("startTime", NUMBERS), attr("stopTime", NUMBERS)),
    )
        .prop_map(|(root, name, system_bindings, components, connections, system_connectors, (start, stop))| {
            let system_connectors = if system_connectors {
                r#"<ssd:Connectors><ssd:Connector name="u" kind="input"/></ssd:Connectors>"#
            } else {
                ""
            };
            format!(
                r#"<?xml version="1.0" encoding="UTF-8"?><{root} xmlns:ssc="{NS_SSC}" xmlns:ssd="{NS_SSD}" xmlns:ssv="{NS_SSV}" version="1.0"{name}><ssd:System name="T">{system_connectors}{system_bindings}<ssd:Elements>{}</ssd:Elements><ssd:Connections>{}</ssd:Connections></ssd:System><ssd:DefaultExperiment{start}{stop}/></{root}>"#,
                components.concat(),
                connections.concat()
            )
        })
}

/// A well-formed SSD of Reference.fmu alone: the runner gets as far as the FMU with the
/// fuzzed bindings and experiment.
fn runnable_ssd() -> impl Strategy<Value = String> {
    (
        bindings(),
        bindings(),
        (attr("startTime", STARTS), attr("stopTime", STOPS)),
    )
        .prop_map(|(component, system, (start, stop))| {
            ssd_of_reference(
                &component,
                &format!("<ssd:DefaultExperiment{start}{stop}/>"),
                &system,
            )
        })
}

/// A few byte edits: (position as a fraction of the length, what to do, byte).
fn mutations() -> impl Strategy<Value = Vec<(f64, u8, u8)>> {
    prop_oneof![
        6 => Just(Vec::new()),
        1 => proptest::collection::vec(
            (0.0..1.0f64, 0u8..3, prop_oneof![4 => 0x20u8..0x7f, 1 => any::<u8>()]),
            1..6
        ),
    ]
}

fn mutate(text: String, edits: &[(f64, u8, u8)]) -> Vec<u8> {
    let mut b = text.into_bytes();
    for &(at, op, byte) in edits {
        let i = ((at * b.len() as f64) as usize).min(b.len());
        match op {
            0 if i < b.len() => b[i] = byte,
            1 => b.insert(i, byte),
            _ => b.truncate(i),
        }
    }
    b
}

#[derive(Debug, Clone)]
enum Entry {
    Absent,
    Good,
    Garbage(Vec<u8>),
    Folder,
    Link,
}

fn entry() -> impl Strategy<Value = Entry> {
    prop_oneof![
        1 => Just(Entry::Absent),
        16 => Just(Entry::Good),
        1 => proptest::collection::vec(any::<u8>(), 0..64).prop_map(Entry::Garbage),
        1 => Just(Entry::Folder),
        1 => Just(Entry::Link),
    ]
}

#[derive(Debug, Clone)]
struct Case {
    ssd: String,
    edits: Vec<(f64, u8, u8)>,
    ssd_entry: Entry,
    fmu_entry: Entry,
    ssv: String,
    ssv_entry: Entry,
    /// The whole archive replaced by these bytes.
    not_a_zip: Option<Vec<u8>>,
    master: Master,
    stop: Option<f64>,
    step: Option<f64>,
}

fn case() -> impl Strategy<Value = Case> {
    let times = prop_oneof![
        Just(None),
        Just(Some(0.003)),
        Just(Some(0.0)),
        Just(Some(-1.0)),
        Just(Some(1e20)),
        Just(Some(f64::NAN)),
        Just(Some(f64::INFINITY)),
    ];
    let steps = prop_oneof![
        Just(None),
        Just(Some(1e-3)),
        Just(Some(0.0)),
        Just(Some(-1e-3)),
        Just(Some(f64::NAN)),
        Just(Some(1e-300)),
        Just(Some(2.0)),
        Just(Some(f64::MIN_POSITIVE)),
    ];
    (
        (prop_oneof![1 => ssd(), 2 => runnable_ssd()], mutations(), entry(), entry()),
        (parameter_set(), entry()),
        prop_oneof![19 => Just(None), 1 => proptest::collection::vec(any::<u8>(), 0..256).prop_map(Some)],
        prop_oneof![Just(Master::Jacobi), Just(Master::GaussSeidel)],
        times,
        steps,
    )
        .prop_map(|((ssd, edits, ssd_entry, fmu_entry), (ssv, ssv_entry), not_a_zip, master, stop, step)| Case {
            ssd,
            edits,
            ssd_entry,
            fmu_entry,
            ssv,
            ssv_entry,
            not_a_zip,
            master,
            stop,
            step,
        })
}

fn build(case: &Case, path: &std::path::Path) {
    if let Some(bytes) = &case.not_a_zip {
        std::fs::write(path, bytes).unwrap();
        return;
    }
    let mut entries = Vec::new();
    let ssd = mutate(case.ssd.clone(), &case.edits);
    let ssv = format!(
        r#"<?xml version="1.0"?>{}"#,
        case.ssv.replacen(
            "<ssv:ParameterSet",
            &format!(r#"<ssv:ParameterSet xmlns:ssv="{NS_SSV}""#),
            1
        )
    );
    let push = |entries: &mut Vec<(&'static str, Content)>, name, e: &Entry, good: Content| match e
    {
        Entry::Absent => {}
        Entry::Good => entries.push((name, good)),
        Entry::Garbage(b) => entries.push((name, Content::Bytes(b.clone()))),
        Entry::Folder => entries.push((name, Content::Folder)),
        Entry::Link => entries.push((name, Content::Symlink("/etc/passwd".into()))),
    };
    push(
        &mut entries,
        "SystemStructure.ssd",
        &case.ssd_entry,
        Content::Bytes(ssd),
    );
    push(
        &mut entries,
        "resources/r.ssv",
        &case.ssv_entry,
        Content::Text(ssv),
    );
    push(
        &mut entries,
        "resources/Reference.fmu",
        &case.fmu_entry,
        Content::File(reference_fmu()),
    );
    entries.push((
        "resources/link",
        Content::Symlink("../../etc/passwd".into()),
    ));
    write_zip(path, entries);
}

/// With `SSP_FUZZ_VERBOSE` set, one line per case (`OUTCOME read-err|run-err|run-ok ...`), to
/// see which paths a campaign reaches.
fn outcome(kind: &str, what: &dyn std::fmt::Display) {
    if std::env::var_os("SSP_FUZZ_VERBOSE").is_some() {
        eprintln!("OUTCOME {kind} {what}");
    }
}

fn cases() -> u32 {
    std::env::var("SSP_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        // A failing case shrinks by rebuilding archives: keep that short.
        max_shrink_iters: 200,
        ..ProptestConfig::default()
    })]

    #[test]
    fn reading_and_running_any_archive_returns(case in case()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fuzz.ssp");
        build(&case, &path);
        match SystemStructure::read(&path) {
            Err(e) => {
                outcome("read-err", &e);
                prop_assert!(!e.to_string().is_empty())
            }
            Ok(s) => {
                let stop = case.stop.or(s.stop_time);
                // Reference.fmu's DefaultExperiment stepSize is 1 ms.
                let step = case.step.unwrap_or(1e-3);
                let steps = stop.map(|stop| (stop - s.start_time) / step);
                // NaN and refused figures go through (the guard must refuse them quickly);
                // long legal runs do not.
                if steps.is_some_and(|n| n > MAX_FUZZ_STEPS && n <= ssp::MAX_RUN_STEPS as f64) {
                    return Ok(());
                }
                let options = RunOptions { master: case.master, stop_time: case.stop, step: case.step };
                match ssp::run(&path, &options) {
                    Err(e) => {
                        outcome("run-err", &e);
                        prop_assert!(!e.to_string().is_empty())
                    }
                    Ok(run) => {
                        outcome("run-ok", &format!("{} steps", run.time.len()));
                        for row in &run.values {
                            prop_assert!(row.iter().all(|v| v.is_finite()), "{:?}", row);
                        }
                        prop_assert!(run.time.iter().all(|t| t.is_finite()));
                    }
                }
            }
        }
    }
}
