//! `rollsim plot` from the outside: every format is written and valid (the
//! PNG decodes, the SVG parses as XML with the expected text, the PDF is one
//! page with a correct cross-reference table), `--label` names the runs, the
//! title comes from the scenario, and no tick reads `-0`.
use std::path::{Path, PathBuf};
#[path = "common/cli.rs"]
mod cli;
use cli::rollsim;

fn tmp(name: &str) -> PathBuf {
    cli::tmp("plot", name)
}

fn ok(args: &[&str]) -> String {
    let o = rollsim(args);
    assert!(
        o.status.success(),
        "rollsim {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Runs a shipped scenario into `dir`.
fn run(scenario: &str, dir: &Path) {
    ok(&[
        "run",
        &format!("scenarios/{scenario}.toml"),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
}

/// The text content of every `<text>` element of an SVG (parsed as XML).
fn svg_texts(path: &Path) -> Vec<String> {
    use xml::reader::{EventReader, XmlEvent};
    let file = std::fs::File::open(path).unwrap();
    let mut texts = Vec::new();
    let mut in_text = false;
    let mut root = None;
    for e in EventReader::new(std::io::BufReader::new(file)) {
        match e.unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display())) {
            XmlEvent::StartElement { name, .. } => {
                root.get_or_insert(name.local_name.clone());
                in_text = name.local_name == "text";
            }
            XmlEvent::Characters(s) if in_text => texts.push(s.trim().to_string()),
            XmlEvent::EndElement { .. } => in_text = false,
            _ => {}
        }
    }
    assert_eq!(root.as_deref(), Some("svg"), "{}", path.display());
    texts
}

/// Asserts that no text is a negative zero (`-0`, `−0`, `-0.0`, ...).
fn no_negative_zero(texts: &[String], what: &str) {
    for t in texts {
        let ascii = t.trim().replace('−', "-");
        if let Ok(v) = ascii.parse::<f64>() {
            assert!(!(v == 0.0 && ascii.starts_with('-')), "{what}: tick `{t}`");
        }
    }
}

/// Checks the PDF's structure: header, one page, every object where the
/// cross-reference table says, the trailer. Returns the text.
fn check_pdf(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.starts_with(b"%PDF-1."), "{}", path.display());
    let text = String::from_utf8_lossy(&bytes).into_owned();
    assert!(text.ends_with("%%EOF\n"));
    assert!(text.contains("/Type /Pages /Kids [3 0 R] /Count 1"));
    assert!(text.contains("/Type /Page /Parent 2 0 R /MediaBox [0 0 252 "));
    let start: usize = text
        .rsplit("startxref\n")
        .next()
        .and_then(|t| t.lines().next())
        .and_then(|n| n.parse().ok())
        .expect("startxref");
    assert!(
        bytes[start..].starts_with(b"xref\n0 8\n"),
        "xref at {start}"
    );
    let table = String::from_utf8_lossy(&bytes[start..]).into_owned();
    for (i, line) in table.lines().skip(3).take(7).enumerate() {
        let off: usize = line[..10].parse().unwrap();
        let head = format!("{} 0 obj", i + 1);
        assert!(
            bytes[off..].starts_with(head.as_bytes()),
            "object {} at {off}",
            i + 1
        );
    }
    // The content stream's length is right.
    let len: usize = text
        .split("<< /Length ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    let marker = b">>\nstream\n";
    let s = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("a content stream")
        + marker.len();
    assert_eq!(&bytes[s + len..s + len + 9], b"endstream");
    text
}

#[test]
fn every_format_is_written_and_valid_with_labels_titles_and_ticks() {
    let base = tmp("formats");
    let (none, rac, out) = (base.join("none"), base.join("rac"), base.join("fig"));
    run("pylon_course", &none);
    run("pylon_course_rac_discrete", &rac);
    let printed = ok(&[
        "plot",
        none.to_str().unwrap(),
        rac.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "png,svg,pdf",
        "--label",
        "truck alone",
        "--label",
        "with RAC (discrete)",
    ]);
    for fig in ["fig5_trajectory", "fig6_rollover"] {
        for ext in ["png", "svg", "pdf"] {
            let p = out.join(format!("{fig}.{ext}"));
            assert!(printed.contains(&p.display().to_string()), "{printed}");
        }
        // PNG: decodes, one column (252 pt) at 300 dpi.
        let img = image::open(out.join(format!("{fig}.png"))).expect("a PNG");
        assert_eq!(img.width(), 1050);
        assert!(
            img.height() > 500 && img.height() < 1200,
            "{}",
            img.height()
        );

        let texts = svg_texts(&out.join(format!("{fig}.svg")));
        let has = |s: &str| texts.iter().any(|t| t == s);
        assert!(has("truck alone"), "{fig}: {texts:?}");
        assert!(has("with RAC (discrete)"), "{fig}");
        assert!(
            has("Paper's obstacle course"),
            "{fig}: title from the scenario"
        );
        assert!(!texts.iter().any(|t| t.contains('^')), "{fig}: no δ^drv");
        no_negative_zero(&texts, fig);

        let pdf = check_pdf(&out.join(format!("{fig}.pdf")));
        assert!(pdf.contains("(truck alone) Tj"), "{fig}");
        assert!(pdf.contains("(Paper's obstacle course) Tj"), "{fig}");
    }
    let f5 = svg_texts(&out.join("fig5_trajectory.svg"));
    for s in [
        "reference path",
        "pylon",
        "vehicle width (2.5 m)",
        "lateral position y [m]",
    ] {
        assert!(f5.iter().any(|t| t == s), "fig5 has `{s}`: {f5:?}");
    }
    // The y axis spans the two-lane road (±3.75 m), not more.
    let ys: Vec<f64> = f5
        .iter()
        .filter_map(|t| t.replace('−', "-").parse::<f64>().ok())
        .filter(|v| v.abs() < 50.0)
        .collect();
    assert!(ys.iter().all(|v| v.abs() <= 4.0), "{ys:?}");
    let f6 = svg_texts(&out.join("fig6_rollover.svg"));
    for s in [
        "road-wheel angle δ [°]",
        "rollover coefficient R",
        "RAC override",
        "±(1 − ε), ε = 0.1",
        // δ_drv and δ_cmd: the subscript is its own text element.
        "drv",
        "cmd",
    ] {
        assert!(f6.iter().any(|t| t == s), "fig6 has `{s}`: {f6:?}");
    }
    assert!(f6.iter().any(|t| t == "−0.5"), "a real minus: {f6:?}");
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn a_ramp_steer_is_titled_as_one_and_scaled_to_its_manoeuvre() {
    let base = tmp("ramp");
    let run_dir = base.join("run");
    run("ramp_steer", &run_dir);
    ok(&["plot", run_dir.to_str().unwrap(), "--format", "svg"]);
    assert!(
        !run_dir.join("fig5_trajectory.png").exists(),
        "only the format asked for"
    );
    assert!(!run_dir.join("fig5_trajectory.pdf").exists());
    let texts = svg_texts(&run_dir.join("fig5_trajectory.svg"));
    assert!(
        texts
            .iter()
            .any(|t| t == "Ramp steer at 6 deg/s (steering wheel), 80 km/h"),
        "{texts:?}"
    );
    assert!(!texts
        .iter()
        .any(|t| t.contains("pylon") || t.contains("obstacle")));
    assert!(texts.iter().any(|t| t == "no controller"));
    // 200 lanes of 3.75 m: the axis stays near the 40 m the truck moves sideways.
    let ticks: Vec<f64> = texts
        .iter()
        .filter_map(|t| t.replace('−', "-").parse::<f64>().ok())
        .collect();
    assert!(ticks.iter().all(|v| *v > -50.0 && *v <= 200.0), "{ticks:?}");
    no_negative_zero(&texts, "ramp");
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn more_labels_than_runs_is_refused() {
    let base = tmp("labels");
    let o = rollsim(&[
        "plot",
        base.to_str().unwrap(),
        "--label",
        "a",
        "--label",
        "b",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.lines().next().unwrap_or(""),
        "Error: 2 --label for 1 run folder(s): give at most one label per DIR, in their order"
    );
}
