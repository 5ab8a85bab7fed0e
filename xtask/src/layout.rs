//! The workspace's layout rules, checked on cargo's own dependency graph (`cargo metadata`):
//! the plant library carries physics dependencies only, and no crate but an FMU crate links an
//! FMU (whose `fmi2*` exports are global symbols).

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::process::Command;

    use serde_json::Value;

    /// Resolved dependency graph: package name → names of its direct dependencies (all kinds).
    fn graph() -> (BTreeSet<String>, BTreeMap<String, Vec<String>>) {
        let out = Command::new(crate::cargo())
            .current_dir(crate::root())
            .args(["metadata", "--format-version", "1", "--locked"])
            .output()
            .expect("cargo metadata runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata is JSON");
        let name_of = |id: &str| -> String {
            meta["packages"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["id"] == id)
                .map(|p| p["name"].as_str().unwrap().to_string())
                .unwrap()
        };
        let members: BTreeSet<String> = meta["workspace_members"]
            .as_array()
            .unwrap()
            .iter()
            .map(|id| name_of(id.as_str().unwrap()))
            .collect();
        let mut deps = BTreeMap::new();
        for node in meta["resolve"]["nodes"].as_array().unwrap() {
            let name = name_of(node["id"].as_str().unwrap());
            let d: Vec<String> = node["deps"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| name_of(d["pkg"].as_str().unwrap()))
                .collect();
            deps.entry(name).or_insert_with(Vec::new).extend(d);
        }
        (members, deps)
    }

    fn closure(deps: &BTreeMap<String, Vec<String>>, root: &str) -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut todo = vec![root.to_string()];
        while let Some(p) = todo.pop() {
            for d in deps.get(&p).into_iter().flatten() {
                if seen.insert(d.clone()) {
                    todo.push(d.clone());
                }
            }
        }
        seen
    }

    #[test]
    fn the_plant_library_has_no_application_dependencies() {
        let (_, deps) = graph();
        let all = closure(&deps, "quadrotor-plant");
        for app in [
            "clap",
            "plotters",
            "rayon",
            "zip",
            "libloading",
            "cc",
            "fmi-schema",
            "indicatif",
        ] {
            assert!(!all.contains(app), "quadrotor-plant pulls in `{app}`");
        }
        assert!(all.contains("rapier3d-f64"), "the graph was read: {all:?}");
    }

    #[test]
    fn only_fmu_crates_link_an_fmu() {
        let (members, deps) = graph();
        let fmus: Vec<&String> = members.iter().filter(|m| m.starts_with("fmu-")).collect();
        assert!(fmus.iter().any(|f| *f == "fmu-controller"), "{members:?}");
        for m in &members {
            if m.starts_with("fmu-") {
                continue;
            }
            for f in &fmus {
                assert!(
                    !deps.get(m).is_some_and(|d| d.contains(f)),
                    "`{m}` depends on the FMU crate `{f}`: it would link its fmi2* exports"
                );
            }
        }
        // The control method and the export layer know nothing of each other.
        assert!(!closure(&deps, "ftsta-control").contains("fmi2-export"));
        assert!(!closure(&deps, "fmi2-export").contains("ftsta-control"));
    }
}
