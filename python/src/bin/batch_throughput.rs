//! `batch-throughput DIR [REPEATS]`: the Rust side of the batch benchmark
//! (`python/bench/bench_batch.py` writes DIR): the same batch solved with no
//! Python around it, on 1 and on every thread of the machine.
//!
//! DIR holds `manifest.json` (`{"template": "template.toml", "arrays":
//! {"positions": {"shape": [B, C, 3], "file": "positions.f64"}, ...}}`, each
//! file the array's float64 values, little-endian, row-major). Two figures
//! per thread count, the best of REPEATS (default 3) runs each:
//! `engine`, the batch engine (`grasp_harness_native::batch`: each problem
//! built from the arrays, then solved) as `solve_batch` runs it; `library`,
//! the problems built beforehand and only solved, `grasp_metric`'s own
//! throughput. Prints one JSON object; writes the engine's `eta` to
//! `DIR/eta_rust.f64`.

use std::path::Path;
use std::time::Instant;

use grasp_harness_native::batch::{Batch, Field, Outputs};
use grasp_metric::{GraspProblem, MetricSettings, MetricSolver};
use rayon::prelude::*;

fn read_f64(path: &Path) -> Result<Vec<f64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() % 8 != 0 {
        return Err(format!("{}: {} bytes, not a whole number of float64", path.display(), bytes.len()));
    }
    Ok(bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect())
}

fn run(dir: &Path, repeats: usize) -> Result<serde_json::Value, String> {
    let manifest_path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest_path).map_err(|e| format!("{}: {e}", manifest_path.display()))?;
    let manifest: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("manifest.json: {e}"))?;
    let template_file = dir.join(manifest["template"].as_str().ok_or("manifest.json: no template")?);
    let template = grasp_metric::read_problem(&template_file).map_err(|e| e.to_string())?;
    let mut owned = Vec::new();
    for (name, a) in manifest["arrays"].as_object().ok_or("manifest.json: no arrays")? {
        let field = Field::from_name(name).ok_or(format!("manifest.json: unknown array {name}"))?;
        let shape: Vec<usize> = a["shape"]
            .as_array()
            .ok_or(format!("{name}: no shape"))?
            .iter()
            .map(|v| v.as_u64().map(|n| n as usize).ok_or(format!("{name}: a bad shape")))
            .collect::<Result<_, _>>()?;
        let data = read_f64(&dir.join(a["file"].as_str().ok_or(format!("{name}: no file"))?))?;
        owned.push((field, shape, data));
    }
    let arrays: Vec<(Field, Vec<usize>, &[f64])> =
        owned.iter().map(|(f, s, d)| (*f, s.clone(), d.as_slice())).collect();
    let batch = Batch::new(template, &arrays).map_err(|e| e.to_string())?;
    let n = batch.len();
    let settings = MetricSettings::default();
    let problems: Vec<GraspProblem> =
        (0..n).map(|i| batch.problem(i)).collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    let mut figures = serde_json::Map::new();
    let mut eta = vec![0.0; n];
    let all = rayon::current_num_threads();
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
        let (mut engine_s, mut library_s) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..repeats {
            let (mut status, mut iterations) = (vec![0u8; n], vec![0u32; n]);
            let start = Instant::now();
            pool.install(|| {
                let out = Outputs { eta: &mut eta, status: &mut status, iterations: &mut iterations, wrenches: None };
                batch.solve_range(0..n, &settings, out)
            })
            .map_err(|e| e.to_string())?;
            engine_s = engine_s.min(start.elapsed().as_secs_f64());
            let start = Instant::now();
            let solved: Vec<f64> = pool
                .install(|| {
                    problems
                        .par_iter()
                        .map_init(
                            || MetricSolver::without_reuse(settings.clone()).expect("default settings"),
                            |solver, p| solver.solve(p).map(|s| s.eta().unwrap_or(f64::NAN)),
                        )
                        .collect::<Result<_, _>>()
                })
                .map_err(|e| e.to_string())?;
            library_s = library_s.min(start.elapsed().as_secs_f64());
            if solved.iter().zip(&eta).any(|(a, b)| a.to_bits() != b.to_bits()) {
                return Err("the engine's eta differs from the library's on the same problems (a bug)".into());
            }
        }
        figures.insert(threads.to_string(), serde_json::json!({"engine_s": engine_s, "library_s": library_s}));
    }
    let bytes: Vec<u8> = eta.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(dir.join("eta_rust.f64"), bytes).map_err(|e| e.to_string())?;
    Ok(serde_json::json!({"problems": n, "threads": figures}))
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let Some(dir) = args.get(1) else {
        eprintln!("usage: batch-throughput DIR [REPEATS]");
        return std::process::ExitCode::from(2);
    };
    let repeats = args.get(2).and_then(|r| r.parse().ok()).unwrap_or(3);
    match run(Path::new(dir), repeats) {
        Ok(v) => {
            println!("{v}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
