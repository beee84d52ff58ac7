//! The broad phase of association: which pairs of sets may intersect at all, found without
//! looking at every pair. Two sets whose interval hulls are apart on some coordinate do not
//! intersect, so only pairs whose hulls overlap on the first two coordinates (the position)
//! are candidates. A uniform grid over the plane finds them: each hull is entered in the cells
//! it covers and each pair sharing a cell is reported once, in the cell holding the lower
//! corner of the two hulls' overlap. With road users spread over a scene the cost is linear in
//! the sets plus the candidate pairs, where testing every pair is quadratic.

/// A set's interval hull over the two coordinates the grid indexes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneBox {
    /// Lower corner.
    pub lo: [f64; 2],
    /// Upper corner.
    pub hi: [f64; 2],
}

impl PlaneBox {
    /// True when every corner coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.lo.iter().chain(&self.hi).all(|v| v.is_finite())
    }

    /// True when the two boxes have a point in common (closed boxes).
    pub fn overlaps(&self, other: &PlaneBox) -> bool {
        (0..2).all(|k| self.lo[k] <= other.hi[k] && other.lo[k] <= self.hi[k])
    }
}

/// A box covering more cells than this is wide: compared with every other box directly, so
/// that one large set cannot fill the grid.
const MAX_CELLS_PER_BOX: i64 = 64;

/// The pairs `(a, b)`, `a < b`, of `boxes` that overlap, each once, sorted. A box with a
/// coordinate that is not finite overlaps every other (it is never left out).
pub fn overlapping_pairs(boxes: &[PlaneBox]) -> Vec<(usize, usize)> {
    let Some(cell) = cell_size(boxes.iter().filter(|b| b.is_finite())) else {
        return all_pairs(boxes.len())
            .filter(|&(a, b)| meet(&boxes[a], &boxes[b]))
            .collect();
    };
    let cell_of = |v: f64| (v / cell).floor() as i64;
    // (cell, box) for every cell each box covers, sorted: each cell's boxes are one run.
    let mut entries: Vec<((i64, i64), usize)> = Vec::with_capacity(4 * boxes.len());
    let mut wide = vec![false; boxes.len()];
    for (i, b) in boxes.iter().enumerate() {
        let (x0, x1) = (cell_of(b.lo[0]), cell_of(b.hi[0]));
        let (y0, y1) = (cell_of(b.lo[1]), cell_of(b.hi[1]));
        if !b.is_finite() || (x1 - x0 + 1).saturating_mul(y1 - y0 + 1) > MAX_CELLS_PER_BOX {
            wide[i] = true;
            continue;
        }
        for x in x0..=x1 {
            entries.extend((y0..=y1).map(|y| ((x, y), i)));
        }
    }
    entries.sort_unstable();
    let mut pairs = Vec::new();
    for run in entries.chunk_by(|p, q| p.0 == q.0) {
        let (x, y) = run[0].0;
        for (n, &(_, a)) in run.iter().enumerate() {
            for &(_, b) in &run[n + 1..] {
                let (ba, bb) = (&boxes[a], &boxes[b]);
                // The overlap's lower corner lies in exactly one cell: report the pair there.
                if ba.overlaps(bb)
                    && cell_of(ba.lo[0].max(bb.lo[0])) == x
                    && cell_of(ba.lo[1].max(bb.lo[1])) == y
                {
                    pairs.push((a, b));
                }
            }
        }
    }
    for w in (0..boxes.len()).filter(|&w| wide[w]) {
        for other in 0..boxes.len() {
            // A pair of two wide boxes is reported by the first of them.
            let reported_already = wide[other] && other < w;
            if other != w && !reported_already && meet(&boxes[w], &boxes[other]) {
                pairs.push((w.min(other), w.max(other)));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// Whether a pair is reported: the boxes overlap, or one is not finite.
fn meet(a: &PlaneBox, b: &PlaneBox) -> bool {
    !a.is_finite() || !b.is_finite() || a.overlaps(b)
}

/// The grid's cell: the median of the boxes' larger sides, so that a typical box covers at
/// most four cells; `None` when no box has a positive finite side.
fn cell_size<'a>(boxes: impl Iterator<Item = &'a PlaneBox>) -> Option<f64> {
    let mut sides: Vec<f64> = boxes
        .map(|b| (b.hi[0] - b.lo[0]).max(b.hi[1] - b.lo[1]))
        .filter(|side| side.is_finite() && *side > 0.0)
        .collect();
    if sides.is_empty() {
        return None;
    }
    let middle = sides.len() / 2;
    let (_, median, _) = sides.select_nth_unstable_by(middle, f64::total_cmp);
    Some(*median)
}

/// Every pair of `n` items.
fn all_pairs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |a| ((a + 1)..n).map(move |b| (a, b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, half: f64) -> PlaneBox {
        PlaneBox {
            lo: [x - half, y - half],
            hi: [x + half, y + half],
        }
    }

    /// What testing every pair finds.
    fn brute_force(boxes: &[PlaneBox]) -> Vec<(usize, usize)> {
        all_pairs(boxes.len())
            .filter(|&(a, b)| meet(&boxes[a], &boxes[b]))
            .collect()
    }

    #[test]
    fn the_grid_finds_exactly_the_overlapping_pairs() {
        // Sizes from a point to a kilometre (wide boxes), positions on and off cell borders,
        // boxes that only touch.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..50 {
            let mut boxes: Vec<PlaneBox> = (0..120)
                .map(|_| {
                    let half = match (next() * 10.0) as u32 {
                        0 => 0.0,
                        1 => 500.0,
                        _ => 0.5 + 4.0 * next(),
                    };
                    square(200.0 * next() - 100.0, 200.0 * next() - 100.0, half)
                })
                .collect();
            boxes.push(square(1.0, 0.0, 1.0));
            boxes.push(square(3.0, 0.0, 1.0));
            assert_eq!(overlapping_pairs(&boxes), brute_force(&boxes));
        }
    }

    #[test]
    fn a_box_that_is_not_finite_is_paired_with_every_other() {
        let mut boxes = vec![square(0.0, 0.0, 1.0), square(50.0, 0.0, 1.0)];
        boxes.push(PlaneBox {
            lo: [f64::NAN, 0.0],
            hi: [1.0, 1.0],
        });
        assert_eq!(overlapping_pairs(&boxes), vec![(0, 2), (1, 2)]);
        assert_eq!(overlapping_pairs(&boxes[2..]), Vec::<(usize, usize)>::new());
    }

    #[test]
    fn points_alone_are_compared_directly() {
        let boxes = vec![
            square(0.0, 0.0, 0.0),
            square(0.0, 0.0, 0.0),
            square(9.0, 0.0, 0.0),
        ];
        assert_eq!(overlapping_pairs(&boxes), vec![(0, 1)]);
    }

    #[test]
    fn spread_boxes_give_few_pairs() {
        // 1,000 boxes of 4 m on a 10 m lattice: no two overlap.
        let boxes: Vec<PlaneBox> = (0..1000)
            .map(|i| square(10.0 * (i % 40) as f64, 10.0 * (i / 40) as f64, 2.0))
            .collect();
        assert!(overlapping_pairs(&boxes).is_empty());
    }
}
