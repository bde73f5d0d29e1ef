use super::{Driver, DriverCommand, Observation};

/// A recorded stream of driver commands: each entry takes effect at its
/// physics step index and holds until the next. Replaying it gives the
/// bit-identical run (architecture rule 5).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CommandStream {
    /// (step index, command) in increasing step order.
    pub entries: Vec<(u64, DriverCommand)>,
}

impl CommandStream {
    /// Appends a command taking effect at `step` if it differs from the last one.
    pub fn push(&mut self, step: u64, cmd: DriverCommand) {
        if self.entries.last().map(|e| e.1) != Some(cmd) {
            self.entries.push((step, cmd));
        }
    }
    /// The command in force at `step`.
    pub fn at(&self, step: u64) -> DriverCommand {
        let i = self.entries.partition_point(|e| e.0 <= step);
        if i == 0 {
            DriverCommand::default()
        } else {
            self.entries[i - 1].1
        }
    }
}

/// Replays a [`CommandStream`].
#[derive(Clone, Debug)]
pub struct ReplayDriver {
    /// The recording.
    pub stream: CommandStream,
}

impl Driver for ReplayDriver {
    fn command(&mut self, obs: &Observation, _dt: f64) -> DriverCommand {
        self.stream.at(obs.step)
    }
}
