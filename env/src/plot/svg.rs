//! The SVG writer: a figure's layout as an SVG document, each string a `<text>` element that
//! asks for the bundled font's family, the face the PNG is drawn in. The two writers share
//! the layout and nothing else, so each lives in a file of its own.

use std::fmt::Write as _;

use super::figure::{Figure, Rgba};
use super::font;
use super::layout::{Anchor, Prim, TextItem};

impl Rgba {
    fn svg(self) -> String {
        format!(
            "rgba({},{},{},{:.3})",
            self.0,
            self.1,
            self.2,
            self.3 as f32 / 255.0
        )
    }
}

impl Figure {
    /// The figure as an SVG document. Text is `<text>` in the bundled font's family.
    pub fn to_svg(&self) -> String {
        let scene = self.scene();
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="100%" height="100%" fill="white"/>"#,
            w = scene.width,
            h = scene.height
        );
        let p = scene.plot;
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="plot"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs><g clip-path="url(#plot)">"#,
            p.x, p.y, p.w, p.h
        );
        for prim in &scene.data {
            prim.write_svg(&mut s);
        }
        s.push_str("</g>\n");
        for prim in &scene.overlay {
            prim.write_svg(&mut s);
        }
        s.push_str("</svg>\n");
        s
    }
}

impl TextItem {
    fn write_svg(&self, s: &mut String) {
        let esc = self
            .text
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let anchor = match self.anchor {
            Anchor::Start => "",
            Anchor::Middle => r#" text-anchor="middle""#,
            Anchor::End => r#" text-anchor="end""#,
        };
        let turn = if self.upright {
            format!(r#" transform="rotate(-90 {:.1} {:.1})""#, self.x, self.y)
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-family="{}" font-size="{}" fill="{}"{anchor}{turn}>{esc}</text>"#,
            self.x,
            self.y,
            font::SVG_FAMILY,
            self.size,
            self.color.svg()
        );
    }
}

impl Prim {
    fn write_svg(&self, s: &mut String) {
        let paint = |c: &Option<Rgba>| c.map_or("none".to_string(), |c| c.svg());
        match self {
            Prim::Line { a, b, color, width } => {
                let _ = writeln!(
                    s,
                    r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="{width}" stroke-linecap="round"/>"#,
                    a.0,
                    a.1,
                    b.0,
                    b.1,
                    color.svg()
                );
            }
            Prim::Circle {
                c,
                r,
                fill,
                stroke,
                width,
            } => {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{r:.1}" fill="{}" stroke="{}" stroke-width="{width}"/>"#,
                    c.0,
                    c.1,
                    paint(fill),
                    paint(stroke)
                );
            }
            Prim::Polyline {
                points,
                color,
                width,
            } => {
                let pts: Vec<String> = points
                    .iter()
                    .map(|(x, y)| format!("{x:.1},{y:.1}"))
                    .collect();
                let _ = writeln!(
                    s,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"/>"#,
                    pts.join(" "),
                    color.svg()
                );
            }
            Prim::Rect {
                r,
                fill,
                stroke,
                width,
            } => {
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" stroke="{}" stroke-width="{width}"/>"#,
                    r.x,
                    r.y,
                    r.w,
                    r.h,
                    paint(fill),
                    paint(stroke)
                );
            }
            Prim::Text(t) => t.write_svg(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::decorated;

    /// The `<text>` elements of an SVG document: (content unescaped, x, y, anchor, rotated).
    fn svg_texts(svg: &str) -> Vec<(String, f32, f32, String, bool)> {
        let attr = |tag: &str, name: &str| {
            let key = format!(" {name}=\"");
            tag.find(&key).map(|i| {
                let rest = &tag[i + key.len()..];
                rest[..rest.find('"').unwrap()].to_string()
            })
        };
        let mut out = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find("<text ") {
            rest = &rest[i..];
            let open = rest.find('>').unwrap();
            let close = rest.find("</text>").unwrap();
            let tag = &rest[..open];
            let content = rest[open + 1..close]
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&");
            out.push((
                content,
                attr(tag, "x").unwrap().parse().unwrap(),
                attr(tag, "y").unwrap().parse().unwrap(),
                attr(tag, "text-anchor").unwrap_or_else(|| "start".into()),
                attr(tag, "transform").is_some(),
            ));
            rest = &rest[close..];
        }
        out
    }

    #[test]
    fn svg_and_png_carry_the_same_strings() {
        let fig = decorated();
        let svg = fig.to_svg();
        let mut in_svg: Vec<String> = svg_texts(&svg).into_iter().map(|t| t.0).collect();
        in_svg.sort();
        let mut expected: Vec<String> = [
            "A test figure",
            "x (m)",
            "y (m)",
            "path",
            "points",
            "caption & <notes>",
            "world label",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(
            ["\u{2212}1.0", "\u{2212}0.5", "0.0", "0.5", "1.0"]
                .iter()
                .flat_map(|s| [s.to_string(), s.to_string()]),
        )
        .collect();
        expected.sort();
        assert_eq!(in_svg, expected);
        assert!(svg.contains("caption &amp; &lt;notes&gt;"));
        // The PNG draws the same items at the same points and anchors (and the test above
        // shows each one inks its box).
        let scene = fig.scene();
        let mut drawn: Vec<(String, f32, f32, String, bool)> = scene
            .texts()
            .iter()
            .map(|t| {
                let anchor = match t.anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                let r = |v: f32| (v * 10.0).round() / 10.0;
                (
                    t.text.clone(),
                    r(t.x),
                    r(t.y),
                    anchor.to_string(),
                    t.upright,
                )
            })
            .collect();
        let mut in_svg = svg_texts(&svg);
        let key = |a: &(String, f32, f32, String, bool), b: &(String, f32, f32, String, bool)| {
            (&a.0, a.1, a.2).partial_cmp(&(&b.0, b.1, b.2)).unwrap()
        };
        drawn.sort_by(key);
        in_svg.sort_by(key);
        assert_eq!(drawn, in_svg);
        // Which anchors the layout uses: x ticks centred, y ticks right-aligned, y title
        // upright.
        let find = |s: &str| -> Vec<_> { in_svg.iter().filter(|t| t.0 == s).cloned().collect() };
        assert!(find("y (m)")[0].4);
        assert_eq!(find("x (m)")[0].3, "middle");
        let mut ones: Vec<String> = find("1.0").into_iter().map(|t| t.3).collect();
        ones.sort();
        assert_eq!(ones, ["end", "middle"]);
    }
}
