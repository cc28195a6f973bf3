//! `--plot` of the signal and simulation verbs: each writes a PNG (decoded here: its
//! size, and curves in the series colour) and an SVG (well-formed XML with its text as
//! `<text>` elements); a bad file name is an error that names it, before any work and
//! without leaving a file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spindle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spindle")).current_dir(root()).args(args).output().expect("runs")
}

fn ok(args: &[&str]) -> Output {
    let o = spindle(args);
    assert!(o.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spindle-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The PNG at `path` decoded: (width, height, RGB rows). Handles what the bitmap
/// backend writes: 8-bit RGB or RGBA, not interlaced, the five scanline filters.
fn decode_png(path: &Path) -> (usize, usize, Vec<Vec<[u8; 3]>>) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG signature", path.display());
    let (mut pos, mut idat, mut head) = (8, Vec::new(), None);
    while pos + 8 <= b.len() {
        let len = u32::from_be_bytes(b[pos..pos + 4].try_into().unwrap()) as usize;
        let (kind, data) = (&b[pos + 4..pos + 8], &b[pos + 8..pos + 8 + len]);
        match kind {
            b"IHDR" => {
                let w = u32::from_be_bytes(data[0..4].try_into().unwrap()) as usize;
                let h = u32::from_be_bytes(data[4..8].try_into().unwrap()) as usize;
                assert_eq!((data[8], data[12]), (8, 0), "8-bit, not interlaced");
                head = Some((w, h, data[9]));
            }
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            _ => {}
        }
        pos += 12 + len;
    }
    let (w, h, colour) = head.expect("an IHDR chunk");
    let bpp = match colour {
        2 => 3,
        6 => 4,
        c => panic!("colour type {c}"),
    };
    let raw = miniz_oxide::inflate::decompress_to_vec_zlib(&idat).expect("zlib data");
    let stride = w * bpp;
    assert_eq!(raw.len(), h * (stride + 1), "scanline bytes");
    let mut prev = vec![0u8; stride];
    let mut rows = Vec::with_capacity(h);
    for r in 0..h {
        let line = &raw[r * (stride + 1)..(r + 1) * (stride + 1)];
        let mut cur = line[1..].to_vec();
        for i in 0..stride {
            let a = if i >= bpp { cur[i - bpp] as i32 } else { 0 };
            let (up, c) = (prev[i] as i32, if i >= bpp { prev[i - bpp] as i32 } else { 0 });
            let pred = match line[0] {
                0 => 0,
                1 => a,
                2 => up,
                3 => (a + up) / 2,
                4 => {
                    let p = a + up - c;
                    let (pa, pb, pc) = ((p - a).abs(), (p - up).abs(), (p - c).abs());
                    if pa <= pb && pa <= pc {
                        a
                    } else if pb <= pc {
                        up
                    } else {
                        c
                    }
                }
                f => panic!("filter {f}"),
            };
            cur[i] = (cur[i] as i32 + pred) as u8;
        }
        rows.push(cur.chunks(bpp).map(|p| [p[0], p[1], p[2]]).collect());
        prev = cur;
    }
    (w, h, rows)
}

/// Checks a PNG: its size, some non-white pixels, and pixels of the first series
/// colour (31, 119, 180), i.e. a curve was drawn.
fn check_png(path: &Path, size: (usize, usize)) {
    let (w, h, rows) = decode_png(path);
    assert_eq!((w, h), size, "{}", path.display());
    let px = || rows.iter().flatten();
    let ink = px().filter(|p| **p != [255, 255, 255]).count();
    // grid, text and curves: a few per cent of the pixels at least
    assert!(ink > w * h / 50, "{}: {ink} non-white pixels of {}", path.display(), w * h);
    let blue = px().filter(|p| **p == [31, 119, 180]).count();
    assert!(blue > 200, "{}: {blue} pixels of the first series colour", path.display());
}

/// Checks that `text` is well-formed XML in the subset an SVG writer emits (elements,
/// attributes in double quotes, character data with escaped `<` and `&`), with an `svg`
/// root; returns the character data of its `<text>` elements.
fn check_svg(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut stack, mut texts, mut rest, mut roots) = (Vec::<String>::new(), Vec::new(), text.as_str(), 0);
    let check_chars = |c: &str| {
        let mut it = c.split('&').skip(1);
        assert!(
            it.all(|e| ["lt;", "gt;", "amp;", "quot;", "apos;"].iter().any(|x| e.starts_with(x))),
            "bare & in {c:?}"
        );
    };
    while let Some(i) = rest.find('<') {
        let chars = &rest[..i];
        check_chars(chars);
        if stack.last().is_some_and(|t| t == "text") {
            texts.push(chars.trim().to_string());
        } else if stack.is_empty() {
            assert!(chars.trim().is_empty(), "text outside the root: {chars:?}");
        }
        let j = rest[i..].find('>').map(|j| i + j).expect("unclosed tag");
        let tag = &rest[i + 1..j];
        if tag.starts_with('?') || tag.starts_with('!') {
        } else if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "mismatched </{name}>");
        } else {
            let name = tag.split(|c: char| c.is_whitespace() || c == '/').next().unwrap().to_string();
            assert!(!name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric()), "tag name {name:?}");
            assert_eq!(tag.matches('"').count() % 2, 0, "unbalanced quotes in <{tag}>");
            if stack.is_empty() {
                roots += 1;
                assert_eq!(name, "svg", "root element");
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[j + 1..];
    }
    assert!(stack.is_empty(), "{}: unclosed {stack:?}", path.display());
    assert_eq!(roots, 1, "one root element");
    assert!(rest.trim().is_empty(), "text after the root");
    assert!(!texts.is_empty(), "{}: no <text> element", path.display());
    texts
}

fn has(texts: &[String], needle: &str) -> bool {
    texts.iter().any(|t| t.contains(needle))
}

#[test]
fn simulate_draws_traces_orbit_and_stiffness() {
    let d = scratch("simulate");
    let (out, png, svg) = (d.join("run"), d.join("sim.png"), d.join("sim.svg"));
    let case = "data/cases/outer-1mm.toml";
    ok(&["simulate", case, "--out", s(&out), "--duration", "0.02", "--quiet", "--plot", s(&png)]);
    // four panels of 700 x 460
    check_png(&png, (1400, 920));
    ok(&["simulate", case, "--out", s(&out), "--duration", "0.02", "--quiet", "--plot", s(&svg)]);
    let t = check_svg(&svg);
    for needle in ["acceleration (m/s^2)", "orbit of shaft@0.0", "z displacement (um)", "stiffness (N/um)", "1/BPFO"] {
        assert!(has(&t, needle), "no `{needle}` in the SVG text");
    }
    // the period marked is the kinematic one of the run's summary (bearing-kinematics)
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let b1 = summary["bearing_frequencies_hz"].as_array().unwrap().iter().find(|b| b[0] == "B1").unwrap();
    let period = format!("1/BPFO = {:.2} ms", 1e3 / b1[1]["bpfo"].as_f64().unwrap());
    assert!(has(&t, &period), "no `{period}` in the SVG text");
    // the outputs were written as well, and no temporary file is left
    assert!(out.join("signals.npy").is_file());
    let names: Vec<String> =
        std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(!names.iter().any(|n| n.contains("partial")), "{names:?}");
}

#[test]
fn kurtogram_finds_the_resonance_and_draws_its_map() {
    // impacts ringing a 7 kHz resonance in white noise: the best band holds 7 kHz
    let x = diag::synth::impulse_train(&diag::testing::train(80.0, 7));
    let d = scratch("kurtogram");
    let sig = d.join("impacts.f64");
    std::fs::write(&sig, x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
    let fs = diag::testing::FS.to_string();
    let o = ok(&["kurtogram", s(&sig), "--fs", &fs, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let band = [v["band_hz"][0].as_f64().unwrap(), v["band_hz"][1].as_f64().unwrap()];
    assert!(band[0] < diag::testing::RESONANCE_HZ && diag::testing::RESONANCE_HZ < band[1], "{band:?}");
    // the band `envelope` demodulates without a bearing is this one (same pre-whitening)
    let o = ok(&["envelope", s(&sig), "--fs", &fs, "--json"]);
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["kurtogram_best"], v["best"]);
    let levels = v["kurtogram"]["levels"].as_array().unwrap();
    assert!(levels.len() >= 10, "{} levels", levels.len());
    let (png, svg) = (d.join("k.png"), d.join("k.svg"));
    ok(&["kurtogram", s(&sig), "--fs", &fs, "--plot", s(&png)]);
    // a heat map: the map's dark blue and yellow rather than the series colour
    let (w, h, rows) = decode_png(&png);
    assert_eq!((w, h), (1000, 600));
    let colours: std::collections::HashSet<[u8; 3]> = rows.iter().flatten().copied().collect();
    assert!(colours.len() > 50, "{} colours", colours.len());
    ok(&["kurtogram", s(&sig), "--fs", &fs, "--plot", s(&svg)]);
    let t = check_svg(&svg);
    assert!(has(&t, "spectral kurtosis") && has(&t, "best "), "{t:?}");
    // a level too deep for the record is refused, naming the option
    let o = spindle(&["kurtogram", s(&sig), "--fs", &fs, "--max-level", "40"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--max-level 40"), "{err}");
}

#[test]
fn envelope_and_spectrum_draw_png_and_svg() {
    let d = scratch("envelope");
    let sig = "data/real/mfpt_outer_race_1.f64";
    let (png, svg) = (d.join("e.png"), d.join("e.svg"));
    ok(&["envelope", sig, "--plot", s(&png)]);
    check_png(&png, (1000, 600));
    ok(&["envelope", sig, "--plot", s(&svg)]);
    let t = check_svg(&svg);
    // the verdict in the title and the fault-frequency markers with harmonics
    assert!(has(&t, "verdict outer_race"), "{t:?}");
    for m in ["BPFO", "2BPFO", "3BPFO", "BPFI", "fr"] {
        assert!(t.iter().any(|x| x == m), "no marker {m}: {t:?}");
    }
    let (png, svg) = (d.join("s.png"), d.join("s.svg"));
    ok(&["spectrum", sig, "--plot", s(&png)]);
    check_png(&png, (1000, 600));
    ok(&["spectrum", sig, "--plot", s(&svg)]);
    assert!(has(&check_svg(&svg), "frequency (Hz)"));
}

#[test]
fn bad_plot_names_are_refused_before_any_work() {
    let d = scratch("bad");
    let jpg = d.join("x.jpg");
    let missing = d.join("no-such-dir").join("x.png");
    let sig = "data/real/mfpt_outer_race_1.f64";
    let cases: Vec<Vec<&str>> = vec![
        vec!["spectrum", sig, "--plot", s(&jpg)],
        vec!["envelope", sig, "--plot", s(&jpg)],
        vec!["kurtogram", sig, "--plot", s(&jpg)],
        vec!["kurtogram", sig, "--plot", s(&missing)],
    ];
    for args in &cases {
        let o = spindle(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !err.contains("panicked"), "{args:?}: {err}");
        let path = args[3];
        assert!(err.contains(path), "{args:?}: the error names the path: {err}");
        assert!(err.contains(".png or .svg") || err.contains("does not exist"), "{err}");
    }
    // simulate checks the name first: no run, no output directory
    let out = d.join("run");
    let o = spindle(&["simulate", "data/cases/outer-1mm.toml", "--out", s(&out), "--quiet", "--plot", s(&jpg)]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("x.jpg"));
    assert!(!out.exists(), "simulate ran before refusing the plot name");
    // nor inside the output directory, which simulate replaces as a whole
    let inside = out.join("sim.png");
    let o = spindle(&["simulate", "data/cases/outer-1mm.toml", "--out", s(&out), "--quiet", "--plot", s(&inside)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("inside the output directory"), "{err}");
    assert!(!out.exists());
    // nor for a case that records nothing the figure shows
    let model = root().join("data/spindles/reference.toml").canonicalize().unwrap();
    let case = std::env::temp_dir().join(format!("spindle-plots-{}-rotations.toml", std::process::id()));
    let text = format!(
        "model = {:?}\nspeed_rpm = 1000.0\nduration = 0.01\n[[outputs]]\nat = \"shaft@0.0\"\ndirections = [\"ry\"]\n",
        model.to_str().unwrap()
    );
    std::fs::write(&case, text).unwrap();
    let png = d.join("rot.png");
    let o = spindle(&["simulate", s(&case), "--out", s(&out), "--quiet", "--plot", s(&png)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("nothing to draw"), "{err}");
    std::fs::remove_file(&case).ok();
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "a file was left");
}
