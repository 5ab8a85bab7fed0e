//! `fmi-fuzz-run [--fmi3] [--fmu PATH] [--rename FILE] [--quiet] [--log] [FILE...]`: replays FMI call
//! sequences against the FMU's shared library in this process and prints one JSON line per call
//! (see `fmi_fuzz::calls::Record`).
//!
//! Each FILE holds one sequence or a JSON array of them; without FILE, sequences (objects or
//! arrays, concatenated) are read from stdin. `--fmu` takes an `.fmu` or an unpacked FMU
//! directory (default `$FTSTA_FMU`, else `target/fmu/FtStaController.fmu`). `--quiet` prints
//! only the closing summary (for valgrind), `--log` echoes the FMU's messages on stderr.
//! `--rename` renames the variables of every sequence (`fmi_fuzz::calls::Rename`: the generic
//! corpus, written with the controller's names, against another FMU). `--fmi3` reads FMI 3.0
//! sequences (`fmi_fuzz::fmi3::Sequence3`) and runs them against an FMI 3.0 FMU (`--fmu` then
//! names it, e.g. `target/fmu/Reference-fmi3.fmu`); the records are the same.
//! Exit status: 0 when every sequence ran to its end, 2 on bad arguments or input.

use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use fmi_fuzz::calls::{Rename, Sequence};
use fmi_fuzz::exec::Executor;
use fmi_fuzz::fmi3::exec::{Executor3, Fmu3};
use fmi_fuzz::fmi3::Sequence3;
use fmi_fuzz::fmu::{fmu_path, install_logger, Fmu};

#[derive(serde::Deserialize)]
#[serde(untagged)]
enum OneOrMany<S> {
    One(S),
    Many(Vec<S>),
}

/// What both versions' sequences have for the reader.
trait Named: serde::de::DeserializeOwned {
    fn name_mut(&mut self) -> &mut String;
    fn check(&self) -> Result<(), String>;
}

impl Named for Sequence {
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn check(&self) -> Result<(), String> {
        Sequence::check(self)
    }
}

impl Named for Sequence3 {
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn check(&self) -> Result<(), String> {
        Sequence3::check(self)
    }
}

impl<S> OneOrMany<S> {
    fn into_vec(self) -> Vec<S> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

fn read_inputs<S: Named>(files: &[PathBuf]) -> Result<Vec<S>, String> {
    let mut out = Vec::new();
    if files.is_empty() {
        let stdin = std::io::stdin().lock();
        for item in serde_json::Deserializer::from_reader(stdin).into_iter::<OneOrMany<S>>() {
            out.extend(item.map_err(|e| format!("stdin: {e}"))?.into_vec());
        }
    }
    for f in files {
        let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
        let item: OneOrMany<S> =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", f.display()))?;
        let mut seqs = item.into_vec();
        for s in &mut seqs {
            if s.name_mut().is_empty() {
                *s.name_mut() = f.display().to_string();
            }
        }
        out.extend(seqs);
    }
    for s in &out {
        s.check()?;
    }
    Ok(out)
}

fn run() -> Result<(), String> {
    let mut fmu = fmu_path();
    let mut quiet = false;
    let mut echo = false;
    let mut rename = None;
    let mut files = Vec::new();
    let mut fmi3 = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--fmu" => fmu = PathBuf::from(args.next().ok_or("--fmu needs a path")?),
            "--rename" => {
                rename = Some(Rename::load(&PathBuf::from(
                    args.next().ok_or("--rename needs a file")?,
                ))?)
            }
            "--quiet" => quiet = true,
            "--fmi3" => fmi3 = true,
            "--log" => echo = true,
            "-h" | "--help" => {
                return Err(
                    "usage: fmi-fuzz-run [--fmi3] [--fmu PATH] [--rename FILE] [--quiet] [--log] [FILE...]"
                        .into(),
                )
            }
            _ if a.starts_with("--") => return Err(format!("unknown option `{a}`")),
            _ => files.push(PathBuf::from(a)),
        }
    }
    install_logger(echo);
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let mut calls = 0usize;
    let mut emit = |rec: fmi_fuzz::calls::Record| {
        calls += usize::from(!rec.done);
        if !quiet {
            let line = serde_json::to_string(&rec).expect("records serialize");
            // Flushed per line: after a crash the last line shows how far it got.
            let _ = writeln!(out, "{line}");
            let _ = out.flush();
        }
    };
    let count = if fmi3 {
        if rename.is_some() {
            return Err("--rename applies to FMI 2.0 sequences only".into());
        }
        let sequences: Vec<Sequence3> = read_inputs(&files)?;
        let fmu = Fmu3::open(&fmu)?;
        let mut exec = Executor3::new(&fmu);
        for (k, seq) in sequences.iter().enumerate() {
            exec.run(k, seq, &mut emit);
        }
        sequences.len()
    } else {
        let mut sequences: Vec<Sequence> = read_inputs(&files)?;
        if let Some(r) = &rename {
            sequences = sequences.iter().map(|s| r.apply(s)).collect();
        }
        let fmu = Fmu::open(&fmu)?;
        {
            let mut exec = Executor::new(&fmu);
            for (k, seq) in sequences.iter().enumerate() {
                exec.run(k, seq, &mut emit);
            }
        }
        fmu.close_keeping_library();
        sequences.len()
    };
    let _ = out.flush();
    drop(out);
    eprintln!("fmi-fuzz-run: replayed {count} sequences, {calls} calls");
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmi-fuzz-run: {e}");
            ExitCode::from(2)
        }
    }
}
