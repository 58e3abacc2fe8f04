//! Small allocation-free helpers on `&[f64]` vectors of runtime length n (the DOF of an agent).
//! One implementation serves every dimension; the hot loops of the simulator use these.

#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 0..a.len() {
        s += a[k] * b[k];
    }
    s
}

#[inline]
pub fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}

#[inline]
pub fn norm(a: &[f64]) -> f64 {
    norm2(a).sqrt()
}

/// out = a - b
#[inline]
pub fn sub(a: &[f64], b: &[f64], out: &mut [f64]) {
    for k in 0..a.len() {
        out[k] = a[k] - b[k];
    }
}

/// |a - b|
#[inline]
pub fn dist(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 0..a.len() {
        let d = a[k] - b[k];
        s += d * d;
    }
    s.sqrt()
}

/// out += s * a
#[inline]
pub fn axpy(s: f64, a: &[f64], out: &mut [f64]) {
    for k in 0..a.len() {
        out[k] += s * a[k];
    }
}

pub fn all_finite(a: &[f64]) -> bool {
    a.iter().all(|x| x.is_finite())
}
