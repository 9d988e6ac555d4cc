//! The structure of the charts, checked on the chart code's own layout and on the pixels it
//! draws: no line or cell leaves its panel, every panel has a title and axis labels with units,
//! no empty legend box, and the thinning of long traces keeps their envelope.

use device_sim::wall_follow::{sweep_grid, ContactMetrics, SweepPoint, WallFollowParams};
use wtdr_core::passivity::band_closed_form;
use wtdr_report::chart::line::decimate;
use wtdr_report::chart::{
    grid_layout, line_layout, line_layout_labelled, GridLayout, LineLayout, Panel, PixelRect,
    Series, PALETTE,
};
use wtdr_report::reproduce::one_dof::{self, maps};
use wtdr_report::reproduce::two_link::{
    anchor_panels, anchor_runs, chatter_heat_maps, figure_panels, sweep_panels, SweepQuantity,
    ANCHOR_TITLE,
};

/// An axis label names its unit in brackets after the quantity: "t (s)", "x_e - y (mm)".
fn has_unit(label: &str) -> bool {
    match (label.rfind('('), label.rfind(')')) {
        (Some(a), Some(b)) => a > 0 && b == label.len() - 1 && b > a + 1,
        _ => false,
    }
}

/// A label names a unit in brackets somewhere: "Q (dimensionless): colours clipped to ...".
fn names_unit(label: &str) -> bool {
    label
        .find('(')
        .is_some_and(|a| label[a..].find(')').is_some_and(|b| b > 1))
}

/// The pixels of an image of `size` whose colour `marks` and that are not `inside`.
fn pixels_outside(
    size: (u32, u32),
    pixel: impl Fn(u32, u32) -> (u8, u8, u8),
    marks: impl Fn((u8, u8, u8)) -> bool,
    inside: impl Fn((i32, i32)) -> bool,
) -> Vec<(i32, i32)> {
    (0..size.1)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .filter(|&(x, y)| marks(pixel(x, y)) && !inside((x as i32, y as i32)))
        .map(|(x, y)| (x as i32, y as i32))
        .collect()
}

/// Everything a grid chart (heat map, stability map) must satisfy.
fn check_grid(chart: &GridLayout) {
    let name = &chart.title;
    assert!(!name.trim().is_empty(), "a grid chart has no title");
    assert!(
        has_unit(&chart.x_label),
        "{name}: x label {:?}",
        chart.x_label
    );
    assert!(
        has_unit(&chart.y_label),
        "{name}: y label {:?}",
        chart.y_label
    );
    if let Some((_, label)) = &chart.bar {
        assert!(names_unit(label), "{name}: colour bar label {label:?}");
    }
    assert!(
        !chart.legend_drawn || chart.legend_entries > 0,
        "{name}: an empty legend box"
    );
    // Colour (cells, the colour bar, overlays, their tags) only inside the plotting area or
    // the colour bar; text, axes and frames are grey.
    let near = |p: &PixelRect, (x, y): (i32, i32)| {
        (p.x0 - 2..=p.x1 + 2).contains(&x) && (p.y0 - 2..=p.y1 + 2).contains(&y)
    };
    let outside = pixels_outside(
        chart.size,
        |x, y| chart.pixel(x, y),
        |(r, g, b)| !(r == g && g == b),
        |q| near(&chart.plot, q) || chart.bar.as_ref().is_some_and(|(b, _)| near(b, q)),
    );
    assert!(
        outside.is_empty(),
        "{name}: {} coloured pixels outside the plot and the colour bar, first {:?}",
        outside.len(),
        &outside[..outside.len().min(8)]
    );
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
    let outside = pixels_outside(
        chart.size,
        |x, y| chart.pixel(x, y),
        |c| palette.contains(&c),
        |q| chart.panels.iter().any(|p| near(&p.plot, q)),
    );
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

/// Figs. 5, 9a and 9b as `wtdr reproduce` draws them.
#[test]
fn paper_figures_stay_inside_their_panels() {
    for (preset, waves) in [
        (device_sim::presets::fig5(), false),
        (device_sim::presets::fig9a(), true),
        (device_sim::presets::fig9b(), true),
    ] {
        let t = preset.record().unwrap();
        let panels = one_dof::figure_panels(&t, waves);
        let chart = line_layout(preset.name, "t (s)", &panels, 2).unwrap();
        check(&chart, &panels);
    }
}

/// The robustness sweep's charts, one per quantity, on the sweep's own parameters and values
/// (metrics made up: the structure does not depend on them).
#[test]
fn robustness_sweep_charts_have_a_unit_on_every_axis() {
    let points: Vec<SweepPoint> = sweep_grid(&WallFollowParams::default())
        .into_iter()
        .enumerate()
        .map(|(i, (parameter, value, _))| {
            let m = |s: f64| ContactMetrics {
                first_contact: 0.1,
                contact_transitions: (i % 7) * (s as usize),
                penetration_std: 1e-4 * s * (1.0 + (i % 5) as f64),
                ..ContactMetrics::default()
            };
            SweepPoint {
                parameter,
                value,
                conventional: m(2.0),
                wtdr: m(1.0),
            }
        })
        .collect();
    for q in SweepQuantity::ALL {
        let (panels, x_labels) = sweep_panels(&points, q);
        // One quantity per panel: every panel of a chart shares its y label.
        assert!(panels.iter().all(|p| p.y_label == panels[0].y_label));
        let chart = line_layout_labelled(q.title(), &x_labels, &panels, 3).unwrap();
        for (p, x) in chart.panels.iter().zip(&x_labels) {
            assert_eq!(&p.x_label, x);
            assert!(p.legend.is_none(), "{}: a legend over the lines", p.title);
        }
        check(&chart, &panels);
    }
}

/// Fig. 8 and the chatter maps as `wtdr reproduce` draws them; the chatter counts made up, one
/// cell without data.
#[test]
fn heat_maps_keep_their_cells_inside_and_label_the_colour_bar() {
    let (k, t) = (10_000.0, 1e-3);
    let band = band_closed_form(k, t).unwrap();
    check_grid(&grid_layout(&one_dof::fig8_map(k, t, &band)).unwrap());
    let (nl, np) = (
        device_sim::wall_follow::MAP_LAGS.len(),
        device_sim::wall_follow::MAP_PRESS.len(),
    );
    let conv: Vec<Vec<f64>> = (0..nl)
        .map(|i| (0..np).map(|j| (i * j) as f64).collect())
        .collect();
    let mut wtdr: Vec<Vec<f64>> = (0..nl)
        .map(|i| (0..np).map(|j| (i + j) as f64).collect())
        .collect();
    wtdr[1][1] = f64::NAN;
    let fixed = maps::fixed_title(
        &device_sim::wall_follow::WallFollowParams::default().chatter_map_fixed(),
    );
    for map in chatter_heat_maps(&conv, &wtdr, &fixed) {
        let chart = grid_layout(&map).unwrap();
        check_grid(&chart);
        // No contour at integer differences, no overlays: no legend box at all.
        if map.contour == f64::MAX {
            assert!(!chart.legend_drawn);
        }
    }
}

/// A stability map of every default kind, on a coarse grid, as `wtdr reproduce` draws it.
#[test]
fn stability_maps_keep_their_cells_inside() {
    let band = band_closed_form(10_000.0, 1e-3).unwrap();
    let ratio = (band.lo / 10.0, band.hi.map(|h| h / 10.0));
    for (name, title, grid) in maps::default_maps((8, 5)) {
        let r = grid.run(&|| ()).unwrap();
        let chart = grid_layout(&maps::stability_chart(&title, &r, &ratio)).unwrap();
        assert!(chart.legend_entries > 0, "{name}");
        check_grid(&chart);
        if name == "map_wtdr_damping_mass" {
            check_grid(&grid_layout(&one_dof::damping::growth_map(&r)).unwrap());
        }
    }
}
