//! Captured frames (pcap/pcapng) into the pipeline, as `v2xgw replay` and the benchmarks
//! feed it: UDP datagrams to or from an input's port are that input's, GN frames on 802.11,
//! radiotap or Ethernet are taken directly with their own framing.

use v2xgw_codec::link::capture::{frame_payload, CapturedFrame, Carrier};

use super::reasons::Rejection;
use super::{Arrival, Ingested, Pipeline};

impl Pipeline {
    /// Takes one captured frame through the pipeline, its time stamp as the receive time.
    /// `None` when the frame is not the OBU's (another port, not GN); a frame whose IP/UDP
    /// layers do not parse is counted as rejected.
    pub fn ingest_frame(&mut self, frame: &CapturedFrame) -> Option<Ingested> {
        let payload = match frame_payload(frame.link_type, &frame.data, &self.input_ports) {
            Ok(Some(payload)) => payload,
            Ok(None) => return None,
            Err(e) => {
                let rejection = Rejection::from(&e);
                self.reject(rejection);
                return Some(Ingested {
                    outcome: super::accounting::Outcome::Rejected(rejection),
                    publications: Vec::new(),
                    relayed: None,
                    signature: None,
                });
            }
        };
        let (input, framing, source) = match payload.carrier {
            Carrier::Direct(framing) => (None, framing, None),
            Carrier::Udp {
                source,
                destination_port,
            } => {
                let ports = &self.input_ports;
                let index = ports
                    .iter()
                    .position(|p| *p == destination_port)
                    .or_else(|| ports.iter().position(|p| *p == source.port()))
                    .unwrap_or(0);
                (
                    Some(index),
                    self.settings.inputs[index].framing,
                    Some(source),
                )
            }
        };
        Some(self.ingest(&Arrival {
            input,
            framing,
            received_unix_ns: i128::try_from(frame.time_unix_ns).unwrap_or(i128::MAX),
            source,
            bytes: payload.bytes,
        }))
    }
}
