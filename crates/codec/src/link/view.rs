//! The shape every wire-format view of this module shares, after smoltcp: a struct over a
//! byte buffer, `new_unchecked`, and `new_checked`, which fails with a typed
//! [`LinkError::Truncated`](crate::link::LinkError::Truncated) before any accessor could
//! index past the end.

/// Declares a view `$name<T: AsRef<[u8]>>` with `new_unchecked` and, by the form:
/// - `len = N`: a header of fixed length N; `new_checked` checks N bytes;
/// - `announced_after = N`: a header whose method `header_len()` reads its length from the
///   first N bytes; `new_checked` checks N bytes, then `header_len()`;
/// - `checked_by_hand`: no `new_checked` (the module writes its own).
macro_rules! buffer_view {
    ($(#[$doc:meta])* $name:ident, $layer:expr, len = $len:expr) => {
        buffer_view!($(#[$doc])* $name, checked_by_hand);
        impl<T: AsRef<[u8]>> $name<T> {
            /// Wraps a buffer, failing with
            /// [`LinkError::Truncated`](crate::link::LinkError::Truncated) if it is shorter
            /// than the header.
            pub fn new_checked(buffer: T) -> Result<$name<T>, $crate::link::LinkError> {
                $crate::link::error::check_len($layer, buffer.as_ref(), $len)?;
                Ok($name { buffer })
            }
        }
    };
    ($(#[$doc:meta])* $name:ident, $layer:expr, announced_after = $peek:expr) => {
        buffer_view!($(#[$doc])* $name, checked_by_hand);
        impl<T: AsRef<[u8]>> $name<T> {
            /// Wraps a buffer, failing with
            /// [`LinkError::Truncated`](crate::link::LinkError::Truncated) if it is shorter
            /// than the header length its first bytes announce (or than those bytes).
            pub fn new_checked(buffer: T) -> Result<$name<T>, $crate::link::LinkError> {
                $crate::link::error::check_len($layer, buffer.as_ref(), $peek)?;
                let view = $name { buffer };
                $crate::link::error::check_len($layer, view.buffer.as_ref(), view.header_len())?;
                Ok(view)
            }
        }
    };
    ($(#[$doc:meta])* $name:ident, checked_by_hand) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $name<T: AsRef<[u8]>> {
            buffer: T,
        }

        impl<T: AsRef<[u8]>> $name<T> {
            /// Wraps a buffer without checking its length; accessors panic on a short buffer.
            pub const fn new_unchecked(buffer: T) -> $name<T> {
                $name { buffer }
            }
        }
    };
}
