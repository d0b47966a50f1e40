//! What every picture shares: the bundled font and PNG files.

use std::io::Write;
use std::path::Path;

use plotters::style::FontStyle;

use crate::error::OutputError;

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled DejaVu Sans once (every picture's text uses it, so
/// nothing is looked up on the system).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A plotters backend error (a bug: the backends draw into memory).
pub(crate) fn backend<E: std::fmt::Debug>(e: E) -> OutputError {
    OutputError::Draw { file: "a picture".into(), message: format!("{e:?}") }
}

/// Writes an RGB buffer drawn by plotters' bitmap backend as a PNG file (whole or not at all).
pub fn write_png(path: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), OutputError> {
    let mut file = grasp_io::AtomicFile::create(path)?;
    {
        let mut enc = png::Encoder::new(&mut file, size.0, size.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_filter(png::FilterType::Paeth);
        let written = enc.write_header().and_then(|mut w| w.write_image_data(rgb));
        written.map_err(|e| match e {
            png::EncodingError::IoError(e) => OutputError::Io(grasp_io::IoError::from_io(e, path)),
            other => OutputError::Draw { file: path.display().to_string(), message: other.to_string() },
        })?;
    }
    file.flush().map_err(|e| OutputError::Io(grasp_io::IoError::from_io(e, path)))?;
    file.commit()?;
    Ok(())
}
