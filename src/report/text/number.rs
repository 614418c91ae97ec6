//! One number of a table cell: fixed digits, or `-` when undefined.

/// A number for a table, or `-` when undefined.
pub fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "-".into(),
    }
}
