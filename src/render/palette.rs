//! One colour and one name per source, the same in every picture: fused purple, the ego's own
//! perception green, each sender its own colour in the order of station ids.

use std::collections::BTreeMap;

use plotters::style::RGBColor;
use v2xgw_sim::scenario::Scenario;

use crate::evaluate::{PublishedObject, Row};

/// Fused sets: purple, as in the paper's figures.
const FUSED: RGBColor = RGBColor(128, 0, 170);
/// The ego's own perception: green.
const LOCAL: RGBColor = RGBColor(0, 140, 60);
/// Senders, in order of station id (then round again): none of them green or purple.
const SENDERS: [RGBColor; 6] = [
    RGBColor(31, 100, 200),
    RGBColor(230, 120, 0),
    RGBColor(200, 30, 40),
    RGBColor(0, 160, 180),
    RGBColor(140, 90, 50),
    RGBColor(220, 60, 170),
];

/// Colours and names of the sources of one output.
#[derive(Debug, Clone)]
pub struct Palette {
    /// Every sender of a non-local source, by station id, with its index among them.
    senders: BTreeMap<u32, usize>,
    /// Station names from the scenario, by station id.
    names: BTreeMap<u32, String>,
}

impl Palette {
    /// The palette of the senders in `published`, named after `scenario`'s stations if given.
    pub fn new(published: &[PublishedObject], scenario: Option<&Scenario>) -> Self {
        let mut ids: Vec<u32> = published
            .iter()
            .flat_map(|o| &o.sources)
            .filter(|s| !s.local)
            .map(|s| s.station_id)
            .collect();
        ids.sort_unstable();
        ids.dedup();
        Palette {
            senders: ids.into_iter().enumerate().map(|(i, id)| (id, i)).collect(),
            names: scenario
                .map(|s| {
                    s.stations
                        .iter()
                        .map(|st| (st.station_id, st.name.clone()))
                        .collect()
                })
                .unwrap_or_default(),
        }
    }

    /// The colour of `row`'s sets.
    pub fn colour(&self, row: Row) -> RGBColor {
        match row {
            Row::Fused => FUSED,
            Row::Local => LOCAL,
            Row::Station(id) => {
                let index = self.senders.get(&id).copied().unwrap_or(self.senders.len());
                SENDERS[index % SENDERS.len()]
            }
        }
    }

    /// `row`'s name in a legend: `fused`, `local (ego sensors)`, or a station's id and name.
    pub fn label(&self, row: Row) -> String {
        match row {
            Row::Fused => "fused".to_owned(),
            Row::Local => "local (ego sensors)".to_owned(),
            Row::Station(id) => match self.names.get(&id) {
                Some(name) => format!("{id} ({name})"),
                None => format!("station {id}"),
            },
        }
    }

    /// A station's name from the scenario, or its id.
    pub fn station_name(&self, station_id: u32) -> String {
        self.names
            .get(&station_id)
            .cloned()
            .unwrap_or_else(|| station_id.to_string())
    }
}
