//! Generates each FMU's `modelDescription.xml` (FMI 2.0 and FMI 3.0) and `documentation/index.html` from its
//! variable declarations, and refuses to build when a description breaks a rule of the
//! FMI 2.0 or FMI 3.0 standard. The packager (`src/main.rs`) embeds the results.

use fmi_export::ModelInfo;
use std::path::Path;

fn generate(out: &Path, info: &ModelInfo, equations: &str) -> Result<(), String> {
    let d = fmi_export::describe::model_description(info)?;
    let problems = model_description::validate::validate(&d);
    if !problems.is_empty() {
        let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        return Err(format!(
            "{}: the model description breaks FMI 2.0 rules:\n  {}",
            info.model_identifier,
            list.join("\n  ")
        ));
    }
    let dir = out.join(info.model_identifier);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    std::fs::write(
        dir.join("modelDescription.xml"),
        model_description::write::to_xml(&d),
    )
    .map_err(|e| e.to_string())?;
    std::fs::write(
        dir.join("index.html"),
        fmi_export::doc::index_html(&d, equations),
    )
    .map_err(|e| e.to_string())?;
    let d3 = fmi_export::fmi3::describe::model_description(info)
        .map_err(|e| format!("{}: FMI 3.0 description: {e}", info.model_identifier))?;
    let problems = model_description::fmi3::validate::validate(&d3);
    if !problems.is_empty() {
        let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        return Err(format!(
            "{}: the FMI 3.0 model description breaks FMI 3.0 rules:\n  {}",
            info.model_identifier,
            list.join("\n  ")
        ));
    }
    std::fs::write(
        dir.join("modelDescription3.xml"),
        model_description::fmi3::write::to_xml(&d3),
    )
    .map_err(|e| e.to_string())?;
    std::fs::write(
        dir.join("index3.html"),
        fmi_export::doc::index_html3(&d3, equations),
    )
    .map_err(|e| e.to_string())?;
    Ok(())
}

fn main() {
    let Some(out) = std::env::var_os("OUT_DIR") else {
        eprintln!("OUT_DIR is not set");
        std::process::exit(1);
    };
    let out = Path::new(&out);
    let fmus: [(&ModelInfo, &str); 4] = [
        (hydraulic_servo::info(), hydraulic_servo::EQUATIONS_HTML),
        (
            joint_space_controller::info(),
            joint_space_controller::EQUATIONS_HTML,
        ),
        (stewart_platform::info(), stewart_platform::EQUATIONS_HTML),
        (
            stewart_controller::info(),
            stewart_controller::EQUATIONS_HTML,
        ),
    ];
    for (info, equations) in fmus {
        if let Err(e) = generate(out, info, equations) {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
