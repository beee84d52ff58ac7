//! Where a key sits in the TOML text: from a byte offset to its dotted path, and from a dotted
//! path to its byte span, line and column.

use std::fmt;
use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a dotted key path: a table key or an index into an array (`inputs[0]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PathSegment {
    /// A table key.
    Key(String),
    /// An index into an array (0-based).
    Index(usize),
}

/// A dotted key path such as `inputs[0].bind` (empty for the whole document).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<PathSegment>);

impl KeyPath {
    /// This path extended by the table key `key`.
    pub fn key(&self, key: &str) -> Self {
        let mut segments = self.0.clone();
        segments.push(PathSegment::Key(key.to_owned()));
        Self(segments)
    }

    /// This path extended by the array index `index`.
    pub fn index(&self, index: usize) -> Self {
        let mut segments = self.0.clone();
        segments.push(PathSegment::Index(index));
        Self(segments)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                PathSegment::Key(key) if i == 0 => write!(f, "{key}")?,
                PathSegment::Key(key) => write!(f, ".{key}")?,
                PathSegment::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    // Inside a character: that character's position.
    let offset = (0..=offset.min(text.len()))
        .rev()
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0);
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The deepest key whose key or value span contains byte `offset`: the key an error at that
/// offset is about.
pub fn path_at(document: &DeTable<'_>, offset: usize) -> KeyPath {
    find_in_table(document, offset, &KeyPath::default()).unwrap_or_default()
}

fn contains(span: Range<usize>, offset: usize) -> bool {
    span.contains(&offset) || (span.is_empty() && span.start == offset)
}

fn find_in_table(table: &DeTable<'_>, offset: usize, base: &KeyPath) -> Option<KeyPath> {
    for (key, value) in table.iter() {
        let path = base.key(key.get_ref());
        if contains(key.span(), offset) {
            return Some(path);
        }
        if let Some(found) = find_in_value(value, offset, &path) {
            return Some(found);
        }
    }
    None
}

fn find_in_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &KeyPath) -> Option<KeyPath> {
    match value.get_ref() {
        DeValue::Table(table) => {
            if let Some(found) = find_in_table(table, offset, path) {
                return Some(found);
            }
        }
        DeValue::Array(array) => {
            for (index, element) in array.iter().enumerate() {
                if let Some(found) = find_in_value(element, offset, &path.index(index)) {
                    return Some(found);
                }
            }
        }
        _ => {}
    }
    contains(value.span(), offset).then(|| path.clone())
}

/// The byte span of the value at `path`, or of its deepest ancestor present in the document
/// (a missing key is reported where its table is).
pub fn span_of(document: &Spanned<DeTable<'_>>, path: &KeyPath) -> Range<usize> {
    let (found, _) = walk(document, path);
    found.last().map_or(0..0, |value| value.span())
}

/// The value at `path`, if the document has it.
pub fn value_at<'d, 'i>(
    document: &'d Spanned<DeTable<'i>>,
    path: &KeyPath,
) -> Option<&'d Spanned<DeValue<'i>>> {
    match walk(document, path) {
        (found, true) => found.last().copied(),
        (_, false) => None,
    }
}

/// The key written last before byte `offset` on its line (`a.b` for `b = 1,0` under `[a]`),
/// if any: the key a syntax error on that line is about.
pub fn key_before(document: &DeTable<'_>, text: &str, offset: usize) -> Option<KeyPath> {
    let line = line_col(text, offset).0;
    let mut keys = Vec::new();
    collect_keys(document, &KeyPath::default(), &mut keys);
    keys.into_iter()
        .filter(|(_, span)| span.start <= offset && line_col(text, span.start).0 == line)
        .max_by_key(|(_, span)| span.start)
        .map(|(path, _)| path)
}

/// Every key path below `table` with the span where its key is written.
fn collect_keys(table: &DeTable<'_>, base: &KeyPath, keys: &mut Vec<(KeyPath, Range<usize>)>) {
    for (key, value) in table.iter() {
        let path = base.key(key.get_ref());
        keys.push((path.clone(), key.span()));
        collect_value_keys(value, &path, keys);
    }
}

fn collect_value_keys(
    value: &Spanned<DeValue<'_>>,
    path: &KeyPath,
    keys: &mut Vec<(KeyPath, Range<usize>)>,
) {
    match value.get_ref() {
        DeValue::Table(table) => collect_keys(table, path, keys),
        DeValue::Array(array) => {
            for (index, element) in array.iter().enumerate() {
                collect_value_keys(element, &path.index(index), keys);
            }
        }
        _ => {}
    }
}

/// The values along `path` that the document has, and whether it has all of them.
fn walk<'d, 'i>(
    document: &'d Spanned<DeTable<'i>>,
    path: &KeyPath,
) -> (Vec<&'d Spanned<DeValue<'i>>>, bool) {
    let mut found = Vec::new();
    let mut table = Some(document.get_ref());
    let mut array = None;
    for segment in &path.0 {
        let next = match (segment, table, array) {
            (PathSegment::Key(key), Some(t), _) => t.get(key.as_str()),
            (PathSegment::Index(index), _, Some(a)) => {
                let a: &toml::de::DeArray<'_> = a;
                a.get(*index)
            }
            _ => None,
        };
        let Some(value) = next else {
            return (found, false);
        };
        found.push(value);
        table = value.get_ref().as_table();
        array = value.get_ref().as_array();
    }
    (found, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[a]\nb = 1\n\n[[c]]\nd = \"x\"\n[[c]]\nd = \"é\"\ne = 2\n";

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        assert_eq!(line_col(TEXT, 0), (1, 1));
        assert_eq!(line_col(TEXT, TEXT.find("b =").unwrap()), (2, 1));
        // `d = "é` is 6 characters (7 bytes) before the closing quote.
        let quote = TEXT.find("e =").unwrap() - 2;
        assert_eq!(line_col(TEXT, quote), (7, 7));
        // A byte inside `é` is reported at `é`.
        assert_eq!(line_col(TEXT, quote - 1), (7, 6));
        assert_eq!(line_col(TEXT, quote - 2), (7, 6));
        assert_eq!(line_col(TEXT, TEXT.len() + 5), (9, 1));
    }

    #[test]
    fn paths_and_spans_round_trip() {
        let document = DeTable::parse(TEXT).unwrap();
        let offset = TEXT.find("e =").unwrap();
        let path = path_at(document.get_ref(), offset);
        assert_eq!(path.to_string(), "c[1].e");
        let span = span_of(&document, &path);
        assert_eq!(&TEXT[span], "2");
        let missing = KeyPath::default().key("a").key("z");
        assert!(span_of(&document, &missing).start <= TEXT.find("b =").unwrap());
        assert!(value_at(&document, &missing).is_none());
        assert_eq!(
            value_at(&document, &path).map(|v| v.get_ref().type_str()),
            Some("integer")
        );
    }
}
