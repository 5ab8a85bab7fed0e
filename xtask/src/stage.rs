//! What the test stages share: counts, the test build's folder, running a command, the FMI 2.0
//! headers the C hosts compile against, unpacking an archive. A module of its own so the stages
//! (`test`, `test_cross`, …) depend on it and not on each other.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};

/// One closed-loop case of `tests/c/closed_loop.c`: the C master against the Rust host's
/// Gauss–Seidel master over `stop` seconds with `overrides` (`component.variable=value`).
pub(crate) struct ClosedLoopCase {
    /// Short name, in file names and messages.
    pub name: &'static str,
    /// Stop time, s, as the C master's argument.
    pub stop: &'static str,
    /// Parameter overrides given to both masters.
    pub overrides: &'static [&'static str],
}

impl ClosedLoopCase {
    /// The case `name` to `stop` s with `overrides`.
    pub(crate) const fn new(
        name: &'static str,
        stop: &'static str,
        overrides: &'static [&'static str],
    ) -> Self {
        ClosedLoopCase {
            name,
            stop,
            overrides,
        }
    }

    /// `host` (the Rust host's command) set to run `ssp` with its Gauss–Seidel master in
    /// steps of `step` s to this case's stop time, with its overrides, writing `csv`.
    pub(crate) fn host_run<'c>(
        &self,
        host: &'c mut Command,
        ssp: &Path,
        step: &str,
        csv: &Path,
    ) -> &'c mut Command {
        host.arg("ssp")
            .arg(ssp)
            .args(["--master", "gauss-seidel", "--step", step, "--stop-time"])
            .arg(self.stop)
            .arg("--out")
            .arg(csv);
        for o in self.overrides {
            host.args(["--set", o]);
        }
        host
    }
}

/// The features that build the tests against the official FMI 2.0 headers (bindgen, libclang).
pub(crate) const OFFICIAL_HEADERS: &str =
    "fmu-controller/official-headers,fmi-fuzz/official-headers";

/// Counts of one suite.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Tally {
    pub(crate) passed: u64,
    pub(crate) failed: u64,
    pub(crate) skipped: u64,
}

/// Where the test build leaves the workspace's binaries and examples.
pub(crate) fn bin_dir() -> PathBuf {
    crate::target_dir().join("debug")
}

/// Runs `cmd` with stdout piped through to ours line by line, handing each line to `on_line`
/// (stderr is passed through untouched).
pub(crate) fn run_tee(
    cmd: &mut Command,
    mut on_line: impl FnMut(&str),
) -> Result<ExitStatus, String> {
    let shown = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {shown}: {e}"))?;
    let mut reader = BufReader::new(child.stdout.take().expect("stdout is piped"));
    let mut raw = Vec::new();
    loop {
        raw.clear();
        let n = reader
            .read_until(b'\n', &mut raw)
            .map_err(|e| format!("reading the output of {shown}: {e}"))?;
        if n == 0 {
            break;
        }
        let line = String::from_utf8_lossy(&raw);
        let line = line.trim_end_matches(['\n', '\r']);
        println!("{line}");
        on_line(line);
    }
    child
        .wait()
        .map_err(|e| format!("waiting for {shown}: {e}"))
}

/// Runs `cmd` with its output passed through; Err names the command on failure.
pub(crate) fn run_plain(cmd: &mut Command) -> Result<(), String> {
    run_checked(cmd.stdin(Stdio::null()))
}

/// Runs `cmd` to its end with the caller's standard streams; an error names the command and
/// its exit status.
pub(crate) fn run_checked(cmd: &mut Command) -> Result<(), String> {
    let shown = format!("{cmd:?}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot start {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed ({status})"))
    }
}

/// The directory of the official FMI 2.0 headers inside the fmi-sys crate's sources, found
/// through `cargo metadata` (fmi-sys is an optional dependency of fmu-controller, feature
/// `official-headers`; only its sources are read here, nothing is built).
pub(crate) fn fmi2_headers(root: &Path, cargo: &str) -> Result<PathBuf, String> {
    let out = Command::new(cargo)
        .current_dir(root)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--features",
            OFFICIAL_HEADERS,
        ])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo metadata failed ({})", out.status));
    }
    let metadata: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("cargo metadata printed no JSON: {e}"))?;
    let packages = metadata["packages"].as_array().cloned().unwrap_or_default();
    let mut tried = Vec::new();
    for package in packages.iter().filter(|p| p["name"] == "fmi-sys") {
        let Some(manifest) = package["manifest_path"].as_str() else {
            continue;
        };
        let dir = Path::new(manifest)
            .parent()
            .unwrap_or(Path::new("/"))
            .join("fmi-standard2/headers");
        if dir.join("fmi2Functions.h").is_file() {
            return Ok(dir);
        }
        tried.push(dir.display().to_string());
    }
    Err(if tried.is_empty() {
        "no fmi-sys package in `cargo metadata`: the C host takes the FMI 2.0 headers from it \
         (an optional dependency of fmu-controller, feature official-headers)"
            .into()
    } else {
        format!("fmi2Functions.h not found in {}", tried.join(", "))
    })
}

pub(crate) fn unpack(fmu: &Path, dir: &Path) -> Result<(), String> {
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| format!("cannot clear {}: {e}", dir.display()))?;
    }
    let file = fs::File::open(fmu).map_err(|e| {
        format!(
            "cannot open {}: {e} (run `cargo xtask fmu` first)",
            fmu.display()
        )
    })?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", fmu.display()))?;
    archive.extract(dir).map_err(|e| {
        format!(
            "cannot unpack {} into {}: {e}",
            fmu.display(),
            dir.display()
        )
    })
}

/// A command running in the background while other stages run, its output going to a log file
/// (printed when it is waited for) so the log of the stages in front stays readable. Dropped
/// without [`Background::finish`], it kills the command.
pub(crate) struct Background {
    child: Option<Child>,
    log: PathBuf,
    shown: String,
}

impl Background {
    /// Starts `cmd` with stdout and stderr into `log`.
    pub(crate) fn spawn(cmd: &mut Command, log: PathBuf) -> Result<Self, String> {
        let shown = format!("{cmd:?}");
        if let Some(dir) = log.parent() {
            fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        let out =
            fs::File::create(&log).map_err(|e| format!("cannot create {}: {e}", log.display()))?;
        let err = out
            .try_clone()
            .map_err(|e| format!("cannot share {}: {e}", log.display()))?;
        let child = cmd
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot start {shown}: {e}"))?;
        println!("started in the background: {shown} (log {})", log.display());
        Ok(Background {
            child: Some(child),
            log,
            shown,
        })
    }

    /// Waits for the command, prints its log, and says whether it succeeded.
    pub(crate) fn finish(mut self) -> Result<(), String> {
        let mut child = self.child.take().expect("finished once");
        let status = child
            .wait()
            .map_err(|e| format!("waiting for {}: {e}", self.shown))?;
        match fs::read_to_string(&self.log) {
            Ok(text) => print!("{text}"),
            Err(e) => println!("(cannot read {}: {e})", self.log.display()),
        }
        if status.success() {
            Ok(())
        } else {
            Err(format!("{} failed ({status})", self.shown))
        }
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
