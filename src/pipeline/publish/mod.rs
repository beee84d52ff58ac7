//! One publication step: every live track predicted to a common time, grouped into road users
//! by set intersection, fused, with its occupancy set, in ENU and in the ego frame
//! ([`fuse_tracks`]); the published records are in `records`, the ego's pose in `ego`.

mod consensus;
mod ego;
mod records;

use std::collections::BTreeMap;

use v2xgw_estimator::candidates::{overlapping_pairs, PlaneBox};
use v2xgw_estimator::{
    fuse, intersects, occupancy, Associator, Estimate, Footprint, FusedFrom, FusionOptions, Group,
    HeadingInterval, IntervalHull, LengthInterval, TrackKey, Zonotope, POSITION_COORDS,
};
use v2xgw_frames::EgoPose;

use super::classes::class_of_station;
use super::senders::{Evidence, Senders, SuspectPolicy};
use super::settings::DownlinkSettings;
use super::tracks::{station_key, TrackEntry, TrackTable, STATION_ITSELF};
use consensus::{box_hull, consensus, without, Consensus};
pub use ego::EgoPrediction;
use ego::{ego_set, ego_zonotope};
use records::{area_record, set_record};
pub use records::{AreaRecord, Flags, FusedObject, SetRecord, SourceRecord, SourceSets};

/// What one step needs besides the tracks.
pub struct StepContext<'a> {
    /// Publication time, TimestampIts ms (receive clock).
    pub now_ms: f64,
    /// The ego's station id (its own track is not published).
    pub ego_station_id: u32,
    /// The ego pose at the step's time, if known.
    pub ego: Option<&'a EgoPose>,
    /// The ego's own track predicted to the step's time, if it has one.
    pub ego_track: Option<&'a EgoPrediction<'a>>,
    /// Girard order of fused sets.
    pub reduction_order: usize,
    /// Whether each source record carries its own track's sets.
    pub per_source_sets: bool,
    /// The senders: who is suspect, and what to do with them.
    pub senders: &'a Senders,
    /// The MQTT downlink's sources, if any.
    pub downlink: Option<&'a DownlinkSettings>,
}

/// One publication step's result.
pub struct Step {
    /// The road users.
    pub objects: Vec<FusedObject>,
    /// What the step says about each sender: its tracks, and those in conflict (see
    /// `conflicts`).
    pub evidence: BTreeMap<u32, Evidence>,
}

/// The time (TimestampIts ms) the step predicts to: now, or the latest track if that is later
/// (a message stamped slightly in the future).
pub fn step_time_ms(tracks: &TrackTable, now_ms: f64) -> f64 {
    tracks
        .iter()
        .map(|(_, e)| e.track.time() * 1000.0)
        .fold(now_ms, f64::max)
}

/// Fuses every live track at `step_time_ms` into road users: each group's fused state set,
/// and its occupancy set reduced to the configured order.
pub fn fuse_tracks(
    tracks: &TrackTable,
    associator: &mut Associator,
    context: &StepContext<'_>,
    step_time_ms: f64,
) -> Result<Step, String> {
    let time_s = step_time_ms / 1000.0;
    let suspect =
        |key: &TrackKey| u32::try_from(key.source).is_ok_and(|id| context.senders.is_suspect(id));
    let policy = context.senders.settings().policy;
    let mut step = StepTracks {
        keys: Vec::new(),
        entries: Vec::new(),
        estimates: Vec::new(),
        headings: Vec::new(),
    };
    for (key, entry) in tracks.iter() {
        if is_ego(key, context.ego_station_id) || (policy == SuspectPolicy::Drop && suspect(key)) {
            continue;
        }
        let (set, heading) = entry.track.predicted(time_s).map_err(|e| e.to_string())?;
        step.keys.push(*key);
        step.entries.push(entry);
        step.headings.push(heading);
        step.estimates.push(Estimate { key: *key, set });
    }
    let StepTracks {
        keys,
        entries: entries_in_order,
        estimates,
        headings,
    } = &step;
    let association = associator
        .associate_with(estimates, |a, b| {
            // A suspect's tracks stand apart: none of its sets may shrink another's.
            let apart = policy == SuspectPolicy::Apart
                && keys[a].source != keys[b].source
                && (suspect(&keys[a]) || suspect(&keys[b]));
            !apart
                && same_road_user_possible(
                    entries_in_order[a],
                    entries_in_order[b],
                    &headings[a],
                    &headings[b],
                )
        })
        .map_err(|e| e.to_string())?;
    // What each group's members agree on, and who is left out of its fusion (indices of
    // `step`): the members whose pairing is ambiguous, then the one the others agree without.
    let mut consensuses = Vec::with_capacity(association.groups.len());
    let mut left_out = Vec::new();
    for group in &association.groups {
        let ambiguous = ambiguous_members(&group.members, &association.neighbours, keys, estimates);
        let kept: Vec<usize> = group
            .members
            .iter()
            .copied()
            .filter(|i| !ambiguous.contains(i))
            .collect();
        let sets: Vec<&Zonotope> = kept.iter().map(|&i| &estimates[i].set).collect();
        let suspects: Vec<bool> = kept.iter().map(|&i| suspect(&keys[i])).collect();
        let agreed = consensus(&sets, &suspects)?;
        // Only the one the others agreed without contradicts them (evidence against its
        // sender); an ambiguous member may be right.
        let mut out = ambiguous;
        if let Consensus::Without(m) = agreed {
            out.push(kept[m]);
            left_out.push(kept[m]);
        }
        consensuses.push((sets, agreed, out));
    }
    let evidence = conflicts(
        &step,
        &association.groups,
        &left_out,
        context,
        context.senders.settings().near_m,
    )?;
    let options = FusionOptions {
        max_order: Some(context.reduction_order),
        ..FusionOptions::default()
    };
    let mut objects = Vec::with_capacity(association.groups.len());
    for (group, (sets, agreed, out)) in association.groups.iter().zip(consensuses) {
        let (fused_set, single_input) = match agreed {
            Consensus::All => {
                let fusion = fuse(&sets, &options).map_err(|e| e.to_string())?;
                let single = matches!(fusion.from, FusedFrom::Input(_)) && sets.len() > 1;
                (fusion.set, single)
            }
            Consensus::Without(m) => {
                let fusion = fuse(&without(&sets, m), &options).map_err(|e| e.to_string())?;
                (fusion.set, matches!(fusion.from, FusedFrom::Input(_)))
            }
            Consensus::Hull => (box_hull(&sets)?, false),
        };
        let entries: Vec<(&TrackKey, &TrackEntry)> = group
            .members
            .iter()
            .map(|&i| (&keys[i], entries_in_order[i]))
            .collect();
        // The heading and footprint bounds of the members whose sets were fused.
        let agreeing: Vec<usize> = group
            .members
            .iter()
            .copied()
            .filter(|i| !out.contains(i))
            .collect();
        let member_headings: Vec<HeadingInterval> = agreeing.iter().map(|&i| headings[i]).collect();
        let agreeing_entries: Vec<(&TrackKey, &TrackEntry)> = agreeing
            .iter()
            .map(|&i| (&keys[i], entries_in_order[i]))
            .collect();
        let (heading, heading_conflict) = common_heading(&member_headings);
        let (length, width, footprint_conflict) = common_footprint(&agreeing_entries);
        let footprint = Footprint { length, width };
        // Every agreeing member's set holds the truth too: with the common footprint, its
        // occupancy is another sound bound, smaller where its set lies better with the box.
        // A lone member is the fused set with the common heading already.
        let members = if agreeing.len() > 1 {
            agreeing.len()
        } else {
            0
        };
        // A member's heading that is the common one already (the narrowest usually is) gives
        // the first candidate again.
        let candidates = [(&fused_set, &heading)]
            .into_iter()
            .chain(
                member_headings
                    .iter()
                    .take(members)
                    .filter(|h| **h != heading)
                    .map(|h| (&fused_set, h)),
            )
            .chain(
                agreeing
                    .iter()
                    .zip(&member_headings)
                    .take(members)
                    .map(|(&i, h)| (&estimates[i].set, h)),
            );
        let occupied = smallest_occupancy(candidates, &footprint, context.reduction_order)?;
        let state_ego = match context.ego {
            Some(ego) => Some(ego_set(ego, &fused_set)?),
            None => None,
        };
        let occupancy_ego = match context.ego {
            Some(ego) => Some(area_record(&ego_zonotope(ego, &occupied)?)?),
            None => None,
        };
        let sources: Vec<SourceRecord> = group
            .members
            .iter()
            .map(|&i| {
                let key = &keys[i];
                let fused = !out.contains(&i);
                let mut record =
                    source_record(key, entries_in_order[i], context, suspect(key), fused);
                if context.per_source_sets {
                    record.sets = Some(source_sets(
                        &estimates[i].set,
                        entries_in_order[i],
                        &headings[i],
                        context.reduction_order,
                    )?);
                }
                Ok(record)
            })
            .collect::<Result<_, String>>()?;
        let flags = Flags {
            pending_reading: sources.iter().any(|s| !s.pending_readings.is_empty()),
            inconsistent_strips: entries.iter().map(|(_, e)| e.inconsistent_strips).sum(),
            recently_inconsistent: entries.iter().any(|(_, e)| e.last_update_inconsistent),
            fallbacks: entries.iter().any(|(_, e)| e.fallbacks),
            heading_conflict,
            footprint_conflict,
            single_input,
            contradicted: agreed != Consensus::All,
            ambiguous: out.len() > usize::from(matches!(agreed, Consensus::Without(_))),
            suspect_source: entries.iter().any(|(key, _)| suspect(key)),
            may_be_ego: match context.ego_track {
                Some(ego) => {
                    let compatible = group.members.iter().all(|&i| {
                        same_road_user_possible(
                            entries_in_order[i],
                            ego.entry,
                            &headings[i],
                            &ego.heading,
                        )
                    });
                    let local = entries
                        .iter()
                        .any(|(key, _)| key.source == u64::from(context.ego_station_id));
                    compatible
                        && !local
                        && intersects(&fused_set, &ego.set)
                            .map_err(|e| e.to_string())?
                            .intersects
                }
                None => false,
            },
        };
        objects.push(FusedObject {
            fused_id: group.id,
            class: group_class(&entries),
            time_its_ms: step_time_ms,
            state_enu: set_record(&fused_set)?,
            state_ego,
            occupancy_enu: area_record(&occupied)?,
            occupancy_ego,
            heading_deg: v2xgw_frames::heading_deg_from_yaw_rad(heading.theta()),
            heading_half_width_deg: heading.half_width().to_degrees(),
            length_bounds_m: [length.lo_m, length.hi_m],
            width_bounds_m: [width.lo_m, width.hi_m],
            sources,
            flags,
        });
    }
    Ok(Step { objects, evidence })
}

/// The tracks of one step, in the order of the association's indices.
struct StepTracks<'a> {
    keys: Vec<TrackKey>,
    entries: Vec<&'a TrackEntry>,
    estimates: Vec<Estimate>,
    headings: Vec<HeadingInterval>,
}

/// How many senders the ego's own track counts as: the gateway's own pose outweighs one
/// other sender's claim.
const EGO_BACKING: usize = 2;

/// Per sender: its tracks at this step, those contested and those in conflict.
///
/// A track is contested when a road user of its class that more sources back than its group
/// (distinct senders, none of them suspect, none a CPM v1 object whose sender's readings are
/// still pending; the ego's own track counts as [`EGO_BACKING`])
/// lies within `near_m` of it (between position boxes); in conflict when it could be none of
/// those road users (no such set meets its own with size and heading bounds that meet too),
/// or when its group agreed without it (`left_out`). One road user seen by two sources within their bounds
/// passes both tests. A track near a better-backed road user it cannot be is a misread, a
/// bias, or a road user only this sender sees right beside one others share: the share over
/// a window tells them apart. Two lone tracks that contradict each other say nothing about
/// which one is wrong, so neither counts.
fn conflicts(
    step: &StepTracks<'_>,
    groups: &[Group],
    left_out: &[usize],
    context: &StepContext<'_>,
    near_m: f64,
) -> Result<BTreeMap<u32, Evidence>, String> {
    let (keys, estimates) = (&step.keys, &step.estimates);
    let trusted =
        |source: u64| u32::try_from(source).is_ok_and(|id| !context.senders.is_suspect(id));
    // A CPM v1 object of a sender whose readings are still pending is measured as the hull of
    // every reading left: it meets road users it is not, so it backs none, and being grouped
    // with it says nothing.
    // Whether each sender's readings are decided, asked once per sender.
    let mut decided: BTreeMap<u64, bool> = BTreeMap::new();
    let informative: Vec<bool> = keys
        .iter()
        .map(|key| {
            key.object == STATION_ITSELF
                || *decided.entry(key.source).or_insert_with(|| {
                    u32::try_from(key.source).is_ok_and(|id| {
                        context
                            .senders
                            .candidates_of(id)
                            .is_none_or(|c| c.pending().is_empty())
                    })
                })
        })
        .collect();
    // Per track: the number of distinct trusted senders in its group.
    let mut backing = vec![0usize; keys.len()];
    for group in groups {
        let mut sources: Vec<u64> = group
            .members
            .iter()
            .filter(|&&m| informative[m])
            .map(|&m| keys[m].source)
            .filter(|&s| trusted(s))
            .collect();
        sources.sort_unstable();
        sources.dedup();
        for &m in &group.members {
            backing[m] = sources.len();
        }
    }
    let hulls: Vec<IntervalHull> = estimates.iter().map(|e| e.set.interval_hull()).collect();
    let near_tracks = near_tracks(&hulls, near_m);
    let index: BTreeMap<&TrackKey, usize> = keys.iter().enumerate().map(|(i, k)| (k, i)).collect();
    let ego = context
        .ego_track
        .map(|ego| (&ego.set, ego.set.interval_hull()));
    let ego_source = u64::from(context.ego_station_id);
    let mut evidence: BTreeMap<u32, Evidence> = BTreeMap::new();
    for group in groups {
        let own_backing = group
            .members
            .iter()
            .filter(|&&m| informative[m])
            .map(|&m| keys[m].source)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        for &i in &group.members {
            let source = keys[i].source;
            let Ok(station_id) = u32::try_from(source) else {
                continue;
            };
            let near =
                |hull: &IntervalHull| hulls[i].distance_over(hull, &POSITION_COORDS) < near_m;
            // An object numbered with another station's id, near that station's own track, is
            // that station: it must meet that track, whatever else is near.
            let numbered = u32::try_from(keys[i].object)
                .ok()
                .filter(|&id| u64::from(id) != source)
                .and_then(|id| index.get(&station_key(id)).copied())
                .filter(|&j| near(&hulls[j]));
            // Its group agreed without it: it contradicts the other sources.
            let (contested, conflict) = if left_out.contains(&i) {
                (true, true)
            } else if let Some(j) = numbered {
                let meets = same_road_user_possible(
                    step.entries[i],
                    step.entries[j],
                    &step.headings[i],
                    &step.headings[j],
                ) && intersects(&estimates[i].set, &estimates[j].set)
                    .map_err(|e| e.to_string())?
                    .intersects;
                (true, !meets)
            } else {
                // The near, better-backed road users: set, entry and heading of each.
                let mut others: Vec<(&Zonotope, &TrackEntry, &HeadingInterval)> = near_tracks[i]
                    .iter()
                    .copied()
                    .filter(|&j| {
                        keys[j].source != source
                            && backing[j] > own_backing
                            && step.entries[j].class == step.entries[i].class
                    })
                    .map(|j| (&estimates[j].set, step.entries[j], &step.headings[j]))
                    .collect();
                if let (Some((set, hull)), Some(prediction)) = (&ego, context.ego_track) {
                    if source != ego_source
                        && EGO_BACKING > own_backing
                        && prediction.entry.class == step.entries[i].class
                        && near(hull)
                    {
                        others.push((set, prediction.entry, &prediction.heading));
                    }
                }
                let grouped = group
                    .members
                    .iter()
                    .any(|&m| keys[m].source != source && informative[m]);
                // A track grouped with another source's met it: no conflict to look for.
                let mut could_be_one = grouped;
                for (set, entry, heading) in &others {
                    if could_be_one {
                        break;
                    }
                    could_be_one =
                        same_road_user_possible(step.entries[i], entry, &step.headings[i], heading)
                            && intersects(&estimates[i].set, set)
                                .map_err(|e| e.to_string())?
                                .intersects;
                }
                (!others.is_empty(), !others.is_empty() && !could_be_one)
            };
            let e = evidence.entry(station_id).or_default();
            e.object_steps += 1;
            e.contested += u64::from(contested);
            e.conflicts += u64::from(conflict);
        }
    }
    Ok(evidence)
}

/// Per track, the others whose position boxes are less than `near_m` apart from its own, in
/// index order. The boxes grown by half of `near_m` overlap for every such pair (each
/// coordinate's gap is at most the distance), so the broad phase finds them all without
/// comparing every pair of tracks.
fn near_tracks(hulls: &[IntervalHull], near_m: f64) -> Vec<Vec<usize>> {
    let half = near_m / 2.0;
    let [x, y] = POSITION_COORDS;
    let boxes: Vec<PlaneBox> = hulls
        .iter()
        .map(|h| PlaneBox {
            lo: [h.lo[x] - half, h.lo[y] - half],
            hi: [h.hi[x] + half, h.hi[y] + half],
        })
        .collect();
    let mut near = vec![Vec::new(); hulls.len()];
    for (a, b) in overlapping_pairs(&boxes) {
        if hulls[a].distance_over(&hulls[b], &POSITION_COORDS) < near_m {
            near[a].push(b);
            near[b].push(a);
        }
    }
    for list in &mut near {
        list.sort_unstable();
    }
    near
}

/// Necessary conditions, besides intersecting state sets, for two tracks to be one road user:
/// their length, width and heading bounds meet (each holds the true value). Two road users
/// close enough for their state sets to overlap, a pedestrian beside a car, stay apart.
fn same_road_user_possible(
    a: &TrackEntry,
    b: &TrackEntry,
    heading_a: &HeadingInterval,
    heading_b: &HeadingInterval,
) -> bool {
    a.length.meets(&b.length) && a.width.meets(&b.width) && heading_a.intersect(heading_b).is_some()
}

/// Whether `key` is the ego's own track.
pub fn is_ego(key: &TrackKey, ego_station_id: u32) -> bool {
    *key == station_key(ego_station_id)
}

/// The intersection of the members' heading intervals (each contains the true heading), or
/// the widest one when they do not meet (flagged).
fn common_heading(headings: &[HeadingInterval]) -> (HeadingInterval, bool) {
    let mut common = Some(HeadingInterval::unknown());
    for h in headings {
        common = common.and_then(|c| c.intersect(h));
    }
    match common {
        Some(h) => (h, false),
        None => {
            let widest = headings
                .iter()
                .copied()
                .max_by(|a, b| a.half_width().total_cmp(&b.half_width()))
                .unwrap_or_else(HeadingInterval::unknown);
            (widest, true)
        }
    }
}

/// The intersection of the members' length and width intervals, or their hulls when they do
/// not meet (flagged).
fn common_footprint(
    entries: &[(&TrackKey, &TrackEntry)],
) -> (LengthInterval, LengthInterval, bool) {
    let meet = |f: &dyn Fn(&TrackEntry) -> LengthInterval| {
        let lo = entries.iter().map(|(_, e)| f(e).lo_m).fold(0.0, f64::max);
        let hi = entries
            .iter()
            .map(|(_, e)| f(e).hi_m)
            .fold(f64::INFINITY, f64::min);
        if lo <= hi {
            (LengthInterval { lo_m: lo, hi_m: hi }, false)
        } else {
            let hull_hi = entries.iter().map(|(_, e)| f(e).hi_m).fold(0.0, f64::max);
            (
                LengthInterval {
                    lo_m: 0.0,
                    hi_m: hull_hi,
                },
                true,
            )
        }
    };
    let (length, length_conflict) = meet(&|e| e.length);
    let (width, width_conflict) = meet(&|e| e.width);
    (length, width, length_conflict || width_conflict)
}

/// The class most members give (ties: the first in key order).
fn group_class(entries: &[(&TrackKey, &TrackEntry)]) -> String {
    let mut best: Option<(&str, usize)> = None;
    for (_, e) in entries {
        let n = entries.iter().filter(|(_, o)| o.class == e.class).count();
        if best.is_none_or(|(_, m)| n > m) {
            best = Some((&e.class, n));
        }
    }
    best.map_or_else(|| "unknown".to_owned(), |(c, _)| c.to_owned())
}

/// The members of a group (`members`, indices of the step's `estimates` with `keys`) whose
/// pairing with the others is ambiguous, to leave out of its fusion: a member that meets an
/// estimate outside the group from the source of another member may be that estimate's road
/// user as well as this group's (two pedestrians side by side, seen by the same senders), and
/// the intersection of a wrong pairing can miss both. Wide sets are what make pairings
/// ambiguous, so of the members with such neighbours (`neighbours`, per estimate) the one
/// with the widest position box leaves first, until no member left has one; a group of one
/// has none.
fn ambiguous_members(
    members: &[usize],
    neighbours: &[Vec<usize>],
    keys: &[TrackKey],
    estimates: &[Estimate],
) -> Vec<usize> {
    let position_box_m2 = |i: usize| {
        let hull = estimates[i].set.interval_hull();
        POSITION_COORDS
            .iter()
            .map(|&c| hull.hi[c] - hull.lo[c])
            .product::<f64>()
    };
    let mut kept = members.to_vec();
    let mut out = Vec::new();
    while kept.len() > 1 {
        let sources: Vec<u64> = kept.iter().map(|&k| keys[k].source).collect();
        let has_rival = |i: usize| {
            neighbours[i].iter().any(|&j| {
                !members.contains(&j)
                    && keys[j].source != keys[i].source
                    && sources.contains(&keys[j].source)
            })
        };
        let widest = kept
            .iter()
            .copied()
            .filter(|&i| has_rival(i))
            .max_by(|&a, &b| {
                position_box_m2(a)
                    .total_cmp(&position_box_m2(b))
                    .then(keys[a].cmp(&keys[b]))
            });
        let Some(i) = widest else {
            break;
        };
        kept.retain(|&k| k != i);
        out.push(i);
    }
    out
}

/// The smallest of the occupancies with `footprint` of each (state set, heading) of
/// `candidates` (every one holds the truth, so each occupancy is sound), reduced to `order`.
/// The box turns with the heading's centre, and the area of a Minkowski sum depends on how
/// its terms lie, so neither the smallest set nor the narrowest heading always gives the
/// smallest occupancy. Girard reduction encloses the set, so the published occupancy stays
/// sound while its size (generators, vertices, datagram bytes) stays bounded.
fn smallest_occupancy<'a>(
    candidates: impl IntoIterator<Item = (&'a Zonotope, &'a HeadingInterval)>,
    footprint: &Footprint,
    order: usize,
) -> Result<Zonotope, String> {
    let mut occupancies = candidates.into_iter().map(|(set, heading)| {
        occupancy(set, footprint, heading)
            .and_then(|z| z.reduce_girard(order))
            .map_err(|e| e.to_string())
    });
    let mut best = occupancies
        .next()
        .ok_or_else(|| "an occupancy needs a state set and a heading".to_owned())??;
    // Areas only where there is a choice (most road users have one source).
    let mut best_area = None;
    for occupied in occupancies {
        let occupied = occupied?;
        let smallest = match best_area {
            Some(area) => area,
            None => *best_area.insert(best.area().map_err(|e| e.to_string())?),
        };
        let area = occupied.area().map_err(|e| e.to_string())?;
        if area < smallest {
            best = occupied;
            best_area = Some(area);
        }
    }
    Ok(best)
}

/// A source's own sets at the step: its track's predicted state set and the occupancy of
/// that set with its footprint and heading, reduced to `order`.
fn source_sets(
    set: &Zonotope,
    entry: &TrackEntry,
    heading: &HeadingInterval,
    order: usize,
) -> Result<SourceSets, String> {
    let footprint = Footprint {
        length: entry.length,
        width: entry.width,
    };
    let occupied = smallest_occupancy([(set, heading)], &footprint, order)?;
    Ok(SourceSets {
        state_enu: set_record(set)?,
        occupancy_enu: area_record(&occupied)?,
    })
}

fn source_record(
    key: &TrackKey,
    e: &TrackEntry,
    context: &StepContext<'_>,
    suspect: bool,
    fused: bool,
) -> SourceRecord {
    let station_id = u32::try_from(key.source).unwrap_or(u32::MAX);
    let object_id = u16::try_from(key.object).ok();
    // A CPM v1 object's readings (a CAM has none, nor does a CPM v2 sender).
    let candidates = object_id.and_then(|_| context.senders.candidates_of(station_id));
    SourceRecord {
        station_id,
        object_id,
        readings: candidates.map(|c| c.applied()).unwrap_or_default(),
        pending_readings: candidates.map(|c| c.pending()).unwrap_or_default(),
        station_type: class_of_station(e.sender_type),
        local: station_id == context.ego_station_id,
        remote: context.downlink.is_some_and(|d| d.is_remote(station_id)),
        suspect,
        fused,
        age_ms: context.now_ms - e.updated_ms,
        sets: None,
    }
}
