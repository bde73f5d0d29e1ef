//! A writer on a thread of its own, fed through a bounded queue, so that
//! encoding a frame (PNG in `render`, a video in `render --video` and
//! `replay --compare --video`) overlaps with rendering the next one.

use std::sync::mpsc;
use std::thread;

/// A thread consuming `T`s and ending with an `R` (or the first error).
pub struct Worker<T, R> {
    /// What the thread is, in messages ("the PNG writer").
    what: &'static str,
    tx: Option<mpsc::SyncSender<T>>,
    handle: Option<thread::JoinHandle<anyhow::Result<R>>>,
}

impl<T: Send + 'static, R: Send + 'static> Worker<T, R> {
    /// Starts `body` on a thread named `name`; it receives what [`Self::send`]
    /// queues (at most `queue` items wait) until [`Self::finish`].
    pub fn spawn(
        what: &'static str,
        name: &str,
        queue: usize,
        body: impl FnOnce(mpsc::Receiver<T>) -> anyhow::Result<R> + Send + 'static,
    ) -> anyhow::Result<Self> {
        let (tx, rx) = mpsc::sync_channel::<T>(queue);
        let handle = thread::Builder::new()
            .name(name.into())
            .spawn(move || body(rx))?;
        Ok(Worker {
            what,
            tx: Some(tx),
            handle: Some(handle),
        })
    }

    /// Queues `item` (blocks while the queue is full). Where the thread has
    /// stopped, its error.
    pub fn send(&mut self, item: T) -> anyhow::Result<()> {
        let sent = self.tx.as_ref().map(|tx| tx.send(item).is_ok());
        if sent != Some(true) {
            return self
                .finish()
                .and_then(|_| Err(anyhow::anyhow!("{} stopped", self.what)));
        }
        Ok(())
    }

    /// Closes the queue and waits for the thread: its result.
    pub fn finish(&mut self) -> anyhow::Result<R> {
        self.tx = None;
        let handle = self
            .handle
            .take()
            .ok_or_else(|| anyhow::anyhow!("{} has already stopped", self.what))?;
        handle
            .join()
            .map_err(|_| anyhow::anyhow!("{} thread panicked", self.what))?
    }
}
