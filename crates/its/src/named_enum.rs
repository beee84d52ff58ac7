//! Fieldless enums whose variants have stable snake_case names, shared by logs, metrics, JSON
//! and configuration.

/// Declares fieldless enums (one or several) whose variants have stable names: the enum (serialised by those
/// names; the calling crate needs `serde` with `derive`), `ALL` (every variant, in declaration
/// order), `name()`, `Display` (the name) and [`Named`]. Attributes before `pub enum`, such as doc
/// comments or `#[derive(Default)]`, go on the enum; those before a variant, on the variant.
///
/// ```
/// v2xgw_its::named_enum! {
///     /// Which way round.
///     #[derive(Default)]
///     pub enum Order {
///         /// The usual way.
///         #[default]
///         Forward = "forward",
///         /// The other.
///         Backward = "backward",
///     }
/// }
/// assert_eq!(Order::ALL, &[Order::Forward, Order::Backward]);
/// assert_eq!(Order::default().name(), "forward");
/// assert_eq!(Order::Backward.to_string(), "backward");
/// ```
#[macro_export]
macro_rules! named_enum {
    (
        $(
            $(#[$meta:meta])*
            pub enum $name:ident {
                $($(#[$variant_meta:meta])* $variant:ident = $text:literal,)+
            }
        )+
    ) => {$(
        $crate::named_enum!(@one $(#[$meta])* $name { $($(#[$variant_meta])* $variant = $text,)+ });
    )+};
    (
        @one $(#[$meta:meta])* $name:ident {
            $($(#[$variant_meta:meta])* $variant:ident = $text:literal,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        pub enum $name {
            $($(#[$variant_meta])* #[serde(rename = $text)] $variant,)+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The name used in logs, metrics, JSON and configuration; also the serde name.
            pub const fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }
        }

        impl $crate::Named for $name {
            const ALL: &'static [$name] = $name::ALL;

            fn name(self) -> &'static str {
                $name::name(self)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

/// A fieldless enum whose variants have stable names ([`named_enum!`] implements it), for
/// code generic over such enums.
pub trait Named: Copy + PartialEq + 'static {
    /// Every variant, in declaration order.
    const ALL: &'static [Self];

    /// The variant's name.
    fn name(self) -> &'static str;

    /// The variant named `name`, if any.
    fn named(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == name)
    }
}
