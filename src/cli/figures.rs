//! SVG figures in the style of the paper: trajectories with the avoidance / conflict /
//! detection circles at the end of each interval (Figs. 3 and 5), pairwise distances with r*,
//! r and R marked (Figs. 4 and 6), and the Lyapunov function V(t) of (14).

use crate::scenario::System;
use crate::sim::OwnedFrame;
use plotters::prelude::*;

/// Largest N drawn in trajectories.svg / distances.svg.
pub(crate) const FIGURE_MAX_AGENTS: usize = 64;

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

type Res = Result<String, String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn circle_points(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

/// Trajectories in six time windows (axes 1 and 2 of q; for n > 2 a projection).
pub fn trajectories(sys: &System, frames: &[OwnedFrame], marker_every: f64) -> Res {
    let n = sys.n();
    let na = sys.n_agents();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1500, 1000)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = if n == 2 {
            "Trajectories".to_string()
        } else {
            format!("Trajectories (projection on q1, q2 of n = {n})")
        };
        let root = root.titled(&title, ("sans-serif", 22)).map_err(err)?;
        let (ax, ay) = (0, if n >= 2 { 1 } else { 0 });
        // Common square bounds over the whole run and the targets.
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for f in frames {
            for i in 0..na {
                let (x, y) = (f.q[i * n + ax], f.q[i * n + ay]);
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        for a in sys.agents() {
            x0 = x0.min(a.objective.target[ax]);
            x1 = x1.max(a.objective.target[ax]);
            y0 = y0.min(a.objective.target[ay]);
            y1 = y1.max(a.objective.target[ay]);
        }
        let pad = 0.05 * (x1 - x0).max(y1 - y0) + sys.regions().r;
        let side = (x1 - x0).max(y1 - y0) + 2.0 * pad;
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (x0, x1, y0, y1) = (
            cx - side / 2.0,
            cx + side / 2.0,
            cy - side / 2.0,
            cy + side / 2.0,
        );
        let t_end = frames.last().map(|f| f.t).unwrap_or(0.0);
        let panels = root.split_evenly((2, 3));
        let windows = panels.len();
        for (w, area) in panels.iter().enumerate() {
            let ta = t_end * w as f64 / windows as f64;
            let tb = t_end * (w + 1) as f64 / windows as f64;
            let label = (b'a' + w as u8) as char;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("({label}) t in [{ta:.1}, {tb:.1}] s"),
                    ("sans-serif", 16),
                )
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(40)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            let in_window: Vec<&OwnedFrame> = frames
                .iter()
                .filter(|f| f.t >= ta - 1e-9 && f.t <= tb + 1e-9)
                .collect();
            if in_window.is_empty() {
                continue;
            }
            for i in 0..na {
                let c = color(i);
                let pts: Vec<(f64, f64)> = in_window
                    .iter()
                    .map(|f| (f.q[i * n + ax], f.q[i * n + ay]))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, c.mix(0.5)))
                    .map_err(err)?;
                let mut next = ta;
                let mut marks = Vec::new();
                for f in &in_window {
                    if f.t >= next - 1e-9 {
                        marks.push((f.q[i * n + ax], f.q[i * n + ay]));
                        next += marker_every;
                    }
                }
                chart
                    .draw_series(
                        marks
                            .into_iter()
                            .map(|p| Circle::new(p, 2, c.mix(0.35).filled())),
                    )
                    .map_err(err)?;
                let first = in_window[0];
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (first.q[i * n + ax], first.q[i * n + ay]),
                        4,
                        c.filled(),
                    )))
                    .map_err(err)?;
                let last = in_window[in_window.len() - 1];
                let p = (last.q[i * n + ax], last.q[i * n + ay]);
                // Avoidance (bold), conflict (thin), detection (dashed) at the end of the window.
                // A circle around a point of the window with a radius above 1.5 times the side
                // lies wholly outside it (and its pixels would overflow): not drawn.
                let shown = |radius: f64| radius <= 1.5 * side;
                if shown(sys.regions().r) {
                    chart
                        .draw_series(LineSeries::new(
                            circle_points(p, sys.regions().r),
                            c.stroke_width(3),
                        ))
                        .map_err(err)?;
                }
                if sys.regions().r_bar > sys.regions().r && shown(sys.regions().r_bar) {
                    chart
                        .draw_series(LineSeries::new(
                            circle_points(p, sys.regions().r_bar),
                            c.stroke_width(1),
                        ))
                        .map_err(err)?;
                }
                if shown(sys.regions().big_r) {
                    chart
                        .draw_series(DashedLineSeries::new(
                            circle_points(p, sys.regions().big_r),
                            6,
                            5,
                            c.stroke_width(1),
                        ))
                        .map_err(err)?;
                }
                if w == 0 {
                    let tg = &sys.agents()[i].objective.target;
                    chart
                        .draw_series(std::iter::once(Cross::new(
                            (tg[ax], tg[ay]),
                            6,
                            c.stroke_width(2),
                        )))
                        .map_err(err)?;
                }
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Pairwise distances over time with r*, r and R.
pub fn distances(sys: &System, frames: &[OwnedFrame]) -> Res {
    let na = sys.n_agents();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let t_end = frames.last().map(|f| f.t).unwrap_or(1.0).max(1e-9);
        let dmax = frames
            .iter()
            .flat_map(|f| f.pair_distances.iter().copied())
            .fold(sys.regions().big_r, f64::max);
        let ymax = (1.5 * sys.regions().big_r)
            .min(dmax * 1.05)
            .max(sys.regions().big_r * 1.1);
        let mut chart = ChartBuilder::on(&root)
            .caption("Distances among agents", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_end, 0.0..ymax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("|q_i - q_j| [m]")
            .draw()
            .map_err(err)?;
        let mut p = 0;
        for i in 0..na {
            for j in i + 1..na {
                let c = color(p);
                let pts: Vec<(f64, f64)> = frames
                    .iter()
                    .filter_map(|f| f.pair_distances.get(p).map(|d| (f.t, d.min(ymax))))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(err)?
                    .label(format!("{{{}, {}}}", i + 1, j + 1))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                    });
                p += 1;
            }
        }
        for (v, name, style) in [
            (
                sys.regions().big_r,
                "R",
                ShapeStyle::from(&BLACK).stroke_width(1),
            ),
            (sys.regions().r, "r", ShapeStyle::from(&RED).stroke_width(2)),
            (
                sys.regions().r_star,
                "r*",
                ShapeStyle::from(&BLACK).stroke_width(2),
            ),
        ] {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, v), (t_end, v)],
                    8,
                    6,
                    style,
                ))
                .map_err(err)?
                .label(format!("{name} = {v}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// V(t), the Lyapunov function (14).
pub fn lyapunov(frames: &[OwnedFrame]) -> Res {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let t_end = frames.last().map(|f| f.t).unwrap_or(1.0).max(1e-9);
        let vmax = frames.iter().map(|f| f.lyapunov).fold(0.0, f64::max) * 1.05 + 1e-12;
        let mut chart = ChartBuilder::on(&root)
            .caption("Lyapunov function V(t), (14)", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_end, 0.0..vmax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("V")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                frames.iter().map(|f| (f.t, f.lyapunov)),
                BLUE.stroke_width(2),
            ))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
