//! Figures with more curves than colours (issue 10's roads report: 3 configurations x 5 ISO
//! classes): a colour per configuration, a dash and marker per class, and a legend that names
//! the configurations and the classes once each instead of 15 combinations in 7 colours.

use inerterlab::chart::{Chart, Curve, Key, Panel};

fn chart(keyed: bool) -> Chart {
    let mut curves = Vec::new();
    for config in ["Without inerter", "Passive inerter", "Variable inerter"] {
        for (c, class) in ["A", "B", "C", "D", "E"].iter().enumerate() {
            let points = (0..3).map(|i| (10.0 * (i + 1) as f64, (c + i) as f64)).collect();
            curves.push(Curve {
                label: format!("{config}, class {class}"),
                points,
                reference: false,
                points_only: false,
                key: keyed.then(|| Key { group: config.into(), variant: format!("class {class}") }),
            });
        }
    }
    Chart {
        id: "keys".into(),
        x_label: "v (m/s)".into(),
        panels: vec![Panel { title: String::new(), y_label: "y".into(), curves, markers: true }],
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
    }
}

fn texts(svg: &str, text: &str) -> usize {
    // plotters writes a text's content on a line of its own.
    svg.matches(&format!(">\n{text}\n</text>")).count()
}

#[test]
fn keyed_curves_get_a_factored_legend() {
    let svg = chart(true).to_svg().unwrap();
    for name in ["Without inerter", "Passive inerter", "Variable inerter", "class A", "class E"] {
        assert_eq!(texts(&svg, name), 1, "{name} once in the legend");
    }
    assert_eq!(texts(&svg, "Passive inerter, class C"), 0);
    // Unkeyed, every combination is its own legend entry.
    let plain = chart(false).to_svg().unwrap();
    assert_eq!(texts(&plain, "Passive inerter, class C"), 1);
    assert_eq!(texts(&plain, "class A"), 0);
}

#[test]
fn keyed_curves_share_their_configuration_colour_and_differ_by_dash() {
    let svg = chart(true).to_svg().unwrap();
    // Okabe-Ito's first three colours, one per configuration; no fourth one for a curve.
    for colour in ["#0072B2", "#D55E00", "#009E73"] {
        assert!(svg.contains(colour), "{colour}");
    }
    assert!(!svg.contains("#CC79A7"), "a fourth colour appeared");
    // Dashed variants are drawn as many short segments: far more lines than the unkeyed chart.
    let lines = |s: &str| s.matches("<polyline").count() + s.matches("<line").count();
    assert!(lines(&svg) > lines(&chart(false).to_svg().unwrap()));
}

#[test]
fn a_labelled_axis_ticks_its_labels_and_no_numbers() {
    // Five ISO classes at x = 0..4, as the quarter-car kind offers a labelled `vary:` input.
    let labels: Vec<String> = ["A", "B", "C", "D", "E"].iter().map(|c| format!("class {c}")).collect();
    let curve = Curve {
        label: "Passive inerter".into(),
        points: (0..5).map(|i| (i as f64, 100.0 * (1.0 + i as f64))).collect(),
        reference: false,
        points_only: false,
        key: None,
    };
    let chart = Chart {
        id: "labelled".into(),
        x_label: "Road roughness Gd(n0)".into(),
        panels: vec![Panel { title: String::new(), y_label: "y".into(), curves: vec![curve], markers: true }],
        layered: false,
        log_axes: false,
        x_ticks: labels.clone(),
    };
    let svg = chart.to_svg().unwrap();
    for label in &labels {
        assert_eq!(texts(&svg, label), 1, "{label} ticked once");
    }
    // No numeric tick between or beside the labels (0.5, 1, ...), none of a log axis.
    for number in ["0", "0.5", "1", "2", "3", "4", "10⁻⁵"] {
        assert_eq!(texts(&svg, number), 0, "tick {number}");
    }
}

/// A points-only curve (measured samples beside a fitted line, issue 31's loops) is drawn as
/// markers and not joined; its legend entry is a marker, and a long one is thinned to
/// `MAX_MARKED` markers.
#[test]
fn a_points_only_curve_is_drawn_as_markers_not_a_line() {
    use inerterlab::chart::MAX_MARKED;
    let chart = |points_only: bool, n: usize| Chart {
        id: "points".into(),
        x_label: "x".into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: "y".into(),
            curves: vec![Curve {
                label: "Measured".into(),
                points: (0..n).map(|i| (i as f64, (i as f64 / 7.0).sin())).collect(),
                reference: false,
                points_only,
                key: None,
            }],
            markers: false,
        }],
        layered: false,
        log_axes: false,
        x_ticks: Vec::new(),
    };
    let (points, line) = (chart(true, 50).to_svg().unwrap(), chart(false, 50).to_svg().unwrap());
    let circles = |s: &str| s.matches("<circle").count();
    let polylines = |s: &str| s.matches("<polyline").count();
    // 50 markers (and the legend's, if it has one); the line chart none, and its line.
    assert!((50..=51).contains(&circles(&points)), "{} markers", circles(&points));
    assert_eq!(circles(&line), 0);
    assert!(polylines(&line) > polylines(&points));
    let many = chart(true, 10 * MAX_MARKED).to_svg().unwrap();
    assert!(circles(&many) <= MAX_MARKED + 1, "{} markers", circles(&many));
}
