//! Which rollover avoidance controller an interactive drive runs
//! (`rollsim drive --controller`).
//!
//! The interactive drive exists to let a person feel the RAC take over, and
//! a person driving a demo with a wheel must not be able to roll the truck,
//! so a scenario without a controller (the paper's `pylon_course.toml` keeps
//! none, for the RAC-off runs) is driven with rollsim's backup-manoeuvre
//! safety filter `rac-backup` (safe on every adversarial drive, the driver
//! keeps authority up to |R| ≈ 1 − ε) unless the user asks for another kind
//! (`none` included). The choice is one more edit of the scenario, applied
//! with the drive's `--set`s by the core's [`Scenario::edited`], so
//! `--set controller.epsilon=0.2` sets the ε of the controller that runs.

use rollsim_core::control::{ControllerKind, ControllerSpec};
use rollsim_core::scenario::{Edits, Scenario, Setting};

/// What [`choose_controller`] decided.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerChoice {
    /// What the drive runs, in words.
    pub note: String,
    /// The controller the drive runs when it is not the scenario file's own
    /// (recorded so a replay runs it too); `None` when it is.
    pub overridden: Option<ControllerSpec>,
}

/// The scenario the drive runs: `sc` with the controller `choice` (`None`:
/// auto, the scenario's or rac-backup where it has none) and `set` applied
/// and validated once; and what it runs.
pub fn choose_controller(
    sc: &Scenario,
    choice: Option<ControllerKind>,
    set: &[Setting],
) -> anyhow::Result<(Scenario, ControllerChoice)> {
    let before = &sc.file().controller;
    let kind =
        choice.or((before.kind() == ControllerKind::None).then_some(ControllerKind::RacBackup));
    let edited = sc.edited(&Edits {
        controller: kind,
        set: set.to_vec(),
        ..Edits::default()
    })?;
    let now = &edited.file().controller;
    let note = if now == before {
        format!("controller: {} (the scenario's)", now.name())
    } else if now.kind() == before.kind() {
        format!("controller: {} (the scenario's, with --set)", now.name())
    } else {
        format!(
            "controller: {} (the scenario has {}{})",
            now.name(),
            before.name(),
            if set.iter().any(|s| s.key.starts_with("controller.")) {
                "; parameters: the defaults and --set"
            } else {
                "; default parameters"
            }
        )
    };
    let overridden = (now != before).then(|| now.clone());
    Ok((edited, ControllerChoice { note, overridden }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rollsim_core::control::RacBackupParams;
    use rollsim_core::scenario::ControllerSpec as C;
    use std::path::Path;

    fn scenario(controller: &str) -> Scenario {
        let text = format!("[vehicle]\n[controller]\n{controller}\n");
        Scenario::from_str(&text, Path::new("t.toml")).unwrap()
    }

    #[test]
    fn auto_adds_the_backup_rac_only_where_the_scenario_has_none() {
        let sc = scenario("kind = \"none\"");
        let (sc, choice) = choose_controller(&sc, None, &[]).unwrap();
        assert_eq!(sc.file().controller, C::RacBackup(Default::default()));
        assert_eq!(choice.overridden, Some(C::RacBackup(Default::default())));
        assert!(
            choice.note.contains("rac-backup") && choice.note.contains("has none"),
            "{}",
            choice.note
        );

        let sc = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        let before = sc.file().controller.clone();
        let (sc, choice) = choose_controller(&sc, None, &[]).unwrap();
        assert_eq!(
            sc.file().controller,
            before,
            "the scenario's own parameters stay"
        );
        assert_eq!(choice.overridden, None);
        assert!(choice.note.contains("the scenario's"), "{}", choice.note);
    }

    #[test]
    fn explicit_choices_replace_or_keep() {
        let base = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        let (sc, choice) = choose_controller(&base, Some(ControllerKind::None), &[]).unwrap();
        assert_eq!(sc.file().controller, C::None);
        assert_eq!(choice.overridden, Some(C::None));

        let (sc, _) = choose_controller(&base, Some(ControllerKind::RacPredictive), &[]).unwrap();
        assert_eq!(sc.file().controller, C::RacPredictive(Default::default()));

        let (sc, choice) =
            choose_controller(&base, Some(ControllerKind::RacDiscrete), &[]).unwrap();
        assert_eq!(sc.file().controller, base.file().controller);
        assert_eq!(choice.overridden, None);
    }

    /// `--set controller.…` sets the controller that runs, the default
    /// rac-backup of a scenario without one included, and the recording
    /// records what ran.
    #[test]
    fn settings_apply_to_the_controller_that_runs() {
        let sc = scenario("kind = \"none\"");
        let set = ["controller.epsilon=0.2".parse().unwrap()];
        let (sc, choice) = choose_controller(&sc, None, &set).unwrap();
        let want = C::RacBackup(RacBackupParams {
            epsilon: 0.2,
            ..Default::default()
        });
        assert_eq!(sc.file().controller, want);
        assert_eq!(choice.overridden, Some(want));
        let bad = ["controller.epsilon=3".parse().unwrap()];
        let e = choose_controller(&scenario("kind = \"none\""), None, &bad)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`controller.epsilon`") && e.contains("--set controller.epsilon=3"),
            "{e}"
        );
    }
}
