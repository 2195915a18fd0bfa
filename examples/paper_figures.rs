//! The tables and figures of docs/reproduction.md from a run of examples/paper_study.toml:
//!
//!     cargo run --release -- sweep examples/paper_study.toml
//!     cargo run --release --example paper_figures -- out/paper_study/paper_study_summary.csv docs
//!
//! Prints Tables 2 and 3 next to the paper's values and the design-code table as Markdown, and writes
//! `figure3.svg` (η at the left wall, H = 2 m, every record and method) and `figure6.svg` (roof force,
//! Northridge, H = 2.85 m) into the given folder.

use slosh::output::plot::{Panel, Series, plot};
use slosh::sweep::figures::{Extremes, dominant_wave_amplitude};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The paper's fills [m] and their percentages of the 3 m tank.
const FILLS: [(f64, u32); 7] = [(1.0, 33), (1.5, 50), (2.0, 67), (2.25, 75), (2.55, 85), (2.7, 90), (2.85, 95)];
/// Records in the paper's column order: (our name, the paper's label).
const RECORDS: [(&str, &str); 3] =
    [("NORTHR_RRS228", "Northridge"), ("IMPVALL_H-E07230", "Imperial Valley"), ("KOBE_SHI000", "Kobe")];
/// Güray & Yazıcı (2015) Table 2 (dominant-wave amplitude at the left wall [m]) and Table 3 (largest
/// roof force [kN]) for those records, by fill.
const PAPER_TABLE2: [[f64; 3]; 7] = [
    [0.36, 0.31, 0.07],
    [0.56, 0.29, 0.06],
    [0.49, 0.28, 0.17],
    [0.39, 0.16, 0.07],
    [0.21, 0.11, 0.06],
    [0.10, 0.13, 0.07],
    [0.09, 0.07, 0.08],
];
const PAPER_TABLE3: [[f64; 3]; 7] = [
    [0.0, 0.0, 0.0],
    [4.47, 0.0, 0.0],
    [8.27, 4.70, 0.0],
    [10.63, 5.36, 0.0],
    [16.93, 13.63, 0.65],
    [27.04, 11.54, 3.52],
    [96.37, 38.43, 7.92],
];
const PAPER_T_NAT: [f64; 7] = [2.22, 2.05, 1.99, 1.98, 1.97, 1.97, 1.97];
/// Methods of the study, in table order, with their column titles.
const METHODS: [(&str, &str); 3] = [("linear", "linear"), ("delta", "δ-SPH 60"), ("seed", "seed 60")];

type Row = BTreeMap<String, String>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (summary, docs) = match args.as_slice() {
        [_, s, d] => (PathBuf::from(s), PathBuf::from(d)),
        _ => return Err("usage: paper_figures SUMMARY.csv DOCS_DIR".into()),
    };
    let mut reader = csv::Reader::from_path(&summary)?;
    let header: Vec<String> = reader.headers()?.iter().map(str::to_owned).collect();
    let rows: Vec<Row> = reader
        .records()
        .map(|r| r.map(|r| header.iter().cloned().zip(r.iter().map(str::to_owned)).collect()))
        .collect::<Result<_, _>>()?;
    let find = |record: &str, fill: f64, method: &str| {
        rows.iter().find(|r| {
            r["record"] == record
                && r["fill_m"].parse::<f64>() == Ok(fill)
                && r["method"] == method
                && r["status"] == "ok"
        })
    };
    let cell = |record: &str, fill: f64, method: &str, column: &str, factor: f64, digits: usize| {
        find(record, fill, method)
            .and_then(|r| r[column].parse::<f64>().ok())
            .map_or("–".to_string(), |v| format!("{:.*}", digits, v * factor))
    };

    println!("### Table 2: dominant-wave amplitude at the left wall [m]\n");
    table_header("T_nat paper / T₁ ours [s]");
    for (i, &(h, pct)) in FILLS.iter().enumerate() {
        let t1 = cell("KOBE_SHI000", h, "linear", "t1_s", 1.0, 2);
        let mut line = format!("| {pct} % ({h} m) | {:.2} / {t1} |", PAPER_T_NAT[i]);
        for (j, (record, _)) in RECORDS.iter().enumerate() {
            line.push_str(&format!(" **{:.2}** |", PAPER_TABLE2[i][j]));
            for (method, _) in METHODS {
                line.push_str(&format!(" {} |", cell(record, h, method, "dominant_amplitude_left_m", 1.0, 2)));
            }
        }
        println!("{line}");
    }
    println!("\n### Table 3: largest roof force [kN per metre width]\n");
    table_header("freeboard [m]");
    for (i, &(h, pct)) in FILLS.iter().enumerate() {
        let mut line = format!("| {pct} % ({h} m) | {:.2} |", 3.0 - h);
        for (j, (record, _)) in RECORDS.iter().enumerate() {
            line.push_str(&format!(" **{:.2}** |", PAPER_TABLE3[i][j]));
            for (method, _) in METHODS {
                let value = if method == "linear" {
                    // The linear model has no roof: whether its surface would reach it.
                    find(record, h, method).map_or("–".into(), |r| {
                        if r["contact"] == "1" {
                            format!(
                                "({})",
                                r["eta_max_over_freeboard"]
                                    .parse::<f64>()
                                    .map_or(String::new(), |v| format!("{v:.2}×"))
                            )
                        } else {
                            "0".into()
                        }
                    })
                } else {
                    cell(record, h, method, "roof_force_max_N", 1e-3, 2)
                };
                line.push_str(&format!(" {value} |"));
            }
        }
        println!("{line}");
    }
    println!("\n### Design codes: convective wave height against the simulated peak at the left wall [m]\n");
    println!(
        "| record | fill | T₁ [s] | S_a(T₁, 0.5 %) [g] | Housner 0.84 (L/2) S_a/g | ACI 350.3 (L/2) S_a(T_c)/g | linear max η_L | δ-SPH 60 max η_L | freeboard |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (record, label) in RECORDS {
        for &(h, pct) in &FILLS {
            println!(
                "| {label} | {pct} % | {} | {} | {} | {} | {} | {} | {:.2} |",
                cell(record, h, "linear", "t1_s", 1.0, 3),
                cell(record, h, "linear", "sa_t1_g", 1.0, 3),
                cell(record, h, "linear", "d_housner_m", 1.0, 2),
                cell(record, h, "linear", "d_aci_m", 1.0, 2),
                cell(record, h, "linear", "eta_left_max_m", 1.0, 2),
                cell(record, h, "delta", "eta_left_max_m", 1.0, 2),
                3.0 - h
            );
        }
    }
    let mut wall = BTreeMap::<String, (usize, f64)>::new();
    for r in &rows {
        if let Ok(w) = r["wall_time_s"].parse::<f64>() {
            let e = wall.entry(r["method"].clone()).or_default();
            *e = (e.0 + 1, e.1 + w);
        }
    }
    println!("\n### Wall time per method (sum over its cases, one thread per case)\n");
    for (method, (n, w)) in &wall {
        println!("- {method}: {n} cases, {w:.1} s");
    }

    let folder = summary.parent().unwrap_or(Path::new(""));
    let history = |record: &str, fill: f64, method: &str, column: &str| -> Option<Vec<(f64, f64)>> {
        let row = find(record, fill, method)?;
        let mut r = csv::Reader::from_path(folder.join(format!("{}.csv", row["case"]))).ok()?;
        let header: Vec<String> = r.headers().ok()?.iter().map(str::to_owned).collect();
        let i = header.iter().position(|h| h.split(' ').next() == Some(column))?;
        Some(
            r.records()
                .filter_map(|row| {
                    let row = row.ok()?;
                    Some((row[0].parse().ok()?, row[i].parse().ok()?))
                })
                .collect(),
        )
    };
    // Sensitivity of the dominant-wave measure to its hysteresis band, and against max |η| and the half range.
    println!("\n### Sensitivity of the dominant-wave amplitude (every case with a file)\n");
    println!("| measure | largest change against δ = 2 % | median change |");
    println!("|---|---|---|");
    let mut changes: Vec<(&str, Vec<f64>)> = Vec::new();
    for row in rows.iter().filter(|r| r["status"] == "ok") {
        let Some(eta) = history(&row["record"], row["fill_m"].parse()?, &row["method"], "eta_left") else { continue };
        let y: Vec<f64> = eta.iter().map(|p| p.1).collect();
        let reference: f64 = row["dominant_amplitude_left_m"].parse()?;
        let peak = Extremes::of(&y).abs_max();
        let half_range: f64 = row["eta_left_half_range_m"].parse()?;
        for (name, value) in [
            ("δ = 0", dominant_wave_amplitude(&y, 0.0)),
            ("δ = 1 %", dominant_wave_amplitude(&y, 0.01 * peak)),
            ("δ = 5 %", dominant_wave_amplitude(&y, 0.05 * peak)),
            ("δ = 10 %", dominant_wave_amplitude(&y, 0.10 * peak)),
            ("max abs(η_L)", peak),
            ("(max − min)/2 of η_L", half_range),
        ] {
            match changes.iter_mut().find(|(n, _)| *n == name) {
                Some((_, c)) => c.push(value / reference - 1.0),
                None => changes.push((name, vec![value / reference - 1.0])),
            }
        }
    }
    for (name, mut c) in changes {
        c.sort_by(f64::total_cmp);
        let largest = c.iter().fold(0.0f64, |m, &v| if v.abs() > m.abs() { v } else { m });
        println!("| {name} | {:+.1} % | {:+.1} % |", 100.0 * largest, 100.0 * c[c.len() / 2]);
    }

    // One line per method that ran the case, in the order of METHODS (so colours match across panels).
    let by_method = |record: &str, fill: f64, column: &str| -> Vec<Series> {
        METHODS.iter().filter_map(|(m, title)| Some(Series::line(*title, history(record, fill, m, column)?))).collect()
    };
    let panels: Vec<Panel> = RECORDS
        .iter()
        .map(|(record, label)| Panel {
            title: format!("{label} ({record}), H = 2 m (67 %): elevation at the left wall"),
            y_label: "η_left [m]".into(),
            series: by_method(record, 2.0, "eta_left"),
        })
        .collect();
    plot("time [s]", &panels, &docs.join("figure3.svg"))?;
    let roof = Panel {
        title: "Northridge RRS228, H = 2.85 m (95 %): roof force".into(),
        y_label: "F_roof [N per m]".into(),
        // The linear model has no roof (its roof force is 0); listed so that colours match the panel below.
        series: by_method("NORTHR_RRS228", 2.85, "force_roof"),
    };
    let eta = Panel {
        title: "the same case: elevation at the left wall".into(),
        y_label: "η_left [m]".into(),
        series: by_method("NORTHR_RRS228", 2.85, "eta_left"),
    };
    plot("time [s]", &[roof, eta], &docs.join("figure6.svg"))?;
    Ok(())
}

fn table_header(second: &str) {
    let mut titles = format!("| fill | {second} |");
    let mut rule = String::from("|---|---|");
    for (_, label) in RECORDS {
        titles.push_str(&format!(" {label} paper |"));
        rule.push_str("---|");
        for (_, m) in METHODS {
            titles.push_str(&format!(" {m} |"));
            rule.push_str("---|");
        }
    }
    println!("{titles}\n{rule}");
}
