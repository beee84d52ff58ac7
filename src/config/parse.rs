//! Turns toml's syntax errors and serde's type errors into messages in the words of the
//! configuration: the key, what is wrong with it, and what its spec allows.

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::error::ConfigError;
use super::locate::{key_before, line_col, path_at, value_at, KeyPath};
use super::spec::{self, Kind};

/// The longest value quoted in a message, characters.
const MAX_QUOTED_CHARS: usize = 40;

/// A syntax error (`error`, from the parser), located in `document` as far as the parser
/// recovered it.
pub fn syntax_error(
    file: &str,
    text: &str,
    document: &Spanned<DeTable<'_>>,
    error: &toml::de::Error,
) -> ConfigError {
    let span = error.span().unwrap_or(0..0);
    let offset = span.start;
    // What the parser recovered around a syntax error may be anything: the error is about
    // the key written before it on its line, if there is one.
    let path = key_before(document.get_ref(), text, offset).unwrap_or_default();
    // A table's spec says what it holds, not how to write its header.
    let spec = spec::lookup(&path).filter(|s| {
        !matches!(
            s.kind,
            Kind::Table(_) | Kind::TableArray(_) | Kind::TableMap(_)
        )
    });
    let (message, expected) = split_expected(error.message());
    let source = text
        .get(span)
        .map(str::trim)
        .filter(|s| !s.contains('\n') && s.chars().count() <= MAX_QUOTED_CHARS);
    let allowed = spec.map_or_else(|| expected.to_owned(), spec::KeySpec::allowed);
    // toml reads a bad value as an unquoted string: wrong for a key that takes none.
    let takes_string = spec.is_none_or(|s| matches!(s.kind, Kind::Choice(_) | Kind::Text(_)));
    let once = || "each key once in its table".to_owned();
    let (what, allowed) = match (message, source) {
        ("duplicate key", Some(key)) if !key.is_empty() => {
            (format!("duplicate key `{key}`"), once())
        }
        ("duplicate key", _) => ("duplicate key".to_owned(), once()),
        ("string values must be quoted", Some("")) if !takes_string => {
            ("no value".to_owned(), allowed)
        }
        ("string values must be quoted", Some(value)) if !takes_string => {
            (format!("`{value}` is not a value"), allowed)
        }
        _ => (message.to_owned(), allowed),
    };
    located(
        file,
        text,
        offset,
        path,
        format!("invalid TOML: {what}"),
        allowed,
    )
}

/// A type or shape error from deserializing the parsed `document`.
pub fn type_error(
    file: &str,
    text: &str,
    document: &Spanned<DeTable<'_>>,
    error: &toml::de::Error,
) -> ConfigError {
    let offset = error.span().map_or(0, |s| s.start);
    let mut path = path_at(document.get_ref(), offset);
    let (message, expected) = split_expected(error.message());
    let spec_allowed = |path: &KeyPath| spec::lookup(path).map(spec::KeySpec::allowed);

    if let Some(field) = backticked(message, "missing field ") {
        path = path.key(field);
        let spec = spec::lookup(&path);
        let what = match spec.map(|s| s.kind) {
            Some(Kind::Table(_) | Kind::TableArray(_) | Kind::TableMap(_)) => {
                "missing required table"
            }
            _ => "missing required key",
        };
        let allowed = spec.map_or_else(|| "see config/README.md".to_owned(), |s| s.allowed());
        return located(file, text, offset, path, what.to_owned(), allowed);
    }
    if let Some(field) = backticked(message, "unknown field ") {
        let candidates = backticked_list(expected);
        let what = match spec::retired(&path) {
            Some(retired) => format!("no longer used: {}", retired.advice),
            None => with_suggestion("unknown key".to_owned(), field, &candidates),
        };
        let allowed = if candidates.is_empty() {
            "no keys here".to_owned()
        } else {
            expected
                .strip_prefix("one of ")
                .unwrap_or(expected)
                .to_owned()
        };
        return located(file, text, offset, path, what, allowed);
    }
    if let Some(variant) = backticked(message, "unknown variant ") {
        let candidates = backticked_list(expected);
        let what = with_suggestion(format!("unknown value \"{variant}\""), variant, &candidates);
        let allowed = spec_allowed(&path).unwrap_or_else(|| expected.to_owned());
        return located(file, text, offset, path, what, allowed);
    }

    let spec = spec::lookup(&path);
    let value = value_at(document, &path);
    let quoted = value.and_then(|v| quote(text, v));
    if let (Some(spec), Some(value)) = (spec, value) {
        if !fits(spec.kind, value.get_ref()) {
            let found = found_name(value.get_ref());
            let expected = spec.kind.type_name();
            let what = match &quoted {
                Some(quoted) => format!("{quoted} is {found}, not {expected}"),
                None => format!("{found}, not {expected}"),
            };
            return located(file, text, offset, path, what, spec.allowed());
        }
    }
    let what = match (message.starts_with("invalid value: "), &quoted) {
        (true, Some(quoted)) => format!("{quoted} is out of range"),
        (false, Some(quoted)) => format!("{quoted} is not a valid value ({message})"),
        (_, None) => message.to_owned(),
    };
    let allowed = spec.map_or_else(|| expected.to_owned(), spec::KeySpec::allowed);
    located(file, text, offset, path, what, allowed)
}

fn located(
    file: &str,
    text: &str,
    offset: usize,
    path: KeyPath,
    what: String,
    allowed: String,
) -> ConfigError {
    let (line, column) = line_col(text, offset);
    ConfigError {
        file: file.to_owned(),
        line,
        column,
        key: path.to_string(),
        what,
        allowed,
    }
}

/// serde's `"what, expected allowed"` as its two parts (`allowed` empty when absent).
fn split_expected(message: &str) -> (&str, &str) {
    let message = message.trim();
    message.split_once(", expected ").unwrap_or((message, ""))
}

/// The name in `` prefix`name` `` if `message` is exactly that.
fn backticked<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    message
        .strip_prefix(prefix)?
        .strip_prefix('`')?
        .strip_suffix('`')
}

/// The names of serde's "one of `a`, `b`, `c`", "`a` or `b`" or "`a`".
fn backticked_list(expected: &str) -> Vec<&str> {
    expected
        .strip_prefix("one of ")
        .unwrap_or(expected)
        .split(", ")
        .flat_map(|item| item.split(" or "))
        .filter_map(|item| item.strip_prefix('`')?.strip_suffix('`'))
        .collect()
}

fn with_suggestion(what: String, given: &str, candidates: &[&str]) -> String {
    match super::closest(given, candidates.iter().copied()) {
        Some(close) => format!("{what} (did you mean `{close}`?)"),
        None => what,
    }
}

/// The value's source text, if it is short enough to quote and on one line.
fn quote(text: &str, value: &Spanned<DeValue<'_>>) -> Option<String> {
    let source = text.get(value.span())?.trim();
    let fits =
        !source.is_empty() && !source.contains('\n') && source.chars().count() <= MAX_QUOTED_CHARS;
    fits.then(|| source.to_owned())
}

/// Whether a TOML value of this type can be what `kind` asks for.
fn fits(kind: Kind, value: &DeValue<'_>) -> bool {
    match kind {
        Kind::Number { .. } => value.is_integer() || value.is_float(),
        Kind::Integer { .. } => value.is_integer(),
        Kind::Bool => value.is_bool(),
        Kind::Choice(_) | Kind::Text(_) => value.is_str(),
        Kind::TextList(_) | Kind::TableArray(_) => value.is_array(),
        Kind::Table(_) | Kind::TableMap(_) => value.is_table(),
    }
}

/// The TOML type of `value`, with an article.
fn found_name(value: &DeValue<'_>) -> &'static str {
    match value {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}
