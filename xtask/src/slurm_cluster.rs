//! A one-node Slurm cluster from Debian's `slurm-wlm` and `munge`, everything of it (munge key
//! and socket, slurm.conf, state, spool, logs, pid files) in one folder of its own, on free
//! ports: started and stopped by the Slurm stage of `cargo xtask test`, and by
//! `cargo xtask slurm-cluster start|stop DIR` for campaigns by hand (`export
//! SLURM_CONF=DIR/slurm.conf` then `sbatch`, `sinfo`, `rapier-plant slurm …`).
//!
//! The daemons are Slurm's own (`munged`, `slurmctld`, `slurmd`) run in the foreground as
//! children of this process; the scheduler is Slurm's. They run as root (`SlurmUser=root`),
//! with `proctrack/linuxproc` and `task/none` so no cgroup setup is needed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The Debian packages the cluster comes from.
pub const PACKAGES: [&str; 2] = ["slurm-wlm", "munge"];

/// A running one-node cluster; stopped by [`Cluster::stop`] or when dropped (also on a failed
/// test or a panic), unless detached.
pub struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// (daemon, process) in start order.
    daemons: Vec<(&'static str, Child)>,
    detached: bool,
}

fn program_present(name: &str) -> bool {
    ["/usr/sbin", "/usr/bin", "/sbin", "/bin"]
        .iter()
        .any(|d| Path::new(d).join(name).is_file())
}

/// Whether the cluster can be started here; `Err` says why not (not root, not installed and
/// cannot install). Installs the packages through apt-get when missing and running as root.
pub fn available() -> Result<(), String> {
    if !cfg!(target_os = "linux") {
        return Err("the one-node cluster needs Linux (Debian's slurm-wlm)".into());
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false);
    if !root {
        return Err(
            "the one-node cluster runs its daemons as root (SlurmUser=root): run as root".into(),
        );
    }
    let needed = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "squeue",
        "scancel",
        "scontrol",
        "sinfo",
    ];
    if needed.iter().all(|p| program_present(p)) {
        return Ok(());
    }
    println!("installing {} (apt-get)", PACKAGES.join(" "));
    let ok = |c: &mut Command| c.status().map(|s| s.success()).unwrap_or(false);
    if !ok(Command::new("apt-get").args(["update", "-qq"])) {
        return Err("apt-get update failed".into());
    }
    if !ok(Command::new("apt-get")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(PACKAGES)
        .env("DEBIAN_FRONTEND", "noninteractive"))
    {
        return Err(format!("apt-get install {} failed", PACKAGES.join(" ")));
    }
    match needed.iter().find(|p| !program_present(p)) {
        Some(p) => Err(format!(
            "{p} is still missing after installing {}",
            PACKAGES.join(" ")
        )),
        None => Ok(()),
    }
}

/// A TCP port nobody listens on now (the kernel's pick), so clusters of two checkouts or a
/// system Slurm do not collide.
fn free_port() -> Result<u16, String> {
    let l = std::net::TcpListener::bind("0.0.0.0:0").map_err(|e| format!("no free port: {e}"))?;
    l.local_addr().map(|a| a.port()).map_err(|e| e.to_string())
}

fn short_hostname() -> Result<String, String> {
    let h = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map_err(|e| format!("cannot read the host name: {e}"))?;
    let h = h.trim().split('.').next().unwrap_or("").to_string();
    if h.is_empty() {
        return Err("empty host name".into());
    }
    Ok(h)
}

/// slurm.conf of the one-node cluster.
fn slurm_conf(dir: &Path, host: &str, ports: (u16, u16), cpus: usize) -> String {
    let d = dir.display();
    // The node is reached through 127.0.0.1, so a host name that does not resolve is no
    // obstacle.
    format!(
        "# One-node cluster written by `cargo xtask slurm-cluster`.\n\
         ClusterName=ftsta\n\
         SlurmctldHost={host}(127.0.0.1)\n\
         SlurmctldPort={ctld}\n\
         SlurmdPort={slurmd}\n\
         SlurmUser=root\n\
         SlurmdUser=root\n\
         AuthType=auth/munge\n\
         AuthInfo=socket={d}/munge/munge.socket\n\
         CredType=cred/munge\n\
         ProctrackType=proctrack/linuxproc\n\
         TaskPlugin=task/none\n\
         SelectType=select/cons_tres\n\
         SelectTypeParameters=CR_CPU\n\
         MpiDefault=none\n\
         ReturnToService=2\n\
         JobAcctGatherType=jobacct_gather/none\n\
         AccountingStorageType=accounting_storage/none\n\
         StateSaveLocation={d}/state\n\
         SlurmdSpoolDir={d}/spool\n\
         SlurmctldPidFile={d}/run/slurmctld.pid\n\
         SlurmdPidFile={d}/run/slurmd.pid\n\
         SlurmctldLogFile={d}/log/slurmctld.log\n\
         SlurmdLogFile={d}/log/slurmd.log\n\
         NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN\n\
         PartitionName=main Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
        ctld = ports.0,
        slurmd = ports.1,
    )
}

fn wait_for(what: &str, timeout: Duration, mut ready: impl FnMut() -> bool) -> Result<(), String> {
    let t0 = Instant::now();
    while !ready() {
        if t0.elapsed() > timeout {
            return Err(format!("{what} not ready after {} s", timeout.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    Ok(())
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd with everything in `dir` (emptied first) and waits
    /// until `sinfo` shows the node idle.
    pub fn start(dir: &Path) -> Result<Cluster, String> {
        Self::start_with(dir, false)
    }

    /// [`Cluster::start`]; `own_group` puts the daemons in a process group of their own, so a
    /// Ctrl-C in the terminal that started them does not reach them (for [`Cluster::detach`]).
    pub fn start_with(dir: &Path, own_group: bool) -> Result<Cluster, String> {
        available()?;
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        for sub in ["munge", "state", "spool", "log", "run"] {
            std::fs::create_dir_all(dir.join(sub))
                .map_err(|e| format!("{}: {e}", dir.join(sub).display()))?;
        }
        let dir = std::fs::canonicalize(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let munge = dir.join("munge");
        {
            use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
            // munged refuses a key readable by others or in a folder others can write.
            std::fs::set_permissions(&munge, std::fs::Permissions::from_mode(0o711))
                .map_err(|e| format!("{}: {e}", munge.display()))?;
            let mut key = vec![0u8; 1024];
            std::fs::File::open("/dev/urandom")
                .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut key))
                .map_err(|e| format!("/dev/urandom: {e}"))?;
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .mode(0o600)
                .open(munge.join("munge.key"))
                .and_then(|mut f| f.write_all(&key))
                .map_err(|e| format!("{}: {e}", munge.join("munge.key").display()))?;
        }
        let host = short_hostname()?;
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let conf = dir.join("slurm.conf");
        std::fs::write(
            &conf,
            slurm_conf(&dir, &host, (free_port()?, free_port()?), cpus),
        )
        .map_err(|e| format!("{}: {e}", conf.display()))?;

        let mut cluster = Cluster {
            dir: dir.clone(),
            conf: conf.clone(),
            daemons: Vec::new(),
            detached: false,
        };
        let log = |name: &str| -> Result<Stdio, String> {
            let p = dir.join("log").join(format!("{name}.out"));
            std::fs::File::create(&p)
                .map(Stdio::from)
                .map_err(|e| format!("{}: {e}", p.display()))
        };
        let mut spawn = |name: &'static str, cmd: &mut Command| -> Result<(), String> {
            if own_group {
                use std::os::unix::process::CommandExt;
                cmd.process_group(0);
            }
            let child = cmd
                .stdin(Stdio::null())
                .stdout(log(name)?)
                .stderr(log(&format!("{name}.err"))?)
                .spawn()
                .map_err(|e| format!("cannot start {name}: {e}"))?;
            cluster.daemons.push((name, child));
            Ok(())
        };
        spawn(
            "munged",
            Command::new("munged")
                .args(["--force", "--foreground"])
                .arg(format!("--socket={}", munge.join("munge.socket").display()))
                .arg(format!("--key-file={}", munge.join("munge.key").display()))
                .arg(format!(
                    "--pid-file={}",
                    dir.join("run/munged.pid").display()
                ))
                .arg(format!(
                    "--seed-file={}",
                    munge.join("munged.seed").display()
                ))
                .arg(format!(
                    "--log-file={}",
                    dir.join("log/munged.log").display()
                )),
        )?;
        wait_for("munged", Duration::from_secs(10), || {
            munge.join("munge.socket").exists()
        })?;
        // -c: a clean start, no jobs of an earlier cluster in this folder.
        spawn(
            "slurmctld",
            Command::new("slurmctld")
                .args(["-D", "-c", "-f"])
                .arg(&conf),
        )?;
        spawn(
            "slurmd",
            Command::new("slurmd")
                .args(["-D", "-N", &host, "-f"])
                .arg(&conf),
        )?;
        let mut last = String::new();
        let idle = wait_for("the node", Duration::from_secs(60), || {
            last = cluster
                .command("sinfo")
                .args(["-h", "-o", "%T"])
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
                .unwrap_or_default();
            last == "idle"
        });
        if let Err(e) = idle {
            return Err(format!(
                "{e} (sinfo: `{last}`; logs in {})",
                dir.join("log").display()
            ));
        }
        cluster.write_pids()?;
        Ok(cluster)
    }

    /// The folder of the cluster.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Its slurm.conf (what `SLURM_CONF` must name for sbatch, squeue, …).
    pub fn conf(&self) -> &Path {
        &self.conf
    }

    /// `program` with `SLURM_CONF` set to this cluster.
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn write_pids(&self) -> Result<(), String> {
        let text: String = self
            .daemons
            .iter()
            .map(|(name, c)| format!("{name} {}\n", c.id()))
            .collect();
        let p = self.dir.join("run/daemons");
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    }

    /// Leaves the daemons running after this process ends (`cargo xtask slurm-cluster stop
    /// DIR` stops them).
    pub fn detach(mut self) {
        self.detached = true;
    }

    /// Stops the daemons: `scontrol shutdown`, then SIGTERM and, after 10 s, SIGKILL for any
    /// left; munged last.
    pub fn stop(&mut self) -> Result<(), String> {
        if self.daemons.is_empty() {
            return Ok(());
        }
        let _ = self
            .command("scontrol")
            .arg("shutdown")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        let mut left = Vec::new();
        // Slurm's daemons first (they still need munge to say goodbye), munged last.
        let mut daemons: Vec<_> = std::mem::take(&mut self.daemons);
        daemons.reverse();
        for (name, mut child) in daemons {
            let t0 = Instant::now();
            if name == "munged" {
                let _ = child.kill();
            }
            loop {
                match child.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if t0.elapsed() < Duration::from_secs(10) => {
                        if t0.elapsed() > Duration::from_secs(3) {
                            signal(child.id(), "TERM");
                        }
                        std::thread::sleep(Duration::from_millis(100));
                    }
                    _ => {
                        let _ = child.kill();
                        let _ = child.wait();
                        left.push(name);
                        break;
                    }
                }
            }
        }
        let _ = std::fs::remove_file(self.dir.join("run/daemons"));
        if left.is_empty() {
            Ok(())
        } else {
            Err(format!("killed after 10 s: {}", left.join(", ")))
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.detached {
            if let Err(e) = self.stop() {
                eprintln!("slurm cluster: {e}");
            }
        }
    }
}

fn signal(pid: u32, sig: &str) {
    let _ = Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(pid.to_string())
        .stderr(Stdio::null())
        .status();
}

fn alive(pid: &str) -> bool {
    Path::new("/proc").join(pid).exists()
}

/// Stops a detached cluster of `dir` by the pids it recorded.
pub fn stop_dir(dir: &Path) -> Result<(), String> {
    let pids = dir.join("run/daemons");
    let text = std::fs::read_to_string(&pids).map_err(|e| {
        format!(
            "{}: {e} (no cluster running from `{}`?)",
            pids.display(),
            dir.display()
        )
    })?;
    let _ = Command::new("scontrol")
        .env("SLURM_CONF", dir.join("slurm.conf"))
        .arg("shutdown")
        .status();
    let mut daemons: Vec<(&str, &str)> = text.lines().filter_map(|l| l.split_once(' ')).collect();
    daemons.reverse();
    for (name, pid) in daemons {
        let t0 = Instant::now();
        if name == "munged" {
            let _ = Command::new("kill").arg(pid).status();
        }
        while alive(pid) && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(100));
        }
        if alive(pid) {
            let _ = Command::new("kill").args(["-KILL", pid]).status();
            eprintln!("{name} ({pid}) killed after 10 s");
        }
    }
    std::fs::remove_file(&pids).map_err(|e| format!("{}: {e}", pids.display()))
}

/// `cargo xtask slurm-cluster start|stop [DIR]` (DIR defaults to target/slurm-cluster), or
/// `test`: the Slurm stage of `cargo xtask test` alone, on an earlier test build.
pub fn run(args: &[String]) -> Result<(), String> {
    let dir = args
        .get(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| crate::target_dir().join("slurm-cluster"));
    match args.first().map(String::as_str) {
        Some("start") => {
            let c = Cluster::start_with(&dir, true)?;
            println!(
                "one-node cluster up (daemons detached); use it with\n  export SLURM_CONF={}\nstop it with\n  cargo xtask slurm-cluster stop {}",
                c.conf().display(),
                c.dir().display()
            );
            c.detach();
            Ok(())
        }
        Some("stop") => {
            stop_dir(&dir)?;
            println!("stopped the cluster of {}", dir.display());
            Ok(())
        }
        Some("test") => crate::test::test_slurm::run_alone(),
        _ => Err("usage: cargo xtask slurm-cluster start|stop [DIR] | test".into()),
    }
}
