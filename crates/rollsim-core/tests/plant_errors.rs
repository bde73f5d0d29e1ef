//! `[plant]`: relative errors of the simulated plant while the driver and the
//! controller keep the `[vehicle]` model.
use std::path::Path;

use rollsim_core::scenario::{Scenario, Setting};
use rollsim_core::sim::write_csv;

const BASE: &str = "[vehicle]\npreset = \"truck-high-cg\"\n[initial]\nspeed_kmh = 80.0\n[driver]\nkind = \"j-turn\"\n[controller]\nkind = \"rac-discrete\"\n[end]\nt_max = 4.0\n";

fn telemetry(sim: &mut rollsim_core::sim::Simulation) -> Vec<u8> {
    sim.run_to_end();
    let mut csv = Vec::new();
    write_csv(&mut csv, sim.telemetry()).unwrap();
    csv
}

#[test]
fn plant_errors_change_the_plant_only() {
    let path = Path::new("plant.toml");
    let base = Scenario::from_str(BASE, path).unwrap();
    let with =
        Scenario::from_str(&format!("{BASE}[plant]\nh = 0.1\nc_phi = -0.05\n"), path).unwrap();
    // The model (driver's calibration, controller) is the [vehicle] one ...
    assert_eq!(
        with.vehicle_params().unwrap(),
        base.vehicle_params().unwrap()
    );
    // ... the plant is it with the errors.
    let mut plant = base.vehicle_params().unwrap();
    plant.h *= 1.1;
    plant.c_phi *= 0.95;
    assert_eq!(with.plant_params().unwrap(), plant);
    let by_hand = telemetry(&mut base.build_with_plant(plant.clone()).unwrap());
    assert_eq!(telemetry(&mut with.build().unwrap()), by_hand);
    assert_ne!(
        telemetry(&mut base.build().unwrap()),
        by_hand,
        "the errors matter"
    );
    // An override sets them too, and the TOML of the resolved file keeps them.
    let set = base
        .with_settings(&[
            "plant.h=0.1".parse::<Setting>().unwrap(),
            "plant.c_phi=-0.05".parse().unwrap(),
        ])
        .unwrap();
    assert_eq!(set.plant_params().unwrap(), plant);
    let text = toml::to_string(&set.file()).unwrap();
    assert!(text.contains("[plant]"), "{text}");
    assert!(!toml::to_string(&base.file()).unwrap().contains("[plant]"));
}

#[test]
fn bad_plant_errors_name_the_key() {
    let path = Path::new("plant.toml");
    let e = Scenario::from_str(&format!("{BASE}[plant]\nh = 1.5\n"), path).unwrap_err();
    assert_eq!(e.field.as_deref(), Some("plant.h"));
    assert!(e.message.contains("must be in (-0.9, 0.9)"), "{e}");
    let e = Scenario::from_str(&format!("{BASE}[plant]\nw = 0.1\n"), path).unwrap_err();
    assert!(e.to_string().contains("unknown field `w`"), "{e}");
}
