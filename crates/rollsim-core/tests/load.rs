//! `[load]`: the payload actually aboard. The plant carries it; the driver
//! and the controller keep `[vehicle]` (the truck half laden). Without the
//! section the plant is exactly what it was.
mod common;

use std::path::Path;

use rollsim_core::experiments::run_folder::Provenance;
use rollsim_core::scenario::{LoadSection, Scenario, ScenarioError, ScenarioErrorKind as K};
use rollsim_core::sim::{write_csv, Simulation};
use rollsim_core::vehicle::payload::loaded;
use rollsim_core::vehicle::{LoadPreset, Payload, VehicleParams};

const BASE: &str = "[vehicle]\npreset = \"truck-high-cg\"\n[initial]\nspeed_kmh = 80.0\n[driver]\nkind = \"j-turn\"\n[controller]\nkind = \"rac-discrete\"\n[end]\nt_max = 4.0\n";

fn load(text: &str) -> Scenario {
    Scenario::from_str(text, Path::new("load.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn set(sc: &Scenario, sets: &[&str]) -> Result<Scenario, ScenarioError> {
    let o: Vec<_> = sets.iter().map(|s| s.parse().unwrap()).collect();
    sc.with_settings(&o)
}

fn telemetry(sim: &mut Simulation) -> Vec<u8> {
    sim.run_to_end();
    let mut csv = Vec::new();
    write_csv(&mut csv, sim.telemetry()).unwrap();
    csv
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// m2, h, J_x and J_z of `a` within `tol` (relative) of `b`'s, every
/// other parameter identical.
fn assert_close(a: &VehicleParams, b: &VehicleParams, tol: f64) {
    for ((name, x), (_, y)) in a.fields().into_iter().zip(b.fields()) {
        if ["m2", "h", "j_x", "j_z"].contains(&name) {
            assert!(rel(x, y) <= tol, "{name}: {x} vs {y}");
        } else {
            assert_eq!(x, y, "{name}");
        }
    }
}

#[test]
fn without_load_the_plant_is_the_vehicle() {
    let base = load(BASE);
    assert_eq!(base.file().load, None);
    assert_eq!(base.payload().unwrap(), None);
    assert_eq!(
        base.loaded_params().unwrap(),
        base.vehicle_params().unwrap()
    );
    assert_eq!(base.plant_params().unwrap(), base.vehicle_params().unwrap());
    // The file written back has no [load] ...
    let text = toml::to_string(base.file()).unwrap();
    assert!(!text.contains("[load]"), "{text}");
    // ... and one that has it keeps it.
    let laden = base
        .edit(|f| f.load = Some(LoadSection::preset(LoadPreset::Laden)))
        .unwrap();
    let text = toml::to_string(laden.file()).unwrap();
    assert!(text.contains("[load]\npreset = \"laden\""), "{text}");
    assert_eq!(load(&text).file(), laden.file());
}

#[test]
fn the_plant_carries_the_payload_the_controller_does_not_know() {
    let base = load(BASE);
    let laden = load(&format!("{BASE}[load]\npreset = \"laden\"\n"));
    let v = base.vehicle_params().unwrap();
    // The driver and the controller keep [vehicle] ...
    assert_eq!(laden.vehicle_params().unwrap(), v);
    assert_eq!(laden.nominal_model().unwrap().params(), &v);
    // ... the plant carries 0.9·m2 at 1.2·h above the roll joint.
    let plant = loaded(&v, LoadPreset::Laden.payload(&v)).unwrap();
    assert_eq!(laden.plant_params().unwrap(), plant);
    assert!(rel(plant.m2, 1.4 * v.m2) < 1e-15);
    assert!(rel(plant.h, 1.48 / 1.4 * v.h) < 1e-14);
    let mut sim = laden.build().unwrap();
    assert_eq!(sim.model().params(), &plant);
    let by_hand = telemetry(&mut base.build_with_plant(plant).unwrap());
    assert_eq!(telemetry(&mut sim), by_hand);
    assert_ne!(
        telemetry(&mut base.build().unwrap()),
        by_hand,
        "the payload matters"
    );
    // The same payload as payload_kg at payload_h above the road.
    let p = LoadPreset::Laden.payload(&v);
    let explicit = load(&format!(
        "{BASE}[load]\npayload_kg = {:?}\npayload_h = {:?}\n",
        p.mass,
        p.height_above_road(&v)
    ));
    assert_eq!(
        explicit.payload().unwrap(),
        Some(Payload::above_road(p.mass, p.height_above_road(&v), &v))
    );
    assert_close(
        &explicit.plant_params().unwrap(),
        &laden.plant_params().unwrap(),
        1e-12,
    );
}

#[test]
fn the_half_preset_is_the_vehicle_and_the_others_move_the_plant() {
    let base = load(BASE);
    let v = base.vehicle_params().unwrap();
    let at = |preset: &str| {
        load(&format!("{BASE}[load]\npreset = \"{preset}\"\n"))
            .plant_params()
            .unwrap()
    };
    assert_close(&at("half"), &v, 1e-12);
    let (empty, top) = (at("empty"), at("top-heavy"));
    assert!(rel(empty.m2, 0.5 * v.m2) < 1e-15 && rel(empty.h, 0.8 * v.h) < 1e-15);
    assert!(rel(top.m2, 1.2 * v.m2) < 1e-15 && rel(top.h, 1.625 / 1.2 * v.h) < 1e-14);
    // The half-laden run is the nominal one, to rounding.
    let mut half = load(&format!("{BASE}[load]\npreset = \"half\"\n"))
        .build()
        .unwrap();
    let mut nominal = base.build().unwrap();
    half.run_to_end();
    nominal.run_to_end();
    let (a, b) = (half.summary(), nominal.summary());
    assert!((a.max_abs_r - b.max_abs_r).abs() < 1e-9, "{a:?} vs {b:?}");
    assert_eq!(a.override_fraction, b.override_fraction);
}

#[test]
fn plant_errors_apply_on_top_of_the_loaded_plant() {
    let sc = load(&format!(
        "{BASE}[load]\npreset = \"top-heavy\"\n[plant]\nh = 0.1\nc_phi = -0.05\n"
    ));
    let v = sc.vehicle_params().unwrap();
    let mut plant = loaded(&v, LoadPreset::TopHeavy.payload(&v)).unwrap();
    assert_eq!(sc.loaded_params().unwrap(), plant);
    plant.h *= 1.1;
    plant.c_phi *= 0.95;
    assert_eq!(sc.plant_params().unwrap(), plant);
    assert_eq!(sc.nominal_model().unwrap().params(), &v);
}

#[test]
fn the_provenance_records_the_loaded_plant() {
    let sc = load(&format!(
        "{BASE}[load]\npayload_kg = 3000.0\npayload_h = 3.2\n"
    ));
    let prov = Provenance::of(&sc, vec![]).unwrap();
    assert_eq!(prov.vehicle, sc.plant_params().unwrap());
    assert_ne!(prov.vehicle, sc.vehicle_params().unwrap());
    // m2' = 6 250 + 3 000 kg; the stored scenario carries the section.
    assert_eq!(prov.vehicle.m2, 9_250.0);
    assert!(
        prov.scenario_toml.contains("[load]"),
        "{}",
        prov.scenario_toml
    );
    let again = prov.scenario(Path::new("summary.json")).unwrap();
    assert_eq!(again.plant_params().unwrap(), prov.vehicle);
}

#[test]
fn an_edit_of_one_payload_form_replaces_the_other() {
    let explicit = load(&format!(
        "{BASE}[load]\npayload_kg = 3000.0\npayload_h = 3.2\n"
    ));
    let laden = set(&explicit, &["load.preset=laden"]).unwrap();
    assert_eq!(
        laden.file().load,
        Some(LoadSection::preset(LoadPreset::Laden)),
        "the file's payload_kg and payload_h gave way to the preset"
    );
    let back = set(&laden, &["load.payload_kg=3000", "load.payload_h=3.2"]).unwrap();
    assert_eq!(back.file().load, Some(LoadSection::payload(3000.0, 3.2)));
    assert_eq!(
        back.plant_params().unwrap(),
        explicit.plant_params().unwrap()
    );
    // One key edited replaces the preset; it needs its partner.
    let e = set(&laden, &["load.payload_kg=3000"]).unwrap_err();
    assert_eq!(e.kind, K::Missing);
    assert_eq!(
        e.to_string(),
        "load.toml: `load.payload_kg`: `load.payload_h`: `payload_kg` needs `payload_h`, the height of the payload's CG above the road [m] (with --set load.payload_kg=3000)"
    );
    // A preset and a key edited together contradict each other.
    let e = set(&explicit, &["load.preset=laden", "load.payload_kg=1"]).unwrap_err();
    assert_eq!(e.kind, K::Conflict);
    assert_eq!(
        e.to_string(),
        "load.toml: `load.payload_kg`: give the payload as `preset` or as `payload_kg` and `payload_h`, not both (from --set load.payload_kg=1)"
    );
    // On a scenario without [load] an edit adds the section.
    let base = load(BASE);
    let top = set(&base, &["load.preset=top-heavy"]).unwrap();
    assert_eq!(
        top.file().load,
        Some(LoadSection::preset(LoadPreset::TopHeavy))
    );
    let e = set(&base, &["load.preset=full"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "load.toml: `load.preset`: unknown variant `full`, expected one of `empty`, `half`, `laden`, `top-heavy` (from --set load.preset=full)"
    );
    let e = set(&base, &["load.payload_h=12"]).unwrap_err();
    assert_eq!(e.kind, K::Missing);
    let e = set(&base, &["load.payload_h=12", "load.payload_kg=100"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "load.toml: `load.payload_h`: 12 is not allowed: must be in (0, 10] m (from --set load.payload_h=12)"
    );
}

/// The paper's pylon course without a controller, up to just before the
/// nominal truck lifts (it lifts at 21.8 s): a top-heavy payload rolls it
/// further, an empty truck less.
#[test]
fn a_top_heavy_truck_rolls_more_and_an_empty_one_less_on_the_pylon_course() {
    let base = Scenario::load(&common::scenarios_dir().join("pylon_course.toml")).unwrap();
    let run = |sets: &[&str]| {
        let mut all = vec!["end.t_max=20", "end.stop_on_wheel_lift=true"];
        all.extend_from_slice(sets);
        let sc = set(&base, &all).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = sc.build().unwrap();
        sim.run_to_end();
        sim.summary()
    };
    let nominal = run(&[]);
    let top = run(&["load.preset=top-heavy"]);
    let empty = run(&["load.preset=empty"]);
    println!(
        "max |R|: empty {:.4}, nominal {:.4}, top-heavy {:.4} (lift: {}, {}, {})",
        empty.max_abs_r,
        nominal.max_abs_r,
        top.max_abs_r,
        empty.wheel_lift,
        nominal.wheel_lift,
        top.wheel_lift
    );
    assert!(!nominal.wheel_lift, "{nominal:?}");
    assert!(top.max_abs_r > nominal.max_abs_r, "{top:?}");
    assert!(empty.max_abs_r < nominal.max_abs_r, "{empty:?}");
    assert!(!empty.wheel_lift);
}
