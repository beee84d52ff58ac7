//! Commsignia Capture Protocol, version 1 (UDP port 7943; layout in `docs/obu-link.md` and
//! Wireshark's `c2p` dissector). All fields big-endian.
//!
//! Byte 0 is version << 4 | type; bytes 1-8 the receive time (seconds since
//! 2004-01-01T00:00:00Z, then milliseconds). DSRC RX records (34-byte header) and DSRC TX
//! records (29 bytes) are followed by the 802.11 frame; NAV records (46 bytes) carry the OBU's
//! GNSS fix and nothing else. "Unavailable" sentinels become `None`.

use super::btp::be16;
use super::error::{Layer, LinkError};
use super::geonet::position::be32;

mod field {
    use core::ops::Range;
    pub const VERSION_TYPE: usize = 0;
    pub const TIME_S: Range<usize> = 1..5;
    pub const TIME_MS: Range<usize> = 5..9;
    // DSRC RX / TX.
    pub const PRIMARY_CHANNEL: usize = 9;
    pub const SECONDARY_CHANNEL: usize = 10;
    pub const INTERFACE: usize = 11;
    pub const DATA_RATE: usize = 12;
    pub const ANTENNA: usize = 13;
    pub const LATITUDE: Range<usize> = 14..18;
    pub const LONGITUDE: Range<usize> = 18..22;
    pub const SPEED: Range<usize> = 22..24;
    pub const HEADING: Range<usize> = 24..26;
    // DSRC RX.
    pub const RSSI: Range<usize> = 26..28;
    pub const NOISE: Range<usize> = 28..30;
    pub const CBR_1: Range<usize> = 30..32;
    pub const CBR_2: Range<usize> = 32..34;
    // DSRC TX.
    pub const TX_POWER: usize = 26;
    pub const TSSI: Range<usize> = 27..29;
    // NAV.
    pub const NAV_VALID: usize = 9;
    pub const NAV_GPS_TIME: Range<usize> = 10..18;
    pub const NAV_LATITUDE: Range<usize> = 18..22;
    pub const NAV_LONGITUDE: Range<usize> = 22..26;
    pub const NAV_ALTITUDE: Range<usize> = 26..30;
    pub const NAV_HEADING: Range<usize> = 30..32;
    pub const NAV_SPEED: Range<usize> = 32..34;
    pub const NAV_SEMI_MAJOR: Range<usize> = 34..36;
    pub const NAV_SEMI_MINOR: Range<usize> = 36..38;
    pub const NAV_ORIENTATION: Range<usize> = 38..40;
    pub const NAV_ALTITUDE_ACC: Range<usize> = 40..42;
    pub const NAV_HEADING_ACC: Range<usize> = 42..44;
    pub const NAV_SPEED_ACC: Range<usize> = 44..46;
}

/// Header length of a DSRC RX record, in bytes.
pub const DSRC_RX_HEADER_LEN: usize = field::CBR_2.end;
/// Header length of a DSRC TX record, in bytes.
pub const DSRC_TX_HEADER_LEN: usize = field::TSSI.end;
/// Length of a NAV record, in bytes.
pub const NAV_LEN: usize = field::NAV_SPEED_ACC.end;
/// The C2P version this parser reads.
pub const VERSION: u8 = 1;
/// Seconds from 1970-01-01 to 2004-01-01 (the C2P time epoch), as Wireshark counts them.
pub const EPOCH_2004_UNIX_S: u64 = 1_072_915_200;

/// Record type code of DSRC RX.
pub const TYPE_DSRC_RX: u8 = 1;
/// Record type code of DSRC TX.
pub const TYPE_DSRC_TX: u8 = 2;
/// Record type code of NAV.
pub const TYPE_NAV: u8 = 3;

const LATITUDE_UNAVAILABLE: i32 = 900_000_001;
const LONGITUDE_UNAVAILABLE: i32 = 1_800_000_001;
const SPEED_UNAVAILABLE: u16 = 16_383;
const HEADING_UNAVAILABLE: u16 = 3601;
const POWER_UNAVAILABLE: i8 = 127;
const CBR_UNAVAILABLE: u16 = 1001;
const ALTITUDE_UNAVAILABLE: i32 = 800_001;
const SEMI_AXIS_UNAVAILABLE: u16 = 4095;
const ALTITUDE_ACC_UNAVAILABLE: u16 = 65_535;
const HEADING_SPEED_ACC_UNAVAILABLE: u16 = 127;

buffer_view! {
    /// A read/write view of a C2P record.
    Packet, Layer::C2p, announced_after = 1
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// Version (high nibble of byte 0).
    pub fn version(&self) -> u8 {
        self.buffer.as_ref()[field::VERSION_TYPE] >> 4
    }

    /// Record type (low nibble of byte 0).
    pub fn record_type(&self) -> u8 {
        self.buffer.as_ref()[field::VERSION_TYPE] & 0x0f
    }

    /// Header length of this record type, in bytes (9 for record types this parser does not
    /// read).
    pub fn header_len(&self) -> usize {
        match self.record_type() {
            TYPE_DSRC_RX => DSRC_RX_HEADER_LEN,
            TYPE_DSRC_TX => DSRC_TX_HEADER_LEN,
            TYPE_NAV => NAV_LEN,
            _ => field::TIME_MS.end,
        }
    }

    /// Receive (or send) time: seconds since 2004-01-01T00:00:00Z.
    pub fn time_s(&self) -> u32 {
        be32(&self.buffer.as_ref()[field::TIME_S])
    }

    /// Receive time: the milliseconds part.
    pub fn time_ms(&self) -> u32 {
        be32(&self.buffer.as_ref()[field::TIME_MS])
    }

    /// Byte `index` as a u8 (the caller's field constant is inside the checked header).
    fn u8_at(&self, index: usize) -> u8 {
        self.buffer.as_ref()[index]
    }

    fn i32_at(&self, range: core::ops::Range<usize>) -> i32 {
        be32(&self.buffer.as_ref()[range]) as i32
    }

    fn u16_at(&self, range: core::ops::Range<usize>) -> u16 {
        be16(&self.buffer.as_ref()[range])
    }

    /// The bytes after the header (the 802.11 frame of DSRC records).
    pub fn payload(&self) -> &[u8] {
        &self.buffer.as_ref()[self.header_len()..]
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Sets version and record type.
    pub fn set_version_type(&mut self, version: u8, record_type: u8) {
        self.buffer.as_mut()[field::VERSION_TYPE] = (version << 4) | (record_type & 0x0f);
    }

    /// Sets the time (seconds since 2004, milliseconds).
    pub fn set_time(&mut self, seconds: u32, milliseconds: u32) {
        self.buffer.as_mut()[field::TIME_S].copy_from_slice(&seconds.to_be_bytes());
        self.buffer.as_mut()[field::TIME_MS].copy_from_slice(&milliseconds.to_be_bytes());
    }

    fn set_u8(&mut self, index: usize, value: u8) {
        self.buffer.as_mut()[index] = value;
    }

    fn set_bytes(&mut self, range: core::ops::Range<usize>, value: &[u8]) {
        self.buffer.as_mut()[range].copy_from_slice(value);
    }
}

/// The time stamp of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Time {
    /// Seconds since 2004-01-01T00:00:00Z.
    pub seconds_since_2004: u32,
    /// Milliseconds within the second.
    pub milliseconds: u32,
}

impl Time {
    /// The time as Unix milliseconds (Wireshark's reading: 2004 epoch + 1 072 915 200 s).
    pub fn unix_ms(&self) -> u64 {
        (u64::from(self.seconds_since_2004) + EPOCH_2004_UNIX_S) * 1000
            + u64::from(self.milliseconds)
    }
}

/// The radio fields shared by DSRC RX and TX records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Radio {
    /// Primary channel number (`None`: unavailable, 0).
    pub primary_channel: Option<u8>,
    /// Secondary channel number (`None`: unavailable, 0).
    pub secondary_channel: Option<u8>,
    /// Interface used.
    pub interface: u8,
    /// Data rate, kbit/s (wire: 500 kbit/s units; `None`: unavailable, 0).
    pub data_rate_kbps: Option<u32>,
    /// Antenna used.
    pub antenna: u8,
}

/// The OBU's own position fix as a DSRC record carries it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fix {
    /// Latitude, degrees (wire 1e-7 deg; unavailable 900000001).
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees (wire 1e-7 deg; unavailable 1800000001).
    pub longitude_deg: Option<f64>,
    /// Speed, m/s (wire 0.01 m/s; unavailable 16383).
    pub speed_mps: Option<f64>,
    /// Heading, degrees clockwise from north (wire 0.1 deg; unavailable 3601).
    pub heading_deg: Option<f64>,
}

/// The OBU's GNSS fix of a NAV record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NavFix {
    /// The fix is valid.
    pub valid: bool,
    /// GNSS time, Unix milliseconds (`None`: unavailable, 0).
    pub gps_time_unix_ms: Option<u64>,
    /// Latitude, degrees.
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees.
    pub longitude_deg: Option<f64>,
    /// Altitude, metres (wire 0.01 m; unavailable 800001).
    pub altitude_m: Option<f64>,
    /// Heading, degrees clockwise from north.
    pub heading_deg: Option<f64>,
    /// Speed, m/s.
    pub speed_mps: Option<f64>,
    /// Position confidence ellipse semi-major axis, metres (wire 0.01 m; unavailable 4095).
    pub semi_major_m: Option<f64>,
    /// Semi-minor axis, metres.
    pub semi_minor_m: Option<f64>,
    /// Orientation of the semi-major axis, degrees from north (wire 0.1 deg).
    pub semi_major_orientation_deg: Option<f64>,
    /// Altitude accuracy, metres (wire 0.01 m; unavailable 65535).
    pub altitude_accuracy_m: Option<f64>,
    /// Heading accuracy, degrees (wire 0.1 deg; unavailable 127).
    pub heading_accuracy_deg: Option<f64>,
    /// Speed accuracy, m/s (wire 0.01 m/s; unavailable 127).
    pub speed_accuracy_mps: Option<f64>,
}

/// A parsed C2P record header.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "record", rename_all = "snake_case")]
pub enum Repr {
    /// A frame the OBU received.
    DsrcRx {
        /// Receive time.
        time: Time,
        /// Radio parameters.
        radio: Radio,
        /// The OBU's own fix at reception.
        fix: Fix,
        /// RSSI per antenna, dBm (unavailable 127).
        rssi_dbm: [Option<i8>; 2],
        /// Noise per antenna, dBm (unavailable 127).
        noise_dbm: [Option<i8>; 2],
        /// Channel busy ratio per antenna, percent (wire 0.1 %; unavailable 1001).
        cbr_percent: [Option<f64>; 2],
    },
    /// A frame the OBU sent.
    DsrcTx {
        /// Send time.
        time: Time,
        /// Radio parameters.
        radio: Radio,
        /// The OBU's own fix at sending.
        fix: Fix,
        /// TX power byte, raw (Wireshark shows it without a unit).
        tx_power_raw: u8,
        /// TSSI per antenna, raw.
        tssi_raw: [u8; 2],
    },
    /// The OBU's GNSS fix (an ego-pose source).
    Nav {
        /// Record time.
        time: Time,
        /// The fix.
        nav: NavFix,
    },
}

impl Repr {
    /// Reads a checked record. Version 0 (legacy byte values 0x01 / 0x02) is
    /// [`LinkError::BadVersion`]; record types other than DSRC RX / TX and NAV are
    /// [`LinkError::UnknownNextHeader`].
    pub fn parse<T: AsRef<[u8]>>(packet: &Packet<T>) -> Result<Repr, LinkError> {
        if packet.version() != VERSION {
            return Err(LinkError::BadVersion {
                layer: Layer::C2p,
                offset: field::VERSION_TYPE,
                found: packet.version(),
                expected: VERSION,
            });
        }
        let time = Time {
            seconds_since_2004: packet.time_s(),
            milliseconds: packet.time_ms(),
        };
        let radio = || Radio {
            primary_channel: nonzero(packet.u8_at(field::PRIMARY_CHANNEL)),
            secondary_channel: nonzero(packet.u8_at(field::SECONDARY_CHANNEL)),
            interface: packet.u8_at(field::INTERFACE),
            data_rate_kbps: nonzero(packet.u8_at(field::DATA_RATE)).map(|r| u32::from(r) * 500),
            antenna: packet.u8_at(field::ANTENNA),
        };
        let fix = || Fix {
            latitude_deg: degrees(packet.i32_at(field::LATITUDE), LATITUDE_UNAVAILABLE),
            longitude_deg: degrees(packet.i32_at(field::LONGITUDE), LONGITUDE_UNAVAILABLE),
            speed_mps: scaled(packet.u16_at(field::SPEED), SPEED_UNAVAILABLE, 100.0),
            heading_deg: scaled(packet.u16_at(field::HEADING), HEADING_UNAVAILABLE, 10.0),
        };
        let power = |index: usize| {
            let value = packet.u8_at(index) as i8;
            (value != POWER_UNAVAILABLE).then_some(value)
        };
        match packet.record_type() {
            TYPE_DSRC_RX => Ok(Repr::DsrcRx {
                time,
                radio: radio(),
                fix: fix(),
                rssi_dbm: [power(field::RSSI.start), power(field::RSSI.start + 1)],
                noise_dbm: [power(field::NOISE.start), power(field::NOISE.start + 1)],
                cbr_percent: [
                    scaled(packet.u16_at(field::CBR_1), CBR_UNAVAILABLE, 10.0),
                    scaled(packet.u16_at(field::CBR_2), CBR_UNAVAILABLE, 10.0),
                ],
            }),
            TYPE_DSRC_TX => Ok(Repr::DsrcTx {
                time,
                radio: radio(),
                fix: fix(),
                tx_power_raw: packet.u8_at(field::TX_POWER),
                tssi_raw: [
                    packet.u8_at(field::TSSI.start),
                    packet.u8_at(field::TSSI.start + 1),
                ],
            }),
            TYPE_NAV => {
                let gps = u64::from_be_bytes(
                    packet.buffer.as_ref()[field::NAV_GPS_TIME]
                        .try_into()
                        .unwrap_or([0; 8]),
                );
                let semi = |range| scaled(packet.u16_at(range), SEMI_AXIS_UNAVAILABLE, 100.0);
                let altitude = packet.i32_at(field::NAV_ALTITUDE);
                Ok(Repr::Nav {
                    time,
                    nav: NavFix {
                        valid: packet.u8_at(field::NAV_VALID) != 0,
                        gps_time_unix_ms: (gps != 0).then_some(gps),
                        latitude_deg: degrees(
                            packet.i32_at(field::NAV_LATITUDE),
                            LATITUDE_UNAVAILABLE,
                        ),
                        longitude_deg: degrees(
                            packet.i32_at(field::NAV_LONGITUDE),
                            LONGITUDE_UNAVAILABLE,
                        ),
                        altitude_m: (altitude != ALTITUDE_UNAVAILABLE)
                            .then(|| f64::from(altitude) / 100.0),
                        heading_deg: scaled(
                            packet.u16_at(field::NAV_HEADING),
                            HEADING_UNAVAILABLE,
                            10.0,
                        ),
                        speed_mps: scaled(
                            packet.u16_at(field::NAV_SPEED),
                            SPEED_UNAVAILABLE,
                            100.0,
                        ),
                        semi_major_m: semi(field::NAV_SEMI_MAJOR),
                        semi_minor_m: semi(field::NAV_SEMI_MINOR),
                        semi_major_orientation_deg: scaled(
                            packet.u16_at(field::NAV_ORIENTATION),
                            HEADING_UNAVAILABLE,
                            10.0,
                        ),
                        altitude_accuracy_m: scaled(
                            packet.u16_at(field::NAV_ALTITUDE_ACC),
                            ALTITUDE_ACC_UNAVAILABLE,
                            100.0,
                        ),
                        heading_accuracy_deg: scaled(
                            packet.u16_at(field::NAV_HEADING_ACC),
                            HEADING_SPEED_ACC_UNAVAILABLE,
                            10.0,
                        ),
                        speed_accuracy_mps: scaled(
                            packet.u16_at(field::NAV_SPEED_ACC),
                            HEADING_SPEED_ACC_UNAVAILABLE,
                            100.0,
                        ),
                    },
                })
            }
            value => Err(LinkError::UnknownNextHeader {
                layer: Layer::C2p,
                offset: field::VERSION_TYPE,
                value,
            }),
        }
    }

    /// The record's time.
    pub fn time(&self) -> Time {
        match *self {
            Repr::DsrcRx { time, .. } | Repr::DsrcTx { time, .. } | Repr::Nav { time, .. } => time,
        }
    }

    /// Length of the record header, in bytes.
    pub fn buffer_len(&self) -> usize {
        match self {
            Repr::DsrcRx { .. } => DSRC_RX_HEADER_LEN,
            Repr::DsrcTx { .. } => DSRC_TX_HEADER_LEN,
            Repr::Nav { .. } => NAV_LEN,
        }
    }

    /// Writes the record header into a packet of at least [`Repr::buffer_len`] bytes;
    /// `None` values become their "unavailable" sentinels.
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, packet: &mut Packet<T>) {
        let time = self.time();
        let record_type = match self {
            Repr::DsrcRx { .. } => TYPE_DSRC_RX,
            Repr::DsrcTx { .. } => TYPE_DSRC_TX,
            Repr::Nav { .. } => TYPE_NAV,
        };
        packet.set_version_type(VERSION, record_type);
        packet.set_time(time.seconds_since_2004, time.milliseconds);
        match self {
            Repr::DsrcRx {
                radio,
                fix,
                rssi_dbm,
                noise_dbm,
                cbr_percent,
                ..
            } => {
                emit_radio_fix(packet, radio, fix);
                for (i, v) in rssi_dbm.iter().enumerate() {
                    packet.set_u8(field::RSSI.start + i, v.unwrap_or(POWER_UNAVAILABLE) as u8);
                }
                for (i, v) in noise_dbm.iter().enumerate() {
                    packet.set_u8(field::NOISE.start + i, v.unwrap_or(POWER_UNAVAILABLE) as u8);
                }
                let cbr = |v: Option<f64>| unscaled(v, CBR_UNAVAILABLE, 10.0).to_be_bytes();
                packet.set_bytes(field::CBR_1, &cbr(cbr_percent[0]));
                packet.set_bytes(field::CBR_2, &cbr(cbr_percent[1]));
            }
            Repr::DsrcTx {
                radio,
                fix,
                tx_power_raw,
                tssi_raw,
                ..
            } => {
                emit_radio_fix(packet, radio, fix);
                packet.set_u8(field::TX_POWER, *tx_power_raw);
                packet.set_bytes(field::TSSI, tssi_raw);
            }
            Repr::Nav { nav, .. } => {
                packet.set_u8(field::NAV_VALID, u8::from(nav.valid));
                packet.set_bytes(
                    field::NAV_GPS_TIME,
                    &nav.gps_time_unix_ms.unwrap_or(0).to_be_bytes(),
                );
                let lat = undegrees(nav.latitude_deg, LATITUDE_UNAVAILABLE);
                let lon = undegrees(nav.longitude_deg, LONGITUDE_UNAVAILABLE);
                packet.set_bytes(field::NAV_LATITUDE, &lat.to_be_bytes());
                packet.set_bytes(field::NAV_LONGITUDE, &lon.to_be_bytes());
                let altitude = nav
                    .altitude_m
                    .map_or(ALTITUDE_UNAVAILABLE, |m| (m * 100.0).round() as i32);
                packet.set_bytes(field::NAV_ALTITUDE, &altitude.to_be_bytes());
                let u16s = [
                    (
                        field::NAV_HEADING,
                        unscaled(nav.heading_deg, HEADING_UNAVAILABLE, 10.0),
                    ),
                    (
                        field::NAV_SPEED,
                        unscaled(nav.speed_mps, SPEED_UNAVAILABLE, 100.0),
                    ),
                    (
                        field::NAV_SEMI_MAJOR,
                        unscaled(nav.semi_major_m, SEMI_AXIS_UNAVAILABLE, 100.0),
                    ),
                    (
                        field::NAV_SEMI_MINOR,
                        unscaled(nav.semi_minor_m, SEMI_AXIS_UNAVAILABLE, 100.0),
                    ),
                    (
                        field::NAV_ORIENTATION,
                        unscaled(nav.semi_major_orientation_deg, HEADING_UNAVAILABLE, 10.0),
                    ),
                    (
                        field::NAV_ALTITUDE_ACC,
                        unscaled(nav.altitude_accuracy_m, ALTITUDE_ACC_UNAVAILABLE, 100.0),
                    ),
                    (
                        field::NAV_HEADING_ACC,
                        unscaled(
                            nav.heading_accuracy_deg,
                            HEADING_SPEED_ACC_UNAVAILABLE,
                            10.0,
                        ),
                    ),
                    (
                        field::NAV_SPEED_ACC,
                        unscaled(nav.speed_accuracy_mps, HEADING_SPEED_ACC_UNAVAILABLE, 100.0),
                    ),
                ];
                for (range, value) in u16s {
                    packet.set_bytes(range, &value.to_be_bytes());
                }
            }
        }
    }
}

fn emit_radio_fix<T: AsRef<[u8]> + AsMut<[u8]>>(packet: &mut Packet<T>, radio: &Radio, fix: &Fix) {
    packet.set_u8(field::PRIMARY_CHANNEL, radio.primary_channel.unwrap_or(0));
    packet.set_u8(
        field::SECONDARY_CHANNEL,
        radio.secondary_channel.unwrap_or(0),
    );
    packet.set_u8(field::INTERFACE, radio.interface);
    let rate = radio
        .data_rate_kbps
        .map_or(0, |kbps| (kbps / 500).min(255) as u8);
    packet.set_u8(field::DATA_RATE, rate);
    packet.set_u8(field::ANTENNA, radio.antenna);
    let lat = undegrees(fix.latitude_deg, LATITUDE_UNAVAILABLE);
    let lon = undegrees(fix.longitude_deg, LONGITUDE_UNAVAILABLE);
    packet.set_bytes(field::LATITUDE, &lat.to_be_bytes());
    packet.set_bytes(field::LONGITUDE, &lon.to_be_bytes());
    let speed = unscaled(fix.speed_mps, SPEED_UNAVAILABLE, 100.0);
    let heading = unscaled(fix.heading_deg, HEADING_UNAVAILABLE, 10.0);
    packet.set_bytes(field::SPEED, &speed.to_be_bytes());
    packet.set_bytes(field::HEADING, &heading.to_be_bytes());
}

fn nonzero(value: u8) -> Option<u8> {
    (value != 0).then_some(value)
}

/// 1e-7 degree units to degrees, `None` for the sentinel.
fn degrees(value: i32, unavailable: i32) -> Option<f64> {
    (value != unavailable).then(|| f64::from(value) / 1e7)
}

fn undegrees(value: Option<f64>, unavailable: i32) -> i32 {
    value.map_or(unavailable, |deg| (deg * 1e7).round() as i32)
}

/// `value / units_per_si` (e.g. 100 for a 0.01 resolution), `None` for the sentinel.
fn scaled(value: u16, unavailable: u16, units_per_si: f64) -> Option<f64> {
    (value != unavailable).then(|| f64::from(value) / units_per_si)
}

fn unscaled(value: Option<f64>, unavailable: u16, units_per_si: f64) -> u16 {
    value.map_or(unavailable, |v| {
        (v * units_per_si).round().clamp(0.0, 65535.0) as u16
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A DSRC RX header as a Commsignia OBU writes it, made by hand from the layout (no C2P
    /// capture is public): 2025-01-01T00:00:00.250Z, channel 180, 6 Mbit/s, antenna 1, fix at
    /// 59.17 N 17.63 E, 13.89 m/s, heading 90.0, RSSI -70/unavailable, noise -95/-96,
    /// CBR 12.5 % / unavailable, then the 802.11 frame control.
    static RX_BYTES: [u8; 35] = [
        0x11, 0x27, 0x81, 0x22, 0x80, 0x00, 0x00, 0x00, 0xfa, 0xb4, 0x00, 0x00, 0x0c, 0x01, 0x23,
        0x44, 0xa0, 0x20, 0x0a, 0x82, 0x1f, 0xe0, 0x05, 0x6d, 0x03, 0x84, 0xba, 0x7f, 0xa1, 0xa0,
        0x00, 0x7d, 0x03, 0xe9, 0x88,
    ];

    fn rx() -> Repr {
        Repr::DsrcRx {
            time: Time {
                seconds_since_2004: 0x2781_2280,
                milliseconds: 250,
            },
            radio: Radio {
                primary_channel: Some(180),
                secondary_channel: None,
                interface: 0,
                data_rate_kbps: Some(6000),
                antenna: 1,
            },
            fix: Fix {
                latitude_deg: Some(59.17),
                longitude_deg: Some(17.63),
                speed_mps: Some(13.89),
                heading_deg: Some(90.0),
            },
            rssi_dbm: [Some(-70), None],
            noise_dbm: [Some(-95), Some(-96)],
            cbr_percent: [Some(12.5), None],
        }
    }

    #[test]
    fn deconstruct() {
        let packet = Packet::new_checked(&RX_BYTES[..]).unwrap();
        assert_eq!((packet.version(), packet.record_type()), (1, 1));
        assert_eq!(packet.header_len(), 34);
        assert_eq!(packet.time_ms(), 250);
        assert_eq!(packet.payload(), &[0x88]);
    }

    #[test]
    fn construct() {
        let mut bytes = [0u8; 35];
        let mut packet = Packet::new_unchecked(&mut bytes[..]);
        packet.set_version_type(1, 1);
        packet.set_time(0x2781_2280, 250);
        rx().emit(&mut packet);
        bytes[34] = 0x88;
        assert_eq!(bytes, RX_BYTES);
    }

    #[test]
    fn parse() {
        let repr = Repr::parse(&Packet::new_checked(&RX_BYTES[..]).unwrap()).unwrap();
        assert_eq!(repr, rx());
        // 2004 epoch + 0x271d9b80 s = 2025-01-01T00:00:00Z.
        assert_eq!(repr.time().unix_ms(), 1_735_689_600_250);
    }

    #[test]
    fn emit() {
        let mut bytes = [0u8; 34];
        rx().emit(&mut Packet::new_unchecked(&mut bytes[..]));
        assert_eq!(bytes, RX_BYTES[..34]);
    }

    #[test]
    fn nav_and_tx_round_trip() {
        let nav = Repr::Nav {
            time: Time {
                seconds_since_2004: 1,
                milliseconds: 2,
            },
            nav: NavFix {
                valid: true,
                gps_time_unix_ms: Some(1_735_689_600_000),
                latitude_deg: Some(59.17),
                longitude_deg: None,
                altitude_m: Some(12.34),
                heading_deg: None,
                speed_mps: Some(0.5),
                semi_major_m: Some(1.5),
                semi_minor_m: None,
                semi_major_orientation_deg: Some(10.0),
                altitude_accuracy_m: None,
                heading_accuracy_deg: Some(2.0),
                speed_accuracy_mps: None,
            },
        };
        let tx = Repr::DsrcTx {
            time: Time {
                seconds_since_2004: 3,
                milliseconds: 4,
            },
            radio: Radio {
                primary_channel: Some(172),
                secondary_channel: Some(174),
                interface: 1,
                data_rate_kbps: None,
                antenna: 2,
            },
            fix: Fix {
                latitude_deg: None,
                longitude_deg: None,
                speed_mps: None,
                heading_deg: None,
            },
            tx_power_raw: 20,
            tssi_raw: [1, 2],
        };
        for repr in [nav, tx] {
            let mut bytes = vec![0u8; repr.buffer_len()];
            repr.emit(&mut Packet::new_unchecked(&mut bytes[..]));
            let parsed = Repr::parse(&Packet::new_checked(&bytes[..]).unwrap()).unwrap();
            let mut again = vec![0u8; bytes.len()];
            parsed.emit(&mut Packet::new_unchecked(&mut again[..]));
            assert_eq!(again, bytes);
        }
    }

    #[test]
    fn legacy_version_0_and_can_records_are_typed_errors() {
        let mut bytes = RX_BYTES;
        bytes[0] = 0x01;
        let err = Repr::parse(&Packet::new_checked(&bytes[..]).unwrap()).unwrap_err();
        assert_eq!(
            (err.layer(), err.kind(), err.offset()),
            (Layer::C2p, "bad_version", 0)
        );
        bytes[0] = 0x14;
        let err = Repr::parse(&Packet::new_checked(&bytes[..]).unwrap()).unwrap_err();
        assert_eq!(err.kind(), "unknown_next_header");
        let err = Packet::new_checked(&RX_BYTES[..20]).unwrap_err();
        assert_eq!((err.kind(), err.offset()), ("truncated", 0));
    }
}
