//! Every file in `vehicles/` loads, names its source, and has the thrust-to-weight ratio of its
//! class (recomputed here from the file's own figures by hand-written arithmetic).

use std::path::Path;

use quadrotor_model::VehicleFile;

fn load(name: &str) -> VehicleFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../vehicles")
        .join(name);
    VehicleFile::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn every_vehicle_file_loads_with_a_source() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let v = VehicleFile::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(v.source.len() > 20, "{}: no source", path.display());
        assert!(v.params.mass > 0.0);
        n += 1;
    }
    assert!(n >= 4, "only {n} vehicle files");
}

#[test]
fn thrust_to_weight_of_each_class() {
    // (file, lowest, highest T/W of its class as the file's header states it). The bounds are
    // the class, not the figure: a file edited out of its class fails.
    for (name, lo, hi) in [
        ("ar-drone-2.toml", 8.0, 9.0),
        ("crazyflie-2.toml", 1.7, 2.3),
        ("hummingbird.toml", 9.0, 11.0),
        ("f450.toml", 3.0, 4.1),
    ] {
        let v = load(name);
        let p = &v.params;
        let tw = 4.0 * p.thrust_coefficient * p.omega_max * p.omega_max / (p.mass * p.gravity);
        assert!((lo..=hi).contains(&tw), "{name}: T/W {tw}");
        assert_eq!(v.vehicle().thrust_to_weight(), tw, "{name}");
    }
}

#[test]
fn the_ar_drone_file_is_table_1() {
    assert_eq!(
        load("ar-drone-2.toml").vehicle(),
        quadrotor_model::VehicleParams::AR_DRONE_2
    );
}
