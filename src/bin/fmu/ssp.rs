//! `fmu/RideSystem.ssp`: an SSP 1.0 system of Road.fmu driving QuarterCar.fmu,
//! each Road output connected to the QuarterCar input of the same name. The
//! connectors come from the models' variable tables (Road's outputs, and
//! QuarterCar's inputs and Real outputs), so the system follows the
//! declarations. fmpy's `simulate_ssp` runs it (tests/python/test_ride_system.py).

use fmu_runtime::variables::{Causality, VariableInfo, VariableType};
use mr_suspension::models::{quarter_car, road};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const FILE: &str = "RideSystem.ssp";

/// The two components: their names in the system and their FMU files.
const ROAD: (&str, &str) = ("Road", "Road.fmu");
const CAR: (&str, &str) = ("QuarterCar", "QuarterCar.fmu");

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A component's connectors: its inputs and its Real outputs. The connectors
/// carry no unit: SSP would ask for each unit's SI exponents in `ssd:Units`,
/// and the FMUs' own declarations already give them.
fn component(name: &str, fmu: &str, variables: &[VariableInfo]) -> String {
    let mut out = format!(
        "      <ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{fmu}\">\n        <ssd:Connectors>\n"
    );
    for v in variables.iter().filter(|v| v.kind == VariableType::Real) {
        let kind = match v.causality {
            Causality::Input => "input",
            Causality::Output => "output",
            _ => continue,
        };
        out += &format!(
            "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n",
            escape(v.name)
        );
    }
    out + "        </ssd:Connectors>\n      </ssd:Component>\n"
}

/// Road's outputs that QuarterCar takes as inputs of the same name.
pub fn connected() -> Vec<&'static str> {
    road::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .filter(|v| {
            quarter_car::VARIABLES
                .iter()
                .any(|w| w.name == v.name && w.causality == Causality::Input)
        })
        .map(|v| v.name)
        .collect()
}

pub fn system_structure() -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"RideSystem\">\n  <ssd:System name=\"RideSystem\" description=\"Road.fmu's road under QuarterCar.fmu's tire: x_r and v_r connected\">\n    <ssd:Elements>\n",
    );
    out += &component(ROAD.0, ROAD.1, &road::VARIABLES);
    out += &component(CAR.0, CAR.1, &quarter_car::VARIABLES);
    out += "    </ssd:Elements>\n    <ssd:Connections>\n";
    for name in connected() {
        out += &format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{name}\" endElement=\"{}\" endConnector=\"{name}\"/>\n",
            ROAD.0, CAR.0
        );
    }
    out + "    </ssd:Connections>\n  </ssd:System>\n</ssd:SystemStructureDescription>\n"
}

/// Writes `out/RideSystem.ssp` with the packaged Road.fmu and QuarterCar.fmu
/// of `out` as its resources (stored: they are compressed already).
pub fn write(out: &Path) -> Result<PathBuf, String> {
    let path = out.join(FILE);
    let tmp = path.with_extension("ssp.partial");
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&tmp).map_err(io)?);
        let options =
            zip::write::SimpleFileOptions::default().last_modified_time(zip::DateTime::default());
        zip.start_file(
            "SystemStructure.ssd",
            options.compression_method(zip::CompressionMethod::Deflated),
        )
        .map_err(|e| e.to_string())?;
        zip.write_all(system_structure().as_bytes()).map_err(io)?;
        for (_, fmu) in [ROAD, CAR] {
            let bytes = std::fs::read(out.join(fmu)).map_err(|e| format!("{fmu}: {e}"))?;
            zip.start_file(
                format!("resources/{fmu}"),
                options.compression_method(zip::CompressionMethod::Stored),
            )
            .map_err(|e| e.to_string())?;
            zip.write_all(&bytes).map_err(io)?;
        }
        zip.finish().map_err(|e| e.to_string())?;
    }
    std::fs::rename(&tmp, &path).map_err(io)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_drives_the_cars_road_inputs() {
        assert_eq!(connected(), ["x_r", "v_r"]);
        let ssd = system_structure();
        assert!(ssd.contains("<ssd:Connector name=\"x_r\" kind=\"input\">"));
        assert!(ssd.contains("<ssd:Connector name=\"a_s\" kind=\"output\">"));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 2);
    }
}
