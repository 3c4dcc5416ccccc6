//! NumPy arrays in and out. Input is read in place when it is C-contiguous float64 (copied
//! otherwise, once); every check names the argument and the first bad row.

use crate::arg_error;
use brdfkit::data::pairs::UNIT_TOLERANCE;
use glam::DVec3;
use numpy::PyUntypedArrayMethods;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use rayon::prelude::*;

// glam's `DVec3` is `#[repr(C)] { x, y, z: f64 }`: three f64 with the alignment of one.
const _: () = assert!(std::mem::size_of::<DVec3>() == 24 && std::mem::align_of::<DVec3>() == 8);

/// Rows of three f64 viewed as vectors, without a copy; `None` when misaligned or not a
/// multiple of 3.
fn as_vec3(v: &[f64]) -> Option<&[DVec3]> {
    if !v.len().is_multiple_of(3) || v.as_ptr().align_offset(std::mem::align_of::<DVec3>()) != 0 {
        return None;
    }
    // SAFETY: DVec3 is three f64 in a repr(C) struct (asserted above), the pointer is aligned
    // and the length covers exactly v.len() / 3 vectors of the same borrow.
    Some(unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<DVec3>(), v.len() / 3) })
}

/// A `Vec<f64>`'s buffer as vectors (its allocation is aligned for f64, hence for DVec3).
pub fn as_vec3_mut(v: &mut [f64]) -> &mut [DVec3] {
    assert!(
        v.len().is_multiple_of(3) && v.as_ptr().align_offset(std::mem::align_of::<DVec3>()) == 0
    );
    // SAFETY: as in `as_vec3`, with the exclusive borrow of `v`.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<DVec3>(), v.len() / 3) }
}

/// The index of the first element where `bad` holds, searched in parallel chunks (a tight
/// loop per chunk: rayon's per-item `position_first` costs ~100 ns per element here).
pub fn first_bad<T: Sync>(v: &[T], bad: impl Fn(&T) -> bool + Sync) -> Option<usize> {
    const CHUNK: usize = 1 << 16;
    v.par_chunks(CHUNK)
        .enumerate()
        .find_map_first(|(k, c)| c.iter().position(&bad).map(|j| k * CHUNK + j))
}

/// A float64 array argument: its data (borrowed from NumPy, or a copy) and its shape.
pub struct Floats<'py> {
    pub name: &'static str,
    pub shape: Vec<usize>,
    array: PyReadonlyArrayDyn<'py, f64>,
    owned: Option<Vec<f64>>,
}

impl<'py> Floats<'py> {
    /// `obj` as float64: any array-like of real numbers (bool, integer and float dtypes are
    /// converted; complex, object and string dtypes are refused).
    pub fn new(name: &'static str, obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        let py = obj.py();
        let np = PyModule::import(py, "numpy")?;
        let arr = np
            .call_method1("asarray", (obj,))
            .map_err(|e| arg_error(format!("{name}: not an array of numbers ({e})")))?;
        let dtype = arr.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        let arr = match kind.as_str() {
            "f" if dtype.getattr("itemsize")?.extract::<usize>()? == 8 => arr,
            "f" | "i" | "u" | "b" => arr.call_method1("astype", ("float64",))?,
            _ => {
                return Err(arg_error(format!(
                    "{name}: expected real numbers (float64), got an array of dtype {}",
                    dtype.str()?
                )))
            }
        };
        let arr = arr
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| arg_error(format!("{name}: expected a NumPy array of float64")))?;
        let array = arr.readonly();
        let shape = array.shape().to_vec();
        // Only C order is read in place (`as_slice` also accepts Fortran order, whose memory
        // order is not the row order).
        let owned = if array.is_c_contiguous() && array.as_slice().is_ok() {
            None
        } else {
            Some(array.as_array().iter().copied().collect())
        };
        Ok(Floats {
            name,
            shape,
            array,
            owned,
        })
    }

    /// The values in C order.
    pub fn data(&self) -> &[f64] {
        match &self.owned {
            Some(v) => v,
            // `new` copied whenever the array is not contiguous.
            None => self.array.as_slice().unwrap_or(&[]),
        }
    }

    /// The number of values.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// The shape as NumPy prints it.
    pub fn shape_text(&self) -> String {
        shape_text(&self.shape)
    }

    /// Requires a 1-D array, or a scalar (taken as one value); returns the values.
    pub fn vector(&self) -> PyResult<&[f64]> {
        if self.shape.len() > 1 {
            return Err(arg_error(format!(
                "{}: expected a 1-D array (N,), got shape {}",
                self.name,
                self.shape_text()
            )));
        }
        Ok(self.data())
    }

    /// Requires finite values; names the first bad index.
    pub fn finite(&self) -> PyResult<&Self> {
        if let Some(i) = first_bad(self.data(), |v| !v.is_finite()) {
            return Err(arg_error(format!(
                "{}: value {} at flat index {i} is not finite",
                self.name,
                self.data()[i]
            )));
        }
        Ok(self)
    }
}

pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An `(N, 3)` array of 3-vectors (a single `(3,)` vector is one row).
pub struct Vec3s<'py> {
    floats: Floats<'py>,
    copy: Option<Vec<DVec3>>,
}

impl<'py> Vec3s<'py> {
    pub fn new(name: &'static str, obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        let floats = Floats::new(name, obj)?;
        let ok = matches!(floats.shape.as_slice(), [3] | [_, 3]);
        if !ok {
            return Err(arg_error(format!(
                "{name}: expected an (N, 3) array, got shape {}",
                floats.shape_text()
            )));
        }
        // NumPy's float64 buffers are 8-byte aligned, so the view succeeds; a copy covers
        // the rest.
        let copy = match as_vec3(floats.data()) {
            Some(_) => None,
            None => Some(
                floats
                    .data()
                    .chunks_exact(3)
                    .map(|c| DVec3::new(c[0], c[1], c[2]))
                    .collect(),
            ),
        };
        Ok(Vec3s { floats, copy })
    }

    pub fn name(&self) -> &'static str {
        self.floats.name
    }

    pub fn rows(&self) -> &[DVec3] {
        match &self.copy {
            Some(v) => v,
            None => as_vec3(self.floats.data()).unwrap_or(&[]),
        }
    }

    pub fn len(&self) -> usize {
        self.floats.len() / 3
    }

    /// Requires every row to be finite.
    pub fn finite(self) -> PyResult<Self> {
        let rows = self.rows();
        if let Some(i) = first_bad(rows, |v| !v.is_finite()) {
            return Err(arg_error(format!(
                "{}[{i}]: ({}, {}, {}) is not finite",
                self.name(),
                rows[i].x,
                rows[i].y,
                rows[i].z
            )));
        }
        Ok(self)
    }

    /// Requires every row to be a finite unit vector (|length − 1| ≤ 1e-6, as `eval --dirs`).
    pub fn unit(self) -> PyResult<Self> {
        let s = self.finite()?;
        let rows = s.rows();
        if let Some(i) = first_bad(rows, not_unit) {
            return Err(arg_error(format!(
                "{}[{i}]: ({}, {}, {}) is not a unit vector (length {}; expected |length - 1| <= {UNIT_TOLERANCE:e})",
                s.name(),
                rows[i].x,
                rows[i].y,
                rows[i].z,
                rows[i].length()
            )));
        }
        Ok(s)
    }
}

/// Whether `v` is not a finite unit vector within [`UNIT_TOLERANCE`] (NaN and infinite
/// components fail too). The squared length decides without a square root whenever it lies
/// safely inside the band (a third of the cost of `eval` on a cheap model otherwise); only
/// near the band's edges is the exact test of `eval --dirs` run.
#[inline]
pub fn not_unit(v: &DVec3) -> bool {
    const INSIDE_LO: f64 = (1.0 - 0.99 * UNIT_TOLERANCE) * (1.0 - 0.99 * UNIT_TOLERANCE);
    const INSIDE_HI: f64 = (1.0 + 0.99 * UNIT_TOLERANCE) * (1.0 + 0.99 * UNIT_TOLERANCE);
    let l2 = v.length_squared();
    if l2 > INSIDE_LO && l2 < INSIDE_HI {
        return false;
    }
    let d = (v.length() - 1.0).abs();
    d.is_nan() || d > UNIT_TOLERANCE
}

/// The common length of per-row arguments, where a single row broadcasts.
pub fn common_len(args: &[(&str, usize)]) -> PyResult<usize> {
    let n = args
        .iter()
        .map(|a| a.1)
        .filter(|&l| l != 1)
        .max()
        .unwrap_or(1);
    for (name, len) in args {
        if *len != 1 && *len != n {
            let all = args
                .iter()
                .map(|(a, l)| format!("{a} has {l}"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(arg_error(format!(
                "{name}: the arguments disagree in their number of rows ({all}); each must have N rows or 1"
            )));
        }
    }
    Ok(n)
}

/// Row `i` of a broadcast argument of `len` rows.
#[inline]
pub fn at<T: Copy>(v: &[T], i: usize) -> T {
    if v.len() == 1 {
        v[0]
    } else {
        v[i]
    }
}

/// A new `(n, 3)` float64 array whose rows `fill` writes with the GIL released. The buffer
/// is handed to NumPy without a copy.
pub fn fill_rows<'py, F, R>(
    py: Python<'py>,
    n: usize,
    fill: F,
) -> PyResult<(Bound<'py, PyArray2<f64>>, R)>
where
    F: FnOnce(&mut [DVec3]) -> R + Send,
    R: Send,
{
    let mut buf = vec![0.0f64; 3 * n];
    let r = py.detach(|| fill(as_vec3_mut(&mut buf)));
    Ok((PyArray1::from_vec(py, buf).reshape([n, 3])?, r))
}

/// Fills a caller's `(n, 3)` float64 C-contiguous array (`out=`) with the GIL released.
pub fn fill_out<'py, F, R>(
    name: &str,
    out: &Bound<'py, PyAny>,
    n: usize,
    fill: F,
) -> PyResult<(Bound<'py, PyAny>, R)>
where
    F: FnOnce(&mut [DVec3]) -> R + Send,
    R: Send,
{
    let py = out.py();
    let arr = out.cast::<PyArray2<f64>>().map_err(|_| {
        arg_error(format!(
            "{name}: expected a float64 NumPy array of shape ({n}, 3)"
        ))
    })?;
    if arr.shape() != [n, 3] || !arr.is_c_contiguous() {
        return Err(arg_error(format!(
            "{name}: expected a C-contiguous float64 array of shape ({n}, 3), got shape {}",
            shape_text(arr.shape())
        )));
    }
    let mut rw = arr
        .try_readwrite()
        .map_err(|e| arg_error(format!("{name}: not writeable ({e})")))?;
    let data = rw
        .as_slice_mut()
        .map_err(|e| arg_error(format!("{name}: {e}")))?;
    let rows = as_vec3_mut(data);
    let r = py.detach(|| fill(rows));
    Ok((out.clone(), r))
}

/// Vectors as a new `(n, 3)` float64 array.
pub fn rows_to_array<'py>(py: Python<'py>, rows: &[DVec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flat_map(|v| v.to_array()).collect();
    // One copy: the Vec is handed to NumPy and reshaped in place.
    PyArray1::from_vec(py, flat)
        .reshape([rows.len(), 3])
        .unwrap_or_else(|_| PyArray2::zeros(py, [rows.len(), 3], false))
}

/// A new 1-D float64 array.
pub fn vec_to_array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}
