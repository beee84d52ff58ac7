//! CAM (EN 302 637-2 V1.4.1) -> [`MessageView`].

use super::{units, GenerationTime, GeoPosition, MessageView, StationType};
use crate::asn1::its_v2::cam_pdu_descriptions::{HighFrequencyContainer, CAM};
use crate::asn1::its_v2::its_container::ReferencePosition;
use crate::error::MessageType;

/// The SI view of an ITS-Container v2 reference position (CAM, DENM, CPM v1).
pub(super) fn position(position: &ReferencePosition) -> GeoPosition {
    let ellipse = &position.position_confidence_ellipse;
    super::geo_position(
        position.latitude.0,
        position.longitude.0,
        position.altitude.altitude_value.0,
        position.altitude.altitude_confidence as u8,
        ellipse.semi_major_confidence.0,
        ellipse.semi_minor_confidence.0,
        ellipse.semi_major_orientation.0,
    )
}

pub(super) fn view(cam: &CAM) -> MessageView {
    let parameters = &cam.cam.cam_parameters;
    let basic = &parameters.basic_container;
    let mut view = MessageView::new(
        MessageType::Cam,
        cam.header.station_id.0,
        StationType::from_code(basic.station_type.0),
        GenerationTime::DeltaMs(cam.cam.generation_delta_time.0),
        position(&basic.reference_position),
    );
    if let HighFrequencyContainer::basicVehicleContainerHighFrequency(hf) =
        &parameters.high_frequency_container
    {
        view.heading_deg = units::wgs84_angle_deg(hf.heading.heading_value.0);
        view.heading_confidence_deg = units::angle_confidence_deg(hf.heading.heading_confidence.0);
        view.speed_mps = units::speed_mps(hf.speed.speed_value.0);
        view.speed_confidence_mps = units::speed_confidence_mps(hf.speed.speed_confidence.0);
        view.vehicle_length_m = units::vehicle_length_m(hf.vehicle_length.vehicle_length_value.0);
        view.vehicle_width_m = units::vehicle_width_m(hf.vehicle_width.0);
    }
    view
}
