//! What every figure of every stage shares: the font, compiled in and registered once per
//! process, so text renders the same on every machine (plotters' bitmap backend has no system
//! fonts), and the legend box.

use std::sync::Once;

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::{DrawingBackend, BLACK, WHITE};
use plotters::style::{register_font, Color, FontStyle};

/// The family name figures ask for; it resolves to the embedded DejaVu Sans.
pub const FONT: &str = "sans-serif";

/// Registers DejaVu Sans (regular and bold) as [`FONT`]. Call before drawing; later calls do
/// nothing.
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A font that fails to parse is a build defect, not an input problem.
        assert!(register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok(), "DejaVu Sans parses");
        assert!(register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok(), "DejaVu Sans Bold parses");
    });
}

/// The series legend every chart draws: labels in [`FONT`] at `size` points on a translucent
/// white box with a black border, at `position` (plotters' own default is `MiddleRight`).
pub fn boxed_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart.configure_series_labels().position(position).label_font((FONT, size)).background_style(WHITE.mix(0.8)).border_style(BLACK).draw()
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;

    #[test]
    fn text_renders_in_the_embedded_font_and_registering_twice_is_harmless() {
        super::register_fonts();
        super::register_fonts();
        let mut buf = vec![255u8; 60 * 20 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (60, 20)).into_drawing_area();
            root.draw_text("Ag", &(super::FONT, 16).into_font().color(&BLACK), (2, 2)).unwrap();
            root.present().unwrap();
        }
        assert!(buf.iter().any(|&b| b < 128), "some pixels are inked");
    }
}
