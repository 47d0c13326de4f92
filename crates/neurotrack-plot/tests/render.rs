//! End-to-end rendering tests: SVG well-formedness and text, PNG decoding and content.

use std::collections::HashSet;

use neurotrack_plot::{
    colors, render_png, render_svg, svg_for_inline, Figure, LegendPos, Panel, Series,
};
use quick_xml::events::Event;

const NAMES: [&str; 3] = ["DNN estimate", "real trajectory", "controller 30"];

fn two_panel_figure() -> Figure {
    let t: Vec<f64> = (0..5000).map(|i| i as f64 * 2e-3).collect();
    let err: Vec<f64> = t.iter().map(|t| 3.0 * (-2.0 * t).exp() + 1e-3).collect();
    let chat: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(i, t)| 2.0 * (-t).exp() + if i % 2 == 0 { 0.05 } else { 0.0 })
        .collect();
    let x: Vec<f64> = t.iter().map(|t| (t * 0.6).cos()).collect();
    let y: Vec<f64> = t.iter().map(|t| (t * 1.2).sin()).collect();
    Figure::new("Test figure", 900, 500)
        .grid(1, 2)
        .panel(
            Panel::new("log panel")
                .labels("t [s]", "|e|")
                .log_y()
                .hline(15.0, "bound", colors::BLACK)
                .series(Series::new(NAMES[0], t.clone(), err).color(colors::RED))
                .series(Series::new(NAMES[1], t, chat).color(colors::BLUE).dotted()),
        )
        .panel(
            Panel::new("X-Y plane")
                .labels("x [m]", "y [m]")
                .equal_aspect()
                .series(Series::new(NAMES[2], x, y).color(colors::GREEN).dashed()),
        )
}

/// Parses the SVG with quick-xml (fails on any error) and returns the text content of
/// every `<text>` element.
fn svg_texts(svg: &str) -> Vec<String> {
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut texts = Vec::new();
    let mut depth_in_text = 0usize;
    let mut cur = String::new();
    let mut saw_root = false;
    loop {
        match reader.read_event() {
            Err(e) => panic!("SVG is not well-formed XML: {e}"),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) => {
                if e.name().as_ref() == "svg" {
                    saw_root = true;
                }
                if e.name().as_ref() == "text" {
                    depth_in_text += 1;
                    cur.clear();
                }
            }
            Ok(Event::End(e)) => {
                if e.name().as_ref() == "text" {
                    depth_in_text -= 1;
                    texts.push(std::mem::take(&mut cur));
                }
            }
            Ok(Event::Text(t)) if depth_in_text > 0 => {
                cur.push_str(&t.xml10_content());
            }
            Ok(Event::GeneralRef(r)) if depth_in_text > 0 => {
                let c = match r.resolve_char_ref().expect("valid char ref") {
                    Some(c) => c,
                    None => match &*r {
                        "amp" => '&',
                        "lt" => '<',
                        "gt" => '>',
                        "quot" => '"',
                        "apos" => '\'',
                        other => panic!("unknown entity &{other};"),
                    },
                };
                cur.push(c);
            }
            Ok(_) => {}
        }
    }
    assert!(saw_root, "no <svg> root element");
    texts
}

fn decode(png: &[u8]) -> image::RgbImage {
    image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .expect("PNG decodes")
        .to_rgb8()
}

fn is_dark(p: &image::Rgb<u8>) -> bool {
    p.0.iter().all(|&c| c < 90)
}

#[test]
fn svg_is_wellformed_and_labels_series() {
    let svg = render_svg(&two_panel_figure()).unwrap();
    let texts = svg_texts(&svg);
    for name in NAMES
        .iter()
        .chain(&["bound", "log panel", "X-Y plane", "t [s]", "Test figure"])
    {
        assert!(
            texts.iter().any(|t| t.trim() == *name),
            "no <text> element with {name:?}; texts: {texts:?}"
        );
    }
    // Every text element carries a font family (no embedded font needed by viewers).
    assert!(svg.contains("font-family=\"DejaVu Sans\""));
    // No external references besides the SVG namespace.
    let ns = "http://www.w3.org/2000/svg";
    let mut rest = svg.as_str();
    while let Some(i) = rest.find("http") {
        assert!(
            rest[i..].starts_with(ns),
            "unexpected reference: {}",
            &rest[i..(i + 60).min(rest.len())]
        );
        rest = &rest[i + 4..];
    }
}

#[test]
fn png_decodes_with_size_and_content() {
    let fig = two_panel_figure();
    let img = decode(&render_png(&fig).unwrap());
    assert_eq!((img.width(), img.height()), (900, 500));
    let distinct: HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 2, "only {} colors", distinct.len());
    // The series colors are actually drawn.
    let near = |c: neurotrack_plot::Rgb| {
        img.pixels()
            .filter(|p| {
                (i32::from(p.0[0]) - i32::from(c.0)).abs() < 8
                    && (i32::from(p.0[1]) - i32::from(c.1)).abs() < 8
                    && (i32::from(p.0[2]) - i32::from(c.2)).abs() < 8
            })
            .count()
    };
    for c in [colors::RED, colors::BLUE, colors::GREEN] {
        assert!(near(c) > 50, "color {c:?} barely present ({})", near(c));
    }
}

/// Counts dark pixels in the upper-right part of a single panel's plotting area,
/// where only the legend (text and sample lines) can put them: the data is kept in
/// the lower half and the series colors are not dark.
fn dark_in_legend_region(legend: LegendPos) -> usize {
    let t: Vec<f64> = (0..200).map(f64::from).collect();
    let y: Vec<f64> = t.iter().map(|t| (t / 20.0).sin() * 0.4).collect();
    let fig = Figure::new("", 800, 600).panel(
        Panel::new("")
            .y_range(-0.5, 3.0)
            .legend(legend)
            .series(Series::new("Legend Text One", t.clone(), y.clone()).color(colors::RED))
            .series(Series::new("Legend Text Two", t, y).color(colors::BLUE)),
    );
    let img = decode(&render_png(&fig).unwrap());
    let (w, h) = (img.width(), img.height());
    let mut n = 0;
    for yy in (h * 6 / 100)..(h * 30 / 100) {
        for xx in (w * 55 / 100)..(w * 94 / 100) {
            if is_dark(img.get_pixel(xx, yy)) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn legend_text_renders_glyphs() {
    let with = dark_in_legend_region(LegendPos::UpperRight);
    let without = dark_in_legend_region(LegendPos::None);
    assert_eq!(without, 0, "region is not legend-only");
    assert!(with > 30, "legend text has only {with} dark pixels");
}

#[test]
fn nan_and_nonpositive_values_do_not_fail() {
    let t: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-3).collect();
    let mut y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
    y[10] = f64::NAN;
    y[5000] = f64::INFINITY;
    y[7000] = f64::NEG_INFINITY;
    let mut x = t.clone();
    x[42] = f64::NAN;
    let all_nan = vec![f64::NAN; 100];
    let fig = Figure::new("nan", 600, 400)
        .grid(1, 2)
        .panel(
            Panel::new("linear")
                .series(Series::new("with nan", x.clone(), y.clone()))
                .series(Series::new("all nan", all_nan.clone(), all_nan.clone())),
        )
        .panel(
            Panel::new("log")
                .log_y()
                .series(Series::new("sin on log", x, y))
                .series(Series::new("all nan", all_nan.clone(), all_nan)),
        );
    let svg = render_svg(&fig).unwrap();
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    svg_texts(&svg);
    decode(&render_png(&fig).unwrap());
}

#[test]
fn degenerate_inputs_render() {
    let fig = Figure::new("", 500, 500)
        .grid(2, 3)
        .panel(Panel::new("empty series").series(Series::new("nothing", vec![], vec![])))
        .panel(
            Panel::new("constant")
                .series(Series::new("const", vec![1.0, 2.0, 3.0], vec![5.0; 3]))
                .log_y(),
        )
        .panel(Panel::new("single point").series(Series::new("one", vec![2.0], vec![0.0])))
        .panel(Panel::new("no series at all").equal_aspect())
        .panel(
            Panel::new("bad ranges")
                .x_range(3.0, 3.0)
                .y_range(2.0, -2.0)
                .series(Series::new("zero", vec![0.0, 0.0], vec![0.0, 0.0])),
        )
        .panel(
            Panel::new("mismatched lengths")
                .equal_aspect()
                .series(Series::new("xy", vec![0.0, 1.0, 2.0], vec![1.0])),
        );
    let svg = render_svg(&fig).unwrap();
    let texts = svg_texts(&svg);
    for name in ["nothing", "const", "one", "zero", "xy"] {
        assert!(
            texts.iter().any(|t| t.trim() == name),
            "legend lacks {name}: {texts:?}"
        );
    }
    let img = decode(&render_png(&fig).unwrap());
    assert_eq!((img.width(), img.height()), (500, 500));
    // No panels at all is fine too.
    decode(&render_png(&Figure::new("empty", 100, 100)).unwrap());
}

#[test]
fn long_series_are_decimated_in_output() {
    let n = 60_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let y: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let fig = Figure::new("", 800, 400)
        .max_points(2000)
        .panel(Panel::new("").series(Series::new("sq", t, y)));
    let svg = render_svg(&fig).unwrap();
    // One polyline; its point count bounds the decimated size.
    let points: usize = svg
        .split("<polyline")
        .skip(1)
        .map(|p| {
            let start = p.find("points=\"").unwrap() + 8;
            let end = start + p[start..].find('"').unwrap();
            p[start..end].split_whitespace().count()
        })
        .max()
        .unwrap();
    assert!(points <= 2000 && points > 1000, "{points} points drawn");
}

#[test]
fn invalid_figures_are_errors() {
    let fig = Figure::new("", 400, 300)
        .grid(1, 1)
        .panel(Panel::new("a"))
        .panel(Panel::new("b"));
    assert!(render_svg(&fig).is_err());
    assert!(render_png(&Figure::new("", 0, 300)).is_err());
}

#[test]
fn inline_svg_has_no_declaration() {
    let svg = render_svg(&two_panel_figure()).unwrap();
    let with_decl = format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- c -->\n{svg}");
    let inl = svg_for_inline(&with_decl);
    assert!(inl.starts_with("<svg"), "{}", &inl[..40]);
    assert!(!inl.contains("<?xml"));
    assert_eq!(svg_for_inline(&svg), svg.trim_start());
}

/// A 2x2 figure whose data fills every plotting area, with legend labels `names`.
fn filled_figure(names: [&str; 3]) -> Figure {
    let t: Vec<f64> = (0..4000).map(|i| i as f64 * 1e-2).collect();
    let zig: Vec<f64> = t.iter().enumerate().map(|(i, _)| (i % 7) as f64).collect();
    let pos: Vec<f64> = zig.iter().map(|v| 1.0 + v).collect();
    let mut fig = Figure::new("Legend geometry", 1200, 800).grid(2, 2);
    for k in 0..4 {
        let mut p = Panel::new(format!("panel {k}"))
            .labels("t [s]", "y [m]")
            .hline(3.0, names[0], colors::BLACK)
            .series(Series::new(names[1], t.clone(), pos.clone()).color(colors::RED))
            .series(
                Series::new(names[2], t.clone(), zig.clone())
                    .color(colors::BLUE)
                    .dotted(),
            );
        if k == 3 {
            p = p.log_y();
        }
        fig = fig.panel(p);
    }
    fig
}

/// Legends never cover data: on the rendered image, the legend box of every panel is disjoint
/// from every plotting area, and changing only the legend texts changes no pixel inside any
/// plotting area (while it does change pixels inside the legend boxes).
#[test]
fn legends_never_cover_data() {
    let (a, la) = neurotrack_plot::render_png_with_layout(&filled_figure([
        "bound Δ⁺",
        "DNN + ISMC",
        "controller (30)",
    ]))
    .unwrap();
    let (b, lb) = neurotrack_plot::render_png_with_layout(&filled_figure([
        "limit ΔᵀPΔ",
        "estimate ê₁",
        "reference θ_d",
    ]))
    .unwrap();
    assert_eq!(la.len(), 4);
    for (x, y) in la.iter().zip(&lb) {
        assert_eq!(
            x.plot, y.plot,
            "the legend text must not move the plotting area"
        );
    }
    for l in &la {
        let legend = l.legend.expect("every panel has a legend");
        for other in &la {
            assert!(
                !legend.intersects(&other.plot),
                "legend {legend:?} overlaps plot {:?}",
                other.plot
            );
        }
    }
    let (a, b) = (decode(&a), decode(&b));
    let (mut inside_plots, mut inside_legends) = (0, 0);
    for (x, y, p) in a.enumerate_pixels() {
        if p != b.get_pixel(x, y) {
            let (x, y) = (x as i32, y as i32);
            if la.iter().any(|l| l.plot.contains(x, y)) {
                inside_plots += 1;
            }
            if la
                .iter()
                .any(|l| l.legend.is_some_and(|r| r.contains(x, y)))
            {
                inside_legends += 1;
            }
        }
    }
    assert_eq!(inside_plots, 0, "legend text drawn inside a plotting area");
    assert!(
        inside_legends > 200,
        "legend texts did not render ({inside_legends} pixels)"
    );
}

/// SVGs name the embedded font family, and dashed or dotted series are one polyline each
/// (a `stroke-dasharray`), not one element per dash.
#[test]
fn svg_names_font_and_dashes_natively() {
    let svg = render_svg(&two_panel_figure()).unwrap();
    assert!(svg.contains("font-family=\"DejaVu Sans\""));
    assert!(!svg.contains("font-family=\"sans-serif\""));
    assert!(svg.contains("stroke-dasharray=\"2 4\""), "dotted series");
    assert!(svg.contains("stroke-dasharray=\"8 5\""), "dashed series");
    assert!(!svg.contains("opacity=\"0.99"), "an untranslated dash tag");
    let polylines = svg.matches("<polyline").count();
    assert!(polylines < 200, "{polylines} polylines");
}

/// Log-axis ticks share one format: powers of ten written 10ⁿ.
#[test]
fn log_ticks_use_one_format() {
    let t: Vec<f64> = (0..100).map(f64::from).collect();
    let y: Vec<f64> = t.iter().map(|t| 10f64.powf(-5.0 + t / 20.0)).collect();
    let fig = Figure::new("", 800, 600).panel(Panel::new("").log_y().series(Series::new("", t, y)));
    let texts = svg_texts(&render_svg(&fig).unwrap());
    let texts: Vec<String> = texts.iter().map(|s| s.trim().to_string()).collect();
    let powers: Vec<&String> = texts.iter().filter(|s| s.starts_with("10")).collect();
    assert!(powers.len() >= 4, "{texts:?}");
    assert!(powers.iter().any(|s| s.contains('⁻')), "{texts:?}");
    assert!(
        !texts
            .iter()
            .any(|s| s.contains("e-") || s == "0.01" || s == "0.001"),
        "{texts:?}"
    );
}
