//! Finding the FMU crates and zipping one FMU.

use crate::{doc, stamp, stamp::Stamp};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// The cargo profile the FMUs are built with (Cargo.toml's `[profile.fmu]`: release with fat
/// LTO); their shared objects are in `$TARGET/fmu/`.
pub const PROFILE: &str = "fmu";

/// One FMU to package: `fmus/NAME/` with its cargo package name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuCrate {
    /// The directory name: the FMU file is `NAME.fmu`, its description
    /// `modelDescription/NAME.xml`.
    pub name: String,
    pub package: String,
}

/// Every `fmus/NAME/` with a `modelDescription/NAME.xml`, in name order; the others are
/// reported as skipped.
pub fn find_fmus(root: &Path) -> Result<Vec<FmuCrate>, String> {
    let dir = root.join("fmus");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        if !root
            .join("modelDescription")
            .join(format!("{name}.xml"))
            .is_file()
        {
            println!(
                "build-fmus: skipping {name} (modelDescription/{name}.xml does not exist yet)"
            );
            continue;
        }
        let manifest = dir.join(&name).join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)
            .map_err(|e| format!("cannot read {}: {e}", manifest.display()))?;
        let package = package_name(&text)
            .ok_or_else(|| format!("cannot read the package name from {}", manifest.display()))?;
        out.push(FmuCrate { name, package });
    }
    Ok(out)
}

/// The `name = "..."` of a manifest's `[package]` table.
fn package_name(manifest: &str) -> Option<String> {
    let mut in_package = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_package = line == "[package]";
        } else if in_package {
            if let Some(v) = line.strip_prefix("name") {
                let v = v.trim_start().strip_prefix('=')?.trim();
                return Some(v.trim_matches('"').to_string());
            }
        }
    }
    None
}

/// The CoSimulation `modelIdentifier` of a modelDescription.
pub fn model_identifier(xml: &str, source: &Path) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml)
        .map_err(|e| format!("{}: not well-formed XML: {e}", source.display()))?;
    doc.descendants()
        .find(|n| n.has_tag_name("CoSimulation"))
        .and_then(|n| n.attribute("modelIdentifier"))
        .map(str::to_string)
        .ok_or_else(|| {
            format!(
                "{} declares no CoSimulation modelIdentifier",
                source.display()
            )
        })
}

/// Files below `dir` (symlinks followed) as (path on disk, path inside `dir` with '/'),
/// in name order at each level.
fn walk(dir: &Path, prefix: &str, out: &mut Vec<(PathBuf, String)>) -> Result<(), String> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok())
        .collect();
    entries.sort_by_key(|e| e.file_name());
    let (mut files, mut dirs) = (Vec::new(), Vec::new());
    for e in entries {
        let path = e.path();
        let name = format!("{prefix}/{}", e.file_name().to_string_lossy());
        // metadata() follows symlinks
        if path.is_dir() {
            dirs.push((path, name));
        } else if path.is_file() {
            files.push((path, name));
        }
    }
    out.extend(files);
    for (path, name) in dirs {
        walk(&path, &name, out)?;
    }
    Ok(())
}

/// What one zip entry holds.
enum Content {
    /// A file on disk, copied.
    File(PathBuf),
    /// Bytes made by the packaging (the dated modelDescription, the documentation).
    Bytes(Vec<u8>),
    /// An empty folder.
    Dir,
}

/// Zips `f` into `out/NAME.fmu` (written to a temporary name, then renamed) and returns
/// the path. The modelDescription gets its generation date from `stamp`, and every entry
/// that date; `documentation/index.html` is generated from the modelDescription
/// ([`crate::doc`]); an FMU without resource files still gets an empty `resources/`
/// folder, so that the resource location a host passes exists.
pub fn package(
    root: &Path,
    target: &Path,
    out: &Path,
    f: &FmuCrate,
    stamp: &Stamp,
) -> Result<PathBuf, String> {
    let md = root
        .join("modelDescription")
        .join(format!("{}.xml", f.name));
    let xml =
        std::fs::read_to_string(&md).map_err(|e| format!("cannot read {}: {e}", md.display()))?;
    let id = model_identifier(&xml, &md)?;
    let so = target.join(PROFILE).join(format!("lib{id}.so"));
    if !so.is_file() {
        return Err(format!(
            "{} was not built (is the [lib] name of fmus/{} '{id}'?)",
            so.display(),
            f.name
        ));
    }
    let dated = stamp::with_generation_date(&xml, &stamp.xs_date_time())
        .map_err(|e| format!("{}: {e}", md.display()))?;
    let html = doc::index_html(&dated).map_err(|e| format!("{}: {e}", md.display()))?;
    let mut entries = vec![
        (
            "modelDescription.xml".to_string(),
            Content::Bytes(dated.into_bytes()),
            0o644,
        ),
        (
            format!("binaries/linux64/{id}.so"),
            Content::File(so),
            0o755,
        ),
        (
            "documentation/index.html".to_string(),
            Content::Bytes(html.into_bytes()),
            0o644,
        ),
    ];
    for sub in ["resources", "documentation"] {
        let src = root.join("fmus").join(&f.name).join(sub);
        if src.is_dir() {
            let mut files = Vec::new();
            walk(&src, sub, &mut files)?;
            for (p, n) in files {
                if n == "documentation/index.html" {
                    return Err(format!(
                        "{}: documentation/index.html is generated from the modelDescription; remove the file",
                        p.display()
                    ));
                }
                entries.push((n, Content::File(p), 0o644));
            }
        } else if sub == "resources" {
            entries.push(("resources/".to_string(), Content::Dir, 0o755));
        }
    }
    let fmu = out.join(format!("{}.fmu", f.name));
    let tmp = out.join(format!("{}.fmu.tmp", f.name));
    write_zip(&tmp, &entries, stamp.zip_time())?;
    std::fs::rename(&tmp, &fmu)
        .map_err(|e| format!("cannot rename {} to {}: {e}", tmp.display(), fmu.display()))?;
    Ok(fmu)
}

/// Writes a deflated zip of `entries` (name in the archive, content, Unix mode), every
/// entry dated `time`.
fn write_zip(
    path: &Path,
    entries: &[(String, Content, u32)],
    time: zip::DateTime,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = File::create(path).map_err(|e| err(&e))?;
    let mut zip = ZipWriter::new(file);
    for (name, content, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .unix_permissions(*mode)
            .last_modified_time(time);
        let bytes = match content {
            Content::Dir => {
                zip.add_directory(name.as_str(), options)
                    .map_err(|e| err(&e))?;
                continue;
            }
            Content::File(src) => {
                std::fs::read(src).map_err(|e| format!("cannot read {}: {e}", src.display()))?
            }
            Content::Bytes(b) => b.clone(),
        };
        zip.start_file(name.as_str(), options)
            .map_err(|e| err(&e))?;
        zip.write_all(&bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn package_names_come_from_the_package_table() {
        let m = "[package]\nname = \"controller-pd-fmu\"\nversion = \"1\"\n[lib]\nname = \"controller_pd\"\n";
        assert_eq!(package_name(m).as_deref(), Some("controller-pd-fmu"));
        assert_eq!(package_name("[lib]\nname = \"x\"\n"), None);
    }

    #[test]
    fn the_identifier_is_the_cosimulation_one() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m"><CoSimulation modelIdentifier="controller_pd"/></fmiModelDescription>"#;
        assert_eq!(
            model_identifier(xml, Path::new("m.xml")).unwrap(),
            "controller_pd"
        );
        let e = model_identifier("<fmiModelDescription/>", Path::new("m.xml")).unwrap_err();
        assert!(
            e.contains("m.xml declares no CoSimulation modelIdentifier"),
            "{e}"
        );
    }

    fn stamp() -> Stamp {
        Stamp::from_source_date_epoch("1797590034").unwrap()
    }

    #[test]
    fn an_fmu_zip_holds_the_dated_description_the_binary_the_docs_and_the_resources() {
        let root = tempfile::tempdir().unwrap();
        let r = root.path();
        std::fs::create_dir_all(r.join("modelDescription")).unwrap();
        std::fs::create_dir_all(r.join("fmus/demo/resources/sub")).unwrap();
        std::fs::create_dir_all(r.join("target").join(PROFILE)).unwrap();
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="demo" generationTool="t"><CoSimulation modelIdentifier="demo_id"/><ModelVariables><ScalarVariable name="v" valueReference="1" causality="output"><Real unit="m"/></ScalarVariable></ModelVariables></fmiModelDescription>"#;
        std::fs::write(r.join("modelDescription/demo.xml"), xml).unwrap();
        std::fs::write(
            r.join("target").join(PROFILE).join("libdemo_id.so"),
            b"\x7fELF binary",
        )
        .unwrap();
        std::fs::write(r.join("fmus/demo/resources/b.json"), b"{}").unwrap();
        std::fs::write(r.join("fmus/demo/resources/sub/a.txt"), b"text").unwrap();
        let out = r.join("target/fmus");
        std::fs::create_dir_all(&out).unwrap();
        let f = FmuCrate {
            name: "demo".into(),
            package: "demo-fmu".into(),
        };
        let fmu = package(r, &r.join("target"), &out, &f, &stamp()).unwrap();
        assert_eq!(fmu, out.join("demo.fmu"));
        assert!(!out.join("demo.fmu.tmp").exists());
        let bytes = std::fs::read(&fmu).unwrap();
        let mut z = zip::ZipArchive::new(File::open(&fmu).unwrap()).unwrap();
        let names: Vec<String> = z.file_names().map(str::to_string).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/demo_id.so",
                "documentation/index.html",
                "resources/b.json",
                "resources/sub/a.txt"
            ]
        );
        let mut s = String::new();
        z.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut s)
            .unwrap();
        assert_eq!(
            s,
            xml.replace(
                r#"generationTool="t""#,
                r#"generationTool="t" generationDateAndTime="2026-12-18T10:33:54Z""#
            )
        );
        let mut html = String::new();
        z.by_name("documentation/index.html")
            .unwrap()
            .read_to_string(&mut html)
            .unwrap();
        assert!(html.contains("<td class=\"n\">v</td>") && html.contains("2026-12-18T10:33:54Z"));
        let so = z.by_name("binaries/linux64/demo_id.so").unwrap();
        assert_eq!(so.compression(), CompressionMethod::Deflated);
        assert_eq!(so.unix_mode().map(|m| m & 0o777), Some(0o755));
        let t = so.last_modified().unwrap();
        assert_eq!((t.year(), t.month(), t.day(), t.hour()), (2026, 12, 18, 10));
        drop(so);
        // the same source and date give the same archive, byte for byte
        let again = package(r, &r.join("target"), &out, &f, &stamp()).unwrap();
        assert_eq!(std::fs::read(again).unwrap(), bytes);
        // an FMU without resource files gets an empty resources/ folder
        std::fs::remove_dir_all(r.join("fmus/demo/resources")).unwrap();
        let fmu = package(r, &r.join("target"), &out, &f, &stamp()).unwrap();
        let z = zip::ZipArchive::new(File::open(&fmu).unwrap()).unwrap();
        assert!(z.file_names().any(|n| n == "resources/"));
        // a hand-written index.html would be silently replaced: refused
        std::fs::create_dir_all(r.join("fmus/demo/documentation")).unwrap();
        std::fs::write(r.join("fmus/demo/documentation/index.html"), b"x").unwrap();
        let e = package(r, &r.join("target"), &out, &f, &stamp()).unwrap_err();
        assert!(e.contains("is generated"), "{e}");
        std::fs::remove_dir_all(r.join("fmus/demo/documentation")).unwrap();
        // a missing binary names the expected library
        std::fs::remove_file(r.join("target").join(PROFILE).join("libdemo_id.so")).unwrap();
        let e = package(r, &r.join("target"), &out, &f, &stamp()).unwrap_err();
        assert!(e.contains("libdemo_id.so was not built"), "{e}");
    }
}
