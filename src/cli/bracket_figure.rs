//! The SVG of `bracket --svg`: the least separation robustness found against the value, with
//! the certified bound and the falsified value drawn.

use crate::bracket::Bracket;
use plotters::prelude::*;

/// The least separation robustness found against the value, the certified bound and the
/// falsified value drawn (log scale for the value when the probes span more than 20x).
pub fn figure(b: &Bracket) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let pts: Vec<(f64, f64, bool)> = b
        .probes
        .iter()
        .filter_map(|p| {
            p.least_robustness
                .map(|r| (p.value, r, p.violation.is_some()))
        })
        .collect();
    let mut xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    xs.extend(b.certified.value);
    xs.extend(b.falsified.value);
    let positive = xs.iter().all(|&x| x > 0.0);
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &x| {
            (a.min(x), c.max(x))
        });
    let log = positive && hi / lo > 20.0;
    let tx = |x: f64| if log { x.log10() } else { x };
    let (x0, x1) = if lo.is_finite() {
        let (a, c) = (tx(lo), tx(hi));
        let pad = ((c - a) * 0.05).max(1e-9 * a.abs().max(1.0));
        (a - pad, c + pad)
    } else {
        (0.0, 1.0)
    };
    let (ymin, ymax) = pts.iter().fold((0.0f64, 0.0f64), |(a, c), p| {
        (a.min(p.1), c.max(p.1.min(2.0)))
    });
    let (y0, y1) = (
        ymin - 0.05 * (ymax - ymin + 1e-3),
        ymax + 0.05 * (ymax - ymin + 1e-3),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: {} (hypothesis {})",
                    b.scenario,
                    b.parameter,
                    b.hypothesis.name()
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let xdesc = if log {
            format!("log10({})", b.parameter)
        } else {
            b.parameter.clone()
        };
        chart
            .configure_mesh()
            .x_desc(xdesc)
            .y_desc("least (min distance - r) / R")
            .draw()
            .map_err(|e| err(&e))?;
        let mut sorted = pts.clone();
        sorted.sort_by(|a, c| a.0.total_cmp(&c.0));
        chart
            .draw_series(LineSeries::new(
                sorted.iter().map(|p| (tx(p.0), p.1)),
                BLUE.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(sorted.iter().map(|p| {
                let c = if p.2 { RED } else { BLUE };
                Circle::new((tx(p.0), p.1), 4, c.filled())
            }))
            .map_err(|e| err(&e))?
            .label("probe (red: confirmed violation)")
            .legend(|(x, y)| Circle::new((x + 8, y), 4, BLUE.filled()));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, 0.0), (x1, 0.0)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        if let Some(c) = b.certified.value {
            let style = ShapeStyle::from(&GREEN).stroke_width(3);
            chart
                .draw_series(LineSeries::new(vec![(tx(c), y0), (tx(c), y1)], style))
                .map_err(|e| err(&e))?
                .label(format!("certified bound {c}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        if let Some(f) = b.falsified.value {
            let style = ShapeStyle::from(&RED).stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(tx(f), y0), (tx(f), y1)],
                    8,
                    5,
                    style,
                ))
                .map_err(|e| err(&e))?
                .label(format!("first confirmed violation {f}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
