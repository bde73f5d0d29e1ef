//! The input thread: polls wheels/gamepads (gilrs) and the keyboard state at
//! a fixed rate, publishes the driver command, forwards discrete actions.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rollsim_core::driver::DriverCommand;
use rollsim_input::{Calibration, InputAction, InputManager, Key};

use super::cells::{CommandCell, SnapshotCell};
use super::physics::PhysicsMsg;

/// Input polling rate \[Hz].
pub const INPUT_RATE_HZ: f64 = 500.0;

/// Actions for the render thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UiAction {
    /// Next camera.
    CycleCamera,
    /// Show/hide the debug overlay.
    ToggleDebug,
    /// Pause toggled (force feedback must go quiet).
    TogglePause,
    /// RAC toggled.
    ToggleRac,
    /// Leave.
    Quit,
}

/// Scripted input instead of the devices (`rollsim drive --scripted-input`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScriptedInput {
    /// The scenario's own driver steers, stepped by the physics thread
    /// (deterministic; its commands are recorded like a human's).
    Course,
    /// The input thread steers a slalom, paced by wall time.
    Slalom(ScriptedSteering),
}

impl ScriptedInput {
    /// The slalom the input thread steers, if any.
    pub fn slalom(self) -> Option<ScriptedSteering> {
        match self {
            ScriptedInput::Slalom(s) => Some(s),
            ScriptedInput::Course => None,
        }
    }
}

/// A scripted steering input for demos and smoke tests: a slalom of
/// `amplitude` \[rad] at the steering wheel with period `period` \[s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptedSteering {
    /// Amplitude \[rad].
    pub amplitude: f64,
    /// Period \[s].
    pub period: f64,
}

impl ScriptedSteering {
    /// The command `t` seconds after the start.
    pub fn at(&self, t: f64) -> DriverCommand {
        DriverCommand::steer(self.amplitude * (2.0 * std::f64::consts::PI * t / self.period).sin())
    }
}

/// HUD messages with the instant they arrived.
pub type Messages = Arc<Mutex<Vec<(String, Instant)>>>;

/// A running input thread.
pub struct InputThread {
    /// Keyboard events from the window.
    pub keys: Sender<(Key, bool)>,
    stop: Arc<AtomicBool>,
    join: Option<JoinHandle<()>>,
}

impl InputThread {
    /// Stops and joins the thread.
    pub fn stop(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(j) = self.join.take() {
            let _ = j.join();
        }
    }
}

/// Starts the input thread.
#[allow(clippy::too_many_arguments)]
pub fn spawn_input(
    calibration: Calibration,
    commands: Arc<CommandCell>,
    snapshots: Arc<SnapshotCell>,
    physics: Sender<PhysicsMsg>,
    ui: Sender<UiAction>,
    messages: Messages,
    scripted: Option<ScriptedSteering>,
) -> anyhow::Result<InputThread> {
    let (keys_tx, keys_rx) = std::sync::mpsc::channel::<(Key, bool)>();
    let stop = Arc::new(AtomicBool::new(false));
    let stop_t = stop.clone();
    let join = std::thread::Builder::new()
        .name("rollsim-input".into())
        .spawn(move || {
            // gilrs is created on this thread; without udev it falls back to the keyboard.
            let mut input = InputManager::with_gilrs(&calibration);
            let period = Duration::from_secs_f64(1.0 / INPUT_RATE_HZ);
            let start = Instant::now();
            let mut last = start;
            while !stop_t.load(Ordering::Relaxed) {
                while let Ok((k, down)) = keys_rx.try_recv() {
                    input.key_event(k, down);
                }
                let now = Instant::now();
                let dt = now.duration_since(last).as_secs_f64();
                last = now;
                let mut cmd = input.update(dt);
                if let Some(s) = scripted {
                    cmd = s.at(now.duration_since(start).as_secs_f64());
                }
                commands.set(cmd, now);
                if let Some(p) = snapshots.latest() {
                    input.set_rollover_feedback(p.current.rollover_coefficient);
                }
                for a in input.drain_actions() {
                    match a {
                        InputAction::Restart => {
                            let _ = physics.send(PhysicsMsg::Restart);
                        }
                        InputAction::ToggleRac => {
                            let _ = physics.send(PhysicsMsg::ToggleRac);
                            let _ = ui.send(UiAction::ToggleRac);
                        }
                        InputAction::Pause => {
                            let _ = physics.send(PhysicsMsg::TogglePause);
                            let _ = ui.send(UiAction::TogglePause);
                        }
                        InputAction::CycleCamera => {
                            let _ = ui.send(UiAction::CycleCamera);
                        }
                        InputAction::ToggleDebugOverlay => {
                            let _ = ui.send(UiAction::ToggleDebug);
                        }
                        InputAction::Quit => {
                            let _ = ui.send(UiAction::Quit);
                        }
                    }
                }
                let msgs = input.drain_messages();
                if !msgs.is_empty() {
                    let mut m = messages.lock().unwrap_or_else(|e| e.into_inner());
                    for msg in msgs {
                        m.push((msg.text, Instant::now()));
                    }
                }
                std::thread::sleep(period.saturating_sub(now.elapsed()));
            }
        })?;
    Ok(InputThread {
        keys: keys_tx,
        stop,
        join: Some(join),
    })
}
