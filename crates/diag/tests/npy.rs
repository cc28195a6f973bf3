//! NPY through `npyz`: the writer round-trips through the readers, 2-D tables give a
//! column in either memory order, and headers that would make the parser recurse or
//! allocate without bound are refused before it sees them.
mod common;
use common::*;
use diag::DiagError;
use diag::io::*;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("diag-npy-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn err_text<T: std::fmt::Debug>(r: Result<T, DiagError>) -> String {
    r.unwrap_err().to_string()
}

/// A 5 x 3 table: row r, column c holds 10 r + c (+ a fraction that f4 would round).
fn table() -> (Vec<f64>, usize, usize) {
    let (rows, cols) = (5, 3);
    let data = (0..rows * cols).map(|i| (10 * (i / cols) + i % cols) as f64 + 1.0 / 3.0).collect();
    (data, rows, cols)
}

#[test]
fn write_npy_round_trips_through_read_signal_by_column_index() {
    let (data, rows, cols) = table();
    let p = tmp("table.npy");
    write_npy(std::fs::File::create(&p).unwrap(), &data, rows, cols).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    // NumPy's format: magic, version 1.0, a dict header padded so the data is aligned
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(header.contains("'descr': '<f8'") && header.contains("'fortran_order': False"), "{header}");
    assert_eq!((10 + hlen) % 16, 0, "data offset {} not aligned", 10 + hlen);
    assert_eq!(bytes.len(), 10 + hlen + 8 * rows * cols);
    for c in 0..cols {
        let s = read_signal(&p, &ReadOptions { var: Some(c.to_string()) }).unwrap();
        // <f8 written and read: bit-exact
        let want: Vec<f64> = (0..rows).map(|r| data[r * cols + c]).collect();
        assert_eq!(s.samples, want, "column {c}");
        assert!(s.source.ends_with(&format!("table.npy column {c}")), "{}", s.source);
    }
    // the same through the in-memory reader
    let s = read_signal_bytes("npy", &bytes, Some("2")).unwrap();
    assert_eq!(s.samples[4], data[4 * cols + 2]);
    // a table has several channels: none chosen is refused, naming the shape
    let e = err_text(read_signal(&p, &ReadOptions::default()));
    assert!(e.contains("table.npy") && e.contains("shape (5, 3)") && e.contains("choose a column"), "{e}");
    // a column beyond the table and a column name are refused, naming them
    let e = err_text(read_signal(&p, &ReadOptions { var: Some("3".into()) }));
    assert!(e.contains("column 3 does not exist") && e.contains("3 columns"), "{e}");
    let e = err_text(read_signal(&p, &ReadOptions { var: Some("accel".into()) }));
    assert!(e.contains("column `accel`") && e.contains("no column names") && e.contains("index"), "{e}");
}

#[test]
fn write_npy_single_column_reads_as_a_signal_without_a_choice() {
    let x: Vec<f64> = (0..100).map(|i| (i as f64 * 0.37).sin() * 1e-3).collect();
    let mut b = Vec::new();
    write_npy(&mut b, &x, x.len(), 1).unwrap();
    assert_eq!(read_signal_bytes("npy", &b, None).unwrap().samples, x);
    assert_eq!(parse_npy(&b, Path::new("x.npy"), &Limits::default()).unwrap(), x);
}

#[test]
fn write_npy_refuses_a_data_length_that_is_not_rows_times_cols() {
    let e = write_npy(Vec::new(), &[1.0; 5], 2, 3).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    let m = e.to_string();
    assert!(m.contains("5 values") && m.contains("rows 2") && m.contains("cols 3"), "{m}");
    // rows * cols overflowing usize is a mismatch too, not a wrapped product
    assert!(write_npy(Vec::new(), &[1.0; 4], usize::MAX, 2).is_err());
}

#[test]
fn fortran_order_tables_give_the_same_columns_as_c_order() {
    let (data, rows, cols) = table();
    // the same table stored column after column
    let fortran: Vec<u8> = (0..cols)
        .flat_map(|c| (0..rows).map(move |r| (c, r)))
        .flat_map(|(c, r)| data[r * cols + c].to_le_bytes())
        .collect();
    let c_order: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    let f = npy_ordered(1, "<f8", true, "(5, 3)", &fortran);
    let c = npy_ordered(1, "<f8", false, "(5, 3)", &c_order);
    for col in ["0", "1", "2"] {
        let a = read_signal_bytes("npy", &f, Some(col)).unwrap().samples;
        let b = read_signal_bytes("npy", &c, Some(col)).unwrap().samples;
        assert_eq!(a, b, "column {col}");
        assert_eq!(a.len(), rows);
    }
    // and in another dtype and byte order: >i2 Fortran
    let i2: Vec<u8> =
        (0..cols).flat_map(|c| (0..rows).map(move |r| (10 * r + c) as i16)).flat_map(|v| v.to_be_bytes()).collect();
    let s = read_signal_bytes("npy", &npy_ordered(1, ">i2", true, "(5, 3)", &i2), Some("1")).unwrap();
    assert_eq!(s.samples, vec![1.0, 11.0, 21.0, 31.0, 41.0]);
    // a column asked of a 1-D array is refused: which axis would it be?
    let e = err_text(read_signal_bytes("npy", &npy(1, "<f8", "(3,)", &[0u8; 24]), Some("0")));
    assert!(e.contains("shape (3,)") && e.contains("2-D"), "{e}");
}

#[test]
fn hostile_headers_are_refused_before_the_parser_sees_them() {
    // 10 000 nested tuples: the literal parser recurses once per level
    let deep = format!("{}3{}", "(".repeat(10_000), ",)".repeat(10_000));
    let e = err_text(parse_npy(&npy(1, "<f8", &deep, &[0u8; 8]), Path::new("deep.npy"), &Limits::default()));
    assert!(e.contains("deep.npy") && e.contains("10001 deep") && e.contains("limit of 16"), "{e}");
    // brackets inside strings do not count
    let e = err_text(read_signal_bytes("npy", &npy(1, &"(".repeat(100), "(1,)", &[0u8; 8]), None));
    assert!(e.contains("descr") && e.contains("not supported"), "{e}");
    // a version 2 header longer than any version 1 header can be, present in full
    let mut b = npy(2, "<f8", "(1,)", &[0u8; 8]);
    let long = 70_000usize;
    let mut h = b[12..].to_vec();
    h.truncate(h.len() - 8);
    h.pop();
    h.resize(long - 1, b' ');
    h.push(b'\n');
    b.truncate(12);
    b[8..12].copy_from_slice(&(long as u32).to_le_bytes());
    b.extend(h);
    b.extend([0u8; 8]);
    let e = err_text(read_signal_bytes("npy", &b, None));
    assert!(e.contains("header length 70000 bytes exceeds the limit of 65535"), "{e}");
    // a header that is no Python literal, and one without a byte order
    let e = err_text(read_signal_bytes("npy", &npy(1, "<f8", "(1,", &[0u8; 8]), None));
    assert!(e.contains("not a Python literal"), "{e}");
    let e = err_text(read_signal_bytes("npy", &npy(1, "f8", "(1,)", &[0u8; 8]), None));
    assert!(e.contains("descr 'f8'") && e.contains("not supported"), "{e}");
    // minor versions other than 0 do not exist
    let mut b = npy(1, "<f8", "(1,)", &[0u8; 8]);
    b[7] = 1;
    let e = err_text(read_signal_bytes("npy", &b, None));
    assert!(e.contains("unsupported .npy version 1.1"), "{e}");
}
