//! Markdown of the report: numbers as the tables print them, and table rows.

use std::fmt::Write as _;

/// A number as the tables print it: `-` when not finite, whole from 100, two decimals from 1,
/// else three significant figures in exponent form.
pub fn fmt(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.2e}")
    }
}

/// `mean ± sd`, each as [`fmt`] prints it.
pub fn fmt_mean_sd((mean, sd): (f64, f64)) -> String {
    format!("{} ± {}", fmt(mean), fmt(sd))
}

/// Writes a section's heading and its opening paragraph.
pub fn section(md: &mut String, title: &str, intro: &str) {
    let _ = writeln!(md, "## {title}\n");
    let _ = writeln!(md, "{intro}\n");
}

/// Writes one table row of `cells`.
pub fn row<S: AsRef<str>>(md: &mut String, cells: &[S]) {
    let cells: Vec<&str> = cells.iter().map(AsRef::as_ref).collect();
    let _ = writeln!(md, "| {} |", cells.join(" | "));
}

/// Writes a table's header row and its separator row for `columns`.
pub fn table_header(md: &mut String, columns: &[&str]) {
    row(md, columns);
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len()));
}
