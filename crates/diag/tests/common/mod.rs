//! Small MAT v5 and NPY writers shared by the reader tests.
#![allow(dead_code)]

pub fn el(ty: u32, payload: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    v.extend(ty.to_le_bytes());
    v.extend((payload.len() as u32).to_le_bytes());
    v.extend(payload);
    while v.len() % 8 != 0 {
        v.push(0);
    }
    v
}

/// miMATRIX of class `class` (6 double, 7 single, 10 int16, 2 struct), with the data
/// sub-elements already encoded in `body`.
pub fn matrix(name: &str, class: u8, dims: &[i32], body: &[u8]) -> Vec<u8> {
    let mut p = Vec::new();
    p.extend(el(6, &[&(class as u32).to_le_bytes()[..], &0u32.to_le_bytes()[..]].concat()));
    p.extend(el(5, &dims.iter().flat_map(|d| d.to_le_bytes()).collect::<Vec<u8>>()));
    p.extend(el(1, name.as_bytes()));
    p.extend(body);
    el(14, &p)
}

pub fn doubles(name: &str, x: &[f64]) -> Vec<u8> {
    matrix(name, 6, &[x.len() as i32, 1], &el(9, &x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()))
}

pub fn compressed_raw(z: Vec<u8>) -> Vec<u8> {
    let mut v = Vec::new();
    v.extend(15u32.to_le_bytes());
    v.extend((z.len() as u32).to_le_bytes());
    v.extend(z);
    v
}

pub fn compressed(e: &[u8]) -> Vec<u8> {
    compressed_raw(miniz_oxide::deflate::compress_to_vec_zlib(e, 6))
}

pub fn header() -> Vec<u8> {
    let mut h = format!("{:<116}", "MATLAB 5.0 MAT-file, Platform: test").into_bytes();
    h.extend([0u8; 8]);
    h.extend(0x0100u16.to_le_bytes());
    h.extend(b"IM");
    h
}

pub fn mat_file(elements: &[Vec<u8>]) -> Vec<u8> {
    let mut f = header();
    for e in elements {
        f.extend(e);
    }
    f
}

pub fn npy(version: u8, descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    npy_ordered(version, descr, false, shape, data)
}

/// An NPY file with `fortran_order` as given (`data` already in that order).
pub fn npy_ordered(version: u8, descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let order = if fortran { "True" } else { "False" };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {shape}, }}");
    let pre = if version == 1 { 10 } else { 12 };
    while (pre + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY".to_vec();
    v.push(version);
    v.push(0);
    if version == 1 {
        v.extend((h.len() as u16).to_le_bytes());
    } else {
        v.extend((h.len() as u32).to_le_bytes());
    }
    v.extend(h.as_bytes());
    v.extend(data);
    v
}
