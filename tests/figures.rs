//! The committed figures a reader can trust at a glance (issue #30): every SVG under
//! verification/reports/ is parsed (usvg, which resolves transforms into absolute
//! boxes) and fails on a non-finite coordinate, a data marker outside the axes, a
//! legend box on a data marker or error bar, or a theory curve leaving the axes
//! range. It relies on the structure `studies::plot` writes (the plot area
//! `#plot-area`, groups `#markers-K`, `#error-bars-K`, `#curve-K`, the legend
//! `#legend-box`). Each failure kind is shown to be caught on a committed figure
//! broken on purpose; and the gallery, docs/figures.md, must show every figure.

use resvg::usvg::{self, roxmltree, Node};
use std::path::{Path, PathBuf};

#[path = "../examples/support/svgs.rs"]
mod support;
use support::svgs;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/verification/reports");

/// The committed SVGs; `FIGURES_ROOT=DIR` checks a scratch directory instead (for
/// a look before regenerating the committed ones).
fn committed() -> Vec<PathBuf> {
    svgs(&root())
}

/// Where the figures are: ROOT, or FIGURES_ROOT where set.
fn root() -> PathBuf {
    PathBuf::from(std::env::var("FIGURES_ROOT").unwrap_or_else(|_| ROOT.to_string()))
}

/// (left, top, right, bottom) in pixels.
type Box4 = (f32, f32, f32, f32);

fn bbox(n: &Node) -> Box4 {
    let r = n.abs_bounding_box();
    (r.left(), r.top(), r.right(), r.bottom())
}

/// The drawn shapes under a node (paths, at any depth).
fn leaves<'a>(n: &'a Node, out: &mut Vec<&'a Node>) {
    match n {
        Node::Group(g) => g.children().iter().for_each(|c| leaves(c, out)),
        Node::Path(_) => out.push(n),
        _ => {}
    }
}

/// The shapes of every group whose id starts with `prefix`.
fn parts<'a>(n: &'a Node, prefix: &str, out: &mut Vec<&'a Node>) {
    if let Node::Group(g) = n {
        if g.id().starts_with(prefix) {
            leaves(n, out);
        } else {
            g.children().iter().for_each(|c| parts(c, prefix, out));
        }
    }
}

/// Every number in a numeric attribute, as written.
fn numbers(value: &str) -> impl Iterator<Item = &str> {
    value.split(|c: char| c == ',' || c == ' ' || c == '(' || c == ')' || (c.is_ascii_alphabetic() && c != 'e' && c != 'N' && c != 'a' && c != 'i' && c != 'n' && c != 'f')).filter(|t| !t.is_empty())
}

const NUMERIC: [&str; 14] = ["x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height", "points", "d", "transform"];

/// What is wrong with a figure, one line each (empty: nothing).
fn problems(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    // Non-finite coordinates, in the text itself (a renderer would drop the element).
    match roxmltree::Document::parse(svg) {
        Ok(doc) => {
            for node in doc.descendants().filter(|n| n.is_element()) {
                for a in node.attributes().filter(|a| NUMERIC.contains(&a.name())) {
                    let value = if a.name() == "transform" { a.value().replace("translate", "").replace("rotate", "") } else { a.value().to_string() };
                    for t in numbers(&value) {
                        if !t.parse::<f64>().is_ok_and(f64::is_finite) {
                            out.push(format!("non-finite coordinate {}=\"{}\" in <{}>", a.name(), a.value(), node.tag_name().name()));
                        }
                    }
                }
            }
        }
        Err(e) => return vec![format!("not XML: {e}")],
    }
    let tree = match usvg::Tree::from_str(svg, &usvg::Options::default()) {
        Ok(t) => t,
        Err(e) => return vec![format!("not SVG: {e}")],
    };
    let Some(area) = tree.node_by_id("plot-area").map(bbox) else {
        out.push("no #plot-area".into());
        return out;
    };
    let root = Node::Group(Box::new(tree.root().clone()));
    let (mut markers, mut bars, mut curves) = (Vec::new(), Vec::new(), Vec::new());
    parts(&root, "markers-", &mut markers);
    parts(&root, "error-bars-", &mut bars);
    parts(&root, "curve-", &mut curves);
    if markers.is_empty() {
        out.push("no data markers (#markers-K)".into());
    }
    let tol = 0.01;
    for m in &markers {
        let (l, t, r, b) = bbox(m);
        let (cx, cy) = ((l + r) / 2.0, (t + b) / 2.0);
        if cx < area.0 - tol || cx > area.2 + tol || cy < area.1 - tol || cy > area.3 + tol {
            out.push(format!("data marker at ({cx:.1}, {cy:.1}) outside the axes {area:?}"));
        }
    }
    for c in &curves {
        let (l, t, r, b) = bbox(c);
        if l < area.0 - tol || r > area.2 + tol || t < area.1 - tol || b > area.3 + tol {
            out.push(format!("theory curve spans ({l:.1}, {t:.1})–({r:.1}, {b:.1}), leaving the axes {area:?}"));
        }
    }
    if let Some(legend) = tree.node_by_id("legend-box").map(bbox) {
        for d in markers.iter().chain(&bars) {
            let (l, t, r, b) = bbox(d);
            if l < legend.2 && legend.0 < r && t < legend.3 && legend.1 < b {
                out.push(format!("legend box {legend:?} covers data at ({l:.1}, {t:.1})–({r:.1}, {b:.1})"));
                break;
            }
        }
    }
    out
}

fn relative(p: &Path) -> String {
    p.strip_prefix(ROOT).unwrap_or(p).to_string_lossy().replace('\\', "/")
}

#[test]
fn every_committed_figure_passes() {
    let figures = committed();
    assert!(!figures.is_empty(), "no figures found");
    let mut failed = 0;
    for f in &figures {
        let found = problems(&std::fs::read_to_string(f).unwrap());
        println!("{} {}", if found.is_empty() { "PASS" } else { "FAIL" }, relative(f));
        for p in &found {
            println!("    {p}");
        }
        failed += usize::from(!found.is_empty());
    }
    assert_eq!(failed, 0, "{failed} of {} figures fail (above)", figures.len());
}

/// (width, height) of a PNG, from its header (IHDR follows the 8-byte signature).
fn png_size(png: &[u8]) -> Option<(u32, u32)> {
    let word = |k: usize| Some(u32::from_be_bytes(png.get(k..k + 4)?.try_into().ok()?));
    (png.get(12..16) == Some(b"IHDR".as_slice())).then_some((word(16)?, word(20)?))
}

/// The gallery shows every committed figure, with its PNG preview beside the SVG,
/// rendered from the SVG as it is now (at least of its size: a regenerated figure
/// whose legend moved changes it).
#[test]
fn the_gallery_shows_every_figure() {
    let gallery = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/figures.md")).expect("docs/figures.md");
    let rerender = "run `cargo run --release --example figures`";
    for f in committed() {
        let rel = relative(&f);
        assert!(gallery.contains(&format!("### {rel}\n")), "docs/figures.md does not show {rel}: {rerender}");
        let png = std::fs::read(f.with_extension("png")).unwrap_or_else(|_| panic!("{rel} has no PNG preview: {rerender}"));
        let svg = std::fs::read_to_string(&f).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let size = |a: &str| doc.root_element().attribute(a).and_then(|v| v.parse::<u32>().ok());
        assert_eq!(png_size(&png), size("width").zip(size("height")), "{rel}: the PNG preview is not of this SVG's size (stale?): {rerender}");
    }
}

/// A committed figure broken in each way the check must catch.
mod broken {
    use super::*;

    /// A committed figure with inside-corner legend, theory curves and data.
    fn figure() -> String {
        std::fs::read_to_string(root().join("figures/kurtosis-sign-1-sweep.svg")).unwrap()
    }

    /// The centre of the first marker of series 0 (circles).
    fn first_marker_centre(svg: &str) -> (f64, f64) {
        let doc = roxmltree::Document::parse(svg).unwrap();
        let group = doc.descendants().find(|n| n.attribute("id") == Some("markers-0")).expect("markers-0");
        let shape = group.children().find(|n| n.is_element()).expect("a marker");
        match shape.tag_name().name() {
            "circle" => (shape.attribute("cx").unwrap().parse().unwrap(), shape.attribute("cy").unwrap().parse().unwrap()),
            other => panic!("series 0 is drawn with circles, not {other}"),
        }
    }

    fn assert_caught(svg: &str, what: &str) {
        let found = problems(svg);
        println!("{what}: {found:?}");
        assert!(found.iter().any(|p| p.contains(what)), "the check missed a figure with {what}: {found:?}");
    }

    #[test]
    fn the_unbroken_figure_passes() {
        assert_eq!(problems(&figure()), Vec::<String>::new());
    }

    #[test]
    fn a_legend_moved_onto_the_data_is_caught() {
        let svg = figure();
        let (x, y) = first_marker_centre(&svg);
        let start = svg.find("<g id=\"legend\" transform=\"translate(").expect("a legend");
        let end = start + svg[start..].find(")\"").unwrap() + 2;
        let moved = format!("{}<g id=\"legend\" transform=\"translate({:.2},{:.2})\"{}", &svg[..start], x - 10.0, y - 5.0, &svg[end..]);
        assert_caught(&moved, "legend box");
    }

    #[test]
    fn a_non_finite_coordinate_is_caught() {
        let svg = figure();
        let (x, _) = first_marker_centre(&svg);
        let broken = svg.replacen(&format!("cx=\"{x:.2}\""), "cx=\"NaN\"", 1);
        assert_ne!(broken, svg);
        assert_caught(&broken, "non-finite coordinate");
    }

    #[test]
    fn a_marker_outside_the_axes_is_caught() {
        let broken = figure().replacen("<g id=\"markers-0\">", "<g id=\"markers-0\" transform=\"translate(0,-2000)\">", 1);
        assert_caught(&broken, "outside the axes");
    }

    #[test]
    fn a_curve_leaving_the_axes_range_is_caught() {
        let svg = figure();
        let start = svg.find("<g id=\"curve-").expect("a curve");
        let at = start + svg[start..].find("points=\"").unwrap() + "points=\"".len();
        // Its first point moved far above the plot area.
        let broken = format!("{}10,-500 {}", &svg[..at], &svg[at..]);
        assert_caught(&broken, "leaving the axes");
    }
}
