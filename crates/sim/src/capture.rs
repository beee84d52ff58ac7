//! The capture: C2P records (DSRC RX/TX around 802.11 + LLC/SNAP + GN SHB + BTP-B + PDU, and
//! NAV) carried in Ethernet/IPv4/UDP to port 7943 in a pcap.

use std::io::Write;

use anyhow::Context;
use v2xgw_codec::link::build::{btp_b, build, qos_broadcast, shb};
use v2xgw_codec::link::c2p::{self, Fix, NavFix, Radio, Time, EPOCH_2004_UNIX_S};
use v2xgw_codec::link::capture::{udp_frame, write_pcap, C2P_UDP_PORT, LINKTYPE_ETHERNET};
use v2xgw_codec::link::ethernet::MacAddress;
use v2xgw_codec::link::geonet::position::{GnAddress, LongPositionVector};
use v2xgw_codec::link::Layers;
use v2xgw_frames::StationType;

use super::report::{SelfReport, ALTITUDE, ANGLE_CONFIDENCE, SEMI_AXIS, SPEED_CONFIDENCE};
use super::truth::Record;

/// The link-layer address of a station: `02:00` then its StationID (locally administered).
pub fn mac_address(station_id: u32) -> MacAddress {
    let id = station_id.to_be_bytes();
    MacAddress([0x02, 0x00, id[0], id[1], id[2], id[3]])
}

/// A C2P time stamp of Unix milliseconds (the codec reads it as seconds since 2004 on the
/// Unix clock, as Wireshark does).
pub fn c2p_time(unix_ms: u64) -> anyhow::Result<Time> {
    let seconds = (unix_ms / 1000)
        .checked_sub(EPOCH_2004_UNIX_S)
        .context("a time before 2004")?;
    Ok(Time {
        seconds_since_2004: u32::try_from(seconds)?,
        milliseconds: (unix_ms % 1000) as u32,
    })
}

/// The OBU's own fix as a DSRC record carries it: the ego's self report, or nothing.
fn fix(ego: Option<&SelfReport>) -> Fix {
    Fix {
        latitude_deg: ego.map(SelfReport::latitude_deg),
        longitude_deg: ego.map(SelfReport::longitude_deg),
        speed_mps: ego.and_then(SelfReport::speed_mps),
        heading_deg: ego.and_then(SelfReport::heading_deg),
    }
}

/// The radio of the simulated OBU: ITS-G5 control channel 180 (5.900 GHz), 6 Mbit/s.
const RADIO: Radio = Radio {
    primary_channel: Some(180),
    secondary_channel: None,
    interface: 0,
    data_rate_kbps: Some(6000),
    antenna: 1,
};

/// What the C2P record and the link-layer headers around one message's PDU carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope<'a> {
    /// DSRC RX or TX.
    pub record: Record,
    /// Capture time, Unix ms.
    pub capture_unix_ms: u64,
    /// Sender's StationID (its 802.11 address carries it too).
    pub station_id: u32,
    /// Sender's station type (GN address).
    pub station_type: StationType,
    /// Generation time as TimestampIts, ms (the GN timestamp is it mod 2^32).
    pub timestamp_its_ms: u64,
    /// The sender's self report (GN position vector).
    pub sender: &'a SelfReport,
    /// The ego's self report (the C2P fix), if there is an ego.
    pub ego: Option<&'a SelfReport>,
    /// Received signal strength at the ego's OBU, dBm (RX only).
    pub rssi_dbm: i8,
    /// 802.11 sequence number of the sender.
    pub sequence_number: u16,
    /// BTP-B destination port (2001 CAM, 2009 CPM).
    pub btp_port: u16,
}

/// One Ethernet frame of the capture carrying a message's C2P record.
pub fn message_frame(envelope: &Envelope<'_>, pdu: &[u8]) -> anyhow::Result<Vec<u8>> {
    let time = c2p_time(envelope.capture_unix_ms)?;
    let c2p_record = match envelope.record {
        Record::DsrcRx => c2p::Repr::DsrcRx {
            time,
            radio: RADIO,
            fix: fix(envelope.ego),
            rssi_dbm: [Some(envelope.rssi_dbm), None],
            noise_dbm: [Some(-95), None],
            cbr_percent: [Some(15.0), None],
        },
        Record::DsrcTx => c2p::Repr::DsrcTx {
            time,
            radio: RADIO,
            fix: fix(envelope.ego),
            tx_power_raw: 20,
            tssi_raw: [0, 0],
        },
    };
    let mac = mac_address(envelope.station_id);
    let sender = envelope.sender;
    let source = LongPositionVector {
        address: GnAddress {
            manual: false,
            station_type: envelope.station_type.code(),
            reserved: 0,
            mid: mac,
        },
        timestamp_ms: (envelope.timestamp_its_ms % (1u64 << 32)) as u32,
        latitude_deg: sender.latitude_deg(),
        longitude_deg: sender.longitude_deg(),
        position_accurate: true,
        speed_mps: sender.speed_mps().unwrap_or(0.0),
        heading_deg: sender.heading_deg().unwrap_or(0.0),
    };
    let layers = Layers {
        c2p: Some(c2p_record),
        ieee80211: Some(qos_broadcast(mac, envelope.sequence_number, false)),
        geonet: Some(shb(source)),
        btp: Some(btp_b(envelope.btp_port)),
        ..Layers::default()
    };
    let datagram = build(&layers, pdu)?;
    Ok(udp_frame(&datagram, C2P_UDP_PORT))
}

/// One Ethernet frame carrying a C2P NAV record of the ego's fix at `unix_ms`.
pub fn nav_frame(unix_ms: u64, ego: &SelfReport) -> anyhow::Result<Vec<u8>> {
    let nav = c2p::Repr::Nav {
        time: c2p_time(unix_ms)?,
        nav: NavFix {
            valid: true,
            gps_time_unix_ms: Some(unix_ms),
            latitude_deg: Some(ego.latitude_deg()),
            longitude_deg: Some(ego.longitude_deg()),
            altitude_m: Some(ALTITUDE.decode(i64::from(ego.altitude))),
            heading_deg: ego.heading_deg(),
            speed_mps: ego.speed_mps(),
            semi_major_m: Some(SEMI_AXIS.decode(i64::from(ego.semi_major))),
            semi_minor_m: Some(SEMI_AXIS.decode(i64::from(ego.semi_minor))),
            semi_major_orientation_deg: Some(f64::from(ego.semi_major_orientation) / 10.0),
            // The CAM's altitude confidence, alt-001-00.
            altitude_accuracy_m: Some(1.0),
            heading_accuracy_deg: ego.heading.map(|h| ANGLE_CONFIDENCE.decode(h.confidence)),
            speed_accuracy_mps: ego.speed.map(|s| SPEED_CONFIDENCE.decode(s.confidence)),
        },
    };
    let mut bytes = vec![0u8; nav.buffer_len()];
    nav.emit(&mut c2p::Packet::new_unchecked(&mut bytes[..]));
    Ok(udp_frame(&bytes, C2P_UDP_PORT))
}

/// Writes `frames` (capture time in Unix ns, Ethernet frame) as a pcap.
pub fn write_capture<W: Write>(writer: W, frames: &[(u128, Vec<u8>)]) -> anyhow::Result<W> {
    write_pcap(writer, LINKTYPE_ETHERNET, frames).context("writing the pcap")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c2p_time_counts_unix_seconds_from_2004() {
        // 2026-06-15T10:00:00.250Z.
        let t = c2p_time(1_781_517_600_250).unwrap();
        assert_eq!(t.seconds_since_2004, 1_781_517_600 - 1_072_915_200);
        assert_eq!(t.milliseconds, 250);
        assert_eq!(t.unix_ms(), 1_781_517_600_250);
        assert!(c2p_time(1_000).is_err());
    }

    #[test]
    fn mac_addresses_carry_the_station_id() {
        assert_eq!(mac_address(2001).0, [0x02, 0x00, 0x00, 0x00, 0x07, 0xd1]);
    }
}
