//! Reader tests: small files built here, plus the measured MAT file.
mod common;
use common::*;
use diag::DiagError;
use diag::io::*;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("diag-io-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn err_text<T: std::fmt::Debug>(r: Result<T, DiagError>) -> String {
    r.unwrap_err().to_string()
}

fn struct_bearing(gs: &[f64], sr: f64, rate: f64) -> Vec<u8> {
    let flen = 8usize;
    let mut names = Vec::new();
    for f in ["gs", "sr", "rate"] {
        let mut b = f.as_bytes().to_vec();
        b.resize(flen, 0);
        names.extend(b);
    }
    let mut body = Vec::new();
    // field-name length as a small element (4 bytes: type 5, size 4, then the value)
    body.extend((5u32 | (4u32 << 16)).to_le_bytes());
    body.extend((flen as i32).to_le_bytes());
    body.extend(el(1, &names));
    body.extend(doubles("", gs));
    body.extend(doubles("", &[sr]));
    body.extend(doubles("", &[rate]));
    matrix("bearing", 2, &[1, 1], &body)
}

#[test]
fn mat_struct_compressed_and_top_level_arrays() {
    let gs: Vec<f64> = (0..100).map(|i| (i as f64 * 0.1).sin()).collect();
    let mut f = header();
    f.extend(compressed(&struct_bearing(&gs, 48828.0, 25.0)));
    f.extend(doubles("X097_DE_time", &[1.0, 2.0, 3.0]));
    // single and int16 arrays
    let singles: Vec<u8> = [1.5f32, -2.25].iter().flat_map(|v| v.to_le_bytes()).collect();
    f.extend(matrix("s", 7, &[1, 2], &el(7, &singles)));
    let ints: Vec<u8> = [-3i16, 7, 9].iter().flat_map(|v| v.to_le_bytes()).collect();
    f.extend(matrix("i", 10, &[3, 1], &el(3, &ints)));
    let p = tmp("a.mat");
    std::fs::write(&p, &f).unwrap();
    let m = MatFile::open(&p).unwrap();
    match m.get("bearing.gs").unwrap() {
        MatValue::Numeric { real, dims, .. } => {
            assert_eq!(dims, &[100, 1]);
            assert_eq!(real, &gs);
        }
        v => panic!("{v:?}"),
    }
    assert_eq!(m.get("bearing.sr").unwrap().scalar(), Some(48828.0));
    assert_eq!(m.get("s").unwrap(), &MatValue::Numeric { dims: vec![1, 2], real: vec![1.5, -2.25], complex: false });
    assert_eq!(
        m.get("i").unwrap(),
        &MatValue::Numeric { dims: vec![3, 1], real: vec![-3.0, 7.0, 9.0], complex: false }
    );
    // read_signal with a struct path takes fs and shaft speed from the sibling fields
    let s = read_signal(&p, &ReadOptions { var: Some("bearing.gs".into()) }).unwrap();
    assert_eq!(s.samples, gs);
    assert_eq!(s.fs, Some(48828.0));
    assert_eq!(s.shaft_hz, Some(25.0));
    let s = read_signal(&p, &ReadOptions { var: Some("X097_DE_time".into()) }).unwrap();
    assert_eq!(s.samples, vec![1.0, 2.0, 3.0]);
    assert_eq!(s.fs, None);
    // an unknown name lists what there is
    let e = err_text(read_signal(&p, &ReadOptions { var: Some("bearing.xx".into()) }));
    assert!(e.contains("bearing.gs") && e.contains("X097_DE_time") && e.contains("a.mat"), "{e}");
}

#[test]
fn mat_cwru_style_picks_the_only_signal_and_rpm() {
    let mut f = header();
    let x: Vec<f64> = (0..64).map(|i| i as f64).collect();
    f.extend(doubles("X097_DE_time", &x));
    f.extend(doubles("X097RPM", &[1797.0]));
    let p = tmp("cwru.mat");
    std::fs::write(&p, &f).unwrap();
    let s = read_signal(&p, &ReadOptions::default()).unwrap();
    assert_eq!(s.samples, x);
    assert!((s.shaft_hz.unwrap() - 1797.0 / 60.0).abs() < 1e-12);
}

#[test]
fn mat_rejects_bad_files() {
    let p = tmp("bad.mat");
    std::fs::write(&p, b"").unwrap();
    assert!(err_text(MatFile::open(&p)).contains("empty"));
    std::fs::write(&p, vec![b'x'; 200]).unwrap();
    let e = err_text(MatFile::open(&p));
    assert!(e.contains("not a MATLAB 5") && e.contains("bad.mat"), "{e}");
    // truncated in the middle of a data element
    let mut f = header();
    f.extend(doubles("x", &[1.0; 50]));
    f.truncate(f.len() - 100);
    std::fs::write(&p, &f).unwrap();
    assert!(err_text(MatFile::open(&p)).contains("truncated"));
    // truncated compressed stream
    let mut f = header();
    let c = compressed(&doubles("x", &(0..500).map(|i| i as f64).collect::<Vec<_>>()));
    let mut c2 = c.clone();
    c2.truncate(c.len() / 2);
    let n2 = (c2.len() - 8) as u32;
    c2[4..8].copy_from_slice(&n2.to_le_bytes());
    f.extend(c2);
    std::fs::write(&p, &f).unwrap();
    assert!(err_text(MatFile::open(&p)).contains("corrupt compressed"));
    // bad endian indicator
    let mut f = header();
    f[126] = b'X';
    f.extend(doubles("x", &[1.0]));
    std::fs::write(&p, &f).unwrap();
    assert!(err_text(MatFile::open(&p)).contains("endian"));
    // NaN samples are refused by read_signal
    let mut f = header();
    f.extend(doubles("x", &[1.0, f64::NAN, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
    std::fs::write(&p, &f).unwrap();
    assert!(err_text(read_signal(&p, &ReadOptions::default())).contains("non-finite"));
}

#[test]
fn measured_mat_file() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/real/InnerRaceFault_vload_1.mat");
    let m = MatFile::open(&p).unwrap();
    let list = m.listing().join("; ");
    assert!(list.contains("bearing.gs") && list.contains("bearing.sr") && list.contains("bearing.rate"), "{list}");
    let s = read_signal(&p, &ReadOptions::default()).unwrap();
    // 3 s at 48828 Hz (data/real/README.md)
    assert_eq!(s.samples.len(), 146_484);
    assert_eq!(s.fs, Some(48828.0));
    assert_eq!(s.shaft_hz, Some(25.0));
    assert!(s.source.ends_with(":bearing.gs"));
}

#[test]
fn f64_and_sidecar() {
    let p = tmp("sig.f64");
    let x = [0.5f64, -1.0, 2.0];
    std::fs::write(&p, x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
    std::fs::write(
        tmp("sig.json"),
        r#"{"sampling_rate_hz": 1000.0, "shaft_speed_rpm": 1500.0, "fault_type": "none",
           "bearing": {"n_rolling_elements": 8, "rolling_element_diameter_in": 0.235, "pitch_diameter_in": 1.245, "contact_angle_deg": 0.0}}"#,
    )
    .unwrap();
    let s = read_signal(&p, &ReadOptions::default()).unwrap();
    assert_eq!(s.samples, x);
    assert_eq!(s.fs, Some(1000.0));
    assert_eq!(s.shaft_hz, Some(25.0));
    let g = s.geometry.unwrap();
    assert_eq!(g.n_balls, 8);
    assert!((g.ball_diameter - 0.235 * 0.0254).abs() < 1e-15);
    // rejections
    let q = tmp("trunc.f64");
    std::fs::write(&q, [0u8; 13]).unwrap();
    let e = err_text(read_f64(&q));
    assert!(e.contains("13 bytes") && e.contains("trunc.f64"), "{e}");
    std::fs::write(&q, []).unwrap();
    assert!(err_text(read_f64(&q)).contains("empty"));
    std::fs::write(&q, [1.0, f64::NAN].iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
    assert!(err_text(read_f64(&q)).contains("sample 1"));
    assert!(matches!(read_f64(&tmp("missing.f64")), Err(DiagError::Io { .. })));
}

#[test]
fn measured_sidecars() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/real/mfpt_baseline_1.f64");
    let s = read_signal(&p, &ReadOptions::default()).unwrap();
    assert_eq!(s.samples.len(), 195_312);
    assert_eq!(s.fs, Some(97656.0));
    assert_eq!(s.shaft_hz, Some(25.0));
    let f = s.geometry.unwrap().frequencies(25.0);
    // the sidecar's kinematic BPFI, 118.8755 Hz
    assert!((f.bpfi - 118.875_502_008_032_11).abs() < 1e-9, "{f:?}");
    assert_eq!(s.label.as_deref(), Some("none"));
}

#[test]
fn csv_columns_and_errors() {
    let p = tmp("a.csv");
    std::fs::write(&p, "time,accel\n0.0,1.5\n0.001,-2\n0.002,3e-1\n").unwrap();
    assert_eq!(read_csv(&p, Some("accel")).unwrap(), vec![1.5, -2.0, 0.3]);
    assert_eq!(read_csv(&p, Some("0")).unwrap(), vec![0.0, 0.001, 0.002]);
    assert!(err_text(read_csv(&p, None)).contains("2 columns"));
    let e = err_text(read_csv(&p, Some("nope")));
    assert!(e.contains("accel") && e.contains("time"), "{e}");
    let q = tmp("b.csv");
    std::fs::write(&q, "1.0\n2.0\nabc\n").unwrap();
    assert!(err_text(read_csv(&q, None)).contains("line 3"));
    std::fs::write(&q, "1\n2\n3\n").unwrap();
    assert_eq!(read_csv(&q, None).unwrap(), vec![1.0, 2.0, 3.0]);
    std::fs::write(&q, "\n\n").unwrap();
    assert!(err_text(read_csv(&q, None)).contains("empty"));
    std::fs::write(&q, "x\n1\nNaN\n").unwrap();
    assert!(err_text(read_csv(&q, None)).contains("non-finite"));
}

#[test]
fn npy_versions_dtypes_and_errors() {
    let p = tmp("a.npy");
    let d8: Vec<u8> = [1.0f64, 2.5, -3.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(&p, npy(1, "<f8", "(3,)", &d8)).unwrap();
    assert_eq!(read_npy(&p).unwrap(), vec![1.0, 2.5, -3.0]);
    let d4: Vec<u8> = [0.5f32, 4.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(&p, npy(2, "<f4", "(2, 1)", &d4)).unwrap();
    assert_eq!(read_npy(&p).unwrap(), vec![0.5, 4.0]);
    std::fs::write(&p, npy(1, "<f8", "(3,)", &d8[..16])).unwrap();
    assert!(err_text(read_npy(&p)).contains("truncated"));
    std::fs::write(&p, npy(1, "<f8", "(2, 2)", &[0u8; 32])).unwrap();
    assert!(err_text(read_npy(&p)).contains("1-D"));
    // integer dtypes of data loggers are converted; others are refused by name
    std::fs::write(&p, npy(1, "<i8", "(1,)", &5i64.to_le_bytes())).unwrap();
    assert_eq!(read_npy(&p).unwrap(), vec![5.0]);
    std::fs::write(&p, npy(1, "<u8", "(1,)", &[0u8; 8])).unwrap();
    let e = err_text(read_npy(&p));
    assert!(e.contains("dtype") && e.contains("<u8"), "{e}");
    // mislabelled: raw f64 bytes named .npy
    std::fs::write(&p, &d8).unwrap();
    let e = err_text(read_signal(&p, &ReadOptions::default()));
    assert!(e.contains("bad magic") && e.contains("a.npy"), "{e}");
    // and a .npy named .mat
    let q = tmp("npy.mat");
    std::fs::write(&q, npy(1, "<f8", "(3,)", &[&d8[..], &[0u8; 200][..]].concat())).unwrap();
    assert!(err_text(read_signal(&q, &ReadOptions::default())).contains("not a MATLAB 5"));
}

#[test]
fn wav_channels_and_errors() {
    let p = tmp("a.wav");
    let spec =
        hound::WavSpec { channels: 2, sample_rate: 8000, bits_per_sample: 16, sample_format: hound::SampleFormat::Int };
    let mut w = hound::WavWriter::create(&p, spec).unwrap();
    for i in 0..100i16 {
        w.write_sample(i * 100).unwrap();
        w.write_sample(-i * 50).unwrap();
    }
    w.finalize().unwrap();
    let s = read_signal(&p, &ReadOptions { var: Some("1".into()) }).unwrap();
    assert_eq!(s.fs, Some(8000.0));
    assert_eq!(s.samples.len(), 100);
    // int16 full scale is 32768
    assert!((s.samples[3] - (-150.0 / 32768.0)).abs() < 1e-15);
    assert!(err_text(read_wav(&p, 2)).contains("channel 2"));
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..30]).unwrap();
    assert!(err_text(read_wav(&p, 0)).contains("a.wav"));
}

#[test]
fn unknown_extension() {
    let p = tmp("x.xyz");
    std::fs::write(&p, "1").unwrap();
    assert!(err_text(read_signal(&p, &ReadOptions::default())).contains("unknown signal format"));
}
