//! One actor's estimates over time: its occupancy area (above, with the true footprint's) and
//! its centre error (below), a line per source and fused id in the source's colour, a cross
//! wherever a set misses the truth. A line breaks where the estimate was not published.

use std::collections::BTreeMap;

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::drawing;
use super::legend::{self, Item, LEGEND_FONT_PX, LEGEND_PX};
use super::palette::Palette;
use crate::evaluate::{Row, Sample};

/// Picture size, px: the plots and the legend beside them.
const SIZE_PX: (u32, u32) = (900 + LEGEND_PX, 760);

/// One point of a line.
struct Point {
    step: usize,
    t_s: f64,
    area_m2: f64,
    centre_error_m: f64,
    /// A set of the estimate misses the truth.
    missed: bool,
}

/// One of the two charts.
struct Panel {
    y_desc: &'static str,
    y_max: f64,
    value: fn(&Point) -> f64,
    /// A dashed horizontal line at this value.
    reference: Option<f64>,
}

/// Width of a row's lines, px: the fused ones stronger.
fn line_width(row: Row) -> u32 {
    if row == Row::Fused {
        3
    } else {
        2
    }
}

/// The plots of `actor` from its `samples` (all of it, every source) as an SVG document.
pub fn actor_svg(
    actor: &str,
    samples: &[&Sample<'_>],
    palette: &Palette,
) -> anyhow::Result<String> {
    let mut lines: BTreeMap<(Row, u64), Vec<Point>> = BTreeMap::new();
    for sample in samples {
        let verdict = sample.verdict();
        lines
            .entry((sample.row, sample.fused_id))
            .or_default()
            .push(Point {
                step: sample.step,
                t_s: sample.t_s,
                area_m2: verdict.area_m2,
                centre_error_m: verdict.centre_error_m,
                missed: !(verdict.state_contained && verdict.occupancy_contained),
            });
    }
    let footprint_m2 = samples
        .first()
        .map_or(0.0, |s| s.actor.length_m * s.actor.width_m);
    let points = || lines.values().flatten();
    let end_s = points().map(|p| p.t_s).fold(0.0, f64::max).max(0.1);
    let panels = [
        Panel {
            y_desc: "occupancy area (m^2)",
            y_max: points().map(|p| p.area_m2).fold(footprint_m2, f64::max) * 1.05,
            value: |p| p.area_m2,
            reference: Some(footprint_m2),
        },
        Panel {
            y_desc: "centre error (m)",
            y_max: points().map(|p| p.centre_error_m).fold(0.1, f64::max) * 1.1,
            value: |p| p.centre_error_m,
            reference: None,
        },
    ];
    // The fused lines last, on top.
    let ordered: Vec<(&(Row, u64), &Vec<Point>)> = lines
        .iter()
        .filter(|((row, _), _)| *row != Row::Fused)
        .chain(lines.iter().filter(|((row, _), _)| *row == Row::Fused))
        .collect();
    let mut rows: Vec<Row> = lines.keys().map(|(row, _)| *row).collect();
    rows.dedup();

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let area = root
            .titled(
                &format!("{actor}: occupancy area and centre error"),
                ("sans-serif", 24),
            )
            .map_err(drawing)?
            .margin(5, 10, 10, 20);
        let (w, _) = area.dim_in_pixel();
        let (charts, side) = area.split_horizontally(w.saturating_sub(LEGEND_PX));
        for (panel, on) in panels.iter().zip(charts.split_evenly((2, 1))) {
            let mut chart = ChartBuilder::on(&on)
                .x_label_area_size(50)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..end_s, 0.0..panel.y_max)
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .x_desc("time since the first step (s)")
                .y_desc(panel.y_desc)
                .label_style(("sans-serif", LEGEND_FONT_PX))
                .max_light_lines(1)
                .light_line_style(RGBColor(238, 238, 238))
                .draw()
                .map_err(drawing)?;
            if let Some(y) = panel.reference {
                chart
                    .draw_series(std::iter::once(DashedPathElement::new(
                        vec![(0.0, y), (end_s, y)],
                        6,
                        4,
                        BLACK.stroke_width(1),
                    )))
                    .map_err(drawing)?;
            }
            for ((row, _), points) in &ordered {
                let style = palette.colour(*row).stroke_width(line_width(*row));
                // Consecutive steps (or one step twice) make one run of the line.
                for run in points.chunk_by(|a, b| b.step <= a.step + 1) {
                    chart
                        .draw_series(LineSeries::new(
                            run.iter().map(|p| (p.t_s, (panel.value)(p))),
                            style,
                        ))
                        .map_err(drawing)?;
                }
                chart
                    .draw_series(
                        points.iter().filter(|p| p.missed).map(|p| {
                            Cross::new((p.t_s, (panel.value)(p)), 5, BLACK.stroke_width(2))
                        }),
                    )
                    .map_err(drawing)?;
            }
        }
        let mut items: Vec<Item> = rows
            .iter()
            .map(|row| Item::Line(palette.label(*row), palette.colour(*row), line_width(*row)))
            .collect();
        items.push(Item::Dashed("true footprint's area", BLACK));
        items.push(Item::Cross("set misses the truth"));
        legend::draw(&side, &items)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}
