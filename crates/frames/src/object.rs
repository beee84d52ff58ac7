//! A perceived object (CPM v1 or v2, as the codec's view gives it) to a measurement, and what
//! both versions share: boxes of confidences, the footprint, the finished (finite)
//! measurement.

use nalgebra::Vector2;
use v2xgw_estimator::{Footprint, LengthInterval};
use v2xgw_its::{Measured, ObjectFrame, ObjectView};

use crate::config::StationBounds;
use crate::convention::{CpmConventions, MeasurementTimeSign};
use crate::error::{finite, finite_opt, non_negative_opt, FramesError};
use crate::pose::bound_or;
use crate::relative::{unknown_speed_strip, RelativePosition, VelocityBound};
use crate::sender::SenderFrame;
use crate::strip::{Fallbacks, Observation, StripAxes};
use crate::trial::{CpmCandidates, ReadAs, COURSE_MIN_SPEED_MPS};
use v2xgw_estimator::HeadingInterval;

/// The measurement in ENU of a perceived object, read with the sender's `conventions`,
/// strips along the reporting frame's axes (the sender's body axes for a CPM v1 vehicle,
/// east/north otherwise).
pub fn measure_object(
    object: &ObjectView,
    sender: &SenderFrame,
    conventions: &CpmConventions,
) -> Result<Observation, FramesError> {
    measure_object_along(object, sender, conventions, StripAxes::Sender)
}

/// The measurement in ENU of a perceived object, read with the sender's `conventions`,
/// position strips along `axes`; the frame the object's position is in
/// ([`ObjectView::frame`]) says which standard applies.
pub fn measure_object_along(
    object: &ObjectView,
    sender: &SenderFrame,
    conventions: &CpmConventions,
    axes: StripAxes,
) -> Result<Observation, FramesError> {
    let parts = match object.frame {
        ObjectFrame::SenderReferencePoint => crate::cpm_v1::parts(object, sender, conventions)?,
        ObjectFrame::EastNorthAtReference => crate::cpm_v2::parts(object, sender)?,
    };
    let time_offset_s = conventions
        .measurement_time
        .offset_s(object.measurement_delta_ms);
    parts.measurement(sender, axes, time_offset_s)
}

/// A perceived object read under every combination of a sender's candidate readings.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadObject {
    /// The smallest observation holding all of them: what the object is measured by.
    pub cover: Observation,
    /// The object under each combination, for the trial's tests; empty when the object is
    /// read one way only (one combination left, or a CPM v2 object).
    pub readings: Vec<ReadAs>,
}

/// A perceived object read under every combination of `candidates` with the measurement-time
/// sign `time`, position strips along `axes` (a CPM v2 object, which only the time sign
/// concerns, is read once).
pub fn read_object(
    object: &ObjectView,
    sender: &SenderFrame,
    candidates: &CpmCandidates,
    time: MeasurementTimeSign,
    axes: StripAxes,
) -> Result<ReadObject, FramesError> {
    let combinations = match object.frame {
        ObjectFrame::SenderReferencePoint => candidates.combinations(time),
        ObjectFrame::EastNorthAtReference => Vec::new(),
    };
    if combinations.len() <= 1 {
        let conventions = combinations.first().copied().unwrap_or(CpmConventions {
            measurement_time: time,
            ..CpmConventions::default()
        });
        return Ok(ReadObject {
            cover: measure_object_along(object, sender, &conventions, axes)?,
            readings: Vec::new(),
        });
    }
    let time_offset_s = time.offset_s(object.measurement_delta_ms);
    let mut readings = Vec::with_capacity(combinations.len());
    for conventions in combinations {
        let parts = crate::cpm_v1::parts(object, sender, &conventions)?;
        let course = parts
            .velocity
            .filter(|v| v.speed_mps.0 >= COURSE_MIN_SPEED_MPS)
            .map(|v| v.direction(sender))
            .filter(|course| !course.is_unknown());
        readings.push(ReadAs {
            conventions,
            observation: parts.measurement(sender, axes, time_offset_s)?,
            course,
        });
    }
    let mut cover = readings[0].observation.clone();
    for read in &readings[1..] {
        cover = cover.hull(&read.observation)?;
    }
    Ok(ReadObject { cover, readings })
}

/// The object's reported position (m, in its frame), the half-widths of its hard confidence
/// box (m) and whether a confidence fell back to `fallback_object_distance_m`.
pub(crate) fn object_position(
    object: &ObjectView,
    bounds: &StationBounds,
) -> Result<(Vector2<f64>, Vector2<f64>, bool), FramesError> {
    let (Some(x), Some(y)) = (object.x_m, object.y_m) else {
        return Err(FramesError::PositionUnavailable { field: "object" });
    };
    let d = Vector2::new(
        finite("object.x_m", x.value)?,
        finite("object.y_m", y.value)?,
    );
    let (half_m, fell_back) = confidence_box(
        ["object.x_m.confidence", "object.y_m.confidence"],
        [x.confidence, y.confidence],
        bounds.confidence_scale,
        bounds.fallback_object_distance_m,
    )?;
    Ok((d, half_m, fell_back))
}

/// The object's yaw in its reporting frame and the bound on its error, radians, with the yaw
/// flags set; `None` (flagged) when the yaw is unavailable.
pub(crate) fn object_yaw(
    object: &ObjectView,
    bounds: &StationBounds,
    fallbacks: &mut Fallbacks,
) -> Result<Option<(f64, f64)>, FramesError> {
    let Some(yaw_deg) = finite_opt("object.yaw_deg", object.yaw_deg.map(|m| m.value))? else {
        fallbacks.object_yaw = true;
        return Ok(None);
    };
    let (bound_deg, fell_back) = bound_or(
        "object.yaw_deg.confidence",
        object.yaw_deg.and_then(|m| m.confidence),
        bounds.confidence_scale,
        bounds.fallback_object_yaw_deg,
    )?;
    fallbacks.object_yaw_confidence = fell_back;
    Ok(Some((yaw_deg.to_radians(), bound_deg.to_radians())))
}

/// The heading of an object without a yaw: its direction of motion, or any heading.
pub(crate) fn motion_heading(
    velocity: Option<VelocityBound>,
    sender: &SenderFrame,
) -> HeadingInterval {
    velocity.map_or_else(HeadingInterval::unknown, |v| v.direction(sender))
}

/// A reported size: optional value and optional 95 % confidence (metres), with the names of
/// both inputs for errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ReportedSize {
    /// Name of the value's input field.
    pub field: &'static str,
    /// The value, metres; `None` when unavailable.
    pub value_m: Option<f64>,
    /// Name of the confidence's input field.
    pub confidence_field: &'static str,
    /// The 95 % confidence, metres; `None` when unavailable.
    pub confidence_m: Option<f64>,
}

impl ReportedSize {
    /// A view's size (`None`: unavailable) with the names of its value and confidence.
    pub fn of(field: &'static str, confidence_field: &'static str, size: Option<Measured>) -> Self {
        ReportedSize {
            field,
            value_m: size.map(|m| m.value),
            confidence_field,
            confidence_m: size.and_then(|m| m.confidence),
        }
    }

    /// The view's length of `object`.
    pub fn length_of(object: &ObjectView) -> Self {
        Self::of(
            "object.length_m",
            "object.length_m.confidence",
            object.length_m,
        )
    }

    /// The view's width of `object`.
    pub fn width_of(object: &ObjectView) -> Self {
        Self::of(
            "object.width_m",
            "object.width_m.confidence",
            object.width_m,
        )
    }
}

/// Half-widths of the hard box around a reported 2-vector from its two optional 95 %
/// confidences (`scale * confidence`, or `fallback` for a missing one), and whether any fell
/// back. `fields` name the two confidence inputs.
pub(crate) fn confidence_box(
    fields: [&'static str; 2],
    confidences: [Option<f64>; 2],
    scale: f64,
    fallback: f64,
) -> Result<(Vector2<f64>, bool), FramesError> {
    let (x, fell_back_x) = bound_or(fields[0], confidences[0], scale, fallback)?;
    let (y, fell_back_y) = bound_or(fields[1], confidences[1], scale, fallback)?;
    Ok((Vector2::new(x, y), fell_back_x || fell_back_y))
}

/// Length interval from a reported size: `value ± scale * confidence` (or
/// `± fallback_bound_m` without confidence), `[0, max_m]` without value. Returns the interval
/// and whether the value (first flag) or its confidence (second flag) fell back.
fn size_interval(
    size: ReportedSize,
    scale: f64,
    fallback_bound_m: f64,
    max_m: f64,
) -> Result<(LengthInterval, bool, bool), FramesError> {
    let Some(value_m) = non_negative_opt(size.field, size.value_m)? else {
        return Ok((
            LengthInterval {
                lo_m: 0.0,
                hi_m: max_m,
            },
            true,
            false,
        ));
    };
    let (bound_m, fell_back) = bound_or(
        size.confidence_field,
        size.confidence_m,
        scale,
        fallback_bound_m,
    )?;
    Ok((LengthInterval::around(value_m, bound_m), false, fell_back))
}

/// The object's footprint from its reported `length` and `width`, setting the object size
/// flags.
pub(crate) fn object_footprint(
    bounds: &StationBounds,
    length: ReportedSize,
    width: ReportedSize,
    fallbacks: &mut Fallbacks,
) -> Result<Footprint, FramesError> {
    let scale = bounds.confidence_scale;
    let fallback_m = bounds.fallback_object_dimension_m;
    let (length, no_length, no_length_conf) =
        size_interval(length, scale, fallback_m, bounds.max_object_length_m)?;
    let (width, no_width, no_width_conf) =
        size_interval(width, scale, fallback_m, bounds.max_object_width_m)?;
    fallbacks.object_length = no_length;
    fallbacks.object_width = no_width;
    fallbacks.object_dimension_confidence = no_length_conf || no_width_conf;
    Ok(Footprint { length, width })
}

/// Everything a perceived object's measurement is made of, before its strips are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ObjectParts {
    /// The object's position relative to the sender.
    pub position: RelativePosition,
    /// Its velocity bound, `None` when unavailable.
    pub velocity: Option<VelocityBound>,
    /// Its heading interval in ENU.
    pub heading: HeadingInterval,
    /// Its footprint.
    pub footprint: Footprint,
    /// Inputs that fell back.
    pub fallbacks: Fallbacks,
}

impl ObjectParts {
    /// The measurement: position strips along `axes`, the speed strip (`[0,
    /// max_object_speed_mps]` without velocity); an error if anything overflowed.
    pub fn measurement(
        &self,
        sender: &SenderFrame,
        axes: StripAxes,
        time_offset_s: f64,
    ) -> Result<Observation, FramesError> {
        let [s1, s2] = self.position.strips(sender, axes)?;
        let speed = match self.velocity {
            Some(v) => v.speed_strip()?,
            None => unknown_speed_strip(sender.bounds.max_object_speed_mps)?,
        };
        Observation {
            strips: [s1, s2, speed],
            heading: self.heading,
            footprint: self.footprint,
            time_offset_s,
            fallbacks: self.fallbacks,
        }
        .checked()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn size(value_m: Option<f64>, confidence_m: Option<f64>) -> ReportedSize {
        ReportedSize {
            field: "x",
            value_m,
            confidence_field: "x_confidence",
            confidence_m,
        }
    }

    #[test]
    fn missing_size_uses_zero_to_max_and_flags_it() {
        let (iv, no_value, no_conf) = size_interval(size(None, None), 2.0, 0.5, 12.0).unwrap();
        assert_eq!(
            (iv.lo_m, iv.hi_m, no_value, no_conf),
            (0.0, 12.0, true, false)
        );
        let (iv, no_value, no_conf) = size_interval(size(Some(4.0), None), 2.0, 0.5, 12.0).unwrap();
        assert_eq!(
            (iv.lo_m, iv.hi_m, no_value, no_conf),
            (3.5, 4.5, false, true)
        );
        let (iv, _, _) = size_interval(size(Some(4.0), Some(0.1)), 2.0, 0.5, 12.0).unwrap();
        assert!((iv.lo_m - 3.8).abs() < 1e-12 && (iv.hi_m - 4.2).abs() < 1e-12);
    }

    #[test]
    fn a_bad_size_confidence_names_the_confidence_field() {
        assert!(matches!(
            size_interval(size(Some(4.0), Some(-0.1)), 2.0, 0.5, 12.0),
            Err(FramesError::OutOfRange {
                field: "x_confidence",
                ..
            })
        ));
    }

    #[test]
    fn confidence_box_flags_any_fallback() {
        let (half, fell_back) = confidence_box(["a", "b"], [Some(0.5), None], 2.0, 3.0).unwrap();
        assert_eq!((half, fell_back), (Vector2::new(1.0, 3.0), true));
        let (_, fell_back) = confidence_box(["a", "b"], [Some(0.5), Some(0.1)], 2.0, 3.0).unwrap();
        assert!(!fell_back);
    }
}
