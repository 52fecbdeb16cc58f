//! The table `cargo fmu ride` prints: the seed means of every KPI per road
//! class, speed and controller, each controller also against the study's
//! first controller (the reference, in percent).

use super::means::Mean;
use super::study::Study;

/// Four significant digits.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    if (1e-3..1e6).contains(&x.abs()) {
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// `x` against `reference`, in percent, where that means something.
fn change(x: f64, reference: f64) -> String {
    if reference != 0.0 && reference.is_finite() && x.is_finite() {
        format!("{:+.1}%", 100.0 * (x / reference - 1.0))
    } else {
        String::new()
    }
}

pub fn text(study: &Study, means: &[Mean]) -> String {
    let mut header = vec![
        "class".to_string(),
        "speed m/s".to_string(),
        "controller".to_string(),
    ];
    header.extend(study.kpis.iter().cloned());
    let mut rows = vec![header];
    for m in means {
        let reference = means
            .iter()
            .find(|r| (r.road_class, r.speed, r.controller) == (m.road_class, m.speed, 0));
        let mut row = vec![
            study.road_classes[m.road_class].clone(),
            study.speeds[m.speed].to_string(),
            study.controllers[m.controller].name.clone(),
        ];
        for (k, &x) in m.kpis.iter().enumerate() {
            let mut cell = significant(x);
            if let Some(r) = reference.filter(|_| m.controller != 0) {
                let c = change(x, r.kpis[k]);
                if !c.is_empty() {
                    cell = format!("{cell} ({c})");
                }
            }
            row.push(cell);
        }
        rows.push(row);
    }
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for row in &rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, &w)| format!("{cell:<w$}"))
            .collect();
        out.push_str(cells.join("  ").trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controllers_are_compared_with_the_first() {
        let study = Study::parse(
            r#"duration = 1.0
            kpi_start_time = 0.0
            communication_step = 0.5
            road_classes = ["C"]
            speeds = [20.0]
            seeds = [1]
            kpis = ["comfort"]
            controllers = [{ name = "passive", control = 0 }, { name = "skyhook", control = 1 }]"#,
        )
        .unwrap();
        let mean = |controller, x| Mean {
            road_class: 0,
            speed: 0,
            controller,
            kpis: vec![x],
        };
        let text = text(&study, &[mean(0, 0.8), mean(1, 0.6)]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(
            lines[0].starts_with("class  speed m/s  controller  comfort"),
            "{text}"
        );
        assert!(lines[1].ends_with("passive     0.8000"), "{text}");
        assert!(lines[2].ends_with("skyhook     0.6000 (-25.0%)"), "{text}");
    }
}
