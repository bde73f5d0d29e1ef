//! Which rollover avoidance controller an interactive drive runs
//! (`rollsim drive --controller`).
//!
//! The interactive drive exists to let a person feel the RAC take over, and
//! a person driving a demo with a wheel must not be able to roll the truck,
//! so a scenario without a controller (the paper's `pylon_course.toml` keeps
//! none, for the RAC-off runs) is driven with rollsim's backup-manoeuvre
//! safety filter `rac-backup` (safe on every adversarial drive, the driver
//! keeps authority up to |R| ≈ 1 − ε) unless the user asks for `none` or
//! `rac-discrete` (the paper's RAC).

use rollsim_core::scenario::{ControllerSection as C, Scenario};

/// The choices `--controller` accepts.
pub const CONTROLLER_CHOICES: &str = "auto, rac-backup, rac-discrete, rac-predictive, none";

/// What [`choose_controller`] decided.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerChoice {
    /// What the drive runs, in words.
    pub note: String,
    /// The controller the drive runs when it is not the scenario's own
    /// (recorded so a replay runs it too); `None` when it is.
    pub overridden: Option<C>,
}

/// Applies `--controller` to the scenario; returns what the drive runs.
pub fn choose_controller(sc: &mut Scenario, choice: &str) -> anyhow::Result<ControllerChoice> {
    let before = sc.file.controller.clone();
    let own = before.name();
    sc.file.controller = match choice {
        "auto" if matches!(sc.file.controller, C::None) => C::RacBackup(Default::default()),
        "auto" => sc.file.controller.clone(),
        "rac-backup" => match &sc.file.controller {
            c @ C::RacBackup(_) => c.clone(),
            _ => C::RacBackup(Default::default()),
        },
        "rac-discrete" => match &sc.file.controller {
            c @ C::RacDiscrete(_) => c.clone(),
            _ => C::RacDiscrete(Default::default()),
        },
        "rac-predictive" => match &sc.file.controller {
            c @ C::RacPredictive(_) => c.clone(),
            _ => C::RacPredictive(Default::default()),
        },
        "none" => C::None,
        other => anyhow::bail!("--controller {other}: allowed are {CONTROLLER_CHOICES}"),
    };
    let now = sc.file.controller.name();
    let note = if now == own {
        format!("controller: {now} (the scenario's)")
    } else {
        format!("controller: {now} (default parameters; the scenario has {own})")
    };
    let overridden = (sc.file.controller != before).then(|| sc.file.controller.clone());
    Ok(ControllerChoice { note, overridden })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scenario(controller: &str) -> Scenario {
        let text = format!("[vehicle]\n[controller]\n{controller}\n");
        Scenario::from_str(&text, Path::new("t.toml")).unwrap()
    }

    #[test]
    fn auto_adds_the_backup_rac_only_where_the_scenario_has_none() {
        let mut sc = scenario("kind = \"none\"");
        let choice = choose_controller(&mut sc, "auto").unwrap();
        let note = choice.note;
        assert_eq!(sc.file.controller, C::RacBackup(Default::default()));
        assert_eq!(choice.overridden, Some(C::RacBackup(Default::default())));
        assert!(
            note.contains("rac-backup") && note.contains("has none"),
            "{note}"
        );

        let mut sc = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        let before = sc.file.controller.clone();
        let choice = choose_controller(&mut sc, "auto").unwrap();
        let note = choice.note;
        assert_eq!(
            sc.file.controller, before,
            "the scenario's own parameters stay"
        );
        assert_eq!(choice.overridden, None);
        assert!(note.contains("the scenario's"), "{note}");
    }

    #[test]
    fn explicit_choices_replace_or_keep() {
        let mut sc = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        let choice = choose_controller(&mut sc, "none").unwrap();
        assert_eq!(sc.file.controller, C::None);
        assert_eq!(choice.overridden, Some(C::None));

        let mut sc = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        choose_controller(&mut sc, "rac-predictive").unwrap();
        assert_eq!(sc.file.controller, C::RacPredictive(Default::default()));

        let mut sc = scenario("kind = \"rac-discrete\"\nepsilon = 0.3");
        let before = sc.file.controller.clone();
        let choice = choose_controller(&mut sc, "rac-discrete").unwrap();
        assert_eq!(sc.file.controller, before);
        assert_eq!(choice.overridden, None);

        choose_controller(&mut sc, "rac-backup").unwrap();
        assert_eq!(sc.file.controller, C::RacBackup(Default::default()));
        let mut sc = scenario("kind = \"none\"");
        choose_controller(&mut sc, "rac-discrete").unwrap();
        assert_eq!(sc.file.controller, C::RacDiscrete(Default::default()));

        let e = choose_controller(&mut sc, "pid").unwrap_err().to_string();
        assert!(
            e.contains("--controller pid") && e.contains(CONTROLLER_CHOICES),
            "{e}"
        );
    }
}
