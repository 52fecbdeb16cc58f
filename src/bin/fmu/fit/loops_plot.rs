//! The plot of the fit: measured and fitted force against velocity, one panel
//! per test, drawn like the paper's figures (`plot.rs`, on its larger canvas
//! with a viewBox, so the curves are not rounded to whole pixels).

use super::data::Measurements;
use crate::plot::{Panel, Series, color, plot};
use std::path::Path;

pub const FILE: &str = "fit_loops.svg";

/// Panels per row.
fn columns(tests: usize) -> usize {
    (tests as f64).sqrt().ceil().max(1.0) as usize
}

/// Writes to `path` the plot of `fitted` (the model's force, tests in order)
/// against the measurements from `source`, and returns its text.
pub fn write(
    path: &Path,
    data: &Measurements,
    fitted: &[f64],
    source: &Path,
) -> Result<String, String> {
    let mut panels = Vec::new();
    let mut offset = 0;
    for test in &data.tests {
        let n = test.time.len();
        let model = &fitted[offset..offset + n];
        offset += n;
        let current = test.current.iter().sum::<f64>() / n as f64;
        let mut panel = Panel::new(
            format!("{} (mean i {current:.2} A)", test.name),
            "v (m/s)",
            "f (N)",
        );
        let points = |f: &[f64]| {
            test.velocity
                .iter()
                .copied()
                .zip(f.iter().copied())
                .collect()
        };
        panel
            .series
            .push(Series::line("measured", points(&test.force), color(6)).thin(1, 0.8));
        panel
            .series
            .push(Series::line("fitted", points(model), color(1)).thin(1, 1.0));
        panel.legend = plotters::prelude::SeriesLabelPosition::UpperLeft;
        panels.push(panel);
    }
    let cols = columns(panels.len());
    let rows = panels.len().div_ceil(cols);
    let size = (380 * cols as u32, 320 * rows as u32 + 40);
    let name = source
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let title = format!("cargo fmu fit: {name}, measured and fitted force");
    plot(path, &title, &panels, (rows, cols), size)?;
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::data::parse;

    #[test]
    fn one_panel_per_test_in_a_scaled_view() {
        let csv = "test,time,v,i,f\na,0,0,0.5,1\na,1,1,0.5,2\na,2,0,0.5,1\nb,0,0,1,0\nb,1,1,1,3\nb,2,2,1,1\nc,0,0,0,0\nc,1,1,0,1\nc,2,0,0,2\n";
        let data = parse(csv.as_bytes()).unwrap();
        let fitted = vec![1.0; 9];
        let path = std::env::temp_dir().join(format!("fit_loops_{}.svg", std::process::id()));
        let svg = write(&path, &data, &fitted, Path::new("rig.csv")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
        std::fs::remove_file(&path).unwrap();
        assert!(
            svg.starts_with("<svg width=\"760\" height=\"680\" viewBox=\"0 0 3040 2720\""),
            "{}",
            &svg[..120]
        );
        for name in [
            "a (mean i 0.50 A)",
            "b (mean i 1.00 A)",
            "c (mean i 0.00 A)",
            "rig.csv",
        ] {
            assert!(svg.contains(name), "{name}");
        }
        assert_eq!(columns(10), 4);
        assert_eq!(columns(1), 1);
    }
}
