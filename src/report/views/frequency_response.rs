//! The section of a frequency-response study: gains against frequency (log-log, a panel per
//! signal, a curve per run), J1/J3/J5 against each varied input, the modes table and the H2
//! table with each run's change from the first.

use super::against::against_figure;
use crate::report::data::{column, data_err, figure, summary_numbers, table, Figure, Table};
use crate::chart::{Chart, Curve, Panel};
use crate::report::format::{fixed, input, signed, significant, slug};
use crate::report::ReportError;
use crate::quantity::{metric, Quantity};
use crate::results::StudyOutput;

/// The gain panels: frame column, axis label, scale to the printed unit.
const GAINS: [(&str, &str); 3] = [
    ("body_acceleration", "Body acceleration per road displacement (m/s² per m)"),
    ("dynamic_tire_load", "Dynamic tire load per road displacement (N per m)"),
    ("suspension_travel", "Suspension travel per road displacement (m per m)"),
];

use crate::results::{H2_COLUMNS as H2, RANDOM_COLUMNS as RANDOM};
use super::{Context, Shown, ViewType};

/// Gains against frequency and the H2 measures of each configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse;

impl ViewType for FrequencyResponse {
    fn show(&self, cx: &Context<'_>) -> Result<Shown, ReportError> {
        frequency_response(cx.output, cx.report)
    }
}


/// Most curves in one gain figure; more runs get a figure per configuration.
const MAX_CURVES: usize = 7;

fn quantity(o: &StudyOutput, name: &str) -> Result<Quantity, ReportError> {
    metric(name).ok_or_else(|| data_err(o, format!("unknown quantity `{name}`")))
}

/// A value at its quantity's printed unit and precision ("-" where it does not apply).
fn printed(q: &Quantity, v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| fixed(v * q.scale, q.decimals))
}

/// A row per linear run (a describing function has none of the linear model's measures): its
/// label, then `cells` of each column at that row.
fn run_rows(
    o: &StudyOutput,
    columns: &[(Quantity, Vec<Option<f64>>)],
    cells: impl Fn(&Quantity, &[Option<f64>], usize) -> Vec<String>,
) -> Vec<Vec<String>> {
    o.series
        .iter()
        .enumerate()
        .filter(|&(r, _)| !is_describing(o, r))
        .map(|(r, s)| {
            let mut row = vec![s.label.clone()];
            for (q, values) in columns {
                row.extend(cells(q, values, r));
            }
            row
        })
        .collect()
}

/// Whether run `i` is a describing function (it has an `amplitude`).
fn is_describing(o: &StudyOutput, i: usize) -> bool {
    summary_numbers(o, "amplitude").is_ok_and(|a| a.get(i).copied().flatten().is_some())
}

fn gain_figures(o: &StudyOutput, report: &str) -> Result<Vec<Figure>, ReportError> {
    let base = slug(&o.name);
    // Runs grouped into figures: all together, or by configuration when there are many.
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    if o.series.len() <= MAX_CURVES {
        groups.push((String::new(), (0..o.series.len()).collect()));
    } else {
        for (i, s) in o.series.iter().enumerate() {
            match groups.iter_mut().find(|(c, _)| *c == s.configuration) {
                Some((_, runs)) => runs.push(i),
                None => groups.push((s.configuration.clone(), vec![i])),
            }
        }
    }
    // A lone first run (the reference, as in the tables) is drawn dashed in every other
    // configuration's figure rather than alone in its own.
    let lone_first = matches!(&groups[..], [(c, first), _, ..] if !c.is_empty() && first.len() == 1);
    let reference = lone_first.then(|| groups.remove(0).1[0]);
    let dashed = reference.map_or_else(String::new, |r| format!("; dashed: {}", o.series[r].label));
    let mut figures = Vec::new();
    for (configuration, runs) in groups {
        let mut panels = Vec::new();
        for (signal, axis) in GAINS {
            let mut curves = Vec::new();
            for (i, is_reference) in runs.iter().map(|&i| (i, false)).chain(reference.map(|r| (r, true))) {
                let s = &o.series[i];
                let f = column(o, s, "frequency")?;
                let g = column(o, s, signal)?;
                curves.push(Curve {
                    label: s.label.clone(),
                    points: f.into_iter().zip(g).collect(),
                    reference: is_reference,
                    points_only: false,
                    key: None,
                });
            }
            panels.push(Panel { title: String::new(), y_label: axis.into(), curves, markers: false });
        }
        let id = if configuration.is_empty() {
            format!("{base}-gains")
        } else {
            format!("{base}-gains-{}", slug(&configuration))
        };
        let chart = Chart {
            id: id.clone(),
            x_label: "Frequency f (Hz)".into(),
            panels,
            layered: false,
            log_axes: true,
            x_ticks: Vec::new(),
        };
        let whose = if configuration.is_empty() { String::new() } else { format!(" of {configuration}") };
        let describing = if runs.iter().any(|&i| is_describing(o, i)) {
            "; runs labelled A = … m have a variable inerter: their gain is its describing function, the steady-state fundamental on a sine road of that amplitude, by simulation"
        } else {
            ""
        };
        let caption = format!(
            "Frequency response{whose}: gain per unit road displacement of body acceleration, dynamic tire load and suspension travel (linear model, log-log{dashed}{describing})"
        );
        figures.push(figure(report, &id, "", caption, chart)?);
    }
    Ok(figures)
}

/// Each run's peak gain of each signal and the frequency it peaks at: of every run, the
/// describing functions too, so the table measures what a non-linear inerter does with the
/// road's amplitude (which the linear measures cannot).
fn peak_table(o: &StudyOutput) -> Result<Table, ReportError> {
    let mut rows = Vec::new();
    for s in &o.series {
        let f = column(o, s, "frequency")?;
        let mut row = vec![s.label.clone()];
        for (signal, _) in GAINS {
            let g = column(o, s, signal)?;
            let peak = g.iter().zip(&f).filter(|(g, _)| g.is_finite()).max_by(|a, b| a.0.total_cmp(b.0));
            match peak {
                Some((g, f)) => row.extend([significant(*g, 4), significant(*f, 3)]),
                None => row.extend(["-".to_string(), "-".to_string()]),
            }
        }
        rows.push(row);
    }
    let mut header = vec!["Run".to_string()];
    for (_, axis) in GAINS {
        let (name, unit) = axis.split_once(" (").unwrap_or((axis, ""));
        let name = name.split(" per ").next().unwrap_or(name);
        header.push(format!("{name}: peak gain ({unit}"));
        header.push(format!("{name}: peak at f (Hz)"));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = table(&format!("{}-peaks", slug(&o.name)), "", "Peak gain of every run and where it peaks", &header, rows);
    t.notes.push(
        "On the study's frequency grid. A run labelled A = … m is the variable inerter's describing function at that road amplitude: how its peaks move with A is the non-linear effect.".into(),
    );
    Ok(t)
}

/// J1, J3, J5 against each varied input, a curve per configuration and value of the others:
/// of the linear runs only, as the tables (a describing function has no H2 measures), and no
/// figure when there are none.
fn h2_figures(o: &StudyOutput, report: &str) -> Result<Vec<Figure>, ReportError> {
    let linear: Vec<bool> = (0..o.series.len()).map(|r| !is_describing(o, r)).collect();
    let configs: Vec<String> = o.series.iter().map(|s| s.configuration.clone()).collect();
    // A describing run's inputs are left out, so no curve is made of its rows.
    let inputs: Vec<(&String, Vec<Option<f64>>)> = o
        .varied
        .iter()
        .map(|p| {
            let values = super::varied_numbers(o, p)?;
            Ok((p, values.into_iter().zip(&linear).map(|(v, &l)| v.filter(|_| l)).collect()))
        })
        .collect::<Result<_, ReportError>>()?;
    let y: Vec<String> = H2.iter().map(|s| s.to_string()).collect();
    // An input varied by name (`vehicle.preset`) is drawn against its names, in the spec's order.
    let labels: super::against::Labels = o
        .varied
        .iter()
        .filter_map(|p| {
            let names = crate::report::data::varied_names(o, p)?;
            Some((p.clone(), names.into_iter().enumerate().map(|(i, n)| (i as f64, n)).collect()))
        })
        .collect();
    // Against an input only describing runs have (a variable inerter's flywheel): no figure.
    inputs
        .iter()
        .filter(|(_, values)| values.iter().any(Option::is_some))
        .map(|(x, _)| against_figure(o, report, &configs, &inputs, x, &y, &labels))
        .collect()
}

/// The modes table (eigenvalue pairs: natural frequency and damping ratio) and, where a run
/// has real eigenvalues, a table of those real poles by their time constants: a real pole does
/// not oscillate, so it has no frequency or damping ratio of its own.
fn modes_tables(o: &StudyOutput) -> Result<Vec<Table>, ReportError> {
    let names: Vec<String> = o.summary.get_column_names().iter().map(|c| c.to_string()).collect();
    let table_of = |measures: &[&str], prefix: &str| -> Result<(Vec<String>, Vec<Vec<String>>), ReportError> {
        let count = (1..).take_while(|i| names.contains(&format!("{prefix}{i}.{}", measures[0]))).count();
        let mut header = vec!["Run".to_string()];
        let mut columns = Vec::new();
        for i in 1..=count {
            for measure in measures {
                let name = format!("{prefix}{i}.{measure}");
                let q = quantity(o, &name)?;
                header.push(q.axis());
                columns.push((q, summary_numbers(o, &name)?));
            }
        }
        let rows = run_rows(o, &columns, |q, values, r| vec![printed(q, values.get(r).copied().flatten())]);
        Ok((header, if count == 0 { Vec::new() } else { rows }))
    };
    let (header, rows) = table_of(&["frequency", "damping_ratio"], "mode")?;
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut modes = table(
        &format!("{}-modes", slug(&o.name)),
        "",
        "Modes: natural frequency and damping ratio of each eigenvalue pair",
        &header,
        rows,
    );
    modes.notes.push(
        "Oscillating modes (complex eigenvalue pairs λ, λ̄ of the coupled system) by rising frequency |λ|/2π, damping ratio -Re λ/|λ|; real eigenvalues are in the table of real poles.".into(),
    );
    modes.notes.extend(describing_note(o));
    let mut out = vec![modes];
    let (header, rows) = table_of(&["time_constant"], "pole")?;
    if !rows.is_empty() {
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut poles = table(
            &format!("{}-real-poles", slug(&o.name)),
            "",
            "Real poles: the time constant of each real eigenvalue",
            &header,
            rows,
        );
        poles.notes.push(
            "A real eigenvalue λ (a series damper's, for instance) does not oscillate: its motion decays as e^(λt), in the time constant τ = -1/λ, listed by falling τ (rising |λ|). A run without one shows -.".into(),
        );
        out.push(poles);
    }
    Ok(out)
}

/// A row per run: each of `names` at its printed precision, and its change from the first run.
fn change_table(o: &StudyOutput, names: &[&str], id: &str, caption: String) -> Result<Table, ReportError> {
    let mut header = vec!["Run".to_string()];
    let mut columns = Vec::new();
    for &name in names {
        let q = quantity(o, name)?;
        header.push(q.axis());
        header.push("Change (%)".into());
        columns.push((q, summary_numbers(o, name)?));
    }
    let rows = run_rows(o, &columns, |q, values, r| {
        let v = values.get(r).copied().flatten();
        let change = match (v, values.first().copied().flatten()) {
            (_, _) if r == 0 => "Reference".into(),
            (Some(v), Some(f)) if f != 0.0 => signed(100.0 * (v - f) / f, 2),
            _ => "-".into(),
        };
        vec![printed(q, v), change]
    });
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = table(&format!("{}-{id}", slug(&o.name)), "", caption, &header, rows);
    t.notes.extend(describing_note(o));
    Ok(t)
}

/// Why the variable inerter's runs are missing from a table of linear measures.
fn describing_note(o: &StudyOutput) -> Option<String> {
    (0..o.series.len()).any(|r| is_describing(o, r)).then(|| {
        "The variable inerter's runs are not listed: H2 measures, modes and random-road predictions are the linear model's; its describing functions are in the figure.".to_string()
    })
}

fn h2_table(o: &StudyOutput) -> Result<Table, ReportError> {
    let kappa = o.inputs.get("kappa").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let speed = o.inputs.get("speed").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let caption = format!(
        "H2 measures after Smith & Wang (2004), road velocity white noise of spectral density 2π κ V (κ = {} m³/cycle, V = {} m/s); change from the first run",
        input(kappa),
        input(speed)
    );
    let mut t = change_table(o, &H2, "h2", caption)?;
    t.notes.push(format!(
        "J = 2π √(κV) ‖T‖₂ from road velocity to the signal, exact from a Lyapunov equation. Unrounded: `inerterlab results {}`; the gains: `inerterlab results {} --frequencies`.",
        o.name, o.name
    ));
    Ok(t)
}

/// The RMS responses predicted on the study's ISO 8608 road, when it gives one.
fn random_table(o: &StudyOutput) -> Result<Option<Table>, ReportError> {
    let Some(road) = o.inputs.get("road") else { return Ok(None) };
    let iso = &road["iso8608"];
    let number = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let roughness = number(&iso["roughness"]);
    let waviness = number(&iso["waviness"]);
    let class = crate::model::road::iso8608::class_of(roughness, waviness)
        .map_or_else(String::new, |c| format!("class {c}, "));
    let caption = format!(
        "RMS responses predicted on an ISO 8608 road ({class}Gd(n₀) = {} m³, w = {}, {} to {} cycles/m) at {} m/s; change from the first run",
        input(roughness * 1e6) + "×10⁻⁶",
        input(waviness),
        input(number(&iso["band"][0])),
        input(number(&iso["band"][1])),
        input(number(&road["speed"])),
    );
    let mut t = change_table(o, &RANDOM, "random", caption)?;
    t.notes.push(
        "σ² = ∫ |H(j2πVn)|² Gd(n) dn over the road's band, from the linear model's gains (Wk-weighted for the weighted RMS, ISO 2631-1): the mean over seeds of a long road, without a time simulation."
            .into(),
    );
    Ok(Some(t))
}

/// `View::FrequencyResponse`: gains, H2 measures, random-road measures and modes.
pub(crate) fn frequency_response(o: &StudyOutput, report: &str) -> Result<Shown, ReportError> {
    let mut figures = gain_figures(o, report)?;
    figures.extend(h2_figures(o, report)?);
    let mut tables = vec![h2_table(o)?, peak_table(o)?];
    tables.extend(random_table(o)?);
    tables.extend(modes_tables(o)?);
    Ok((figures, tables))
}
