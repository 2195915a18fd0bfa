//! The library's result under the input semantics of a co-simulation master that holds each input
//! sample over its communication step (what fmpy's `simulate_fmu` does without input derivatives):
//! from t_k to t_k + (t_{k+1} − t_k) with a_x = a_k, that end on the FMU's clock (whole nanoseconds,
//! `slosh::clock`). The reference the Python tests compare the FMU to.
//!
//! `cargo run -p slosh_tank --example held_input_run -- SCENE.json INPUT.csv`
//! INPUT.csv: a header line, then `t,a_x` rows [s, m/s²] at the communication points.
//! Prints a CSV: the channels of `Outputs::channels(MAX_PROBES)` (unused probes 0) at every point,
//! each value in the shortest form that reads back to the same bits.

use slosh::fmi::tank::MAX_PROBES;
use slosh::{Model, Outputs, Scene, TankModel};

fn fail(message: String) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1)
}

fn row(model: &Model) -> String {
    let mut o = model.outputs();
    o.eta_probes.resize(MAX_PROBES, 0.0);
    o.values().iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(",")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, input] = args.as_slice() else { fail("usage: held_input_run SCENE.json INPUT.csv".into()) };
    let scene = Scene::from_file(std::path::Path::new(scene)).unwrap_or_else(|e| fail(e.to_string()));
    let text = std::fs::read_to_string(input).unwrap_or_else(|e| fail(format!("{input}: {e}")));
    let samples: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .enumerate()
        .map(|(i, line)| {
            let cols: Vec<f64> = line
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .unwrap_or_else(|e| fail(format!("{input}:{}: {e}", i + 2)));
            match cols.as_slice() {
                [t, a] => (*t, *a),
                _ => fail(format!("{input}:{}: expected 2 columns t,a_x", i + 2)),
            }
        })
        .collect();
    let mut model = Model::new(&scene).unwrap_or_else(|e| fail(e.to_string()));
    // The start's outputs hold the start's input, as the FMU's do after fmi2ExitInitializationMode.
    if let Some(&(_, a)) = samples.first() {
        model.advance(0.0, &|_| a).unwrap_or_else(|e| fail(e.to_string()));
    }
    let names: Vec<String> = Outputs::channels(MAX_PROBES).into_iter().map(|c| c.name).collect();
    println!("{}", names.join(","));
    println!("{}", row(&model));
    for w in samples.windows(2) {
        let ((t0, a), (t1, _)) = (w[0], w[1]);
        // The end the FMU's clock makes of the master's t0 + h (slosh::clock).
        model.advance(slosh::clock::snap(t0 + (t1 - t0)), &|_| a).unwrap_or_else(|e| fail(e.to_string()));
        println!("{}", row(&model));
    }
}
