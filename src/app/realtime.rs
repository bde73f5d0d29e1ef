//! Real-time measures of the physics thread: a real-time scheduling class
//! and a CPU wake-up latency request.
//!
//! Both are best effort: each needs a privilege (root, `CAP_SYS_NICE`, an
//! `rtprio` limit, or write access to `/dev/cpu_dma_latency`) and the drive
//! runs without them, only with more late steps. What was obtained is
//! reported by `rollsim drive --bench` and in the debug overlay.

use std::fs::File;
use std::io::Write as _;

/// Gives the calling (physics) thread real-time priority where the system
/// allows it (SCHED_FIFO: root, CAP_SYS_NICE or an `rtprio` limit), else a
/// higher nice value where allowed, else leaves it. The thread computes for a
/// few microseconds per millisecond, so it cannot starve anything; what it
/// buys is a prompt wake-up at each step when the renderer (a CPU rasteriser
/// on small machines) keeps every core busy. Returns what it got.
pub fn raise_priority() -> &'static str {
    #[cfg(target_os = "linux")]
    // SAFETY: plain syscalls on the calling thread with a valid sched_param.
    unsafe {
        let param = libc::sched_param { sched_priority: 10 };
        if libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 {
            return "SCHED_FIFO";
        }
        if libc::setpriority(libc::PRIO_PROCESS, 0, -5) == 0 {
            return "nice -5";
        }
    }
    "normal priority"
}

/// A PM QoS request for a CPU wake-up latency of 0 µs, held while this
/// value lives (Linux `/dev/cpu_dma_latency`; closing the file withdraws it).
///
/// Why: an idle CPU halts, and waking it for the next 1 ms physics step can
/// take longer than the step's slack. Measured on the 2-vCPU test VM (guest
/// `haltpoll` idle driver): a 1 kHz sleep loop woke up to 1.8 ms late while
/// idle and 3 ms late when the host was slow to resume the halted vCPU;
/// with this request the idle loop polls and the worst wake-up was 0.56 ms.
/// The price is that idle CPUs spin instead of sleeping while a drive runs.
#[derive(Debug)]
pub struct CpuLatencyRequest {
    _file: File,
}

/// Where the request is made.
pub const CPU_DMA_LATENCY: &str = "/dev/cpu_dma_latency";

impl CpuLatencyRequest {
    /// Requests a wake-up latency of `micros` µs; the error says why not.
    pub fn new(micros: i32) -> Result<Self, String> {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(CPU_DMA_LATENCY)
            .map_err(|e| format!("{CPU_DMA_LATENCY}: {e}"))?;
        file.write_all(&micros.to_ne_bytes())
            .map_err(|e| format!("{CPU_DMA_LATENCY}: {e}"))?;
        Ok(CpuLatencyRequest { _file: file })
    }
}

/// CPU time the hypervisor gave to others while this (virtual) machine
/// wanted to run, summed over all CPUs \[s] since boot (`steal` in
/// `/proc/stat`); `None` where unknown. A late physics step during steal is
/// the host's doing: nothing inside the guest can prevent it.
pub fn steal_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    parse_steal(&stat)
}

fn parse_steal(stat: &str) -> Option<f64> {
    let line = stat.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: f64 = line.split_whitespace().nth(8)?.parse().ok()?;
    // USER_HZ is 100 on every Linux architecture rollsim builds for.
    Some(ticks / 100.0)
}

/// What the physics thread obtained, in words (for reports).
pub fn describe(priority: &str, latency: &Result<CpuLatencyRequest, String>) -> String {
    match latency {
        Ok(_) => format!("{priority}, CPU wake-up latency 0 µs"),
        Err(e) => format!("{priority}, no CPU latency request ({e})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_says_what_was_obtained() {
        assert_eq!(
            describe("SCHED_FIFO", &Err("/dev/cpu_dma_latency: denied".into())),
            "SCHED_FIFO, no CPU latency request (/dev/cpu_dma_latency: denied)"
        );
    }

    #[test]
    fn steal_is_the_eighth_number_of_the_cpu_line() {
        let stat =
            "cpu  1216033 24712 93219 440919 2970 0 609 1040 0 0\ncpu0 1 2 3 4 5 6 7 8 9 10\n";
        assert_eq!(parse_steal(stat), Some(10.40));
        assert_eq!(parse_steal("intr 1 2 3\n"), None);
        assert_eq!(parse_steal("cpu  1 2 3\n"), None);
    }

    #[test]
    fn a_request_is_made_or_refused_with_a_reason() {
        match CpuLatencyRequest::new(0) {
            Ok(r) => drop(r),
            Err(e) => assert!(e.starts_with(CPU_DMA_LATENCY), "{e}"),
        }
    }
}
