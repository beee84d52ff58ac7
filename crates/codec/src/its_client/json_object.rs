//! The few shapes every its-client message is built from.

use rasn::types::{BitStr, Integer};
use serde_json::{Map, Value};

/// A JSON object built member by member, optional members only when present.
#[derive(Debug, Default)]
pub(super) struct Object(Map<String, Value>);

impl Object {
    /// An empty object.
    pub(super) fn new() -> Self {
        Self::default()
    }

    /// With the member `key`.
    pub(super) fn with(mut self, key: &str, value: impl Into<Value>) -> Self {
        self.0.insert(key.to_owned(), value.into());
        self
    }

    /// With the member `key` if `value` is present, as `form` makes it.
    pub(super) fn maybe<T, V: Into<Value>>(
        self,
        key: &str,
        value: Option<T>,
        form: impl FnOnce(T) -> V,
    ) -> Self {
        match value {
            Some(value) => self.with(key, form(value)),
            None => self,
        }
    }
}

impl From<Object> for Value {
    fn from(object: Object) -> Self {
        Value::Object(object.0)
    }
}

/// A reference position (ITS-Container v2's and CDD v2's have the same fields under different
/// types): latitude and longitude (0.1 micro-degree), the confidence ellipse (cm, 0.1 degree)
/// and the altitude with its confidence code.
pub(super) struct ReferencePosition {
    pub(super) latitude: i32,
    pub(super) longitude: i32,
    pub(super) semi_major: u16,
    pub(super) semi_minor: u16,
    pub(super) semi_major_orientation: u16,
    pub(super) altitude: i32,
    pub(super) altitude_confidence: u8,
}

/// The [`ReferencePosition`] of a generated reference position type: ITS-Container v2's and
/// CDD v2's have the same fields.
macro_rules! reference_position_of {
    ($position:expr) => {{
        let position = $position;
        let ellipse = &position.position_confidence_ellipse;
        $crate::its_client::json_object::ReferencePosition {
            latitude: position.latitude.0,
            longitude: position.longitude.0,
            semi_major: ellipse.semi_major_confidence.0,
            semi_minor: ellipse.semi_minor_confidence.0,
            semi_major_orientation: ellipse.semi_major_orientation.0,
            altitude: position.altitude.altitude_value.0,
            altitude_confidence: position.altitude.altitude_confidence as u8,
        }
    }};
}
pub(super) use reference_position_of;

impl From<ReferencePosition> for Value {
    fn from(position: ReferencePosition) -> Self {
        Object::new()
            .with("latitude", position.latitude)
            .with("longitude", position.longitude)
            .with(
                "position_confidence_ellipse",
                Object::new()
                    .with("semi_major", position.semi_major)
                    .with("semi_minor", position.semi_minor)
                    .with("semi_major_orientation", position.semi_major_orientation),
            )
            .with(
                "altitude",
                measured(position.altitude, position.altitude_confidence),
            )
            .into()
    }
}

/// `{"value": value, "confidence": confidence}`.
pub(super) fn measured(value: impl Into<Value>, confidence: impl Into<Value>) -> Value {
    Object::new()
        .with("value", value)
        .with("confidence", confidence)
        .into()
}

/// An extensible INTEGER: a number (the decoder rejects values beyond 64 bits; a message built
/// by hand with one gets its decimal text).
pub(super) fn integer(value: &Integer) -> Value {
    i64::try_from(value).map_or_else(|_| Value::String(value.to_string()), Value::from)
}

/// A CHOICE: `{alternative: value}`.
pub(super) fn choice(alternative: &str, value: impl Into<Value>) -> Value {
    Object::new().with(alternative, value).into()
}

/// The array of `items`, each as `form` makes it.
pub(super) fn array<'a, T: 'a>(
    items: impl IntoIterator<Item = &'a T>,
    form: impl Fn(&'a T) -> Value,
) -> Value {
    Value::Array(items.into_iter().map(form).collect())
}

/// A BIT STRING as one boolean per named bit, `names[n]` for bit n (the first bit sent is bit
/// 0); bits the string is too short to hold are false.
pub(super) fn named_bits(bits: &BitStr, names: &[&str]) -> Value {
    let mut object = Object::new();
    for (n, name) in names.iter().enumerate() {
        object = object.with(name, bits.get(n).is_some_and(|bit| *bit));
    }
    object.into()
}

/// A BIT STRING as the integer whose bit n is ASN.1 bit n (DENM 2.3.0's form).
pub(super) fn bits_integer(bits: &BitStr) -> u64 {
    bits.iter()
        .enumerate()
        .filter(|(n, bit)| **bit && *n < 64)
        .fold(0, |integer, (n, _)| integer | 1 << n)
}
