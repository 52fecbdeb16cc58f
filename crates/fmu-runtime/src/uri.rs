//! The `fmuResourceLocation` URI of fmi2Instantiate, decoded to a directory.

/// The directory an `fmuResourceLocation` URI names. Accepts `file:///path`,
/// `file:/path` and `file://localhost/path`, percent-encoded or not.
pub fn resource_directory(uri: &str) -> Option<std::path::PathBuf> {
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
    let text = String::from_utf8(decoded).ok()?;
    Some(std::path::PathBuf::from(text))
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
}
