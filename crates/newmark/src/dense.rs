//! Small dense kernels for the `m x m` condensed system (m ~ 20): in-place LU with
//! partial pivoting on caller-owned buffers, so that a step never allocates.

/// Factorises the column-major `m x m` matrix `a` in place as `P a = L U` (unit lower
/// `L`). Returns the index of the first pivot that is zero or not finite.
pub(crate) fn lu_in_place(a: &mut [f64], m: usize, piv: &mut [usize]) -> Result<(), usize> {
    debug_assert_eq!(a.len(), m * m);
    for k in 0..m {
        let mut p = k;
        let mut best = a[k + k * m].abs();
        for i in k + 1..m {
            let v = a[i + k * m].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return Err(k);
        }
        piv[k] = p;
        if p != k {
            for j in 0..m {
                a.swap(k + j * m, p + j * m);
            }
        }
        let inv = 1.0 / a[k + k * m];
        a[k * m + k + 1..(k + 1) * m].iter_mut().for_each(|v| *v *= inv);
        // the trailing columns less column k's multipliers, on slices (no bounds
        // checks in the inner loop; the same operations in the same order)
        let (left, right) = a.split_at_mut((k + 1) * m);
        let lk = &left[k * m + k + 1..];
        for col in right.chunks_exact_mut(m) {
            let akj = col[k];
            if akj != 0.0 {
                for (x, l) in col[k + 1..].iter_mut().zip(lk) {
                    *x -= l * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solves `a x = b` in place (`b` becomes `x`) with the factors of [`lu_in_place`].
pub(crate) fn lu_solve(a: &[f64], m: usize, piv: &[usize], b: &mut [f64]) {
    for k in 0..m {
        b.swap(k, piv[k]);
    }
    for j in 0..m {
        let (head, tail) = b.split_at_mut(j + 1);
        let bj = head[j];
        if bj != 0.0 {
            for (x, l) in tail.iter_mut().zip(&a[j * m + j + 1..(j + 1) * m]) {
                *x -= l * bj;
            }
        }
    }
    for j in (0..m).rev() {
        let (head, tail) = b.split_at_mut(j);
        tail[0] /= a[j + j * m];
        let bj = tail[0];
        for (x, u) in head.iter_mut().zip(&a[j * m..j * m + j]) {
            *x -= u * bj;
        }
    }
}

/// `y = alpha A x + beta y` for a column-major `nrows x ncols` matrix.
pub(crate) fn gemv(a: &[f64], nrows: usize, ncols: usize, alpha: f64, x: &[f64], beta: f64, y: &mut [f64]) {
    if beta == 0.0 {
        y.iter_mut().for_each(|v| *v = 0.0);
    } else if beta != 1.0 {
        y.iter_mut().for_each(|v| *v *= beta);
    }
    for j in 0..ncols {
        let xj = alpha * x[j];
        if xj != 0.0 {
            let col = &a[j * nrows..(j + 1) * nrows];
            for (yi, aij) in y.iter_mut().zip(col) {
                *yi += aij * xj;
            }
        }
    }
}

/// FNV-1a 64 hash of the bits of some arrays of doubles, in order (a fingerprint of an
/// integrator's coordinates: see `ModalIntegrator::fingerprint`).
pub(crate) fn fingerprint(parts: &[&[f64]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for part in parts {
        for v in part.iter() {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

/// Euclidean norm.
pub(crate) fn norm2(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        // column-major [[0, 2, 1], [1, 1, 0], [3, 0, 1]] needs a row swap at k = 0
        let a0 = [0.0, 1.0, 3.0, 2.0, 1.0, 0.0, 1.0, 0.0, 1.0];
        let x_true = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        gemv(&a0, 3, 3, 1.0, &x_true, 0.0, &mut b);
        let mut a = a0;
        let mut piv = [0; 3];
        lu_in_place(&mut a, 3, &mut piv).unwrap();
        lu_solve(&a, 3, &piv, &mut b);
        for i in 0..3 {
            // backward-stable LU on a well-conditioned 3x3: error of a few ulps
            assert!((b[i] - x_true[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn lu_reports_singular_pivot() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut piv = [0; 2];
        assert_eq!(lu_in_place(&mut a, 2, &mut piv), Err(1));
    }
}
