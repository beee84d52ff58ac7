//! A scene map at one truth step: the true boxes (the ego darker, each with its heading), the
//! road-side units, the stations' sensor ranges, and each source's occupancy set of every
//! published road user in its colour, the fused sets on top. East to the right, north up, one
//! metre as long on both axes.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use v2xgw_sim::scenario::Scenario;
use v2xgw_sim::truth::{TruthRoadUser, TruthStep};

use super::drawing;
use super::legend::{self, Item, LEGEND_FONT_PX, LEGEND_PX};
use super::palette::Palette;
use crate::evaluate::{PublishedObject, PublishedSet, Row};

/// Font of labels: the legend's.
const LABEL_PX: u32 = LEGEND_FONT_PX;
/// Largest side of the map's plotting area, px.
const MAP_PX: f64 = 900.0;
/// Narrowest plotting area, px.
const MIN_MAP_WIDTH_PX: f64 = 320.0;
/// Room for the axis labels, px.
const X_LABELS_PX: u32 = 45;
const Y_LABELS_PX: u32 = 60;
/// Margin around the default window, m.
const MARGIN_M: f64 = 5.0;
/// Fill of the true boxes, the ego's, and the sensor ranges' line.
const TRUTH_FILL: RGBColor = RGBColor(190, 190, 190);
const EGO_FILL: RGBColor = RGBColor(110, 110, 110);
const FIELD_LINE: RGBColor = RGBColor(150, 150, 150);

/// Fill opacity and outline width of a row's sets: the fused ones stronger.
fn set_style(row: Row) -> (f64, u32) {
    if row == Row::Fused {
        (0.25, 2)
    } else {
        (0.07, 1)
    }
}

/// The part of the ENU plane a map shows, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Western edge, m east of the origin.
    pub west_m: f64,
    /// Eastern edge, m east of the origin.
    pub east_m: f64,
    /// Southern edge, m north of the origin.
    pub south_m: f64,
    /// Northern edge, m north of the origin.
    pub north_m: f64,
}

impl Window {
    /// Every road user's box over the whole run and every road-side unit of `scenario`, with
    /// a margin.
    pub fn around(truth: &[TruthStep], scenario: Option<&Scenario>) -> Self {
        let boxes = truth
            .iter()
            .flat_map(|s| &s.road_users)
            .flat_map(TruthRoadUser::corners);
        let units = scenario
            .into_iter()
            .flat_map(|s| &s.stations)
            .filter_map(|s| Some([s.east_m?, s.north_m?]));
        let mut window = Window {
            west_m: f64::INFINITY,
            east_m: f64::NEG_INFINITY,
            south_m: f64::INFINITY,
            north_m: f64::NEG_INFINITY,
        };
        for [e, n] in boxes.chain(units) {
            window.west_m = window.west_m.min(e - MARGIN_M);
            window.east_m = window.east_m.max(e + MARGIN_M);
            window.south_m = window.south_m.min(n - MARGIN_M);
            window.north_m = window.north_m.max(n + MARGIN_M);
        }
        if window.west_m.is_finite() {
            window
        } else {
            Window {
                west_m: -MARGIN_M,
                east_m: MARGIN_M,
                south_m: -MARGIN_M,
                north_m: MARGIN_M,
            }
        }
    }

    fn width_m(&self) -> f64 {
        self.east_m - self.west_m
    }

    fn height_m(&self) -> f64 {
        self.north_m - self.south_m
    }

    /// The window widened about its centre (in one direction) to `width / height` = `aspect`.
    fn fitted(&self, aspect: f64) -> Self {
        let (cx, cy) = (
            (self.west_m + self.east_m) / 2.0,
            (self.south_m + self.north_m) / 2.0,
        );
        let (mut w, mut h) = (self.width_m(), self.height_m());
        if w / h < aspect {
            w = h * aspect;
        } else {
            h = w / aspect;
        }
        Window {
            west_m: cx - w / 2.0,
            east_m: cx + w / 2.0,
            south_m: cy - h / 2.0,
            north_m: cy + h / 2.0,
        }
    }
}

impl std::str::FromStr for Window {
    type Err = String;

    /// `WEST,EAST,SOUTH,NORTH` in m of the ENU frame.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let values: Vec<f64> = s
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{s:?}: {e}"))?;
        let [west_m, east_m, south_m, north_m] = values[..] else {
            return Err(format!("{s:?}: expected WEST,EAST,SOUTH,NORTH (m)"));
        };
        if !(west_m < east_m && south_m < north_m) {
            return Err(format!("{s:?}: west must be < east and south < north"));
        }
        Ok(Window {
            west_m,
            east_m,
            south_m,
            north_m,
        })
    }
}

/// What a station's sensors cover at a step: the disc within its sensor range of its reference
/// point (the simulator's visibility is scripted by range, not ray-cast).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorField {
    /// The station.
    pub station_id: u32,
    /// Its reference point, m east and north.
    pub centre_m: [f64; 2],
    /// Its sensor range, m.
    pub range_m: f64,
}

impl SensorField {
    /// The sensor fields of `scenario`'s stations at `step`: a vehicle's about the centre of
    /// its box's front, a road-side unit's about its position.
    pub fn of(scenario: &Scenario, step: &TruthStep) -> Vec<Self> {
        scenario
            .stations
            .iter()
            .filter_map(|station| {
                let range_m = station.sensor_range_m?;
                let centre_m = match &station.road_user {
                    Some(name) => step.road_user(name)?.front_m(),
                    None => [station.east_m?, station.north_m?],
                };
                Some(SensorField {
                    station_id: station.station_id,
                    centre_m,
                    range_m,
                })
            })
            .collect()
    }
}

/// Everything one scene map shows.
pub(super) struct Scene<'a> {
    /// Caption.
    pub title: &'a str,
    /// The truth at the map's instant.
    pub step: &'a TruthStep,
    /// The ego's station id, if known.
    pub ego: Option<u32>,
    /// The road users published at that instant.
    pub objects: &'a [&'a PublishedObject],
    /// Sensor ranges to draw.
    pub fields: &'a [SensorField],
    /// Road-side units to mark: station id and position, m.
    pub units: &'a [(u32, [f64; 2])],
    /// The extent asked for (widened to the picture's aspect).
    pub window: Window,
    /// Colours and names.
    pub palette: &'a Palette,
}

type Map<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A polygon filled with `fill` and outlined with `line` (nothing for no points).
fn outlined(
    map: &mut Map<'_, '_>,
    mut points: Vec<(f64, f64)>,
    fill: ShapeStyle,
    line: ShapeStyle,
) -> anyhow::Result<()> {
    let Some(&first) = points.first() else {
        return Ok(());
    };
    map.draw_series(std::iter::once(Polygon::new(points.clone(), fill)))
        .map_err(drawing)?;
    points.push(first);
    map.draw_series(std::iter::once(PathElement::new(points, line)))
        .map_err(drawing)?;
    Ok(())
}

impl Scene<'_> {
    /// The map as an SVG document.
    pub fn svg(&self) -> anyhow::Result<String> {
        let scale = (MAP_PX / self.window.width_m()).min(MAP_PX / self.window.height_m());
        let plot_w = (self.window.width_m() * scale).max(MIN_MAP_WIDTH_PX);
        let plot_h = self.window.height_m() * scale;
        let size = (
            plot_w.ceil() as u32 + Y_LABELS_PX + LEGEND_PX + 30,
            plot_h.ceil() as u32 + X_LABELS_PX + 70,
        );
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            root.fill(&WHITE).map_err(drawing)?;
            let titled = root
                .titled(self.title, ("sans-serif", 24))
                .map_err(drawing)?
                .margin(5, 10, 10, 20);
            let (w, _) = titled.dim_in_pixel();
            let (area, side) = titled.split_horizontally(w.saturating_sub(LEGEND_PX));
            let (w, h) = area.dim_in_pixel();
            let aspect = f64::from(w.saturating_sub(Y_LABELS_PX).max(1))
                / f64::from(h.saturating_sub(X_LABELS_PX).max(1));
            let window = self.window.fitted(aspect);
            let mut map = ChartBuilder::on(&area)
                .x_label_area_size(X_LABELS_PX)
                .y_label_area_size(Y_LABELS_PX)
                .build_cartesian_2d(window.west_m..window.east_m, window.south_m..window.north_m)
                .map_err(drawing)?;
            map.configure_mesh()
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| format!("{v:.0}"))
                .x_desc("east (m)")
                .y_desc("north (m)")
                .label_style(("sans-serif", LABEL_PX))
                .max_light_lines(1)
                .light_line_style(RGBColor(238, 238, 238))
                .bold_line_style(RGBColor(215, 215, 215))
                .draw()
                .map_err(drawing)?;
            self.draw_fields(&mut map)?;
            self.draw_sets(&mut map)?;
            self.draw_truth(&mut map)?;
            self.draw_labels(&mut map, &window)?;
            self.draw_legend(&side)?;
            root.present().map_err(drawing)?;
        }
        Ok(svg)
    }

    /// The rows the map draws sets of, in legend order.
    fn rows(&self) -> Vec<Row> {
        let mut rows: Vec<Row> = self
            .objects
            .iter()
            .flat_map(|o| &o.sources)
            .filter(|s| s.sets.is_some())
            .map(Row::of)
            .collect();
        rows.push(Row::Fused);
        rows.sort_unstable();
        rows.dedup();
        rows
    }

    /// The legend, in the panel beside the map.
    fn draw_legend(&self, panel: &DrawingArea<SVGBackend<'_>, Shift>) -> anyhow::Result<()> {
        let mut items = vec![Item::Swatch("true box".to_owned(), TRUTH_FILL, 1.0, 1)];
        if self.ego.is_some() {
            items.push(Item::Swatch(
                "the ego's true box".to_owned(),
                EGO_FILL,
                1.0,
                1,
            ));
        }
        items.push(Item::Heading("occupancy sets"));
        for row in self.rows() {
            let (fill, width) = set_style(row);
            items.push(Item::Swatch(
                self.palette.label(row),
                self.palette.colour(row),
                fill * 2.0,
                width,
            ));
        }
        if !self.fields.is_empty() {
            items.push(Item::Dashed("sensor range", FIELD_LINE));
        }
        legend::draw(panel, &items)
    }

    fn draw_fields(&self, map: &mut Map<'_, '_>) -> anyhow::Result<()> {
        for field in self.fields {
            let circle: Vec<(f64, f64)> = (0..=96)
                .map(|i| {
                    let a = f64::from(i) * std::f64::consts::TAU / 96.0;
                    (
                        field.centre_m[0] + field.range_m * a.cos(),
                        field.centre_m[1] + field.range_m * a.sin(),
                    )
                })
                .collect();
            map.draw_series(std::iter::once(DashedPathElement::new(
                circle,
                6,
                4,
                FIELD_LINE.stroke_width(1),
            )))
            .map_err(drawing)?;
        }
        Ok(())
    }

    fn draw_truth(&self, map: &mut Map<'_, '_>) -> anyhow::Result<()> {
        for user in &self.step.road_users {
            let ego = user.station_id.is_some() && user.station_id == self.ego;
            let corners: Vec<(f64, f64)> = user.corners().iter().map(|p| (p[0], p[1])).collect();
            let fill = if ego { EGO_FILL } else { TRUTH_FILL };
            outlined(map, corners, fill.filled(), BLACK.stroke_width(1))?;
            // The heading: from the box's centre to the middle of its front.
            let front = user.front_m();
            map.draw_series(std::iter::once(PathElement::new(
                vec![(user.east_m, user.north_m), (front[0], front[1])],
                BLACK.stroke_width(2),
            )))
            .map_err(drawing)?;
        }
        for (_, [e, n]) in self.units {
            map.draw_series(std::iter::once(TriangleMarker::new(
                (*e, *n),
                8,
                BLACK.filled(),
            )))
            .map_err(drawing)?;
        }
        Ok(())
    }

    /// Every source's own occupancy set, then the fused ones on top (the true boxes are drawn
    /// over them).
    fn draw_sets(&self, map: &mut Map<'_, '_>) -> anyhow::Result<()> {
        let mut draw = |set: &PublishedSet, row: Row| -> anyhow::Result<()> {
            let colour = self.palette.colour(row);
            let (fill, width) = set_style(row);
            let points: Vec<(f64, f64)> = set.vertices.iter().map(|p| (p[0], p[1])).collect();
            outlined(
                map,
                points,
                colour.mix(fill).filled(),
                colour.stroke_width(width),
            )
        };
        for object in self.objects {
            for source in &object.sources {
                if let Some(sets) = &source.sets {
                    draw(&sets.occupancy_enu, Row::of(source))?;
                }
            }
        }
        for object in self.objects {
            draw(&object.occupancy_enu, Row::Fused)?;
        }
        Ok(())
    }

    /// Names east of the true boxes and the road-side units, inside `window`.
    fn draw_labels(&self, map: &mut Map<'_, '_>, window: &Window) -> anyhow::Result<()> {
        let font = ("sans-serif", LABEL_PX).into_font();
        let mut labels: Vec<(String, (f64, f64))> = self
            .step
            .road_users
            .iter()
            .map(|u| {
                let east_edge = u.corners().iter().map(|c| c[0]).fold(u.east_m, f64::max);
                let name = if u.station_id.is_some() && u.station_id == self.ego {
                    format!("{} (ego)", u.name)
                } else {
                    u.name.clone()
                };
                (name, (east_edge + 0.8, u.north_m))
            })
            .collect();
        labels.extend(self.units.iter().map(|(id, [e, n])| {
            (
                format!("{} {id}", self.palette.station_name(*id)),
                (e + 1.0, *n),
            )
        }));
        // Text is not clipped to the map: a label whose anchor is outside it is left out.
        let inside = |(e, n): (f64, f64)| {
            (window.west_m..window.east_m).contains(&e)
                && (window.south_m..window.north_m).contains(&n)
        };
        map.draw_series(
            labels
                .into_iter()
                .filter(|(_, at)| inside(*at))
                .map(|(text, at)| Text::new(text, at, font.clone())),
        )
        .map_err(drawing)?;
        Ok(())
    }
}
