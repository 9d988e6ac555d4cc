//! The structure of the line charts, checked on the chart code's own layout and on the pixels
//! it draws: no line leaves its panel, every panel has a title and axis labels with units, and
//! the thinning of long traces keeps their envelope.

use device_sim::wall_follow::WallFollowParams;
use wtdr_report::chart::line::decimate;
use wtdr_report::chart::{line_layout, LineLayout, Panel, PixelRect, Series, PALETTE};
use wtdr_report::reproduce::two_link::{anchor_panels, anchor_runs, figure_panels, ANCHOR_TITLE};

/// An axis label names its unit in brackets after the quantity: "t (s)", "x_e - y (mm)".
fn has_unit(label: &str) -> bool {
    match (label.rfind('('), label.rfind(')')) {
        (Some(a), Some(b)) => a > 0 && b == label.len() - 1 && b > a + 1,
        _ => false,
    }
}

/// Everything a line chart must satisfy, with the panel the failure is in.
fn check(chart: &LineLayout, panels: &[Panel]) {
    assert_eq!(chart.panels.len(), panels.len());
    for (p, given) in chart.panels.iter().zip(panels) {
        let name = &p.title;
        assert!(!p.title.trim().is_empty(), "a panel has no title");
        assert!(has_unit(&p.x_label), "{name}: x label {:?}", p.x_label);
        assert!(has_unit(&p.y_label), "{name}: y label {:?}", p.y_label);
        for (k, (drawn, s)) in p.drawn.iter().zip(&given.series).enumerate() {
            let finite = s.points.iter().any(|q| q.0.is_finite() && q.1.is_finite());
            assert!(
                !finite || !drawn.is_empty(),
                "{name}: series {k} ({}) has data but nothing drawn",
                s.name
            );
            for &q in drawn {
                assert!(
                    p.plot.contains(q),
                    "{name}: series {k} ({}) drawn at {q:?}, outside {:?}",
                    s.name,
                    p.plot
                );
            }
        }
        if let Some(l) = p.legend {
            assert!(p.plot.contains((l.x0, l.y0)) && p.plot.contains((l.x1, l.y1)));
        }
    }
    // Panels do not overlap.
    for (i, a) in chart.panels.iter().enumerate() {
        for b in &chart.panels[i + 1..] {
            let apart = a.plot.x1 < b.plot.x0
                || b.plot.x1 < a.plot.x0
                || a.plot.y1 < b.plot.y0
                || b.plot.y1 < a.plot.y0;
            assert!(apart, "{} overlaps {}", a.title, b.title);
        }
    }
    // On the pixels themselves: a line colour (text and axes are grey, never a palette colour)
    // appears only inside a plotting area, or within half the widest stroke (4 px) of it.
    let palette: Vec<(u8, u8, u8)> = PALETTE.iter().map(|c| (c.0, c.1, c.2)).collect();
    let near = |p: &PixelRect, (x, y): (i32, i32)| {
        (p.x0 - 2..=p.x1 + 2).contains(&x) && (p.y0 - 2..=p.y1 + 2).contains(&y)
    };
    let mut outside = Vec::new();
    for y in 0..chart.size.1 {
        for x in 0..chart.size.0 {
            let q = (x as i32, y as i32);
            let inside = chart.panels.iter().any(|p| near(&p.plot, q));
            if !inside && palette.contains(&chart.pixel(x, y)) {
                outside.push(q);
            }
        }
    }
    assert!(
        outside.is_empty(),
        "{} pixels of line colour outside every plotting area, first {:?}",
        outside.len(),
        &outside[..outside.len().min(8)]
    );
}

/// The anchoring figure as `wtdr reproduce` draws it (three runs of the wall-following scene).
#[test]
fn anchor_figure_stays_inside_its_panels() {
    let runs = anchor_runs(&WallFollowParams::default()).unwrap();
    let runs: Vec<(&str, &device_sim::Table)> = runs.iter().map(|(n, t)| (*n, t)).collect();
    let panels = anchor_panels(&runs);
    // Every panel shows all three runs.
    assert!(panels.iter().all(|p| p.series.len() == 3));
    let chart = line_layout(ANCHOR_TITLE, "t (s)", &panels, 2).unwrap();
    check(&chart, &panels);
}

/// Figs. 12 and 14 as `wtdr reproduce` draws them.
#[test]
fn wall_following_figures_stay_inside_their_panels() {
    for preset in [device_sim::presets::fig12(), device_sim::presets::fig14()] {
        let t = preset.record().unwrap();
        let panels = figure_panels(&t, &WallFollowParams::default());
        let chart = line_layout(preset.name, "t (s)", &panels, 2).unwrap();
        check(&chart, &panels);
    }
}

/// Lines far outside one another's scale, a break (NaN) and a single point: still inside.
#[test]
fn lines_of_every_shape_stay_inside_their_panels() {
    let t: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
    let big: Vec<f64> = t.iter().map(|t| 1e6 * (40.0 * t).sin()).collect();
    let mut broken: Vec<f64> = t.iter().map(|t| t * t).collect();
    broken[2000] = f64::NAN;
    let panels = vec![
        Panel {
            title: "large and small".into(),
            y_label: "y (m)".into(),
            series: vec![
                Series::new("big", &t, &big),
                Series::new("small", &t, &broken),
            ],
        },
        Panel {
            title: "one point".into(),
            y_label: "y (N)".into(),
            series: vec![Series::new("dot", &[1.0], &[2.0])],
        },
        Panel {
            title: "constant".into(),
            y_label: "y (J)".into(),
            series: vec![Series::new("flat", &t, &vec![3.0; t.len()])],
        },
    ];
    let chart = line_layout("shapes", "t (s)", &panels, 2).unwrap();
    check(&chart, &panels);
}

/// A sine far faster than the pixel columns: sampled at 64 points a period, 40 periods a
/// column. Its samples' extremes in every column are A cos(pi / 64) or closer to A (the
/// sample nearest a crest is at most half a sample from it), and the thinned line keeps
/// exactly those extremes, column by column, computed here from the raw samples.
#[test]
fn decimation_keeps_the_exact_envelope_of_every_column() {
    let (amp, columns, per_period, periods_per_column) = (1.7, 300usize, 64usize, 40usize);
    let n = columns * periods_per_column * per_period;
    let span = 2.0;
    let f = (columns * periods_per_column) as f64 / span;
    let points: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let t = i as f64 * span / n as f64;
            (t, amp * (std::f64::consts::TAU * f * t + 0.3).sin())
        })
        .collect();
    let thin = decimate(&points, (0.0, span), columns);
    assert!(thin.len() <= 4 * columns, "{} points kept", thin.len());
    let column = |x: f64| ((x / span * columns as f64).floor() as usize).min(columns - 1);
    let extremes = |pts: &[(f64, f64)]| {
        let mut e = vec![(f64::INFINITY, f64::NEG_INFINITY); columns];
        for &(x, y) in pts {
            let c = &mut e[column(x)];
            *c = (c.0.min(y), c.1.max(y));
        }
        e
    };
    let (raw, kept) = (extremes(&points), extremes(&thin));
    let near = amp * (std::f64::consts::PI / per_period as f64).cos();
    for (c, (r, k)) in raw.iter().zip(&kept).enumerate() {
        assert_eq!(r, k, "column {c}");
        assert!(k.1 >= near && k.1 <= amp, "column {c}: max {}", k.1);
        assert!(k.0 <= -near && k.0 >= -amp, "column {c}: min {}", k.0);
    }
    // Every point kept is a sample, in the samples' order.
    let mut last = 0;
    for q in &thin {
        let at = points[last..].iter().position(|p| p == q).unwrap();
        last += at;
    }
}
