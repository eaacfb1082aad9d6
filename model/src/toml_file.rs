//! Reading a TOML file into a typed value with errors that name the file, the field and
//! the reason: the scenario files' reader, shared with the other files the program reads
//! (the campaign specs of the `auv` crate).

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::ScenarioError;
use crate::scenario::MAX_FILE_BYTES;

/// Reads at most [`MAX_FILE_BYTES`] of UTF-8 text from `path`.
///
/// # Errors
/// [`ScenarioError::Io`] when the file cannot be read or is not UTF-8,
/// [`ScenarioError::Invalid`] (field `.`) when it is larger than the limit (refused unread).
pub fn read_text(path: &Path) -> Result<String, ScenarioError> {
    use std::io::Read as _;
    let io = |source| ScenarioError::Io {
        file: path.to_path_buf(),
        source,
    };
    // read at most one byte more than allowed: a larger file is refused unread
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ScenarioError::Invalid {
            file: path.to_path_buf(),
            field: ".".into(),
            reason: format!(
                "the file is larger than {MAX_FILE_BYTES} bytes (1 MiB), the most a file may be"
            ),
        });
    }
    String::from_utf8(bytes)
        .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}

/// Parses TOML `text` into a `T`; `file` is used in error messages only. Range checks are
/// the caller's: this reports syntax, types, missing and unknown keys.
///
/// # Errors
/// [`ScenarioError::Parse`] naming the dotted path of the offending key (for a missing key
/// the key itself) and, where known, its line.
pub fn parse<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, ScenarioError> {
    let line_of = |span: Option<std::ops::Range<usize>>| {
        span.map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let mut reason = format!("invalid TOML: {}", e.message());
        // name the key a "duplicate key" error is about
        if let Some(key) = e
            .span()
            .and_then(|s| text.get(s))
            .map(str::trim)
            .filter(|k| !k.is_empty() && e.message().starts_with("duplicate key"))
        {
            reason.push_str(&format!(" `{key}`"));
        }
        ScenarioError::Parse {
            file: file.to_path_buf(),
            field: ".".into(),
            reason,
            line: line_of(e.span()),
        }
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let reason = inner.message().to_string();
        // serde reports a missing key at the table that lacks it; name the key itself
        let top_level = path == "." || path.is_empty();
        let (field, line) = match reason.strip_prefix("missing field `") {
            Some(rest) => {
                let key = rest.split('`').next().unwrap_or("");
                if top_level {
                    // the span would be the whole document: no useful line
                    (key.to_string(), None)
                } else {
                    (format!("{path}.{key}"), line_of(inner.span()))
                }
            }
            None => (path, line_of(inner.span())),
        };
        ScenarioError::Parse {
            file: file.to_path_buf(),
            field,
            reason,
            line,
        }
    })
}
