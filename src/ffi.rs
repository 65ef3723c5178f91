//! Small helpers shared by the C boundaries (`fmi`, `capi`): panic payloads, checked views of
//! C arrays and strings; and the one system call of the numerical core, the address-space probe
//! of [`crate::resources`].

use crate::config::{Config, Dof};
use crate::error::{Error, ErrorKind, Result};
use std::any::Any;
use std::ffi::{CStr, c_char};

/// The message of a caught panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Name the parameters behind a failure to build the simulation at t = 0, so that the host
/// knows what to change: the offsets file for a rejected contour, the initial pose for a
/// numerical failure.
pub fn initialization_context(e: Error, c: &Config) -> Error {
    if e.kind() == ErrorKind::Offsets && !e.message().contains("section.offsets_file") {
        let file = c
            .section
            .offsets_file
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        return Error::new(
            ErrorKind::Offsets,
            format!(
                "parameter `section.offsets_file` = {file:?}: {}",
                e.message()
            ),
        );
    }
    if e.kind() != ErrorKind::Numerical {
        return e;
    }
    let pose: Vec<String> = Dof::ALL
        .iter()
        .map(|d| {
            let x = c.motion[d.index()].initial_position;
            let x = if x.abs() > 1e6 {
                format!("{x:e}")
            } else {
                format!("{x}")
            };
            format!("motion.{}.initial_position = {x}", d.name())
        })
        .collect();
    Error::numerical(format!(
        "initialization failed with the body at its initial pose ({}, section.submergence = {}): {}; bring the initial pose back towards rest",
        pose.join(", "),
        c.section.submergence,
        e.message()
    ))
}

fn null(what: &str) -> Error {
    Error::new(
        ErrorKind::InvalidInput,
        format!("argument `{what}` is NULL"),
    )
}

/// An array of `n` elements of `T` that no process can hold (more than `isize::MAX` bytes) is
/// refused before a slice over it is formed.
fn check_len<T>(n: usize, what: &str) -> Result<()> {
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("argument `{what}`: a length of {n} elements is impossible"),
        ));
    }
    Ok(())
}

/// A slice over a C array of `n` elements; `p` may be NULL only when `n` is 0, and `n` must be a
/// possible length.
///
/// # Safety
/// When `p` is not NULL it must point to `n` valid, initialised elements that stay alive and
/// unaliased by writes for `'a`.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(null(what));
    }
    check_len::<T>(n, what)?;
    // SAFETY: non-NULL and, by the caller's contract, valid for n elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice over a C array of `n` elements; `p` may be NULL only when `n` is 0, and `n`
/// must be a possible length.
///
/// # Safety
/// When `p` is not NULL it must point to `n` writable elements, not otherwise accessed for `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(null(what));
    }
    check_len::<T>(n, what)?;
    // SAFETY: non-NULL and, by the caller's contract, valid and exclusive for n elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string as Rust text (invalid UTF-8 replaced); NULL is an error naming `what`.
///
/// # Safety
/// When `p` is not NULL it must point to a NUL-terminated string.
pub unsafe fn string(p: *const c_char, what: &str) -> Result<String> {
    if p.is_null() {
        return Err(null(what));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// Like [`string`], but NULL gives `None`.
///
/// # Safety
/// As [`string`].
pub unsafe fn opt_string(p: *const c_char) -> Option<String> {
    // SAFETY: forwarded contract.
    unsafe { string(p, "") }.ok()
}

/// Write `value` through `out` if `out` is not NULL.
///
/// # Safety
/// When `out` is not NULL it must be valid for a write of `T`.
#[cfg_attr(not(feature = "fmi3"), allow(dead_code))]
pub unsafe fn write<T>(out: *mut T, value: T) {
    if !out.is_null() {
        // SAFETY: non-NULL and valid for writes by the caller's contract.
        unsafe { out.write(value) };
    }
}

/// Whether `bytes` of private anonymous read-write memory can be mapped now, as an allocator maps
/// a large block (counted against `ulimit -v` and, with strict overcommit, the commit limit);
/// the mapping is removed at once and never touched.
#[cfg(unix)]
pub fn can_map(bytes: usize) -> bool {
    if bytes == 0 {
        return true;
    }
    // SAFETY: a fresh private anonymous mapping, no fixed address; it is only unmapped, never
    // read or written.
    unsafe {
        let p = libc::mmap(
            std::ptr::null_mut(),
            bytes,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        );
        if p == libc::MAP_FAILED {
            return false;
        }
        libc::munmap(p, bytes);
    }
    true
}

/// Elsewhere the probe is a fallible reservation through the global allocator.
#[cfg(not(unix))]
pub fn can_map(bytes: usize) -> bool {
    Vec::<u8>::new().try_reserve_exact(bytes).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_arrays_are_errors_unless_empty() {
        let p: *const f64 = std::ptr::null();
        assert!(unsafe { slice(p, 0, "v") }.unwrap().is_empty());
        assert!(
            unsafe { slice(p, 2, "v") }
                .unwrap_err()
                .message()
                .contains("`v` is NULL")
        );
    }

    #[test]
    fn impossible_lengths_are_errors() {
        let x = [1.0f64; 2];
        let e = unsafe { slice(x.as_ptr(), usize::MAX / 2, "v") }.unwrap_err();
        assert!(e.message().contains("impossible"), "{e}");
        let mut y = [0u8; 2];
        assert!(unsafe { slice_mut(y.as_mut_ptr(), usize::MAX, "b") }.is_err());
        assert_eq!(unsafe { slice(x.as_ptr(), 2, "v") }.unwrap(), &x);
    }

    #[test]
    fn panic_payloads_are_read() {
        let e = std::panic::catch_unwind(|| panic!("boom {}", 1)).unwrap_err();
        assert_eq!(panic_message(&*e), "boom 1");
    }
}
