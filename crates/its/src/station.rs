//! Station types (ETSI TS 102 894-2 `StationType`, and `TrafficParticipantType` of CDD v2,
//! which uses the same codes).

use serde::{Deserialize, Serialize};

/// Defines [`StationType`], its named types in code order and their names, from one list.
macro_rules! station_types {
    ($($variant:ident = $code:literal, $name:literal;)*) => {
        /// The kind of ITS station that sent a message, or the class of a perceived vehicle.
        ///
        /// Codes 0..15 are named (12 light VRU vehicle, 13 animal and 14 agricultural are CDD
        /// v2's; ITS-Container v2 leaves them unnamed but in range); 16..255 are reserved and
        /// kept as [`StationType::Other`], which says no more than [`StationType::Unknown`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum StationType {
            $(#[doc = concat!("Code ", $code, ": `", $name, "`.")] $variant,)*
            /// A reserved code (16..255).
            Other(u8),
        }

        impl StationType {
            /// The named station types, in code order (index = code).
            pub const NAMED: [StationType; 16] = [$(StationType::$variant,)*];

            /// The snake_case names of [`StationType::NAMED`], in the same order.
            const NAMES: [&'static str; 16] = [$($name,)*];
        }

        // The list is in code order: a variant's index in NAMED is its code.
        const _: () = {
            let mut index = 0;
            $(
                assert!($code == index, "station_types! must list the codes in order");
                index += 1;
            )*
            let _ = index;
        };
    };
}

station_types! {
    Unknown = 0, "unknown";
    Pedestrian = 1, "pedestrian";
    Cyclist = 2, "cyclist";
    Moped = 3, "moped";
    Motorcycle = 4, "motorcycle";
    PassengerCar = 5, "passenger_car";
    Bus = 6, "bus";
    LightTruck = 7, "light_truck";
    HeavyTruck = 8, "heavy_truck";
    Trailer = 9, "trailer";
    SpecialVehicle = 10, "special_vehicle";
    Tram = 11, "tram";
    LightVruVehicle = 12, "light_vru_vehicle";
    Animal = 13, "animal";
    Agricultural = 14, "agricultural";
    RoadSideUnit = 15, "road_side_unit";
}

impl StationType {
    /// The station type of a code; reserved codes give [`StationType::Other`].
    pub fn from_code(code: u8) -> Self {
        Self::NAMED
            .get(usize::from(code))
            .copied()
            .unwrap_or(StationType::Other(code))
    }

    /// The code of the station type.
    pub fn code(self) -> u8 {
        match self {
            StationType::Other(code) => code,
            named => Self::NAMED
                .iter()
                .position(|t| *t == named)
                .and_then(|i| u8::try_from(i).ok())
                .unwrap_or(0),
        }
    }

    /// The type a configuration knows this one by: itself, or `Unknown` for a reserved code.
    pub fn configured_as(self) -> Self {
        match self {
            StationType::Other(_) => StationType::Unknown,
            named => named,
        }
    }

    /// The snake_case name (`passenger_car`) that serde writes and configurations use; a
    /// reserved code has the name of [`StationType::configured_as`], `unknown`.
    pub fn name(self) -> &'static str {
        Self::NAMES
            .get(usize::from(self.configured_as().code()))
            .copied()
            .unwrap_or("unknown")
    }

    /// The named station type of a [`StationType::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMED.into_iter().find(|t| t.name() == name)
    }

    /// Whether this is a road-side unit (east/north axes in CPM v1, no reference offset).
    pub fn is_rsu(self) -> bool {
        self == StationType::RoadSideUnit
    }

    /// Whether the reference position is the centre of the front of a vehicle's bounding box
    /// (EN 302 637-2 reference point): every type with a length, i.e. not RSU, pedestrian,
    /// animal, unknown or reserved.
    pub fn has_front_reference_point(self) -> bool {
        use StationType::*;
        !matches!(
            self.configured_as(),
            RoadSideUnit | Pedestrian | Animal | Unknown
        )
    }

    /// Whether the reference position may be the centre of the front of a bounding box: every
    /// type with one, and an unknown (or reserved) type, which may be a vehicle (its box
    /// centre is then anywhere from the reference point to half a length behind it).
    pub fn may_have_front_reference_point(self) -> bool {
        self.has_front_reference_point() || self.configured_as() == StationType::Unknown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_round_trips_and_reserved_codes_are_other() {
        for code in 0..=255u8 {
            let t = StationType::from_code(code);
            assert_eq!(t.code(), code);
            assert_eq!(matches!(t, StationType::Other(_)), code > 15, "{code}");
        }
        assert_eq!(StationType::from_code(14), StationType::Agricultural);
        assert_eq!(StationType::from_code(15), StationType::RoadSideUnit);
    }

    #[test]
    fn names_are_the_serde_names_of_the_named_types() {
        for t in StationType::NAMED {
            assert_eq!(serde_json::to_value(t).unwrap(), t.name());
            assert_eq!(StationType::from_name(t.name()), Some(t));
        }
        assert_eq!(StationType::from_name("passenger car"), None);
        assert_eq!(StationType::from_name("other"), None);
        assert_eq!(
            serde_json::to_string(&StationType::Other(99)).unwrap(),
            r#"{"other":99}"#
        );
    }

    #[test]
    fn reserved_codes_are_configured_and_placed_as_unknown() {
        let reserved = StationType::from_code(200);
        assert_eq!(reserved.configured_as(), StationType::Unknown);
        assert_eq!(reserved.name(), "unknown");
        assert!(!reserved.has_front_reference_point());
        assert!(reserved.may_have_front_reference_point());
    }

    #[test]
    fn rsu_has_no_front_reference_and_vehicles_do() {
        assert!(StationType::RoadSideUnit.is_rsu());
        assert!(!StationType::RoadSideUnit.has_front_reference_point());
        assert!(!StationType::RoadSideUnit.may_have_front_reference_point());
        for t in [
            StationType::PassengerCar,
            StationType::HeavyTruck,
            StationType::Agricultural,
        ] {
            assert!(t.has_front_reference_point(), "{t:?}");
        }
        assert!(!StationType::Pedestrian.has_front_reference_point());
        assert!(!StationType::Unknown.has_front_reference_point());
        assert!(StationType::Unknown.may_have_front_reference_point());
    }
}
