//! Corrupted and hostile inputs, one test per bug class: declared sizes beyond the
//! file or the limits, overflowing size arithmetic, decompression bombs, long error
//! messages, unsupported dtypes. Every refusal must name the file, the field and the
//! value, and never panic, abort, hang or yield NaN.
mod common;
use common::*;
use diag::DiagError;
use diag::io::*;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("diag-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn err_text<T>(r: Result<T, DiagError>) -> String {
    match r {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

/// Longest message any reader error may have (bytes).
const MAX_MESSAGE: usize = 400;

fn assert_all(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "`{p}` missing from: {e}");
    }
    assert!(e.len() <= MAX_MESSAGE, "{} bytes: {e}", e.len());
}

/// Struct `name` with `dims` and the given field names, with one empty miMATRIX per
/// field (as if a single element were present).
fn struct_with_dims(name: &str, dims: &[i32], fields: &[&str]) -> Vec<u8> {
    let flen = 8usize;
    let mut names = Vec::new();
    for f in fields {
        let mut b = f.as_bytes().to_vec();
        b.resize(flen, 0);
        names.extend(b);
    }
    let mut body = Vec::new();
    body.extend((5u32 | (4u32 << 16)).to_le_bytes());
    body.extend((flen as i32).to_le_bytes());
    body.extend(el(1, &names));
    for _ in fields {
        body.extend(doubles("", &[1.0]));
    }
    matrix(name, 2, dims, &body)
}

fn mat_err(bytes: &[u8], name: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    let e = err_text(MatFile::open(&p));
    // the same refusal through the generic and the in-memory entry points
    let e2 = err_text(read_signal(&p, &ReadOptions::default()));
    assert!(e2.len() <= MAX_MESSAGE, "{e2}");
    let e3 = err_text(read_signal_bytes("mat", bytes, None));
    assert!(e3.len() <= MAX_MESSAGE, "{e3}");
    e
}

// ---- bug class: declared array sizes beyond the file (MAT dims) ----

#[test]
fn mat_struct_dims_beyond_the_file_are_refused_before_allocation() {
    // a struct whose dims ask for 2^31-1 x 24 elements (about 51e9 values; the reader
    // used to abort on allocating them)
    let e = mat_err(&mat_file(&[struct_with_dims("bearing", &[i32::MAX, 24], &["gs", "sr", "rate"])]), "sdims.mat");
    assert_all(&e, &["sdims.mat", "struct `bearing`", "dims", "2147483647x24", "bytes present"]);
    // the same inside a compressed element
    let c = compressed(&struct_with_dims("bearing", &[100_000_000, 1], &["gs"]));
    let e = mat_err(&mat_file(&[c]), "sdims-z.mat");
    assert_all(&e, &["sdims-z.mat", "dims", "100000000x1"]);
    // a field-less struct with huge dims costs no bytes but one row per element
    let mut body = Vec::new();
    body.extend((5u32 | (4u32 << 16)).to_le_bytes());
    body.extend(8i32.to_le_bytes());
    body.extend(el(1, &[]));
    let e = err_text(MatFile::parse(&mat_file(&[matrix("s", 2, &[i32::MAX, i32::MAX], &body)]), Path::new("nf.mat")));
    assert_all(&e, &["nf.mat", "dims", "2147483647x2147483647"]);
}

#[test]
fn mat_cell_dims_beyond_the_file_are_refused_before_allocation() {
    let e = mat_err(&mat_file(&[matrix("c", 1, &[i32::MAX, 1000], &doubles("", &[1.0]))]), "cdims.mat");
    assert_all(&e, &["cdims.mat", "cell `c`", "dims", "2147483647x1000"]);
}

#[test]
fn mat_dims_overflow_and_negative_dims_are_refused() {
    let body = el(9, &[0u8; 8]);
    let e = mat_err(&mat_file(&[matrix("x", 6, &[i32::MAX, i32::MAX, i32::MAX, i32::MAX, i32::MAX], &body)]), "ov.mat");
    assert_all(&e, &["ov.mat", "`x`", "dims", "overflows"]);
    let e = mat_err(&mat_file(&[matrix("x", 6, &[-5, 1], &body)]), "neg.mat");
    assert_all(&e, &["neg.mat", "`x`", "dims", "-5x1", "negative"]);
    // dims that disagree with the data present
    let e = mat_err(&mat_file(&[matrix("x", 6, &[1_000_000, 1], &body)]), "mis.mat");
    assert_all(&e, &["mis.mat", "`x`", "dims", "1000000x1", "1 values"]);
}

#[test]
fn mat_element_sizes_beyond_the_file_are_refused() {
    // top-level element declaring 4 GB
    let mut f = header();
    f.extend(14u32.to_le_bytes());
    f.extend(0xffff_fff0u32.to_le_bytes());
    f.extend([0u8; 64]);
    let e = mat_err(&f, "elsize.mat");
    assert_all(&e, &["elsize.mat", "data size 4294967280 bytes", "truncated"]);
    // small element claiming more than 4 bytes
    let mut f = header();
    f.extend((14u32 | (7u32 << 16)).to_le_bytes());
    f.extend([0u8; 4]);
    let e = mat_err(&f, "small.mat");
    assert_all(&e, &["small.mat", "data size 7 bytes"]);
    // struct field-name length 0 and absurdly large
    for flen in [0i32, -1, i32::MAX] {
        let mut body = Vec::new();
        body.extend((5u32 | (4u32 << 16)).to_le_bytes());
        body.extend(flen.to_le_bytes());
        body.extend(el(1, b"gs\0\0\0\0\0\0"));
        let e = mat_err(&mat_file(&[matrix("s", 2, &[1, 1], &body)]), "flen.mat");
        assert_all(&e, &["flen.mat", "struct `s`", "field-name length", &flen.to_string()]);
    }
}

#[test]
fn mat_deep_nesting_is_refused() {
    let mut e = doubles("", &[1.0]);
    for _ in 0..40 {
        e = matrix("c", 1, &[1, 1], &e);
    }
    let t = mat_err(&mat_file(&[e]), "deep.mat");
    assert_all(&t, &["deep.mat", "nested more than 32 deep"]);
}

// ---- bug class: unbounded decompression (zlib bombs) ----

#[test]
fn mat_zlib_bomb_is_capped_by_the_declared_size_and_the_limit() {
    // 1. the inner tag declares more than the remaining budget: refused before inflating
    let mut inner = Vec::new();
    inner.extend(14u32.to_le_bytes());
    inner.extend(0xffff_0000u32.to_le_bytes());
    inner.extend(vec![0u8; 1 << 16]);
    let f = mat_file(&[compressed(&inner)]);
    let limits = Limits { max_decompressed_bytes: 1 << 30, ..Limits::default() };
    let e = err_text(MatFile::parse_with(&f, Path::new("bomb.mat"), &limits));
    assert_all(&e, &["bomb.mat", "inner data size 4294901768 bytes", "decompression limit"]);
    // 2. a stream that runs on far past its declared element stops at the element:
    //    a 20-element double followed by 64 MiB of zeros is refused after 217 bytes
    let mut inner = doubles("x", &[0.5; 20]);
    let tail = vec![0u8; 64 << 20];
    inner.extend(&tail);
    drop(tail);
    let zc = miniz_oxide::deflate::compress_to_vec_zlib(&inner, 1);
    drop(inner);
    assert!(zc.len() < 2 << 20, "{}", zc.len());
    let f = mat_file(&[compressed_raw(zc)]);
    let t = std::time::Instant::now();
    let e = err_text(MatFile::parse(&f, Path::new("runon.mat")));
    assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
    assert_all(&e, &["runon.mat", "more than its inner data size 224 bytes"]);
    // 3. honest elements beyond the per-file budget: the second is refused
    let big = compressed(&doubles("a", &vec![1.0; 1 << 17]));
    let f = mat_file(&[big.clone(), big]);
    let limits = Limits { max_decompressed_bytes: 3 << 19, ..Limits::default() };
    let e = err_text(MatFile::parse_with(&f, Path::new("budget.mat"), &limits));
    assert_all(&e, &["budget.mat", "decompression limit", "1572864"]);
}

// ---- bug class: buffers formatted into error messages ----

#[test]
fn corrupt_zlib_stream_gives_a_short_message() {
    // 8 MB of varied data compressed, then the stream broken near its end: the
    // decompressor's partial output (megabytes) must not reach the message
    let x: Vec<f64> = (0..1_000_000i64).map(|i| ((i * 7919) % 1000) as f64).collect();
    let mut z = miniz_oxide::deflate::compress_to_vec_zlib(&doubles("x", &x), 1);
    let n = z.len();
    for b in &mut z[n - 64..n - 8] {
        *b = 0xff;
    }
    let f = mat_file(&[compressed_raw(z)]);
    let e = mat_err(&f, "zlib.mat");
    assert_all(&e, &["zlib.mat", "compressed element at byte 128"]);
    // truncated stream
    let mut z = miniz_oxide::deflate::compress_to_vec_zlib(&doubles("x", &x), 1);
    z.truncate(z.len() / 2);
    let e = mat_err(&mat_file(&[compressed_raw(z)]), "zlib2.mat");
    assert_all(&e, &["zlib2.mat", "corrupt compressed"]);
}

#[test]
fn long_names_and_cells_are_clipped_in_messages() {
    // a 1 MB variable name that is not numeric
    let long = "n".repeat(1 << 20);
    let f = mat_file(&[matrix(&long, 4, &[1, 1], &el(16, b"a"))]);
    let p = tmp("longname.mat");
    std::fs::write(&p, &f).unwrap();
    let e = err_text(read_signal(&p, &ReadOptions { var: Some(long.clone()) }));
    assert_all(&e, &["longname.mat", "is not numeric", "bytes)"]);
    let e = err_text(read_signal(&p, &ReadOptions { var: Some(long.clone() + "x") }));
    assert_all(&e, &["longname.mat", "no variable"]);
    // many variables, none chosen: the listing is cut
    let vars: Vec<Vec<u8>> = (0..5000).map(|i| doubles(&format!("v{i}"), &[1.0, 2.0])).collect();
    let e = err_text(read_signal_bytes("mat", &mat_file(&vars), None));
    assert_all(&e, &["<bytes>.mat", "v0 (numeric 2x1)", "more"]);
    // CSV: a 1 MB non-numeric cell, a 1 MB header, a 1 MB column name
    let csv = format!("1.0\n{long}\n");
    let e = err_text(read_signal_bytes("csv", csv.as_bytes(), None));
    assert_all(&e, &["<bytes>.csv", "line 2", "is not a number"]);
    let csv = format!("{}\n1,2\n", vec!["h"; 100_000].join(","));
    let e = err_text(read_signal_bytes("csv", csv.as_bytes(), None));
    assert_all(&e, &["100000 columns", "choose one"]);
    let e = err_text(read_signal_bytes("csv", csv.as_bytes(), Some(&long)));
    assert_all(&e, &["no variable", "h, h"]);
    // NPY: a 60 kB descr and shape
    let e = err_text(read_signal_bytes("npy", &npy(1, &"x".repeat(60_000), "(3,)", &[0; 24]), None));
    assert_all(&e, &["descr", "not supported"]);
    let shape = format!("({})", vec!["2"; 20_000].join(", "));
    let e = err_text(read_signal_bytes("npy", &npy(1, "<f8", &shape, &[0; 8]), None));
    assert_all(&e, &["shape (2, 2, 2", "bytes)"]);
    // a very long path keeps its file name
    let dir = tmp(&"d".repeat(200));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("trunc.f64");
    std::fs::write(&p, [0u8; 13]).unwrap();
    let e = err_text(read_signal(&p, &ReadOptions::default()));
    assert_all(&e, &["trunc.f64", "data size 13 bytes"]);
}

// ---- NPY: shapes, overflow, dtypes ----

fn npy_err(bytes: &[u8], name: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    let e = err_text(read_npy(&p));
    assert!(err_text(read_signal_bytes("npy", bytes, None)).len() <= MAX_MESSAGE);
    e
}

#[test]
fn npy_shape_overflow_is_refused_not_wrapped() {
    // 2^61 f8 values are 2^64 bytes: the byte count wrapped to 0 and the file read as
    // however many samples were present
    let data: Vec<u8> = (0..1000).flat_map(|i| (i as f64).to_le_bytes()).collect();
    let e = npy_err(&npy(1, "<f8", "(2305843009213693952,)", &data), "wrap.npy");
    assert_all(&e, &["wrap.npy", "shape (2305843009213693952,)"]);
    let e = npy_err(&npy(1, "<f4", "(4611686018427387904, 1)", &data), "wrap4.npy");
    assert_all(&e, &["wrap4.npy", "shape (4611686018427387904, 1)"]);
    // the element count itself overflows
    let e = npy_err(&npy(1, "<f8", "(4294967296, 4294967296, 0)", &data), "prod.npy");
    assert_all(&e, &["prod.npy", "shape (4294967296, 4294967296, 0)", "overflows"]);
    // larger than usize
    let e = npy_err(&npy(1, "<f8", "(99999999999999999999999,)", &data), "huge.npy");
    assert_all(&e, &["huge.npy", "shape (99999999999999999999999,)", "integers"]);
    let e = npy_err(&npy(1, "<f8", "(-3,)", &data), "negshape.npy");
    assert_all(&e, &["negshape.npy", "shape (-3,)"]);
}

#[test]
fn npy_shape_beyond_the_file_and_the_limit_is_refused() {
    let e = npy_err(&npy(2, "<f8", "(1000000000,)", &[0u8; 64]), "big.npy");
    assert_all(&e, &["big.npy", "shape (1000000000,)", "exceed the limit of 268435456 samples"]);
    let e = npy_err(&npy(2, "<f8", "(1000000,)", &[0u8; 64]), "short.npy");
    assert_all(&e, &["short.npy", "shape (1000000,)", "data size 8000000 bytes", "64 present"]);
    let small = Limits { max_samples: 4, ..Limits::default() };
    let e = err_text(parse_npy(&npy(1, "<f8", "(5,)", &[0u8; 40]), Path::new("lim.npy"), &small));
    assert_all(&e, &["lim.npy", "shape (5,)", "5 samples exceed the limit of 4"]);
    // header length beyond the file
    let mut b = npy(2, "<f8", "(1,)", &[0u8; 8]);
    b[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = npy_err(&b, "hlen.npy");
    assert_all(&e, &["hlen.npy", "header length 4294967295 bytes"]);
}

#[test]
fn npy_integer_and_big_endian_dtypes_convert_to_f64() {
    let v = [-3i64, 0, 7, 12000];
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("<i2", v.iter().flat_map(|&x| (x as i16).to_le_bytes()).collect()),
        (">i2", v.iter().flat_map(|&x| (x as i16).to_be_bytes()).collect()),
        ("<i4", v.iter().flat_map(|&x| (x as i32).to_le_bytes()).collect()),
        (">i4", v.iter().flat_map(|&x| (x as i32).to_be_bytes()).collect()),
        ("<i8", v.iter().flat_map(|&x| x.to_le_bytes()).collect()),
        (">i8", v.iter().flat_map(|&x| x.to_be_bytes()).collect()),
        ("<f4", v.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect()),
        (">f4", v.iter().flat_map(|&x| (x as f32).to_be_bytes()).collect()),
        ("<f8", v.iter().flat_map(|&x| (x as f64).to_le_bytes()).collect()),
        (">f8", v.iter().flat_map(|&x| (x as f64).to_be_bytes()).collect()),
    ];
    for (d, data) in cases {
        let p = tmp("int.npy");
        std::fs::write(&p, npy(1, d, "(4,)", &data)).unwrap();
        assert_eq!(read_npy(&p).unwrap(), vec![-3.0, 0.0, 7.0, 12000.0], "{d}");
        let s = read_signal_bytes("npy", &npy(1, d, "(1, 4)", &data), None).unwrap();
        assert_eq!(s.samples, vec![-3.0, 0.0, 7.0, 12000.0], "{d}");
    }
    // extremes of i2 and i8
    let d: Vec<u8> = [i16::MIN, i16::MAX].iter().flat_map(|x| x.to_le_bytes()).collect();
    assert_eq!(read_signal_bytes("npy", &npy(1, "<i2", "(2,)", &d), None).unwrap().samples, vec![-32768.0, 32767.0]);
    let d: Vec<u8> = [i64::MIN].iter().flat_map(|x| x.to_le_bytes()).collect();
    assert_eq!(
        read_signal_bytes("npy", &npy(1, "<i8", "(1,)", &d), None).unwrap().samples,
        vec![-9.223372036854776e18]
    );
}

#[test]
fn npy_other_dtypes_are_refused_by_name() {
    for d in ["<u2", "|u1", "|i1", "<c16", "|b1", "|S10", "<M8[ns]", "O", "<f2", "<f16"] {
        let e = npy_err(&npy(1, d, "(1,)", &[0u8; 32]), "dtype.npy");
        assert_all(&e, &["dtype.npy", "descr", d, "not supported"]);
    }
    // a structured dtype
    let e = npy_err(&npy(1, "[('a', '<f8')]", "(1,)", &[0u8; 8]), "rec.npy");
    assert_all(&e, &["rec.npy", "descr"]);
}

// ---- WAV: declared chunk sizes ----

fn wav(tag: u16, nch: u16, rate: u32, bits: u16, align: u16, data: &[u8], data_size: Option<u32>) -> Vec<u8> {
    let mut fmt = Vec::new();
    fmt.extend(tag.to_le_bytes());
    fmt.extend(nch.to_le_bytes());
    fmt.extend(rate.to_le_bytes());
    fmt.extend((rate * align as u32).to_le_bytes());
    fmt.extend(align.to_le_bytes());
    fmt.extend(bits.to_le_bytes());
    let mut v = b"RIFF".to_vec();
    v.extend(((36 + data.len()) as u32).to_le_bytes());
    v.extend(b"WAVEfmt ");
    v.extend(16u32.to_le_bytes());
    v.extend(fmt);
    v.extend(b"data");
    v.extend(data_size.unwrap_or(data.len() as u32).to_le_bytes());
    v.extend(data);
    v
}

fn wav_err(bytes: &[u8], name: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    let e = err_text(read_wav(&p, 0));
    assert!(err_text(read_signal_bytes("wav", bytes, None)).len() <= MAX_MESSAGE);
    e
}

#[test]
fn wav_declared_data_size_beyond_the_file_is_refused() {
    // a data chunk declaring 4 GB over 100 bytes (the sample iterator's size hint
    // came from this declaration)
    let e = wav_err(&wav(1, 1, 8000, 16, 2, &[0u8; 100], Some(0xffff_fff0)), "size.wav");
    assert_all(&e, &["size.wav", "data size 4294967280 bytes", "100 present"]);
    // another chunk declaring more than the file
    let mut b = wav(1, 1, 8000, 16, 2, &[0u8; 4], None);
    b[16..20].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = wav_err(&b, "fmtsize.wav");
    assert_all(&e, &["fmtsize.wav", "chunk `fmt `", "4294967295 bytes"]);
    let small = Limits { max_samples: 10, ..Limits::default() };
    let e = err_text(parse_wav(&wav(1, 1, 8000, 16, 2, &[0u8; 22], None), 0, Path::new("lim.wav"), &small));
    assert_all(&e, &["lim.wav", "data size", "11 samples exceed the limit of 10"]);
}

#[test]
fn wav_malformed_format_fields_are_refused() {
    let d = [0u8; 16];
    for (tag, nch, rate, bits, align, what) in [
        (1u16, 0u16, 8000u32, 16u16, 2u16, "channels 0"),
        (1, 1, 0, 16, 2, "sample rate 0"),
        (1, 1, 8000, 0, 2, "bits per sample 0"),
        (1, 1, 8000, 16, 0, "block align 0"),
        (1, 2, 8000, 16, 3, "block align 3"),
        (1, 1, 8000, 40, 5, "format tag 1 with 5-byte"),
        (3, 1, 8000, 16, 2, "format tag 3 with 2-byte"),
        (2, 1, 8000, 4, 1, "format tag 2"),
        (1, 1, 8000, 24, 2, "bits per sample 24"),
    ] {
        let e = wav_err(&wav(tag, nch, rate, bits, align, &d, None), "fmt.wav");
        assert_all(&e, &["fmt.wav", what]);
    }
    let e = wav_err(&wav(1, 2, 8000, 16, 4, &[0u8; 6], None), "odd.wav");
    assert_all(&e, &["odd.wav", "data size 6 bytes"]);
    let e = err_text(read_signal_bytes("wav", b"RIFF\0\0\0\0WAVE", None));
    assert_all(&e, &["<bytes>.wav", "no `data` chunk"]);
}

#[test]
fn wav_sample_formats_scale_to_full_scale() {
    // 24-bit PCM
    let d: Vec<u8> = [-4_194_304i32, 4_194_304].iter().flat_map(|v| v.to_le_bytes()[..3].to_vec()).collect();
    let s = read_signal_bytes("wav", &wav(1, 1, 1000, 24, 3, &d, None), None).unwrap();
    assert_eq!(s.samples, vec![-0.5, 0.5]);
    assert_eq!(s.fs, Some(1000.0));
    // 8-bit unsigned PCM
    let s = read_signal_bytes("wav", &wav(1, 1, 1000, 8, 1, &[0, 128, 192], None), None).unwrap();
    assert_eq!(s.samples, vec![-1.0, 0.0, 0.5]);
    // 32-bit float, 64-bit float, second channel
    let d: Vec<u8> = [0.25f32, -0.75].iter().flat_map(|v| v.to_le_bytes()).collect();
    let s = read_signal_bytes("wav", &wav(3, 2, 1000, 32, 8, &d, None), Some("1")).unwrap();
    assert_eq!(s.samples, vec![-0.75]);
    let d: Vec<u8> = [0.125f64, f64::NAN].iter().flat_map(|v| v.to_le_bytes()).collect();
    let e = err_text(read_signal_bytes("wav", &wav(3, 1, 1000, 64, 8, &d, None), None));
    assert_all(&e, &["sample 1 is NaN"]);
}

// ---- f64, CSV and sidecars ----

#[test]
fn f64_csv_over_the_sample_limit_are_refused() {
    let small = Limits { max_samples: 3, ..Limits::default() };
    let e = err_text(parse_f64(&[0u8; 32], Path::new("lim.f64"), &small));
    assert_all(&e, &["lim.f64", "data size", "4 samples exceed the limit of 3"]);
    let e = err_text(parse_csv(b"1\n2\n3\n4\n", None, Path::new("lim.csv"), &small));
    assert_all(&e, &["lim.csv", "line 4", "limit of 3 samples"]);
    let e = err_text(read_signal_bytes("csv", b"1.0\n\xff\xfe\n", None));
    assert_all(&e, &["<bytes>.csv", "not UTF-8", "offset 4"]);
    assert_eq!(read_signal_bytes("csv", "\u{feff}x\n1\n2\n".as_bytes(), None).unwrap().samples, vec![1.0, 2.0]);
    let e = err_text(read_signal_bytes("csv", b"1e999\n", None));
    assert_all(&e, &["sample 0 is inf"]);
}

#[test]
fn sidecar_bad_fields_are_refused_by_name() {
    let p = Path::new("s.json");
    for (json, parts) in [
        (r#"{"sampling_rate_hz": -1}"#, &["s.json", "sampling rate -1"][..]),
        (r#"{"shaft_speed_rpm": 0}"#, &["shaft speed 0"][..]),
        (r#"[1, 2]"#, &["not a JSON object"][..]),
        (r#"{"fs": 1e999}"#, &["not valid JSON"][..]),
        (
            r#"{"bearing": {"n_balls": 1e300, "ball_diameter_mm": 5, "pitch_diameter_mm": 30}}"#,
            &["bearing.n_rolling_elements = 1e300"][..],
        ),
        (
            r#"{"bearing": {"n_balls": 8.5, "ball_diameter_mm": 5, "pitch_diameter_mm": 30}}"#,
            &["bearing.n_rolling_elements = 8.5"][..],
        ),
        (r#"{"bearing": {"n_balls": 8, "ball_diameter_mm": 50, "pitch_diameter_mm": 30}}"#, &["pitch_diameter"][..]),
    ] {
        let e = err_text(parse_sidecar(json.as_bytes(), p));
        assert_all(&e, parts);
    }
    let deep = "[".repeat(100_000);
    let e = err_text(parse_sidecar(deep.as_bytes(), p));
    assert_all(&e, &["not valid JSON"]);
    let big = format!("{{\"x\": \"{}\"}}", "a".repeat(2 << 20));
    let e = err_text(parse_sidecar(big.as_bytes(), p));
    assert_all(&e, &["sidecar size", "exceeds the limit"]);
}

// ---- many corrupted files: messages stay short, nothing panics or yields NaN ----

/// A small deterministic generator (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn valid_files() -> Vec<(&'static str, Vec<u8>)> {
    let x: Vec<f64> = (0..64).map(|i| (i as f64 * 0.3).sin()).collect();
    let d8: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
    let i2: Vec<u8> = x.iter().flat_map(|v| ((v * 1000.0) as i16).to_le_bytes()).collect();
    let mut s = Vec::new();
    s.extend((5u32 | (4u32 << 16)).to_le_bytes());
    s.extend(8i32.to_le_bytes());
    s.extend(el(1, b"gs\0\0\0\0\0\0sr\0\0\0\0\0\0"));
    s.extend(doubles("", &x));
    s.extend(doubles("", &[1000.0]));
    let st = matrix("bearing", 2, &[1, 1], &s);
    let csv: String = std::iter::once("t,accel\n".to_string())
        .chain(x.iter().enumerate().map(|(i, v)| format!("{i},{v}\n")))
        .collect();
    vec![
        ("mat", mat_file(&[doubles("x", &x), doubles("fs", &[100.0])])),
        ("mat", mat_file(&[compressed(&st)])),
        ("mat", mat_file(&[st.clone(), matrix("c", 1, &[1, 2], &[doubles("", &x), doubles("", &x)].concat())])),
        ("npy", npy(1, "<f8", "(64,)", &d8)),
        ("npy", npy(2, "<i2", "(64, 1)", &i2)),
        ("csv", csv.into_bytes()),
        ("wav", wav(1, 2, 8000, 16, 4, &[&i2[..], &i2[..]].concat(), None)),
        ("wav", wav(3, 1, 8000, 32, 4, &x.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect::<Vec<u8>>(), None)),
        ("f64", d8),
    ]
}

#[test]
fn error_messages_of_many_corrupted_files_stay_short() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut counts = std::collections::BTreeMap::<&str, [usize; 2]>::new();
    for (kind, good) in valid_files() {
        let ok = read_signal_bytes(kind, &good, if kind == "csv" { Some("accel") } else { None });
        assert!(ok.is_ok(), "{kind}: {ok:?}");
        let mut variants: Vec<Vec<u8>> = Vec::new();
        // every truncation
        for n in 0..good.len() {
            variants.push(good[..n].to_vec());
        }
        // random byte, word and length-field corruptions
        for _ in 0..1500 {
            let mut b = good.clone();
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(b.len());
                match rng.below(4) {
                    0 => b[i] = rng.next() as u8,
                    1 => b[i] ^= 1 << rng.below(8),
                    2 => {
                        let w = [0u32, u32::MAX, 0x7fff_ffff, 0x8000_0000, rng.next() as u32][rng.below(5)];
                        let j = i.min(b.len().saturating_sub(4));
                        let k = 4.min(b.len() - j);
                        b[j..j + k].copy_from_slice(&w.to_le_bytes()[..k]);
                    }
                    _ => {
                        let j = rng.below(b.len());
                        b.insert(j, rng.next() as u8);
                    }
                }
            }
            variants.push(b);
        }
        for v in variants {
            for var in [None, Some("1"), Some("accel"), Some("bearing.gs")] {
                match read_signal_bytes(kind, &v, var) {
                    Ok(s) => {
                        assert!(!s.samples.is_empty() && s.samples.iter().all(|v| v.is_finite()), "{kind}");
                        counts.entry(kind).or_default()[0] += 1;
                    }
                    Err(e) => {
                        let m = e.to_string();
                        assert!(m.len() <= MAX_MESSAGE, "{kind}: {} bytes: {m}", m.len());
                        assert!(m.contains(&format!("<bytes>.{kind}")) || m.contains("channel"), "{m}");
                        counts.entry(kind).or_default()[1] += 1;
                    }
                }
            }
        }
    }
    eprintln!("accepted / refused per kind: {counts:?}");
    // each kind produced refusals (the corruptions did reach the readers)
    for kind in ["mat", "npy", "csv", "wav", "f64"] {
        assert!(counts[kind][1] > 1000, "{kind}: {:?}", counts[kind]);
    }
}
