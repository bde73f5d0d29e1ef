//! One drive written as files: a scenario and its steering profile that `rollsim run` reproduces exactly.

use crate::vehicle::ERROR_PARAMS;

use super::*;

/// A drive written as files: a scenario (TOML) that runs exactly the drive
/// through [`crate::scenario::Scenario`], and its steering profile (CSV of
/// `t_s,steer_deg`, the scenario's `driver.file`).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedDrive {
    /// `scenario.toml`.
    pub scenario_toml: String,
    /// `profile.csv`.
    pub profile_csv: String,
}

/// File name of an exported drive's profile (next to its scenario).
pub const EXPORTED_PROFILE: &str = "profile.csv";

/// The degrees whose `to_radians()` is exactly `rad` (the nearest such
/// float to `rad.to_degrees()`), so that a profile written in degrees reads
/// back bit for bit.
fn exact_degrees(rad: f64) -> f64 {
    let d = rad.to_degrees();
    if d.to_radians() == rad || !d.is_finite() || d == 0.0 {
        return d;
    }
    for k in 1..=64u64 {
        for bits in [d.to_bits().wrapping_add(k), d.to_bits().wrapping_sub(k)] {
            let c = f64::from_bits(bits);
            if c.signum() == d.signum() && c.to_radians() == rad {
                return c;
            }
        }
    }
    d
}

/// Drive `case` of the suite `cfg` as a scenario with controller `none`:
/// its preset as the nominal `[vehicle]`, its plant errors as `[plant]`, its
/// steering profile as `driver.file`, the suite's open road (40 lanes of
/// 100 m: the same ±2 km edges), speed, dt, delay and duration. Running it
/// gives the campaign's `none` run of the drive exactly; with `--controller
/// KIND --epsilon E`, that controller's run.
pub fn export_case(
    case: &AdversarialCase,
    cfg: &SuiteConfig,
) -> Result<ExportedDrive, toml::ser::Error> {
    use crate::scenario::{
        DriverKind, DriverSection, EndSection, InitialSection, PlantSection, RoadSection,
        ScenarioFile, SimSection, VehicleSection, MAX_STEERING_WHEEL_DEG,
    };
    let road = open_road().road;
    let lane_width = 100.0;
    let file = ScenarioFile {
        name: Some(format!("adversarial-{}-{}", case.index, case.kind.name())),
        description: Some(format!(
            "Drive {} ({}) of the adversarial suite: seed {}, plant errors within ±{} %, {} s at dt {} s, exported by `rollsim design --adversarial N --export {} DIR`",
            case.index,
            case.kind.name(),
            cfg.seed,
            100.0 * cfg.error_box,
            case.duration,
            cfg.dt,
            case.index
        )),
        vehicle: VehicleSection {
            preset: Some(case.preset),
            ..VehicleSection::default()
        },
        road: RoadSection {
            length: road.length,
            lanes: (road.width() / lane_width).round() as u32,
            lane_width,
        },
        initial: InitialSection {
            speed_kmh: case.speed_kmh,
            lane: None,
            x: 0.0,
            y: Some(0.0),
        },
        driver: DriverSection {
            kind: DriverKind::Profile,
            file: Some(EXPORTED_PROFILE.into()),
            max_angle_deg: Some(MAX_STEERING_WHEEL_DEG),
            ..DriverSection::default()
        },
        sim: SimSection {
            dt: cfg.dt,
            telemetry_every: 1,
            controller_delay_samples: cfg.delay_samples,
        },
        end: EndSection {
            t_max: case.duration,
            x_end: None,
            stop_on_wheel_lift: false,
        },
        plant: PlantSection::from_errors(ERROR_PARAMS.iter().copied().zip(case.errors)),
        ..ScenarioFile::default()
    };
    let scenario_toml = toml::to_string(&file)?;
    let mut profile_csv = String::from("t_s,steer_deg\n");
    for &(t, a) in case.profile.points() {
        profile_csv.push_str(&format!("{t},{}\n", exact_degrees(a)));
    }
    Ok(ExportedDrive {
        scenario_toml,
        profile_csv,
    })
}
