//! The growth grid of a plot: rows are dates, columns platforms; each cell the plot in that
//! dataset's nearest image with its numbers, so growth and destructive sampling show at a glance.

use georay_render::overlay::Font;
use georay_render::RgbaImage;
use glam::Vec2;

use super::draw::{draw_label, paste, TEXT_PX, WHITE};

/// Size of one grid cell's picture, pixels.
pub const CELL_SIZE_PX: [u32; 2] = [360, 240];
/// Space for a cell's caption under its picture, pixels.
const CAPTION_PX: u32 = 2 * TEXT_PX as u32 + 14;
/// Width of the date column on the left, pixels.
const LABEL_COLUMN_PX: u32 = 110;
/// Height of the title and platform header, pixels.
const HEADER_PX: u32 = 2 * TEXT_PX as u32 + 24;
const GAP_PX: u32 = 6;

/// One cell: its picture (already [`CELL_SIZE_PX`]) and caption lines; None draws "no image".
pub struct GridCell {
    pub picture: Option<RgbaImage>,
    pub caption: Vec<String>,
}

/// Composes the grid: `cells[row][column]`, rows labelled by `dates`, columns by `platforms`.
pub fn grid_picture(
    title: &str,
    dates: &[String],
    platforms: &[String],
    cells: &[Vec<GridCell>],
    font: &Font,
) -> RgbaImage {
    let [cw, ch] = CELL_SIZE_PX;
    let cols = platforms.len().max(1) as u32;
    let rows = dates.len().max(1) as u32;
    let width = LABEL_COLUMN_PX + cols * (cw + GAP_PX);
    let height = HEADER_PX + rows * (ch + CAPTION_PX + GAP_PX);
    let mut canvas = RgbaImage::new(width, height, [22, 24, 30, 255]);
    draw_label(&mut canvas, font, title, Vec2::new(6.0, 4.0), WHITE);
    for (c, platform) in platforms.iter().enumerate() {
        let x = LABEL_COLUMN_PX + c as u32 * (cw + GAP_PX);
        draw_label(&mut canvas, font, platform, Vec2::new(x as f32 + 4.0, TEXT_PX + 12.0), WHITE);
    }
    for (r, date) in dates.iter().enumerate() {
        let y = HEADER_PX + r as u32 * (ch + CAPTION_PX + GAP_PX);
        draw_label(&mut canvas, font, date, Vec2::new(6.0, y as f32 + ch as f32 * 0.5), WHITE);
        for (c, cell) in cells.get(r).into_iter().flatten().enumerate() {
            let x = LABEL_COLUMN_PX + c as u32 * (cw + GAP_PX);
            match &cell.picture {
                Some(picture) => paste(&mut canvas, picture, x, y),
                None => {
                    let empty = RgbaImage::new(cw, ch, [45, 45, 50, 255]);
                    paste(&mut canvas, &empty, x, y);
                    draw_label(
                        &mut canvas,
                        font,
                        "no image sees the plot",
                        Vec2::new(x as f32 + 8.0, (y + ch / 2) as f32),
                        WHITE,
                    );
                }
            }
            for (k, line) in cell.caption.iter().enumerate() {
                let at = Vec2::new(x as f32 + 2.0, (y + ch + 4) as f32 + k as f32 * (TEXT_PX + 4.0));
                draw_label(&mut canvas, font, line, at, WHITE);
            }
        }
    }
    canvas
}
