//! The SVG writer of diagrams, by hand rather than through plotters, so that every arrow and box
//! is one `<g>` carrying the caller's id.
//!
//! Invariants: numbers are written with at most two decimals and no trailing zeros (never `-0`);
//! every text and id is escaped for XML; an element the PNG leaves out (a non-finite coordinate
//! or size, an arrow without a head) is left out here too, by the same tests in `super`.

use std::fmt::Write as _;

use super::{
    Anchor, Diagram, Label, Rgb, box_ok, cap_height, curves_ending_at, finite, head,
    label_backdrop, label_ok,
};

fn hex([r, g, b]: Rgb) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// `text` with the five XML special characters escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A number as SVG wants it: at most two decimals, no trailing zeros.
fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn svg_label(out: &mut String, label: &Label) {
    if !label_ok(label) {
        return;
    }
    let anchor = match label.anchor {
        Anchor::Start => "start",
        Anchor::Middle => "middle",
        Anchor::End => "end",
    };
    let baseline = label.y + cap_height(label.size) / 2.0;
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{anchor}">{}</text>"#,
        num(label.x),
        num(baseline),
        num(label.size),
        hex(label.color),
        escape(&label.text)
    );
}

/// `diagram` as an SVG document: one `<g id=...>` per arrow and per box, text in DejaVu Sans
/// (falling back to the viewer's sans-serif).
pub fn diagram_svg(diagram: &Diagram) -> String {
    let (w, h) = (diagram.width.max(1.0), diagram.height.max(1.0));
    let (w, h) = if finite(&[w, h]) { (w, h) } else { (1.0, 1.0) };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" font-family="DejaVu Sans, Verdana, sans-serif">"#,
        num(w),
        num(h)
    );
    let _ = writeln!(
        out,
        r#"<rect width="100%" height="100%" fill="{}"/>"#,
        hex(diagram.background)
    );
    for note in &diagram.notes {
        svg_label(&mut out, note);
    }
    for arrow in &diagram.arrows {
        let Some((base, corners)) = head(arrow) else {
            continue;
        };
        let _ = writeln!(out, r#"<g id="{}" class="arrow">"#, escape(&arrow.id));
        let mut d = format!("M {} {}", num(arrow.start[0]), num(arrow.start[1]));
        for [c1, c2, end] in curves_ending_at(arrow, base) {
            let _ = write!(
                d,
                " C {} {} {} {} {} {}",
                num(c1[0]),
                num(c1[1]),
                num(c2[0]),
                num(c2[1]),
                num(end[0]),
                num(end[1])
            );
        }
        let color = hex(arrow.color);
        let _ = writeln!(
            out,
            r#"<path d="{d}" fill="none" stroke="{color}" stroke-width="{}"/>"#,
            num(arrow.width.max(0.0))
        );
        let points: Vec<String> = corners
            .iter()
            .map(|p| format!("{},{}", num(p[0]), num(p[1])))
            .collect();
        let _ = writeln!(
            out,
            r#"<polygon points="{}" fill="{color}"/>"#,
            points.join(" ")
        );
        if let Some(label) = arrow.label.as_ref().filter(|l| label_ok(l)) {
            let [x, y, bw, bh] = label_backdrop(label);
            let _ = writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" fill-opacity="0.85"/>"#,
                num(x),
                num(y),
                num(bw),
                num(bh),
                hex(diagram.background)
            );
            svg_label(&mut out, label);
        }
        out.push_str("</g>\n");
    }
    for b in diagram.boxes.iter().filter(|b| box_ok(b)) {
        let _ = writeln!(out, r#"<g id="{}" class="box">"#, escape(&b.id));
        let _ = writeln!(
            out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
            num(b.x),
            num(b.y),
            num(b.width),
            num(b.height),
            hex(b.fill)
        );
        for stripe in &b.stripes {
            if finite(&[stripe.y, stripe.height]) {
                let _ = writeln!(
                    out,
                    r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                    num(b.x),
                    num(stripe.y),
                    num(b.width),
                    num(stripe.height),
                    hex(stripe.fill)
                );
            }
        }
        for &y in b.rules.iter().filter(|y| y.is_finite()) {
            let _ = writeln!(
                out,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="{}" stroke-width="1"/>"#,
                num(b.x),
                num(b.x + b.width),
                hex(b.stroke),
                y = num(y)
            );
        }
        let _ = writeln!(
            out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{}" stroke-width="{}"/>"#,
            num(b.x),
            num(b.y),
            num(b.width),
            num(b.height),
            hex(b.stroke),
            num(b.stroke_width.max(0.0))
        );
        for label in &b.labels {
            svg_label(&mut out, label);
        }
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::DiagramBox;

    #[test]
    fn svg_escapes_text_and_ids() {
        let d = Diagram {
            width: 100.0,
            height: 50.0,
            background: [255, 255, 255],
            notes: vec![Label {
                x: 5.0,
                y: 10.0,
                text: "a < b & \"c\"".into(),
                size: 12.0,
                color: [0, 0, 0],
                anchor: Anchor::Start,
            }],
            arrows: vec![],
            boxes: vec![DiagramBox {
                id: "x\"y".into(),
                x: 1.0,
                y: 1.0,
                width: 10.0,
                height: 10.0,
                fill: [255, 255, 255],
                stroke: [0, 0, 0],
                stroke_width: 1.0,
                stripes: vec![],
                rules: vec![],
                labels: vec![],
            }],
        };
        let svg = diagram_svg(&d);
        assert!(svg.contains("a &lt; b &amp; &quot;c&quot;"), "{svg}");
        assert!(svg.contains(r#"id="x&quot;y""#), "{svg}");
    }
}
