//! CPM TS 103 324 V2.1.1 with its open-type containers decoded by id.
//!
//! The standard wraps each container in `WrappedCpmContainer { containerId, containerData }`,
//! where containerData is an open type (`CPM-CONTAINER-ID-AND-TYPE` information object set).
//! rasn-compiler keeps open types opaque (`Any`); this module decodes and encodes them by id:
//! 1 originating vehicle, 2 originating RSU, 3 sensor information, 4 perception region,
//! 5 perceived objects. Any other id is kept as its raw bytes, not rejected.

use rasn::types::{Any, SequenceOf};

use crate::asn1::cdd_v2::{cpm_originating_station_containers as osc, cpm_pdu_descriptions as pdu};
use crate::asn1::cdd_v2::{
    cpm_perceived_object_container as poc, cpm_perception_region_container as prc,
    cpm_sensor_information_container as sic, etsi_its_cdd as cdd,
};
use crate::error::{DecodeError, EncodeError, MessageType};

/// A CPM v2 with every container decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct CpmV2 {
    /// ItsPduHeader (protocolVersion 2, messageId 14).
    pub header: cdd::ItsPduHeader,
    /// Reference time and position of the sender.
    pub management: pdu::ManagementContainer,
    /// The containers, in the order they were sent.
    pub containers: Vec<CpmContainer>,
}

/// Defines [`CpmContainer`] and its per-id dispatch from one table, so that the five known
/// containers are listed once: `Variant(Type) = containerId`.
macro_rules! cpm_containers {
    ($($(#[$doc:meta])* $variant:ident($ty:ty) = $id:ident;)*) => {
        /// One entry of `cpmContainers`, decoded according to its containerId.
        #[derive(Debug, Clone, PartialEq)]
        pub enum CpmContainer {
            $($(#[$doc])* $variant($ty),)*
            /// Any other containerId (6..16): kept as the open type's bytes.
            Unknown {
                /// containerId as sent.
                container_id: u8,
                /// containerData's contents, undecoded.
                data: Vec<u8>,
            },
        }

        impl CpmContainer {
            /// The containerId this container is sent with.
            pub fn container_id(&self) -> u8 {
                match self {
                    $(CpmContainer::$variant(_) => $id,)*
                    CpmContainer::Unknown { container_id, .. } => *container_id,
                }
            }

            /// The ASN.1 type name of the container `container_id` names.
            pub fn type_name(container_id: u8) -> &'static str {
                match container_id {
                    $($id => stringify!($variant),)*
                    _ => "unknown container",
                }
            }

            /// Decodes `data` (the open type's contents) as the container `container_id` names.
            /// `index` is the container's position in cpmContainers, for the error's field path.
            pub fn decode(container_id: u8, data: &[u8], index: usize) -> Result<Self, DecodeError> {
                let outer = || {
                    format!(
                        "payload.cpmContainers[{index}].containerData({})",
                        Self::type_name(container_id)
                    )
                };
                Ok(match container_id {
                    $($id => CpmContainer::$variant(open_type(data, outer)?),)*
                    _ => CpmContainer::Unknown { container_id, data: data.to_vec() },
                })
            }

            /// The open type's contents: the container's own UPER encoding.
            pub fn encode_data(&self) -> Result<Vec<u8>, EncodeError> {
                let encoded = match self {
                    $(CpmContainer::$variant(c) => rasn::uper::encode(c),)*
                    CpmContainer::Unknown { data, .. } => return Ok(data.clone()),
                };
                encoded.map_err(|e| EncodeError::from_rasn(MessageType::CpmV2, &e))
            }

            /// The container's JER text; an unknown container is its bytes as a JER hex string.
            pub fn to_jer(&self) -> Result<String, String> {
                match self {
                    $(CpmContainer::$variant(c) => rasn::jer::encode(c).map_err(|e| e.to_string()),)*
                    CpmContainer::Unknown { data, .. } => Ok(format!("\"{}\"", hex::encode_upper(data))),
                }
            }

            /// The container `container_id` names, from its JER text.
            pub fn from_jer(container_id: u8, jer: &str) -> Result<Self, String> {
                Ok(match container_id {
                    $($id => CpmContainer::$variant(rasn::jer::decode(jer).map_err(|e| e.to_string())?),)*
                    _ => CpmContainer::Unknown {
                        container_id,
                        data: jer
                            .strip_prefix('"')
                            .and_then(|t| t.strip_suffix('"'))
                            .and_then(|t| hex::decode(t).ok())
                            .ok_or("an unknown container's data is a hex string")?,
                    },
                })
            }
        }
    };
}

cpm_containers! {
    /// containerId 1.
    OriginatingVehicleContainer(osc::OriginatingVehicleContainer) = ID_ORIGINATING_VEHICLE;
    /// containerId 2.
    OriginatingRsuContainer(osc::OriginatingRsuContainer) = ID_ORIGINATING_RSU;
    /// containerId 3.
    SensorInformationContainer(sic::SensorInformationContainer) = ID_SENSOR_INFORMATION;
    /// containerId 4.
    PerceptionRegionContainer(prc::PerceptionRegionContainer) = ID_PERCEPTION_REGION;
    /// containerId 5.
    PerceivedObjectContainer(poc::PerceivedObjectContainer) = ID_PERCEIVED_OBJECT;
}

/// containerId of the originating vehicle container.
pub const ID_ORIGINATING_VEHICLE: u8 = 1;
/// containerId of the originating RSU container.
pub const ID_ORIGINATING_RSU: u8 = 2;
/// containerId of the sensor information container.
pub const ID_SENSOR_INFORMATION: u8 = 3;
/// containerId of the perception region container.
pub const ID_PERCEPTION_REGION: u8 = 4;
/// containerId of the perceived object container.
pub const ID_PERCEIVED_OBJECT: u8 = 5;

/// Decodes one open type's contents strictly: the container must use all of its bytes.
fn open_type<T: rasn::Decode + PartialEq + std::fmt::Debug>(
    data: &[u8],
    outer: impl Fn() -> String,
) -> Result<T, DecodeError> {
    let (value, rest) = crate::uper::decode_with_remainder::<T>(data)
        .map_err(|e| DecodeError::from_rasn(MessageType::CpmV2, &outer(), &e))?;
    if rest == 0 {
        Ok(value)
    } else {
        Err(DecodeError::Malformed {
            message: MessageType::CpmV2,
            field: outer(),
            detail: format!("{rest} byte(s) of the open type are left after the container"),
        })
    }
}

impl CpmV2 {
    /// Decodes the containers of a generated `CollectivePerceptionMessage`.
    pub fn from_generated(cpm: pdu::CollectivePerceptionMessage) -> Result<Self, DecodeError> {
        let containers = cpm
            .payload
            .cpm_containers
            .0
             .0
            .iter()
            .enumerate()
            .map(|(index, wrapped)| {
                CpmContainer::decode(
                    wrapped.container_id.0,
                    wrapped.container_data.as_bytes(),
                    index,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CpmV2 {
            header: cpm.header,
            management: cpm.payload.management_container,
            containers,
        })
    }

    /// Wraps the containers back into the generated type, ready for UPER encoding.
    pub fn to_generated(&self) -> Result<pdu::CollectivePerceptionMessage, EncodeError> {
        let wrapped: SequenceOf<pdu::WrappedCpmContainer> = self
            .containers
            .iter()
            .map(|container| {
                Ok(pdu::WrappedCpmContainer::new(
                    pdu::CpmContainerId(container.container_id()),
                    Any::new(container.encode_data()?),
                ))
            })
            .collect::<Result<_, EncodeError>>()?;
        Ok(pdu::CollectivePerceptionMessage::new(
            self.header.clone(),
            pdu::CpmPayload::new(
                self.management.clone(),
                pdu::ConstraintWrappedCpmContainers(pdu::WrappedCpmContainers(wrapped)),
            ),
        ))
    }

    /// The perceived objects of all perceived-object containers, in order.
    pub fn perceived_objects(&self) -> impl Iterator<Item = &cdd::PerceivedObject> {
        self.containers
            .iter()
            .flat_map(|container| match container {
                CpmContainer::PerceivedObjectContainer(poc) => poc.perceived_objects.0.iter(),
                _ => [].iter(),
            })
    }
}
