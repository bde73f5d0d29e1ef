//! Recording of an interactive run (scenario + driver command stream + RAC
//! switches) and its bit-exact replay, with the RAC as recorded, on or off
//! (architecture rule 5).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rollsim_core::driver::{CommandStream, ReplayDriver};
use rollsim_core::experiments::run_folder::{check_input_files, input_files, InputFile};
use rollsim_core::numfmt::{Short, Sig};
use rollsim_core::scenario::{
    ControllerSpec, Scenario, ScenarioError, ScenarioErrorKind, MAX_STEERING_WHEEL_DEG,
};
use rollsim_core::sim::Simulation;
use serde::{Deserialize, Serialize};

/// File name of a recording inside its folder.
pub const RECORDING_FILE: &str = "recording.json";

/// Everything needed to replay a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// Path of the scenario file when recorded (informative).
    pub scenario_path: PathBuf,
    /// The scenario's full text (replays do not depend on the file still existing).
    pub scenario_text: String,
    /// Physics steps recorded.
    pub steps: u64,
    /// RAC state at the start.
    pub rac_initially: bool,
    /// (step, new RAC state) switches.
    pub rac_toggles: Vec<(u64, bool)>,
    /// The driver's commands.
    pub stream: CommandStream,
    /// The controller the run used when it differs from the scenario text's
    /// (`rollsim drive --rac`); `None`: the scenario's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerSpec>,
    /// The files the scenario reads (a profile CSV) with their size and
    /// hash: a replay refuses one that changed since the recording.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputFile>,
}

/// How a replay treats the controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RacReplay {
    /// As recorded (including switches).
    AsRecorded,
    /// Forced on throughout.
    On,
    /// Forced off throughout.
    Off,
}

impl Recording {
    /// Writes `DIR/recording.json` (all or nothing).
    pub fn save(&self, dir: &Path) -> anyhow::Result<PathBuf> {
        rollsim_core::experiments::output::write_files(
            dir,
            &[(RECORDING_FILE, serde_json::to_vec(self)?)],
        )?;
        Ok(dir.join(RECORDING_FILE))
    }

    /// Reads `DIR/recording.json` (or the file itself if `path` is a file)
    /// and validates it ([`Self::validate`]).
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let file = if path.is_dir() {
            path.join(RECORDING_FILE)
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read the recording {}", file.display()))?;
        let rec: Self = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a rollsim recording", file.display()))?;
        rec.validate(&file)?;
        check_input_files(&rec.inputs)
            .with_context(|| format!("{}: cannot replay it", file.display()))?;
        Ok(rec)
    }

    /// Everything a recording holds passes the checks of a scenario file:
    /// the scenario text, the controller it ran (`controller`, the same
    /// [`ControllerSpec::validate`]), and the command stream (steps in
    /// order, steering within ±3600°, pedals in \[0, 1]). Errors name
    /// `origin` (the recording file) and the field.
    pub fn validate(&self, origin: &Path) -> Result<(), ScenarioError> {
        self.scenario_from(origin)?;
        let err = |field: String, message: String| ScenarioError {
            file: origin.to_path_buf(),
            line: None,
            column: None,
            field: Some(field),
            kind: ScenarioErrorKind::Value,
            message,
        };
        if self.steps == 0 {
            return Err(err(
                "steps".into(),
                "0 is not allowed: a recording holds at least one physics step".into(),
            ));
        }
        if let Some((step, _)) = self.stream.entries.last() {
            if *step >= self.steps {
                return Err(err(
                    "stream.entries".into(),
                    format!(
                        "a command at step {step} is past the recording's {} steps (`steps` edited?)",
                        self.steps
                    ),
                ));
            }
        }
        let max = MAX_STEERING_WHEEL_DEG.to_radians();
        let mut last = 0;
        for (i, (step, c)) in self.stream.entries.iter().enumerate() {
            let field = || format!("stream.entries[{i}]");
            if *step < last {
                return Err(err(
                    field(),
                    format!("step {step} comes after step {last}: steps must not decrease"),
                ));
            }
            last = *step;
            if !(-max..=max).contains(&c.steering_wheel_angle) {
                return Err(err(
                    field(),
                    format!(
                        "steering-wheel angle {} rad is not allowed: must be within ±{} rad (±3600°)",
                        Short(c.steering_wheel_angle),
                        Sig(max)
                    ),
                ));
            }
            for (name, v) in [("throttle", c.throttle), ("brake", c.brake)] {
                if !(0.0..=1.0).contains(&v) {
                    return Err(err(
                        field(),
                        format!("{name} {} is not allowed: must be in [0, 1]", Short(v)),
                    ));
                }
            }
        }
        let mut last = 0;
        for (i, (step, _)) in self.rac_toggles.iter().enumerate() {
            if *step < last {
                return Err(err(
                    format!("rac_toggles[{i}]"),
                    format!("step {step} comes after step {last}: steps must not decrease"),
                ));
            }
            last = *step;
        }
        Ok(())
    }

    /// Builds the scenario of the recording (with the controller it ran),
    /// validated; errors about the recorded controller name `recording.json`.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        self.scenario_from(Path::new(RECORDING_FILE))
    }

    fn scenario_from(&self, origin: &Path) -> Result<Scenario, ScenarioError> {
        let sc = Scenario::from_str(&self.scenario_text, &self.scenario_path)?;
        match &self.controller {
            Some(c) => {
                c.validate().map_err(|e| ScenarioError {
                    file: origin.to_path_buf(),
                    line: None,
                    column: None,
                    field: Some(format!("controller.{}", e.field)),
                    kind: ScenarioErrorKind::Value,
                    message: format!("{} is not allowed: {}", Short(e.value), e.allowed),
                })?;
                sc.with_controller_spec(c, "the recorded controller")
            }
            None => Ok(sc),
        }
    }

    /// Replays the recording to its recorded length; returns the simulation.
    pub fn replay(&self, rac: RacReplay) -> anyhow::Result<Simulation> {
        let mut run = self.start(rac, self.scenario()?)?;
        while run.active() {
            run.step();
        }
        Ok(run.sim)
    }

    /// A replay of this recording on `scenario` (normally [`Self::scenario`];
    /// a compare replay may swap the controller), ready to step.
    pub fn start(&self, rac: RacReplay, scenario: Scenario) -> anyhow::Result<ReplayRun> {
        let mut sim = scenario.build()?;
        sim.set_driver(Box::new(ReplayDriver {
            stream: self.stream.clone(),
        }));
        let initially = match rac {
            RacReplay::AsRecorded => self.rac_initially,
            RacReplay::On => true,
            RacReplay::Off => false,
        };
        sim.set_controller_enabled(initially);
        let toggles = if rac == RacReplay::AsRecorded {
            self.rac_toggles.clone()
        } else {
            Vec::new()
        };
        Ok(ReplayRun {
            sim,
            steps: self.steps,
            toggles,
            next_toggle: 0,
        })
    }

    /// A recording of `scenario` driven by its own (scripted) driver with the
    /// controller `controller` (`None`: the scenario's): the driver's command
    /// of every step, so a replay with the RAC on reproduces the run bit for
    /// bit and one with it off shows the same inputs without it.
    pub fn from_scripted(
        scenario: &Scenario,
        controller: Option<ControllerSpec>,
    ) -> anyhow::Result<Self> {
        let sc = match &controller {
            Some(c) => scenario.with_controller_spec(c, "the drive's controller")?,
            None => scenario.clone(),
        };
        let mut sim = sc.build().map_err(|e| anyhow::anyhow!("{e}"))?;
        sim.set_recording(false);
        let mut stream = CommandStream::default();
        while !sim.is_finished() {
            let step = sim.steps();
            sim.step();
            stream.push(step, sim.last_command());
        }
        Ok(Recording {
            scenario_path: scenario.path().to_path_buf(),
            scenario_text: scenario.text().to_string(),
            steps: sim.steps(),
            rac_initially: true,
            rac_toggles: Vec::new(),
            stream,
            controller,
            inputs: input_files(scenario)?,
        })
    }
}

/// A replay in progress: [`Self::step`] while [`Self::active`]. The loop
/// condition of every replay (the separate ones and the compare view's).
pub struct ReplayRun {
    /// The simulation.
    pub sim: Simulation,
    steps: u64,
    toggles: Vec<(u64, bool)>,
    next_toggle: usize,
}

impl ReplayRun {
    /// Whether the replay has steps left: the recorded length is not reached
    /// and the run has not ended.
    pub fn active(&self) -> bool {
        self.sim.steps() < self.steps && !self.sim.is_finished()
    }

    /// One step, with the recorded RAC switches that fall due.
    pub fn step(&mut self) {
        while let Some(&(step, on)) = self.toggles.get(self.next_toggle) {
            if step > self.sim.steps() {
                break;
            }
            self.sim.set_controller_enabled(on);
            self.next_toggle += 1;
        }
        self.sim.step();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rollsim_core::driver::DriverCommand;

    fn recording(controller: Option<ControllerSpec>) -> Recording {
        let mut stream = CommandStream::default();
        for k in 0..50 {
            stream.push(
                k,
                DriverCommand {
                    steering_wheel_angle: 0.01 * k as f64,
                    ..DriverCommand::default()
                },
            );
        }
        Recording {
            scenario_path: PathBuf::from("scenarios/pylon_course.toml"),
            scenario_text: "[vehicle]\n[controller]\nkind = \"none\"\n".to_owned(),
            steps: 50,
            rac_initially: true,
            rac_toggles: vec![],
            stream,
            controller,
            inputs: Vec::new(),
        }
    }

    #[test]
    fn a_drive_controller_override_is_saved_and_replayed() {
        let rac = ControllerSpec::RacDiscrete(Default::default());
        let rec = recording(Some(rac.clone()));
        assert_eq!(rec.scenario().unwrap().file().controller, rac);
        let json = serde_json::to_string(&rec).unwrap();
        let back: Recording = serde_json::from_str(&json).unwrap();
        assert_eq!(back, rec);
        let sim = back.replay(RacReplay::AsRecorded).unwrap();
        assert!(sim.snapshot().controller_active);
    }

    #[test]
    fn without_override_the_scenario_text_decides() {
        let rec = recording(None);
        let json = serde_json::to_string(&rec).unwrap();
        assert!(
            !json.contains("\"controller\""),
            "older readers see the old format"
        );
        assert_eq!(
            rec.scenario().unwrap().file().controller,
            ControllerSpec::None
        );
        let sim = rec.replay(RacReplay::AsRecorded).unwrap();
        assert!(!sim.snapshot().controller_active);
    }

    #[test]
    fn a_replay_refuses_a_profile_that_changed_since_the_recording() {
        let dir = std::env::temp_dir().join(format!("rollsim-rec-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("profile.csv"), "t_s,steer_deg\n0,0\n0.2,30\n").unwrap();
        let path = dir.join("profile_drive.toml");
        std::fs::write(
            &path,
            "[vehicle]\n[driver]\nkind = \"profile\"\nfile = \"profile.csv\"\n[end]\nt_max = 0.3\n",
        )
        .unwrap();
        let sc = Scenario::load(&path).unwrap();
        let rec = Recording::from_scripted(&sc, None).unwrap();
        assert_eq!(rec.inputs.len(), 1, "the profile is recorded with its hash");
        let saved = rec.save(&dir).unwrap();
        assert_eq!(Recording::load(&saved).unwrap(), rec);
        std::fs::write(dir.join("profile.csv"), "t_s,steer_deg\n0,0\n0.2,90\n").unwrap();
        let e = format!("{:#}", Recording::load(&saved).unwrap_err());
        assert!(
            e.contains("cannot replay it") && e.contains("changed since the run was recorded"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
