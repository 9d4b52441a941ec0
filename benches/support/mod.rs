//! Helpers shared by the benches that repeat a measure in rounds (this VM's speed
//! drifts within minutes, so a single timing says little).

/// Median, smallest and largest of a few per-round values (at least one).
pub fn median_and_range(mut values: Vec<f64>) -> (f64, f64, f64) {
    values.sort_by(f64::total_cmp);
    let k = values.len();
    let median = if k % 2 == 1 { values[k / 2] } else { 0.5 * (values[k / 2 - 1] + values[k / 2]) };
    (median, values[0], values[k - 1])
}
