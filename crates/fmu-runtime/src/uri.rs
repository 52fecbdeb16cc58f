//! The `fmuResourceLocation` URI of fmi2Instantiate, decoded to a directory.

/// The directory an `fmuResourceLocation` URI names. Accepts `file:///path`,
/// `file:/path` and `file://localhost/path`, percent-encoded or not. On
/// Windows a drive letter follows the URI's root slash (`file:///C:/dir`,
/// RFC 8089 appendix E.2), and the path is the one without that slash.
pub fn resource_directory(uri: &str) -> Option<std::path::PathBuf> {
    let path = decoded_path(uri)?;
    Some(std::path::PathBuf::from(local_path(&path, cfg!(windows))))
}

/// The path of a `file:` URI, percent-decoded (as UTF-8).
fn decoded_path(uri: &str) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        // An authority follows: empty or localhost for a local file.
        let slash = after.find('/')?;
        let host = &after[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &after[slash..]
    } else if rest.starts_with('/') {
        rest
    } else {
        return None;
    };
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                decoded.push(b);
                i += 3;
                continue;
            }
        }
        decoded.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(decoded).ok()
}

/// The URI's path as a path of this system: on Windows, `/C:/dir` is `C:/dir`
/// (a path with a leading slash before the drive letter names no drive).
fn local_path(path: &str, windows: bool) -> &str {
    let bytes = path.as_bytes();
    let drive = bytes.len() >= 3
        && bytes[0] == b'/'
        && bytes[1].is_ascii_alphabetic()
        && bytes[2] == b':'
        && (bytes.len() == 3 || bytes[3] == b'/');
    if windows && drive { &path[1..] } else { path }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn resource_locations_in_every_form() {
        let expect = Some(PathBuf::from("/tmp/my dir/100%/resources"));
        assert_eq!(
            resource_directory("file:///tmp/my%20dir/100%25/resources"),
            expect
        );
        assert_eq!(
            resource_directory("file:/tmp/my%20dir/100%25/resources"),
            expect
        );
        assert_eq!(
            resource_directory("file://localhost/tmp/my%20dir/100%25/resources"),
            expect
        );
        assert_eq!(
            resource_directory("file:///tmp/my dir/100%/resources"),
            expect
        );
        assert_eq!(
            resource_directory("file:/tmp/a%2"),
            Some(PathBuf::from("/tmp/a%2"))
        );
        assert_eq!(resource_directory("http://example.org/x"), None);
        assert_eq!(resource_directory("file://otherhost/x"), None);
        assert_eq!(resource_directory("file:relative"), None);
    }

    #[test]
    fn a_drive_letter_is_a_windows_path() {
        let uri = "file:///C:/FMU%20tests%20%C3%BC/resources";
        let path = decoded_path(uri).unwrap();
        assert_eq!(path, "/C:/FMU tests \u{fc}/resources");
        assert_eq!(local_path(&path, true), "C:/FMU tests \u{fc}/resources");
        assert_eq!(local_path(&path, false), "/C:/FMU tests \u{fc}/resources");
        assert_eq!(local_path("/d:", true), "d:");
        assert_eq!(local_path("/srv/fmu", true), "/srv/fmu");
        assert_eq!(local_path("/C:x", true), "/C:x");
        assert_eq!(local_path("/CD:/x", true), "/CD:/x");
        assert_eq!(
            decoded_path("file://localhost/C:/x").as_deref(),
            Some("/C:/x")
        );
        // Not UTF-8 once decoded.
        assert_eq!(decoded_path("file:///C:/%FF"), None);
    }

    /// On Windows (tests/platforms runs this under wine): a percent-encoded
    /// URI of a directory whose name has spaces and non-ASCII characters
    /// names that directory.
    #[cfg(windows)]
    #[test]
    fn a_windows_resource_uri_names_the_directory() {
        let dir = std::env::temp_dir()
            .join(format!("fmu resources {}", std::process::id()))
            .join("r\u{e9}sum\u{e9} \u{3a9} \u{2713}");
        std::fs::create_dir_all(&dir).unwrap();
        let text = dir.to_str().unwrap().replace('\\', "/");
        assert!(text.as_bytes()[1] == b':', "{text}");
        let mut uri = String::from("file:///");
        for b in text.bytes() {
            if b.is_ascii_alphanumeric() || b"/:-._~".contains(&b) {
                uri.push(b as char);
            } else {
                uri.push_str(&format!("%{b:02X}"));
            }
        }
        let found = resource_directory(&uri).unwrap();
        assert!(found.is_dir(), "{uri} -> {}", found.display());
        assert_eq!(
            std::fs::canonicalize(&found).unwrap(),
            std::fs::canonicalize(&dir).unwrap()
        );
        std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
    }
}
