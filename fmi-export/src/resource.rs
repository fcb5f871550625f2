//! Decoding fmuResourceLocation (an RFC 3986 URI, in practice a `file:` URI)
//! to a local directory.
//!
//! Accepted, leniently, because importers differ:
//! - `file:///abs/path`, `file://localhost/abs/path` and `file:/abs/path`,
//!   the scheme in any case; `%XX` escapes are decoded (to bytes, so
//!   non-UTF-8 file names survive on Unix); a `%` not followed by two hex
//!   digits is kept literally; `?` and `#` are kept as part of the path.
//! - On Windows, `file:///C:/dir` becomes `C:/dir` and `file://host/share`
//!   a UNC path `\\host\share`.
//! - A plain path without a scheme (`/abs/path`, `C:\dir`), taken as is.
//!
//! Refused: other schemes (`http:` ...) and, off Windows, a host other than
//! `localhost`. NULL and the empty string mean "no resources" (`Ok(None)`).

use std::path::PathBuf;

/// Decodes `location`; `Err` explains why it is not a local directory.
pub fn decode_resource_location(location: &str) -> Result<Option<PathBuf>, String> {
    if location.is_empty() {
        return Ok(None);
    }
    let Some((scheme, rest)) = split_scheme(location) else {
        return Ok(Some(PathBuf::from(location)));
    };
    if !scheme.eq_ignore_ascii_case("file") {
        return Err(format!(
            "unsupported URI scheme '{scheme}:' in '{location}'"
        ));
    }
    let path = if let Some(after) = rest.strip_prefix("//") {
        let (host, path) = match after.find('/') {
            Some(i) => after.split_at(i),
            None => (after, ""),
        };
        if host.is_empty() || host.eq_ignore_ascii_case("localhost") {
            path.to_owned()
        } else if cfg!(windows) {
            format!("//{host}{path}")
        } else {
            return Err(format!("remote host '{host}' in '{location}'"));
        }
    } else {
        rest.to_owned()
    };
    if path.is_empty() {
        return Err(format!("no path in '{location}'"));
    }
    Ok(Some(bytes_to_path(percent_decode(&path), cfg!(windows))))
}

/// `scheme:` per RFC 3986 (a letter, then letters, digits, '+', '-', '.'),
/// at least two characters so that a Windows drive `C:` is not a scheme.
fn split_scheme(s: &str) -> Option<(&str, &str)> {
    let colon = s.find(':')?;
    let scheme = &s[..colon];
    let mut chars = scheme.chars();
    let first = chars.next()?;
    let valid = scheme.len() >= 2
        && first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'));
    valid.then(|| (scheme, &s[colon + 1..]))
}

fn hex(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'a'..=b'f' => Some(b - b'a' + 10),
        b'A'..=b'F' => Some(b - b'A' + 10),
        _ => None,
    }
}

fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push(h << 4 | l);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// The decoded bytes as a path; `windows` strips the '/' before a drive
/// letter and turns slashes of a UNC path into backslashes.
fn bytes_to_path(bytes: Vec<u8>, windows: bool) -> PathBuf {
    if windows {
        let s = String::from_utf8_lossy(&bytes).into_owned();
        let b = s.as_bytes();
        let s = if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
            s[1..].to_owned()
        } else if let Some(unc) = s.strip_prefix("//") {
            format!(r"\\{}", unc.replace('/', r"\"))
        } else {
            s
        };
        return PathBuf::from(s);
    }
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStringExt;
        PathBuf::from(std::ffi::OsString::from_vec(bytes))
    }
    #[cfg(not(unix))]
    {
        PathBuf::from(String::from_utf8_lossy(&bytes).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dec(s: &str) -> Option<PathBuf> {
        decode_resource_location(s).unwrap()
    }

    #[test]
    fn empty_is_none() {
        assert_eq!(dec(""), None);
    }

    #[cfg(unix)]
    #[test]
    fn file_uri_forms() {
        let p = Some(PathBuf::from("/tmp/my fmu/resources"));
        assert_eq!(dec("file:///tmp/my%20fmu/resources"), p);
        assert_eq!(dec("file://localhost/tmp/my%20fmu/resources"), p);
        assert_eq!(dec("FILE://LocalHost/tmp/my%20fmu/resources"), p);
        assert_eq!(dec("file:/tmp/my%20fmu/resources"), p);
        assert_eq!(dec("file:///tmp/r/"), Some(PathBuf::from("/tmp/r/")));
    }

    #[cfg(unix)]
    #[test]
    fn percent_escapes() {
        assert_eq!(dec("file:///a%2fb%2Fc"), Some(PathBuf::from("/a/b/c")));
        // Invalid or truncated escapes stay literal.
        assert_eq!(dec("file:///a%zzb%4"), Some(PathBuf::from("/a%zzb%4")));
        assert_eq!(dec("file:///a%"), Some(PathBuf::from("/a%")));
        assert_eq!(dec("file:///100%25"), Some(PathBuf::from("/100%")));
        // UTF-8 and raw bytes.
        assert_eq!(dec("file:///caf%C3%A9"), Some(PathBuf::from("/café")));
        use std::os::unix::ffi::OsStrExt;
        let raw = dec("file:///x%FF").unwrap();
        assert_eq!(raw.as_os_str().as_bytes(), b"/x\xff");
    }

    #[test]
    fn plain_paths_are_taken_as_is() {
        assert_eq!(dec("/tmp/a%20b"), Some(PathBuf::from("/tmp/a%20b")));
        assert_eq!(
            dec(r"C:\fmu\resources"),
            Some(PathBuf::from(r"C:\fmu\resources"))
        );
        assert_eq!(dec("relative/dir"), Some(PathBuf::from("relative/dir")));
    }

    #[test]
    fn refused_locations() {
        assert!(decode_resource_location("http://example.org/r").is_err());
        assert!(decode_resource_location("file://").is_err());
        assert!(decode_resource_location("file:").is_err());
        if !cfg!(windows) {
            assert!(decode_resource_location("file://server/share/r").is_err());
        }
    }

    #[test]
    fn windows_forms() {
        assert_eq!(
            bytes_to_path(percent_decode("/C:/my%20fmu/resources"), true),
            PathBuf::from("C:/my fmu/resources")
        );
        assert_eq!(
            bytes_to_path(percent_decode("//server/share/r"), true),
            PathBuf::from(r"\\server\share\r")
        );
    }
}
