//! The figures of each FMU's documentation: every `<img src="NAME.svg">` of
//! its documentation/index.html is packaged beside it from the committed
//! docs/figures/NAME.svg, which `cargo fmu paper` draws (`DOCS_FIGURES`). So
//! the page decides what it shows, and `cargo fmu` runs no experiment for it.

use crate::paper::{DOCS_FIGURES, DOCS_FIGURES_DIR};
use std::path::Path;

/// The local files the page's `<img>` elements load, in order, once each:
/// the value of every `src="..."` that is a plain file name.
pub fn images(html: &str) -> Vec<&str> {
    let mut names: Vec<&str> = Vec::new();
    for tag in html.split("<img").skip(1) {
        let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
        let Some(start) = tag.find("src=\"") else {
            continue;
        };
        let rest = &tag[start + 5..];
        let name = &rest[..rest.find('"').unwrap_or(rest.len())];
        if !name.contains([':', '/']) && !names.contains(&name) {
            names.push(name);
        }
    }
    names
}

/// The files to package beside index.html: each image the page loads, read
/// from docs/figures/. An image that `cargo fmu paper` does not draw is an
/// error, so every picture in an FMU comes from the paper's figure code.
pub fn files(html: &str) -> Result<Vec<(String, Vec<u8>)>, String> {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join(DOCS_FIGURES_DIR);
    images(html)
        .into_iter()
        .map(|name| {
            if !DOCS_FIGURES.contains(&name) {
                return Err(format!(
                    "the documentation shows {name}, which `cargo fmu paper` does not draw (it draws {})",
                    DOCS_FIGURES.join(", ")
                ));
            }
            let path = folder.join(name);
            let content =
                std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            Ok((name.to_string(), content))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mr_suspension::models::MODELS;

    #[test]
    fn images_are_the_local_img_sources() {
        let html = r#"<p><img src="a.svg" alt="A"> <img alt="B" src="b.svg"/>
            <img src="a.svg"> <img src="https://example.org/c.svg"> <img src="../d.svg">
            <a href="e.svg">e</a> <img alt="no source"></p>"#;
        assert_eq!(images(html), ["a.svg", "b.svg"]);
    }

    #[test]
    fn a_picture_the_paper_does_not_draw_is_refused() {
        let error =
            files(r#"<img src="fig3a_force_velocity.svg"><img src="photo.svg">"#).unwrap_err();
        assert!(
            error.contains("photo.svg") && error.contains("does not draw"),
            "{error}"
        );
    }

    #[test]
    fn each_fmu_shows_its_figures() {
        let shown = |id: &str| {
            let model = MODELS
                .iter()
                .find(|m| m.info.model_identifier == id)
                .unwrap();
            images(model.info.documentation_html)
        };
        assert_eq!(
            shown("MRDamper"),
            ["fig3a_force_velocity.svg", "fig3b_force_velocity.svg"]
        );
        assert_eq!(
            shown("QuarterCar"),
            ["fig9_transmissibility.svg", "fig8_gain.svg"]
        );
        for model in MODELS {
            let packaged = files(model.info.documentation_html).unwrap();
            for (name, content) in packaged {
                assert!(content.starts_with(b"<svg "), "{name}");
            }
        }
    }
}
