//! Where every datagram ended: decoded (per message type), rejected (per reason: malformed at
//! some layer) or dropped (per reason: valid, but not used). The three add up to the datagrams
//! in, always; objects inside CPMs are counted the same way.

use std::collections::BTreeMap;

use serde::Serialize;

use super::reasons::{Decoded, DropReason, Rejection};

/// How one datagram ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Decoded and used.
    Decoded(Decoded),
    /// Malformed or not decodable at some layer.
    Rejected(Rejection),
    /// Well-formed but not used.
    Dropped(DropReason),
}

impl Outcome {
    /// The counter label of the outcome (`cam`, `gn_basic/truncated`, `stale`, ...).
    pub fn label(&self) -> String {
        match self {
            Outcome::Decoded(kind) => kind.as_str().to_owned(),
            Outcome::Rejected(rejection) => rejection.label(),
            Outcome::Dropped(reason) => reason.label().into_owned(),
        }
    }
}

/// Counts per outcome, and per object of perception messages.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct Accounting {
    /// Datagrams that arrived.
    pub datagrams_in: u64,
    /// Decoded datagrams per message type.
    pub decoded: BTreeMap<String, u64>,
    /// Rejected datagrams per `layer/kind`.
    pub rejected: BTreeMap<String, u64>,
    /// Dropped datagrams per reason.
    pub dropped: BTreeMap<String, u64>,
    /// Perceived objects in decoded CPMs.
    pub objects_in: u64,
    /// Objects that updated or started a track.
    pub objects_tracked: u64,
    /// Objects not used, per reason.
    pub objects_dropped: BTreeMap<String, u64>,
    /// Secured datagrams per signature verdict (`verified`, `signer_unknown`, `unsigned`,
    /// `bad_signature`, ...), when signatures are checked.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub signatures: BTreeMap<String, u64>,
}

impl Accounting {
    /// Counts one secured datagram's signature verdict.
    pub fn count_signature(&mut self, verdict: &str) {
        *self.signatures.entry(verdict.to_owned()).or_default() += 1;
    }

    /// Counts one datagram's outcome.
    pub fn count(&mut self, outcome: &Outcome) {
        self.datagrams_in += 1;
        let map = match outcome {
            Outcome::Decoded(_) => &mut self.decoded,
            Outcome::Rejected(_) => &mut self.rejected,
            Outcome::Dropped(_) => &mut self.dropped,
        };
        *map.entry(outcome.label()).or_default() += 1;
    }

    /// Counts an object that was dropped for `reason`.
    pub fn drop_object(&mut self, reason: DropReason) {
        *self
            .objects_dropped
            .entry(reason.label().into_owned())
            .or_default() += 1;
    }

    /// Whether every datagram is accounted for: in == decoded + rejected + dropped, and every
    /// object is tracked or dropped.
    pub fn balances(&self) -> bool {
        let sum = |m: &BTreeMap<String, u64>| m.values().sum::<u64>();
        self.datagrams_in == sum(&self.decoded) + sum(&self.rejected) + sum(&self.dropped)
            && self.objects_in == self.objects_tracked + sum(&self.objects_dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use v2xgw_its::MessageType;

    #[test]
    fn outcomes_add_up() {
        let mut a = Accounting::default();
        a.count(&Outcome::Decoded(Decoded::Message(MessageType::Cam)));
        a.count(&Outcome::Decoded(Decoded::Message(MessageType::Cam)));
        a.count(&Outcome::Rejected(Rejection {
            layer: "gn_basic",
            kind: "truncated",
        }));
        a.count(&Outcome::Dropped(DropReason::Stale));
        assert_eq!(a.datagrams_in, 4);
        assert_eq!(a.decoded["cam"], 2);
        assert_eq!(a.rejected["gn_basic/truncated"], 1);
        assert!(a.balances());
        a.objects_in = 2;
        a.objects_tracked = 1;
        assert!(!a.balances());
        a.drop_object(DropReason::NoObjectId);
        assert!(a.balances());
    }
}
