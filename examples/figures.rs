//! Renders figures to PNG previews with resvg and writes the gallery, docs/figures.md.
//!
//!     cargo run --release --example figures              # every committed figure, and the gallery
//!     cargo run --release --example figures -- A.svg DIR  # just these (PNG beside each), no gallery
//!
//! A dev tool (resvg is a dev-dependency): the main build does not grow. Text needs
//! a sans-serif font on the machine (DejaVu Sans, Debian's fonts-dejavu-core).

use std::path::{Path, PathBuf};

#[path = "support/svgs.rs"]
mod support;
use support::svgs;

/// Where the committed figures live.
const ROOT: &str = "verification/reports";
const GALLERY: &str = "docs/figures.md";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut options = resvg::usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    options.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    let targets: Vec<PathBuf> = if args.is_empty() { svgs(Path::new(ROOT)) } else { args.iter().flat_map(|a| svgs(Path::new(a))).collect() };
    for svg in &targets {
        if let Err(e) = render(svg, &options) {
            eprintln!("{}: {e}", svg.display());
            std::process::exit(1);
        }
        println!("rendered {}", svg.with_extension("png").display());
    }
    if args.is_empty() {
        match gallery(&targets) {
            Ok(text) => {
                if let Err(e) = std::fs::create_dir_all("docs").and_then(|_| std::fs::write(GALLERY, text)) {
                    eprintln!("{GALLERY}: {e}");
                    std::process::exit(1);
                }
            }
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
        println!("wrote {GALLERY} ({} figures)", targets.len());
    }
}

fn render(svg: &Path, options: &resvg::usvg::Options) -> Result<(), String> {
    let text = std::fs::read_to_string(svg).map_err(|e| e.to_string())?;
    let tree = resvg::usvg::Tree::from_str(&text, options).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("empty figure")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::identity(), &mut pixmap.as_mut());
    pixmap.save_png(svg.with_extension("png")).map_err(|e| e.to_string())
}

/// The figure's own title (the plot writes it as `<title>`).
fn title(svg: &Path) -> String {
    let text = std::fs::read_to_string(svg).unwrap_or_default();
    let start = text.find("<title>").map(|k| k + 7).unwrap_or(0);
    let end = text[start..].find("</title>").map(|k| start + k).unwrap_or(start);
    text[start..end].replace("&quot;", "\"").replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
}

/// What a figure shows and the commands that make it (Markdown), from its path; an
/// unknown figure is an error, so that the gallery never leaves one out.
fn describe(rel: &str) -> Result<(String, String), String> {
    let report = |which: &str| format!("granular report {which} --budget full");
    let known: &[(&str, &str, &str)] = &[
        ("thermostat-a2.svg", "thermostat", "a2 of the white-noise steady state against α in d = 1, 2, 3: DSMC beside the first (solid) and second (dashed) Sonine approximations."),
        ("thermostat-a3.svg", "thermostat", "a3, the sixth-moment Sonine coefficient, against α in d = 1, 2, 3: DSMC beside the second Sonine approximation."),
        ("haff.svg", "thermostat", "Free cooling in d = 2 at α = 0.8: T(t) on log–log axes against Haff's law with ζ from the measured a2."),
        ("convergence-time.svg", "thermostat", "The standard error of a2 (d = 2, α = 0.8) against run time, with the time^(−1/2) line."),
        ("convergence-bias.svg", "thermostat", "a2 (d = 2, α = 0.8) against 1/N: the finite-N bias, its linear fit and the N → ∞ value."),
        ("rough-ratio-noise-2d.svg", "rough", "T_rot/T_tr of rough discs under translational white noise against α_t, three α_n, with the Maxwellian ratio (the same for every α_n)."),
        ("rough-ratio-noise-3d.svg", "rough", "T_rot/T_tr of rough spheres under translational white noise against α_t, three α_n, with the Maxwellian ratio."),
        ("rough-ratio-cooling-2d.svg", "rough", "T_rot/T_tr of freely cooling rough discs against α_t, three α_n, each with its Maxwellian curve."),
        ("rough-ratio-cooling-3d.svg", "rough", "T_rot/T_tr of freely cooling rough spheres against α_t, three α_n, each with its Maxwellian curve."),
        ("rrc-mu.svg", "rrc", "The collision-weighted μ(α) of the correlated random restitution at R*, on log–log axes with the α⁻³ line (the paper's Fig. 1)."),
        ("rrc-pcx.svg", "rrc", "P(c_x) of the correlated random restitution at R* on a log axis, with the Gaussian and the ν = 3/2 stretched exponential (the paper's Fig. 2)."),
        ("rrc-pcx-linear.svg", "rrc", "The same P(c_x) on a linear scale (the paper's Fig. 3)."),
        ("exact-cooling-2d.svg", "exact", "ln T(t)/T(t0) of the freely cooling inelastic Maxwell model (d = 2, α = 0.3), mean of independent runs, against the exact decay −Λ(1−q)(t − t0)."),
        ("exact-hcs-1d.svg", "exact", "P(c_x) of the 1D inelastic Maxwell cooling state (α = 0.5) on a log axis against the exact shape 2√2/(π(1 + 2c²)²) with its fitted scale."),
        ("exact-white-noise-1d.svg", "exact", "P(c_x) of the 1D inelastic Maxwell model under white noise (α = 0.5) on a log axis against the exact law of Ben-Naim & Krapivsky."),
        ("figures/paper/thermostat/pcx-log.svg", "paper", "P(c_x) of the 2D thermostat at α = 0.6 and 0.9 on a log axis, with both references (the paper's Fig. 2 for the thermostat)."),
        ("figures/paper/thermostat/pcx-linear.svg", "paper", "The same on a linear scale (the paper's Fig. 3)."),
        ("figures/paper/rrc/pcx-log.svg", "paper", "P(c_x) of the correlated random restitution with a fixed v0 (its genuine steady state) on a log axis, with both references."),
        ("figures/paper/rrc/pcx-linear.svg", "paper", "The same on a linear scale."),
        ("figures/paper/rrc/mu.svg", "paper", "μ(α) of the same run on log–log axes with the α⁻³ line."),
        ("figures/tail/pcx-log.svg", "tail", "P(c_x) of scenes/tail-2d.toml (2D thermostat, α = 0.6) down to about 10⁻⁸ P(0), with both references: the tail target of benches/README.md."),
        ("figures/tail/pcx-linear.svg", "tail", "The same on a linear scale."),
    ];
    if let Some((_, origin, what)) = known.iter().find(|(name, _, _)| *name == rel) {
        let command = match *origin {
            "paper" if rel.contains("thermostat") => "granular plot scenes/thermostat-2d.toml --sweep collision.alpha=0.6,0.9 --set particles=20000 --set replicas=8 --set sampling.samples=2000 --out verification/reports/figures/paper/thermostat".to_string(),
            "paper" => "granular plot scenes/rrc-correlated.toml --set collision.v0=1.0 --set replicas=8 --set sampling.samples=1600 --out verification/reports/figures/paper/rrc".to_string(),
            "tail" => "granular plot scenes/tail-2d.toml --out verification/reports/figures/tail".to_string(),
            which => report(which),
        };
        return Ok((what.to_string(), format!("`{command}`")));
    }
    // The audit's: figures/<claim id>-<check>-<kind>.svg.
    let name = rel.strip_prefix("figures/").filter(|n| !n.contains('/')).ok_or_else(|| format!("{rel}: no description: add one to examples/figures.rs"))?;
    let stem = name.strip_suffix(".svg").unwrap_or(name);
    let (kind, what) = [
        ("-pcx-log", "P(c_x) of the check's runs on a log axis, with the Gaussian and the ν = 3/2 stretched exponential"),
        ("-pcx-linear", "P(c_x) of the check's runs on a linear scale, with both references"),
        ("-mu", "the collision-weighted μ(α) of the check's runs on log–log axes, with the α⁻³ line"),
        ("-sweep", "the measured observable against the swept key, with the theory where there is one (for a crossing: its fit, the level crossed where it is not 0, and the crossing with its 95 % band; for a2 or the kurtosis against α, every quoted Sonine order; for an extrapolation to 0, its fitted line and the value at 0 with its error)"),
    ]
    .into_iter()
    .find(|(suffix, _)| stem.ends_with(suffix))
    .ok_or_else(|| format!("{rel}: no description: add one to examples/figures.rs"))?;
    let claim = stem.strip_suffix(kind).and_then(|s| s.rsplit_once('-')).map(|(id, _)| id).unwrap_or(stem);
    let mut sentence = format!("{what}.");
    sentence[..1].make_ascii_uppercase();
    Ok((sentence, format!("`granular audit --budget full`, or for this claim alone `granular plot --claim {claim} --budget full --out DIR`")))
}

fn gallery(figures: &[PathBuf]) -> Result<String, String> {
    let mut md = String::from(
        "# Figures\n\nEvery committed figure, as a PNG preview (click for the SVG), with what it shows and the command that makes it \
         (`cargo run --release --` in place of `granular` from a checkout). The previews are rendered with resvg by \
         `cargo run --release --example figures`, which also rewrites this page (CONTRIBUTING.md, \"Figures\"); \
         tests/figures.rs checks every SVG (finite coordinates, data inside the axes, legend clear of the data, theory inside the axes range) \
         and that this page lists it.\n",
    );
    // Sections in this order, each sorted by path.
    let section_of = |rel: &str| -> (usize, &'static str) {
        if rel.starts_with("figures/paper/") {
            (2, "The paper's figures (`granular plot`)")
        } else if rel.starts_with("figures/tail/") {
            (3, "The tail target (`granular plot`)")
        } else if rel.starts_with("figures/") {
            (1, "The claims audit (`granular audit --budget full`)")
        } else {
            (0, "The verification reports (`granular report`)")
        }
    };
    let mut rels: Vec<(String, &PathBuf)> = Vec::new();
    for svg in figures {
        rels.push((svg.strip_prefix(ROOT).map_err(|_| format!("{}: not under {ROOT}", svg.display()))?.to_string_lossy().replace('\\', "/"), svg));
    }
    rels.sort_by(|a, b| (section_of(&a.0).0, &a.0).cmp(&(section_of(&b.0).0, &b.0)));
    let mut section = "";
    for (rel, svg) in rels {
        let (what, command) = describe(&rel)?;
        let heading = section_of(&rel).1;
        if heading != section {
            md.push_str(&format!("\n## {heading}\n"));
            section = heading;
        }
        let png = rel.trim_end_matches(".svg").to_string() + ".png";
        md.push_str(&format!(
            "\n### {rel}\n\n{what} *{}*\n\n{command}\n\n[![{rel}](../{ROOT}/{png})](../{ROOT}/{rel})\n",
            title(svg).replace('*', "\\*")
        ));
    }
    Ok(md)
}
