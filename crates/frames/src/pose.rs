//! What a station reports about itself (CAM basic/high-frequency container, CPM management and
//! originating-station containers), in SI units.

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use v2xgw_its::{MessageView, StationType};

use crate::error::{finite_opt, non_negative, non_negative_opt, FramesError};
use crate::geodesy::Geodetic;

/// The horizontal position confidence ellipse (CDD `PosConfidenceEllipse`): 95 % semi-axes and
/// the orientation of the major axis "with regards to the WGS84 north" (clockwise, like a
/// heading).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PositionConfidence {
    /// Semi-major axis, metres (95 %).
    pub semi_major_m: f64,
    /// Semi-minor axis, metres (95 %).
    pub semi_minor_m: f64,
    /// Major-axis orientation, degrees clockwise from north; `None` when unavailable, in which
    /// case the ellipse is taken as the circle of radius `semi_major_m`.
    pub semi_major_orientation_deg: Option<f64>,
}

impl PositionConfidence {
    /// The ellipse from its reported parts; `None` unless both semi-axes are available.
    pub fn from_parts(
        semi_major_m: Option<f64>,
        semi_minor_m: Option<f64>,
        semi_major_orientation_deg: Option<f64>,
    ) -> Option<Self> {
        Some(PositionConfidence {
            semi_major_m: semi_major_m?,
            semi_minor_m: semi_minor_m?,
            semi_major_orientation_deg,
        })
    }

    /// Shape matrix `E` (m^2) of the ellipse scaled by `scale`, in local east/north axes:
    /// the ellipse is `{ p : p^T E^-1 p <= 1 }` and its support along `h` is `sqrt(h^T E h)`.
    ///
    /// A report whose "minor" axis is the longer one (malformed) says nothing reliable about
    /// which way the longer axis points, so it becomes the circle of the longer radius.
    pub fn shape_matrix(&self, scale: f64) -> Matrix2<f64> {
        let a = scale * self.semi_major_m.max(self.semi_minor_m);
        let b = scale * self.semi_minor_m.min(self.semi_major_m);
        let orientation_deg = self
            .semi_major_orientation_deg
            .filter(|_| self.semi_major_m >= self.semi_minor_m);
        match orientation_deg {
            None => Matrix2::identity() * (a * a),
            Some(o) => {
                let (s, c) = o.to_radians().sin_cos();
                // Major axis direction in (east, north): clockwise from north.
                let u = Vector2::new(s, c);
                let v = Vector2::new(c, -s);
                u * u.transpose() * (a * a) + v * v.transpose() * (b * b)
            }
        }
    }

    /// Checks that the semi-axes are finite and non-negative and the orientation finite.
    fn validate(&self) -> Result<(), FramesError> {
        non_negative("pose.position_confidence.semi_major_m", self.semi_major_m)?;
        non_negative("pose.position_confidence.semi_minor_m", self.semi_minor_m)?;
        finite_opt(
            "pose.position_confidence.semi_major_orientation_deg",
            self.semi_major_orientation_deg,
        )?;
        Ok(())
    }
}

/// Support function of the ellipse with shape matrix `e` along `h`: `sqrt(h^T E h)`.
pub fn ellipse_support(e: &Matrix2<f64>, h: &Vector2<f64>) -> f64 {
    (h.dot(&(e * h))).max(0.0).sqrt()
}

/// A station's pose as reported: reference position, heading, speed and size, with confidences.
///
/// The reference position of a vehicle is the ground point at the centre of the front of its
/// bounding box (EN 302 637-2, reference point of a vehicle); RSUs report the point itself.
/// `None` means the standard's "unavailable".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StationPose {
    /// Station type (RSU vs vehicle matters).
    pub station_type: StationType,
    /// Reference position (WGS84).
    pub position: Geodetic,
    /// Position confidence ellipse, if available.
    pub position_confidence: Option<PositionConfidence>,
    /// Heading, degrees clockwise from north.
    pub heading_deg: Option<f64>,
    /// Heading confidence, degrees (95 %).
    pub heading_confidence_deg: Option<f64>,
    /// Speed, m/s; negative when driving backwards.
    pub speed_mps: Option<f64>,
    /// Speed confidence, m/s (95 %).
    pub speed_confidence_mps: Option<f64>,
    /// Vehicle length, metres.
    pub length_m: Option<f64>,
    /// Vehicle width, metres.
    pub width_m: Option<f64>,
}

impl StationPose {
    /// A pose with only the type and position known; everything else unavailable.
    pub fn at(station_type: StationType, position: Geodetic) -> Self {
        Self {
            station_type,
            position,
            position_confidence: None,
            heading_deg: None,
            heading_confidence_deg: None,
            speed_mps: None,
            speed_confidence_mps: None,
            length_m: None,
            width_m: None,
        }
    }

    /// The sender's pose as its message reports it. An unavailable altitude is taken as
    /// `default_altitude_m` (the origin's: the station type's `vertical_offset_m` bounds the
    /// rest); an unavailable latitude or longitude is an error.
    pub fn from_view(view: &MessageView, default_altitude_m: f64) -> Result<Self, FramesError> {
        let p = &view.reference_position;
        let (Some(lat_deg), Some(lon_deg)) = (p.latitude_deg, p.longitude_deg) else {
            return Err(FramesError::PositionUnavailable { field: "sender" });
        };
        let position = Geodetic::new(lat_deg, lon_deg, p.altitude_m.unwrap_or(default_altitude_m))?;
        Ok(StationPose {
            station_type: view.station_type,
            position,
            position_confidence: PositionConfidence::from_parts(
                p.semi_major_m,
                p.semi_minor_m,
                p.semi_major_orientation_deg,
            ),
            heading_deg: view.heading_deg,
            heading_confidence_deg: view.heading_confidence_deg,
            speed_mps: view.speed_mps,
            speed_confidence_mps: view.speed_confidence_mps,
            length_m: view.vehicle_length_m,
            width_m: view.vehicle_width_m,
        })
    }

    /// Checks every present number: finite, and non-negative where it is a size or confidence.
    pub fn validate(&self) -> Result<(), FramesError> {
        self.position.validate("pose.position")?;
        if let Some(pc) = &self.position_confidence {
            pc.validate()?;
        }
        finite_opt("pose.heading_deg", self.heading_deg)?;
        non_negative_opt("pose.heading_confidence_deg", self.heading_confidence_deg)?;
        finite_opt("pose.speed_mps", self.speed_mps)?;
        non_negative_opt("pose.speed_confidence_mps", self.speed_confidence_mps)?;
        non_negative_opt("pose.length_m", self.length_m)?;
        non_negative_opt("pose.width_m", self.width_m)?;
        Ok(())
    }
}

/// Hard bound from an optional 95 % confidence, or the fallback; with a flag when it fell back.
pub(crate) fn bound_or(
    field: &'static str,
    confidence: Option<f64>,
    scale: f64,
    fallback: f64,
) -> Result<(f64, bool), FramesError> {
    match non_negative_opt(field, confidence)? {
        Some(c) => Ok((scale * c, false)),
        None => Ok((fallback, true)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_support_along_major_and_minor_axes() {
        // Major axis 3 m pointing north-east (45 deg), minor 1 m.
        let pc = PositionConfidence {
            semi_major_m: 3.0,
            semi_minor_m: 1.0,
            semi_major_orientation_deg: Some(45.0),
        };
        let e = pc.shape_matrix(2.0);
        let ne = Vector2::new(1.0, 1.0).normalize();
        let nw = Vector2::new(-1.0, 1.0).normalize();
        assert!((ellipse_support(&e, &ne) - 6.0).abs() < 1e-12);
        assert!((ellipse_support(&e, &nw) - 2.0).abs() < 1e-12);
        // Along east: sqrt(36/2 + 4/2).
        assert!((ellipse_support(&e, &Vector2::x()) - 20.0_f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn swapped_semi_axes_become_the_circle_of_the_longer_one() {
        // "Major" 1 m north, "minor" 4 m: the 4 m axis could point anywhere.
        let pc = PositionConfidence {
            semi_major_m: 1.0,
            semi_minor_m: 4.0,
            semi_major_orientation_deg: Some(0.0),
        };
        let e = pc.shape_matrix(1.0);
        for h in [Vector2::x(), Vector2::y(), Vector2::new(0.6, 0.8)] {
            assert!((ellipse_support(&e, &h) - 4.0).abs() < 1e-12, "{h:?}");
        }
    }

    #[test]
    fn ellipse_orientation_zero_is_north() {
        let pc = PositionConfidence {
            semi_major_m: 4.0,
            semi_minor_m: 1.0,
            semi_major_orientation_deg: Some(0.0),
        };
        let e = pc.shape_matrix(1.0);
        assert!((ellipse_support(&e, &Vector2::y()) - 4.0).abs() < 1e-12);
        assert!((ellipse_support(&e, &Vector2::x()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn nan_heading_is_an_error() {
        let mut p = StationPose::at(
            StationType::PassengerCar,
            Geodetic::new(59.17, 17.63, 0.0).unwrap(),
        );
        p.heading_deg = Some(f64::NAN);
        assert!(matches!(
            p.validate(),
            Err(FramesError::NonFinite {
                field: "pose.heading_deg",
                ..
            })
        ));
        p.heading_deg = Some(10.0);
        p.length_m = Some(-1.0);
        assert!(matches!(p.validate(), Err(FramesError::OutOfRange { .. })));
    }
}
