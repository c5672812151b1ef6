//! `tribospread demo`: the whole chain on embedded default data, as a sequence of stages.
//!
//! Each stage is one file with one `run(&mut Demo) -> Result<(), String>` function: it prints
//! short progress lines (`Demo::progress`), writes its files into the output folder, adds
//! its section to the report (`Demo::section`) and its object to `summary.json`
//! (`Demo::record`), and leaves the values later stages need in a typed field of [`Demo`]
//! (e.g. [`Demo::impedance`]). Adding a stage = one file + one call in [`run`].

pub mod cohesion;
pub mod impedance;
pub mod r#loop;
pub mod predict;
pub mod spreading;

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

/// The state passed from stage to stage.
pub struct Demo {
    /// Output folder.
    pub out: PathBuf,
    /// Report sections in order: (title, markdown body).
    pub sections: Vec<(String, String)>,
    /// `summary.json`: one object per stage.
    pub summary: Map<String, Value>,
    /// Output of the impedance stage: the fitted oxide-film parameters per powder.
    pub impedance: Option<impedance::Outcome>,
}

impl Demo {
    /// A demo writing into `out`.
    pub fn new(out: &Path) -> Demo {
        Demo {
            out: out.to_path_buf(),
            sections: Vec::new(),
            summary: Map::new(),
            impedance: None,
        }
    }

    /// A progress line on stderr.
    pub fn progress(&self, msg: &str) {
        eprintln!("demo: {msg}");
    }

    /// Adds a report section.
    pub fn section(&mut self, title: &str, markdown: String) {
        self.sections.push((title.to_string(), markdown));
    }

    /// Adds a stage's object to `summary.json`.
    pub fn record(&mut self, key: &str, value: Value) {
        self.summary.insert(key.to_string(), value);
    }

    /// A path inside the output folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }

    fn write(&self) -> Result<(), String> {
        let mut md = String::from(
            "# tribospread demo report\n\nProduced by `tribospread demo`. Every number below was computed by this run; \
             inputs that are reconstructed rather than measured are marked as such.\n\n",
        );
        for (title, body) in &self.sections {
            md.push_str(&format!("## {title}\n\n{body}\n"));
        }
        let report = self.path("REPORT.md");
        std::fs::write(&report, md).map_err(|e| format!("{}: {e}", report.display()))?;
        let summary = self.path("summary.json");
        let text = serde_json::to_string_pretty(&Value::Object(self.summary.clone()))
            .map_err(|e| e.to_string())?;
        std::fs::write(&summary, text + "\n").map_err(|e| format!("{}: {e}", summary.display()))?;
        Ok(())
    }
}

/// Runs every stage and writes `REPORT.md` and `summary.json` into `out`.
pub fn run(out: &Path) -> Result<Demo, String> {
    std::fs::create_dir_all(out)
        .map_err(|e| format!("{}: cannot create the output folder: {e}", out.display()))?;
    let mut d = Demo::new(out);
    impedance::run(&mut d)?;
    cohesion::run(&mut d)?;
    spreading::run(&mut d)?;
    r#loop::run(&mut d)?;
    predict::run(&mut d)?;
    d.write()?;
    d.progress(&format!(
        "wrote {} and {}",
        d.path("REPORT.md").display(),
        d.path("summary.json").display()
    ));
    Ok(d)
}
