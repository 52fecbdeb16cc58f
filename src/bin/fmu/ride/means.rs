//! The KPIs of a study averaged over its seeds: one value per road class,
//! speed and controller, which the table and the plots show.

use super::schedule::RunResult;
use super::study::Study;

#[derive(Clone, Debug, PartialEq)]
pub struct Mean {
    pub road_class: usize,
    pub speed: usize,
    pub controller: usize,
    /// In the order of `Study::kpis`.
    pub kpis: Vec<f64>,
}

/// The seed means, in the study's order (road class, speed, controller).
pub fn over_seeds(study: &Study, results: &[RunResult]) -> Vec<Mean> {
    let mut means: Vec<Mean> = Vec::new();
    for r in results {
        let p = &r.point;
        let same = |m: &Mean| {
            (m.road_class, m.speed, m.controller) == (p.road_class, p.speed, p.controller)
        };
        match means.iter_mut().find(|m| same(m)) {
            Some(m) => m.kpis.iter_mut().zip(&r.kpis).for_each(|(a, x)| *a += x),
            None => means.push(Mean {
                road_class: p.road_class,
                speed: p.speed,
                controller: p.controller,
                kpis: r.kpis.clone(),
            }),
        }
    }
    let seeds = study.seeds.len() as f64;
    for m in &mut means {
        m.kpis.iter_mut().for_each(|a| *a /= seeds);
    }
    means
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_combination_is_the_mean_of_its_seeds() {
        let study = Study::parse(
            r#"duration = 1.0
            kpi_start_time = 0.0
            communication_step = 0.5
            road_classes = ["B"]
            speeds = [10.0, 20.0]
            seeds = [1, 2]
            kpis = ["a"]
            controllers = [{ name = "passive", control = 0 }]"#,
        )
        .unwrap();
        let results: Vec<RunResult> = study
            .runs()
            .into_iter()
            .zip([1.0, 3.0, 10.0, 30.0])
            .map(|(point, x)| RunResult {
                point,
                kpis: vec![x],
            })
            .collect();
        let means = over_seeds(&study, &results);
        assert_eq!(means.len(), 2);
        assert_eq!((means[0].speed, means[0].kpis[0]), (0, 2.0));
        assert_eq!((means[1].speed, means[1].kpis[0]), (1, 20.0));
    }
}
