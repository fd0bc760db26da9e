//! fmuResourceLocation (FMI 2.0 section 2.1.6): a URI of the unzipped
//! `resources` directory. Importers write `file:///path`, `file:/path` or
//! `file://localhost/path`, percent-encoded.

/// The local path of a `file:` URI, percent-decoded, or None if the URI is
/// not a local file URI. Invalid escapes are kept literally rather than
/// rejected: the location is informational for the models of this crate.
pub fn path_from_file_uri(uri: &str) -> Option<String> {
    // Some older importers pass a plain absolute path instead of a URI.
    if uri.starts_with('/') {
        return Some(uri.to_string());
    }
    let rest = strip_prefix_ignore_case(uri, "file:")?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        // An authority follows: empty or "localhost" means this machine.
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
    let decoded = percent_decode(path);
    // "file:///C:/dir" names the Windows path "C:/dir".
    let b = decoded.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Some(decoded[1..].to_string());
    }
    Some(decoded)
}

fn strip_prefix_ignore_case<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let head = s.get(..prefix.len())?;
    if head.eq_ignore_ascii_case(prefix) {
        s.get(prefix.len()..)
    } else {
        None
    }
}

fn percent_decode(s: &str) -> String {
    fn hex(b: u8) -> Option<u8> {
        match b {
            b'0'..=b'9' => Some(b - b'0'),
            b'a'..=b'f' => Some(b - b'a' + 10),
            b'A'..=b'F' => Some(b - b'A' + 10),
            _ => None,
        }
    }
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push(h * 16 + l);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris() {
        assert_eq!(
            path_from_file_uri("file:///tmp/fmu/resources").as_deref(),
            Some("/tmp/fmu/resources")
        );
        assert_eq!(
            path_from_file_uri("file:/tmp/fmu/resources/").as_deref(),
            Some("/tmp/fmu/resources/")
        );
        assert_eq!(
            path_from_file_uri("file://localhost/tmp/x").as_deref(),
            Some("/tmp/x")
        );
        assert_eq!(
            path_from_file_uri("FILE:///tmp/a%20b/%C3%A9").as_deref(),
            Some("/tmp/a b/é")
        );
        assert_eq!(
            path_from_file_uri("file:///C:/Temp/res").as_deref(),
            Some("C:/Temp/res")
        );
        assert_eq!(
            path_from_file_uri("file:///tmp/100%").as_deref(),
            Some("/tmp/100%")
        );
        assert_eq!(
            path_from_file_uri("file:///tmp/%zz%4").as_deref(),
            Some("/tmp/%zz%4")
        );
        assert_eq!(path_from_file_uri("file://server/share"), None);
        assert_eq!(path_from_file_uri("http://example.org/x"), None);
        assert_eq!(path_from_file_uri("file:relative"), None);
        assert_eq!(
            path_from_file_uri("/plain/path").as_deref(),
            Some("/plain/path")
        );
        assert_eq!(path_from_file_uri(""), None);
    }
}
