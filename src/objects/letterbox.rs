//! Letterboxing an image into a detector's input (the YOLO convention): scaled by
//! s = min(W_in / W, H_in / H) keeping the aspect ratio, centred, the border grey (114 / 255);
//! RGB in 0..1, NCHW. Boxes come back through x_image = (x_input - pad_x) / s.

use image::RgbImage;

/// The grey of the border, as the Ultralytics exporters train with it.
pub const PAD_GREY: f32 = 114.0 / 255.0;

/// How an image sits in the model input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Letterbox {
    /// Input pixels per image pixel (the same on both axes).
    pub scale: f64,
    /// Left and top border, input pixels.
    pub pad_px: [f64; 2],
    /// Size of the scaled image inside the input (width, height), pixels.
    pub inner_px: [u32; 2],
    /// The model input, width and height.
    pub input_px: [u32; 2],
    /// The original image, width and height.
    pub image_px: [u32; 2],
}

impl Letterbox {
    /// The placement of an `image_px` image in an `input_px` input.
    pub fn new(image_px: [u32; 2], input_px: [u32; 2]) -> Self {
        let [w, h] = image_px.map(|v| f64::from(v.max(1)));
        let [wi, hi] = input_px.map(f64::from);
        let scale = (wi / w).min(hi / h);
        // Rounded like the exporters' `round(w * s)`, at least one pixel, at most the input.
        let inner_px = [
            ((w * scale).round() as u32).clamp(1, input_px[0].max(1)),
            ((h * scale).round() as u32).clamp(1, input_px[1].max(1)),
        ];
        // Centred; an odd remainder puts the extra pixel right / bottom.
        let pad_px = [0, 1].map(|k| f64::from(input_px[k].saturating_sub(inner_px[k]) / 2));
        Self { scale, pad_px, inner_px, input_px, image_px }
    }

    /// A box `[x1, y1, x2, y2]` in input pixels back to image pixels, clipped to the image;
    /// None when nothing of it is left inside the image.
    pub fn box_to_image(&self, box_input_px: [f64; 4]) -> Option<[f64; 4]> {
        let [px, py] = self.pad_px;
        let (w, h) = (f64::from(self.image_px[0]), f64::from(self.image_px[1]));
        let x = |v: f64| ((v - px) / self.scale).clamp(0.0, w);
        let y = |v: f64| ((v - py) / self.scale).clamp(0.0, h);
        let b = [x(box_input_px[0]), y(box_input_px[1]), x(box_input_px[2]), y(box_input_px[3])];
        (b[2] > b[0] && b[3] > b[1]).then_some(b)
    }

    /// The model input for `image`: `[1, 3, H_in, W_in]` row-major, RGB in 0..1, the border grey.
    pub fn input_tensor(&self, image: &RgbImage) -> Vec<f32> {
        let [wi, hi] = self.input_px.map(|v| v as usize);
        let resized =
            image::imageops::resize(image, self.inner_px[0], self.inner_px[1], image::imageops::FilterType::Triangle);
        let mut out = vec![PAD_GREY; 3 * wi * hi];
        let (px, py) = (self.pad_px[0] as usize, self.pad_px[1] as usize);
        for (x, y, pixel) in resized.enumerate_pixels() {
            let (xi, yi) = (x as usize + px, y as usize + py);
            if xi < wi && yi < hi {
                for c in 0..3 {
                    out[(c * hi + yi) * wi + xi] = f32::from(pixel[c]) / 255.0;
                }
            }
        }
        out
    }
}
