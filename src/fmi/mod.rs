//! The FMI boundary: an FMI-independent instance layer ([`instance`](crate::fmi::instance)), the variable table
//! ([`variables`](crate::fmi::variables)) with the model descriptions generated from it
//! ([`model_description`](crate::fmi::model_description)), and
//! the exported C functions of FMI 2.0 (`fmi2`, cargo feature `fmi2`) and FMI 3.0 (`fmi3`,
//! cargo feature `fmi3`).
//!
//! Each FMU binary is built with one of the two features, so that its exported symbols are
//! exactly the function list of its standard's header; `cargo test` builds both into the rlib.

pub mod instance;
pub mod model_description;
pub mod variables;

#[cfg(feature = "fmi2")]
pub mod fmi2;
#[cfg(feature = "fmi3")]
pub mod fmi3;

use std::path::PathBuf;

/// The folder named by an FMI 2 `fmuResourceLocation` URI (`file:///a/b`, `file:/a/b`,
/// `file://localhost/a/b`, and the `file:////a/b` some masters send), percent-decoded. A plain
/// absolute path is accepted as well. Other schemes and remote hosts give `None`.
pub fn path_from_file_uri(uri: &str) -> Option<PathBuf> {
    let rest = if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("file:") {
        &uri[5..]
    } else if uri.starts_with('/') {
        return Some(PathBuf::from(uri));
    } else {
        return None;
    };
    let path = if let Some(after) = rest.strip_prefix("//") {
        let slash = after.find('/').unwrap_or(after.len());
        let host = &after[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &after[slash..]
    } else {
        rest
    };
    let path = format!("/{}", path.trim_start_matches('/'));
    Some(PathBuf::from(percent_decode(&path)))
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_of_the_masters_decode() {
        let p = |s: &str| path_from_file_uri(s).map(|p| p.display().to_string());
        assert_eq!(p("file:///tmp/x/resources").unwrap(), "/tmp/x/resources");
        assert_eq!(
            p("file:////tmp/ecos/resources").unwrap(),
            "/tmp/ecos/resources"
        );
        assert_eq!(p("file:/tmp/a%20b").unwrap(), "/tmp/a b");
        assert_eq!(p("file://localhost/tmp/r/").unwrap(), "/tmp/r/");
        assert_eq!(p("/tmp/plain").unwrap(), "/tmp/plain");
        assert!(p("file://server/share").is_none());
        assert!(p("http://x/y").is_none());
    }
}
