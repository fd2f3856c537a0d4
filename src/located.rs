//! Errors at their place in a TOML file: the line and column of a parse error or of a key
//! whose value was checked after parsing, and the refusal of NaN and infinite floats. Every
//! reader of a TOML file (scenarios, settings, sweeps, real cases) reports through these.

use crate::HarnessError;

/// 1-based line and column of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |nl| before.len() - nl - 1)
        + 1;
    (line, column)
}

/// A TOML error at its place in `text` (`origin` names the file), with `prefix` before
/// the message.
pub(crate) fn toml_error(
    text: &str,
    origin: &str,
    prefix: &str,
    e: &toml::de::Error,
) -> HarnessError {
    let (line, column) = e.span().map_or((1, 1), |s| line_col(text, s.start));
    // A value the types refused (an unknown name, a wrong type) is named by its key path,
    // as the checks after parsing name theirs.
    let key = e
        .span()
        .and_then(|s| key_path_at(text, s.start))
        .map_or(String::new(), |k| format!("{k}: "));
    HarnessError::Scenario {
        path: origin.into(),
        line,
        column,
        message: format!("{prefix}{key}{}", e.message().trim()),
    }
}

/// The dotted key path (`people.clothing.sleeves`) of the `key = value` whose value holds
/// byte `offset`, from the last table header before it; none when `offset` is not in a
/// value.
fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[start..];
    let line = &line[..line.find('\n').unwrap_or(line.len())];
    let eq = line.find('=')?;
    let key = line[..eq].trim();
    let bare = |k: &str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
    };
    if start + eq >= offset || !bare(key) {
        return None;
    }
    let table = text[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|h| h.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_string(),
    })
}

/// Where `key = ` first appears at the start of a line (for values checked after parsing).
pub(crate) fn find_key(text: &str, key: &str) -> (usize, usize) {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let header =
            trimmed.starts_with('[') && trimmed.trim_end().trim_end_matches(']').ends_with(key);
        if header
            || (trimmed.starts_with(key) && trimmed[key.len()..].trim_start().starts_with('='))
        {
            return line_col(text, offset + (line.len() - trimmed.len()));
        }
        offset += line.len();
    }
    (1, 1)
}

/// Refuses any float in the TOML `text` that is NaN or infinite (`nan`, `inf`, `1e999`):
/// no value of a scenario or of tracker settings may be one, and a NaN angle or position
/// would otherwise reach the simulator. The error names the key path and the value.
pub(crate) fn check_finite(text: &str, origin: &str) -> Result<(), HarnessError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, origin, "", &e))?;
    let mut bad = None;
    walk_floats(&toml::Value::Table(table), &mut String::new(), &mut bad);
    let Some((path, value)) = bad else {
        return Ok(());
    };
    let key = path
        .rsplit('.')
        .next()
        .unwrap_or(&path)
        .split('[')
        .next()
        .unwrap_or("");
    // The line that sets this key to a non-finite value, else the key's first line.
    let non_finite = |l: &str| {
        let l = l.to_ascii_lowercase();
        l.contains("nan") || l.contains("inf") || l.contains('e')
    };
    let mut offset = 0;
    let mut at = None;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if trimmed.starts_with(key)
            && trimmed[key.len()..].trim_start().starts_with('=')
            && non_finite(&trimmed[key.len()..])
        {
            at = Some(line_col(text, offset + (line.len() - trimmed.len())));
            break;
        }
        offset += line.len();
    }
    let (line, column) = at.unwrap_or_else(|| find_key(text, key));
    Err(HarnessError::Scenario {
        path: origin.into(),
        line,
        column,
        message: format!("{path} = {value}; expected a finite number"),
    })
}

fn walk_floats(v: &toml::Value, path: &mut String, bad: &mut Option<(String, f64)>) {
    if bad.is_some() {
        return;
    }
    match v {
        toml::Value::Float(f) if !f.is_finite() => *bad = Some((path.clone(), *f)),
        toml::Value::Table(t) => {
            for (k, v) in t {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                walk_floats(v, path, bad);
                path.truncate(len);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                walk_floats(v, path, bad);
                path.truncate(len);
            }
        }
        _ => {}
    }
}
