//! Small helpers shared by the C boundaries (`fmi`, `capi`): panic payloads, checked views of
//! C arrays and strings.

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

fn null(what: &str) -> Error {
    Error::new(
        ErrorKind::InvalidInput,
        format!("argument `{what}` is NULL"),
    )
}

/// A slice over a C array of `n` elements; `p` may be NULL only when `n` is 0.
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
    // SAFETY: non-NULL and, by the caller's contract, valid for n elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice over a C array of `n` elements; `p` may be NULL only when `n` is 0.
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
    fn panic_payloads_are_read() {
        let e = std::panic::catch_unwind(|| panic!("boom {}", 1)).unwrap_err();
        assert_eq!(panic_message(&*e), "boom 1");
    }
}
