//! The output file: its format from the extension, and the write through a temporary
//! file in the same directory and a rename.

use std::path::{Path, PathBuf};

use crate::{Result, anyhow};

/// An output format, chosen by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.png`: a bitmap.
    Png,
    /// `.svg`: vector graphics, text as `<text>` elements.
    Svg,
}

/// The format of a figure file from its extension (`.png` or `.svg`, any case), after
/// checking that its directory exists; the error names the path. Call it before a long
/// computation whose result is to be drawn.
pub fn check_path(path: &Path) -> Result<Format> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let format = match ext.as_str() {
        "png" => Format::Png,
        "svg" => Format::Svg,
        "" => return Err(anyhow!("{}: no file extension; a figure is written as .png or .svg", path.display())),
        _ => {
            return Err(anyhow!(
                "{}: unknown figure type `.{ext}`; a figure is written as .png or .svg",
                path.display()
            ));
        }
    };
    if path.file_stem().is_none_or(|s| s.is_empty()) {
        return Err(anyhow!("{}: no file name", path.display()));
    }
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
        && !dir.is_dir()
    {
        return Err(anyhow!("{}: the directory {} does not exist", path.display(), dir.display()));
    }
    Ok(format)
}

/// The temporary file of `path`: `.NAME.partial-PID.EXT` in the same directory (the
/// bitmap encoder picks its format from the extension, so EXT is kept).
fn temporary(path: &Path, format: Format) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = match format {
        Format::Png => "png",
        Format::Svg => "svg",
    };
    path.with_file_name(format!(".{name}.partial-{}.{ext}", std::process::id()))
}

/// Runs `write` on the temporary file of `path`, then renames it to `path`; on an error
/// the temporary file is removed and `path` left as it was.
pub(crate) fn write_atomically(path: &Path, format: Format, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temporary(path, format);
    // `write` has dropped its backend when it returns: a bitmap backend saves what it
    // has on drop, so the removal comes after
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(anyhow!("{}: {}", path.display(), e.0));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow!("renaming {} to {}: {e}", tmp.display(), path.display())
    })
}

/// Draws a figure of `$size` pixels into `$path` in the format of its extension:
/// `$body` (a block returning `Result<()>`) is run with `$root`, the white root drawing
/// area, once for the backend of that format.
macro_rules! render {
    ($path:expr, $size:expr, |$root:ident| $body:block) => {{
        use plotters::prelude::*;
        let path: &std::path::Path = $path;
        let size: (u32, u32) = $size;
        $crate::register_font();
        let format = $crate::render::check_path(path)?;
        $crate::render::write_atomically(path, format, |tmp| match format {
            $crate::Format::Png => {
                let $root = BitMapBackend::new(tmp, size).into_drawing_area();
                $root.fill(&WHITE).map_err($crate::pe)?;
                // a closure, so that `?` in the body returns here
                #[allow(clippy::redundant_closure_call)]
                let drawn: $crate::Result<()> = (|| $body)();
                drawn?;
                $root.present().map_err($crate::pe)
            }
            $crate::Format::Svg => {
                let mut text = String::new();
                {
                    let $root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                    $root.fill(&WHITE).map_err($crate::pe)?;
                    // a closure, so that `?` in the body returns here
                    #[allow(clippy::redundant_closure_call)]
                    let drawn: $crate::Result<()> = (|| $body)();
                    drawn?;
                    $root.present().map_err($crate::pe)?;
                }
                std::fs::write(tmp, text).map_err(|e| $crate::anyhow!("writing {}: {e}", tmp.display()))
            }
        })
    }};
}
pub(crate) use render;
