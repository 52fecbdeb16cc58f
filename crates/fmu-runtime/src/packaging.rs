//! Writes an `.fmu`: a zip with modelDescription.xml, the shared library under
//! `binaries/linux64/<modelIdentifier>.so` and `documentation/index.html`.

use crate::model::ModelInfo;
use std::fs::File;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

pub fn write_fmu(info: &ModelInfo, library: &Path, out: &Path) -> std::io::Result<()> {
    let binary = std::fs::read(library)?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = out.with_extension("fmu.partial");
    {
        let mut zip = zip::ZipWriter::new(File::create(&tmp)?);
        let options = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default());
        zip.start_file("modelDescription.xml", options)?;
        zip.write_all(info.model_description_xml.as_bytes())?;
        zip.start_file(
            format!("binaries/linux64/{}.so", info.model_identifier),
            options.unix_permissions(0o755),
        )?;
        zip.write_all(&binary)?;
        zip.start_file("documentation/index.html", options)?;
        zip.write_all(info.documentation_html.as_bytes())?;
        zip.finish()?;
    }
    std::fs::rename(tmp, out)
}
