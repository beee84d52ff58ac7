//! A perceived object of a CPM (v1 or v2), in SI units.

use serde::{Deserialize, Serialize};

use crate::station::StationType;

/// A value with its confidence (95 % by the standards), both in the same unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// Its confidence (half-width), or `None` when unavailable.
    pub confidence: Option<f64>,
}

/// How an object's position is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectFrame {
    /// CPM v1 (TR 103 562): from the sender's reference point, x along the sender's heading and
    /// y to its left for vehicles; x east and y north for RSUs.
    SenderReferencePoint,
    /// CPM v2 (TS 103 324): the object's box centre, x east and y north of the sender's
    /// reference position, for every sender.
    EastNorthAtReference,
}

/// CPM v1 `ObjectRefPoint`: the point of the object's box its position refers to (CPM v2
/// always gives the box centre, `Mid`).
///
/// `objectRefPoint ::= INTEGER {mid(0), bottomLeft(1), midLeft(2), topLeft(3), bottomMid(4),
/// topMid(5), bottomRight(6), midRight(7), topRight(8)}`, default `mid`. The ASN.1 names the
/// codes only; what they mean on the box (which side is "top") is the frames crate's reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectRefPoint {
    /// 0: the centre of the box (the default).
    #[default]
    Mid,
    /// 1.
    BottomLeft,
    /// 2.
    MidLeft,
    /// 3.
    TopLeft,
    /// 4.
    BottomMid,
    /// 5.
    TopMid,
    /// 6.
    BottomRight,
    /// 7.
    MidRight,
    /// 8.
    TopRight,
}

impl ObjectRefPoint {
    /// Every reference point, in code order (index = code).
    pub const ALL: [ObjectRefPoint; 9] = {
        use ObjectRefPoint::*;
        [
            Mid,
            BottomLeft,
            MidLeft,
            TopLeft,
            BottomMid,
            TopMid,
            BottomRight,
            MidRight,
            TopRight,
        ]
    };

    /// The ASN.1 integer (0..8): the variants are declared in code order.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// From the ASN.1 integer (0..8); other codes give `None`.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(usize::from(code)).copied()
    }
}

/// An object's velocity, as sent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectVelocity {
    /// Components along the position's x and y axes, m/s.
    Cartesian {
        /// Along x.
        x_mps: Measured,
        /// Along y.
        y_mps: Measured,
    },
    /// Magnitude (m/s) and direction (degrees counter-clockwise from the x axis).
    Polar {
        /// Magnitude.
        speed_mps: Measured,
        /// Direction.
        direction_deg: Measured,
    },
}

/// One classification hypothesis of an object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectClass {
    /// The class, as a TS 102 894-2 station type where it maps to one.
    pub class: ClassKind,
    /// Confidence, percent.
    pub confidence_pct: Option<u8>,
}

/// Object classes, over both CPM versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassKind {
    /// A vehicle of the given type.
    Vehicle(StationType),
    /// A pedestrian or other person.
    Person,
    /// A cyclist or rider of a light VRU vehicle.
    Cyclist,
    /// A motorcyclist.
    Motorcyclist,
    /// An animal.
    Animal,
    /// A group of VRUs.
    Group,
    /// Anything else, with the sender's code.
    Other(u8),
}

/// A perceived object, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectView {
    /// objectID (v1: 0..255; v2: 0..65535), if sent.
    pub object_id: Option<u16>,
    /// Time of measurement relative to the message time, ms: CPM v1 timeOfMeasurement (relative
    /// to generationDeltaTime), CPM v2 measurementDeltaTime (relative to referenceTime, positive
    /// after it).
    pub measurement_delta_ms: i16,
    /// Which frame `x_m` / `y_m` are in.
    pub frame: ObjectFrame,
    /// Position along x, m (`None` when out of range).
    pub x_m: Option<Measured>,
    /// Position along y, m (`None` when out of range).
    pub y_m: Option<Measured>,
    /// Position along z, m.
    pub z_m: Option<Measured>,
    /// Velocity, if sent.
    pub velocity: Option<ObjectVelocity>,
    /// Yaw of the object's box, degrees counter-clockwise from the frame's x axis.
    pub yaw_deg: Option<Measured>,
    /// Length of the box along its yaw direction, m.
    pub length_m: Option<Measured>,
    /// Width of the box across its yaw direction, m.
    pub width_m: Option<Measured>,
    /// Height of the box, m.
    pub height_m: Option<Measured>,
    /// The point of the box `x_m` / `y_m` refer to.
    pub reference_point: ObjectRefPoint,
    /// Classification hypotheses.
    pub classification: Vec<ObjectClass>,
}

impl ObjectView {
    /// The class of its most confident classification hypothesis (the first of equals), if
    /// it has any.
    pub fn likeliest_class(&self) -> Option<ClassKind> {
        self.classification
            .iter()
            .enumerate()
            .max_by_key(|(i, c)| (c.confidence_pct.unwrap_or(0), std::cmp::Reverse(*i)))
            .map(|(_, c)| c.class)
    }
}
