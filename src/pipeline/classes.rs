//! Object-class names (the keys of `[object_classes]`) of stations and perceived objects.

use v2xgw_its::{ClassKind, ObjectView, StationType};

/// The object-class name of a station type: its snake_case name (a reserved code: `unknown`).
pub fn class_of_station(station_type: StationType) -> String {
    station_type.name().to_owned()
}

/// The object-class name of a perceived object: its most confident classification
/// (`pedestrian`, `cyclist`, `motorcycle`, `animal`, a vehicle's station-type name), or
/// `unknown`.
pub fn class_of_object(o: &ObjectView) -> String {
    match o.likeliest_class() {
        Some(ClassKind::Person | ClassKind::Group) => "pedestrian".to_owned(),
        Some(ClassKind::Cyclist) => "cyclist".to_owned(),
        Some(ClassKind::Motorcyclist) => "motorcycle".to_owned(),
        Some(ClassKind::Animal) => "animal".to_owned(),
        Some(ClassKind::Vehicle(t)) => class_of_station(t),
        Some(ClassKind::Other(_)) | None => "unknown".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use v2xgw_its::{ObjectClass, ObjectFrame, ObjectRefPoint};

    fn object(classification: Vec<ObjectClass>) -> ObjectView {
        ObjectView {
            object_id: Some(7),
            measurement_delta_ms: 0,
            frame: ObjectFrame::SenderReferencePoint,
            x_m: None,
            y_m: None,
            z_m: None,
            velocity: None,
            yaw_deg: None,
            length_m: None,
            width_m: None,
            height_m: None,
            reference_point: ObjectRefPoint::Mid,
            classification,
        }
    }

    fn class(class: ClassKind, confidence_pct: Option<u8>) -> ObjectClass {
        ObjectClass {
            class,
            confidence_pct,
        }
    }

    #[test]
    fn the_most_confident_class_wins() {
        let o = object(vec![
            class(ClassKind::Cyclist, Some(40)),
            class(ClassKind::Person, Some(60)),
        ]);
        assert_eq!(class_of_object(&o), "pedestrian");
        assert_eq!(class_of_object(&object(Vec::new())), "unknown");
        let truck = object(vec![class(
            ClassKind::Vehicle(StationType::HeavyTruck),
            None,
        )]);
        assert_eq!(class_of_object(&truck), "heavy_truck");
    }

    #[test]
    fn stations_are_classed_by_their_type_and_reserved_codes_as_unknown() {
        assert_eq!(
            class_of_station(StationType::RoadSideUnit),
            "road_side_unit"
        );
        assert_eq!(class_of_station(StationType::Agricultural), "agricultural");
        assert_eq!(class_of_station(StationType::from_code(99)), "unknown");
    }
}
