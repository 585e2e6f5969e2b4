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

/// The gains a run's frame holds: every column with a `_phase` beside it, in frame order
/// (`compute::FREQUENCY_COLUMNS` for the quarter car, `HALF_CAR_COLUMNS` for the half car).
fn gain_signals(o: &StudyOutput) -> Vec<String> {
    let Some(first) = o.series.first() else { return Vec::new() };
    let names: Vec<String> = first.frame.get_column_names().iter().map(|c| c.to_string()).collect();
    names.iter().filter(|n| names.contains(&format!("{n}_phase"))).cloned().collect()
}

/// Signals grouped as their figures and tables show them: the body's (no prefix), then each
/// axle's (`front.`, `rear.`), each group with its id suffix and name ("" for the body's).
fn signal_groups(signals: &[String]) -> Vec<(String, Vec<String>)> {
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for s in signals {
        let axle = match s.split_once('.') {
            Some((axle @ ("front" | "rear"), _)) => axle.to_string(),
            _ => String::new(),
        };
        match groups.iter_mut().find(|(a, _)| *a == axle) {
            Some((_, members)) => members.push(s.clone()),
            None => groups.push((axle, vec![s.clone()])),
        }
    }
    groups
}

/// A gain's axis label: "Body acceleration per road displacement (m/s² per m)".
fn gain_axis(signal: &str) -> String {
    let (reading, unit) = crate::quantity::gain_signal(signal).unwrap_or((signal.to_string(), ""));
    format!("{reading} per road displacement ({unit} per m)")
}

/// "a, b and c".
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

use crate::results::RANDOM_COLUMNS as RANDOM;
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
    let signals = gain_signals(o);
    let per = o.inputs.get("gains_per").and_then(|v| v.as_str()).unwrap_or("unit road displacement");
    let mut figures = Vec::new();
    for (configuration, runs) in groups {
        for (axle, members) in signal_groups(&signals) {
            let mut panels = Vec::new();
            for signal in &members {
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
                panels.push(Panel { title: String::new(), y_label: gain_axis(signal), curves, markers: false });
            }
            let mut id = if configuration.is_empty() {
                format!("{base}-gains")
            } else {
                format!("{base}-gains-{}", slug(&configuration))
            };
            if !axle.is_empty() {
                id = format!("{id}-{axle}");
            }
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
            let readings: Vec<String> = members
                .iter()
                .map(|m| crate::quantity::gain_signal(m).map_or_else(|| m.clone(), |(r, _)| r.to_lowercase()))
                .collect();
            let caption = format!(
                "Frequency response{whose}: gain per {per} of {} (linear model, log-log{dashed}{describing})",
                and_list(&readings)
            );
            figures.push(figure(report, &id, "", caption, chart)?);
        }
    }
    Ok(figures)
}

/// Each run's peak gain of each signal and the frequency it peaks at: of every run, the
/// describing functions too, so the table measures what a non-linear inerter does with the
/// road's amplitude (which the linear measures cannot). A table per group of signals (the
/// half car's body, front and rear), so none runs off the page.
fn peak_tables(o: &StudyOutput) -> Result<Vec<Table>, ReportError> {
    let mut tables = Vec::new();
    for (axle, members) in signal_groups(&gain_signals(o)) {
        let mut rows = Vec::new();
        for s in &o.series {
            let f = column(o, s, "frequency")?;
            let mut row = vec![s.label.clone()];
            for signal in &members {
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
        for signal in &members {
            let axis = gain_axis(signal);
            let (name, unit) = axis.split_once(" (").unwrap_or((&axis, ""));
            let name = name.split(" per ").next().unwrap_or(name);
            header.push(format!("{name}: peak gain ({unit}"));
            header.push(format!("{name}: peak at f (Hz)"));
        }
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let (id, caption) = match axle.as_str() {
            "" => (format!("{}-peaks", slug(&o.name)), "Peak gain of every run and where it peaks".to_string()),
            axle => (
                format!("{}-peaks-{axle}", slug(&o.name)),
                format!("Peak gain of every run and where it peaks: {axle} axle"),
            ),
        };
        let mut t = table(&id, "", caption, &header, rows);
        let describing = (0..o.series.len()).any(|r| is_describing(o, r));
        t.notes.push(if describing {
            "On the study's frequency grid. A run labelled A = … m is the variable inerter's describing function at that road amplitude: how its peaks move with A is the non-linear effect.".into()
        } else {
            "On the study's frequency grid.".into()
        });
        tables.push(t);
    }
    Ok(tables)
}

/// The H2 columns of the tidy table (`h2.J1`, ...; a half car's `h2.heave_acceleration`, ...).
fn h2_columns(o: &StudyOutput) -> Vec<String> {
    o.summary.get_column_names().iter().map(|c| c.to_string()).filter(|c| c.starts_with("h2.")).collect()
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
    let y = h2_columns(o);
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
    // A figure per group of measures (the half car's body, front and rear).
    let signals: Vec<String> = y.iter().map(|c| c["h2.".len()..].to_string()).collect();
    let mut figures = Vec::new();
    for (x, _) in inputs.iter().filter(|(_, values)| values.iter().any(Option::is_some)) {
        for (_, members) in signal_groups(&signals) {
            let ys: Vec<String> = members.iter().map(|m| format!("h2.{m}")).collect();
            figures.push(against_figure(o, report, &configs, &inputs, x, &ys, &labels)?);
        }
    }
    Ok(figures)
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

/// Each run's reference: the first configuration's first run that agrees with it on every
/// varied input that run has (so a run of another layout is compared with the first layout at
/// the same speed), and whether any run's is not the first run.
fn references(o: &StudyOutput) -> Result<(Vec<usize>, bool), ReportError> {
    let first = o.series.first().map(|s| s.configuration.as_str());
    let inputs: Vec<Vec<Option<f64>>> =
        o.varied.iter().map(|p| super::varied_numbers(o, p)).collect::<Result<_, _>>()?;
    let agrees = |candidate: usize, r: usize| {
        inputs.iter().all(|values| match (values.get(candidate).copied().flatten(), values.get(r).copied().flatten()) {
            (Some(a), Some(b)) => a == b,
            (Some(_), None) => false,
            (None, _) => true,
        })
    };
    let refs: Vec<usize> = (0..o.series.len())
        .map(|r| {
            (0..o.series.len())
                .find(|&c| Some(o.series[c].configuration.as_str()) == first && agrees(c, r))
                .unwrap_or(0)
        })
        .collect();
    let moved = refs.iter().any(|&c| c != 0);
    Ok((refs, moved))
}

/// A row per run: each of `names` at its printed precision, and its change from its reference
/// ([`references`]), which `caption` is told.
fn change_table(o: &StudyOutput, names: &[&str], id: &str, caption: String) -> Result<Table, ReportError> {
    let (refs, moved) = references(o)?;
    let caption = match (moved, o.series.first()) {
        (true, Some(s)) => format!(
            "{caption}; change from {} at the same {}",
            s.configuration,
            o.varied.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ")
        ),
        _ => format!("{caption}; change from the first run"),
    };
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
        let change = match (v, values.get(refs[r]).copied().flatten()) {
            (_, _) if r == refs[r] => "Reference".into(),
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

/// The H2 measures, a table per group of signals (the quarter car's J1, J3, J5 in one).
fn h2_tables(o: &StudyOutput) -> Result<Vec<Table>, ReportError> {
    let kappa = o.inputs.get("kappa").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let speed = o.inputs.get("speed").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let speed = if o.varied.iter().any(|p| p == "speed") { "each run's".to_string() } else { format!("{} m/s", input(speed)) };
    let columns = h2_columns(o);
    // The half car's measures by the signals' groups; the quarter car's J1, J3, J5 are one.
    let signals: Vec<String> = columns.iter().map(|c| c["h2.".len()..].to_string()).collect();
    let mut tables = Vec::new();
    for (axle, members) in signal_groups(&signals) {
        let names: Vec<String> = members.iter().map(|m| format!("h2.{m}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let whose = if axle.is_empty() { String::new() } else { format!(" ({axle} axle)") };
        let caption = format!(
            "H2 measures{whose} after Smith & Wang (2004), road velocity white noise of spectral density 2π κ V (κ = {} m³/cycle, V = {speed})",
            input(kappa),
        );
        let id = if axle.is_empty() { "h2".to_string() } else { format!("h2-{axle}") };
        let mut t = change_table(o, &names, &id, caption)?;
        t.notes.push(format!(
            "J = 2π √(κV) ‖T‖₂ from road velocity to the signal, exact from a Lyapunov equation. Unrounded: `inerterlab results {}`; the gains: `inerterlab results {} --frequencies`.",
            o.name, o.name
        ));
        tables.push(t);
    }
    Ok(tables)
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
        "RMS responses predicted on an ISO 8608 road ({class}Gd(n₀) = {} m³, w = {}, {} to {} cycles/m) at {} m/s",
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
    let mut tables = h2_tables(o)?;
    tables.extend(peak_tables(o)?);
    tables.extend(random_table(o)?);
    tables.extend(modes_tables(o)?);
    Ok((figures, tables))
}
