//! What the process must be able to give the computation, checked before it is taken.
//!
//! faer's x86 matrix-product backend (private-gemm-x86, behind faer's products and LU)
//! reserves, once in each thread that uses it, buffers of about twice the L3 cache size the
//! machine reports (measured: 1 006 632 960 bytes per buffer on a machine reporting 480 MiB of
//! L3, three such buffers in a thread that has stepped a simulation). The reservation is
//! infallible: if the address space is not there (`ulimit -v`, strict overcommit) the process
//! aborts. [`ensure_address_space`] first tries that amount and one such buffer more,
//! fallibly, and turns the abort into an [`ErrorKind::Resources`] error; a thread that passed
//! once is not checked again. Measured on that machine with the command line under `ulimit -v`:
//! refused with the error below 4.0 GB, runs from 4.0 GB; with room for three buffers only,
//! limits of 3.0 to 3.1 GB passed the check and aborted.

use crate::error::{Error, ErrorKind, Result};
use std::cell::Cell;

thread_local! {
    static CLEARED: Cell<bool> = const { Cell::new(false) };
}

/// Buffers of twice the L3 size to have room for: the three the backend reserves in a thread
/// that steps, and one more for everything else.
const BUFFERS: usize = 4;

/// The largest L3 (level-3 data or unified) cache size in bytes any CPU reports in sysfs (Linux),
/// or 32 MiB if none does.
pub fn l3_bytes() -> usize {
    let parse = |t: &str| -> Option<usize> {
        let t = t.trim();
        let (num, mul) = match t.chars().last()? {
            'K' => (&t[..t.len() - 1], 1usize << 10),
            'M' => (&t[..t.len() - 1], 1 << 20),
            'G' => (&t[..t.len() - 1], 1 << 30),
            _ => (t, 1),
        };
        num.parse::<usize>().ok()?.checked_mul(mul)
    };
    let mut best = 0;
    if let Ok(cpus) = std::fs::read_dir("/sys/devices/system/cpu") {
        for cpu in cpus.flatten().take(1024) {
            let Ok(idx) = std::fs::read_dir(cpu.path().join("cache")) else {
                continue;
            };
            for i in idx.flatten() {
                let p = i.path();
                let read = |f: &str| std::fs::read_to_string(p.join(f)).ok();
                if read("level").as_deref().map(str::trim) == Some("3")
                    && let Some(size) = read("size").as_deref().and_then(parse)
                {
                    best = best.max(size);
                }
            }
            if best > 0 {
                break;
            }
        }
    }
    if best == 0 { 32 << 20 } else { best }
}

/// The address space to have free before a thread's first factorisation \[bytes].
pub fn required_address_space() -> usize {
    BUFFERS.saturating_mul(2).saturating_mul(l3_bytes())
}

/// Check, once per thread, that the process can reserve [`required_address_space`] (by
/// reserving and releasing it, untouched); an error naming the amount otherwise.
pub fn ensure_address_space() -> Result<()> {
    if CLEARED.with(Cell::get) {
        return Ok(());
    }
    let need = required_address_space();
    // A mapping of the same size, removed at once and never touched (a fallible allocation
    // would do the same but is slow under valgrind, which marks the whole block).
    if !crate::ffi::can_map(need) {
        return Err(Error::new(
            ErrorKind::Resources,
            format!(
                "the process cannot reserve {:.0} MiB of address space for this thread's linear-algebra buffers (four times twice the {:.0} MiB L3 cache the machine reports, which faer's matrix-product backend takes on first use and cannot give back): raise the address-space limit (ulimit -v) or allow overcommit",
                need as f64 / (1u64 << 20) as f64,
                l3_bytes() as f64 / (1u64 << 20) as f64
            ),
        ));
    }
    CLEARED.with(|c| c.set(true));
    Ok(())
}
