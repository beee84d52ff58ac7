//! A legend in a panel of its own beside a chart (plotters' legend sits inside the chart,
//! over what it labels): one line per item, top to bottom.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::drawing;

/// Font of the legend (plotters draws SVG text at 0.8 of it), px.
pub(super) const LEGEND_FONT_PX: u32 = 18;
/// Width of a legend panel, px.
pub(super) const LEGEND_PX: u32 = 260;

/// A line of a legend.
pub(super) enum Item {
    /// A heading over the lines below it.
    Heading(&'static str),
    /// A filled box: its name, colour, fill opacity and outline width.
    Swatch(String, RGBColor, f64, u32),
    /// A line: its name, colour and width.
    Line(String, RGBColor, u32),
    /// A dashed grey line.
    Dashed(&'static str, RGBColor),
    /// A cross.
    Cross(&'static str),
}

/// Draws `items` in `panel`, from its top left corner.
pub(super) fn draw(
    panel: &DrawingArea<SVGBackend<'_>, Shift>,
    items: &[Item],
) -> anyhow::Result<()> {
    let font: TextStyle = ("sans-serif", LEGEND_FONT_PX).into_font().into();
    let size = LEGEND_FONT_PX as i32;
    for (i, item) in items.iter().enumerate() {
        let y = 10 + i as i32 * (size + 8);
        let mid = y + size / 2 - 2;
        let swatch = [(15, y), (40, y + size - 4)];
        let text = match item {
            Item::Heading(text) => {
                panel.draw_text(text, &font, (15, y)).map_err(drawing)?;
                continue;
            }
            Item::Swatch(text, colour, fill, width) => {
                panel
                    .draw(&Rectangle::new(swatch, colour.mix(*fill).filled()))
                    .map_err(drawing)?;
                panel
                    .draw(&Rectangle::new(swatch, colour.stroke_width(*width)))
                    .map_err(drawing)?;
                text.as_str()
            }
            Item::Line(text, colour, width) => {
                panel
                    .draw(&PathElement::new(
                        vec![(15, mid), (40, mid)],
                        colour.stroke_width(*width),
                    ))
                    .map_err(drawing)?;
                text.as_str()
            }
            Item::Dashed(text, colour) => {
                panel
                    .draw(&DashedPathElement::new(
                        vec![(15, mid), (40, mid)],
                        6,
                        4,
                        colour.stroke_width(1),
                    ))
                    .map_err(drawing)?;
                text
            }
            Item::Cross(text) => {
                panel
                    .draw(&Cross::new((27, mid), 5, BLACK.stroke_width(2)))
                    .map_err(drawing)?;
                text
            }
        };
        panel.draw_text(text, &font, (48, y)).map_err(drawing)?;
    }
    Ok(())
}
