//! A scripted [`InputSource`] for tests and demos: events are pushed through a handle.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use super::{DeviceId, DeviceInfo, InputEvent, InputSource};
use crate::controls::{Axis, Button};
use crate::util::lock;

#[derive(Debug, Default)]
struct Shared {
    queue: VecDeque<InputEvent>,
    connected: Vec<(DeviceId, DeviceInfo)>,
    rumble: Vec<(DeviceId, f64)>,
}

/// An [`InputSource`] that replays whatever its [`ScriptedSourceHandle`] pushes.
#[derive(Debug, Clone)]
pub struct ScriptedSource {
    shared: Arc<Mutex<Shared>>,
}

/// The test's end of a [`ScriptedSource`]: push events, read rumble requests.
#[derive(Debug, Clone)]
pub struct ScriptedSourceHandle {
    shared: Arc<Mutex<Shared>>,
}

impl ScriptedSource {
    /// A source with no devices, and the handle that scripts it.
    pub fn new() -> (Self, ScriptedSourceHandle) {
        let shared = Arc::new(Mutex::new(Shared::default()));
        (
            Self {
                shared: shared.clone(),
            },
            ScriptedSourceHandle { shared },
        )
    }
}

impl ScriptedSourceHandle {
    /// Queues any event (connection state is tracked for `devices()`).
    pub fn push(&self, ev: InputEvent) {
        let mut s = lock(&self.shared);
        match &ev {
            InputEvent::Connected { device, info } => {
                s.connected.retain(|(d, _)| d != device);
                s.connected.push((*device, info.clone()));
            }
            InputEvent::Disconnected { device } => s.connected.retain(|(d, _)| d != device),
            _ => {}
        }
        s.queue.push_back(ev);
    }

    /// Queues a connection of `device` named `name`.
    pub fn connect(&self, device: usize, name: &str) {
        self.push(InputEvent::Connected {
            device: DeviceId(device),
            info: DeviceInfo {
                name: name.to_owned(),
                rumble: true,
                ..DeviceInfo::default()
            },
        });
    }

    /// Queues a disconnection of `device`.
    pub fn disconnect(&self, device: usize) {
        self.push(InputEvent::Disconnected {
            device: DeviceId(device),
        });
    }

    /// Queues a raw axis value.
    pub fn axis(&self, device: usize, axis: Axis, value: f64) {
        self.push(InputEvent::Axis {
            device: DeviceId(device),
            axis,
            value,
        });
    }

    /// Queues a button press or release.
    pub fn button(&self, device: usize, button: Button, pressed: bool) {
        self.push(InputEvent::Button {
            device: DeviceId(device),
            button,
            pressed,
        });
    }

    /// Every rumble request so far, oldest first.
    pub fn rumble_requests(&self) -> Vec<(DeviceId, f64)> {
        lock(&self.shared).rumble.clone()
    }
}

impl InputSource for ScriptedSource {
    fn backend(&self) -> &str {
        "scripted"
    }

    fn poll(&mut self) -> Vec<InputEvent> {
        lock(&self.shared).queue.drain(..).collect()
    }

    fn devices(&self) -> Vec<(DeviceId, DeviceInfo)> {
        lock(&self.shared).connected.clone()
    }

    fn set_rumble(&mut self, device: DeviceId, strength: f64) {
        lock(&self.shared).rumble.push((device, strength));
    }
}
