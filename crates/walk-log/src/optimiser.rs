//! The `/optimiser` channel of a walking optimisation's run log: an [`OptimiserLog`] that a
//! search's progress sink writes to, one record per generation, each flushed to disk so a
//! killed search keeps every finished generation.
//!
//! How `metab walk optimise` uses it:
//! ```text
//! let log = OptimiserLog::create(&out.join("optimise.mcap"), &optimiser_metadata(..)?)?;
//! let summary = run_search(model, spec, &inv, log.sink(bar));   // instead of `bar`
//! let written = log.finish()?;                                  // renames the .partial
//! ```
//! A resumed search cannot append to a finished MCAP file: give it a new log (e.g.
//! `optimise-resumed-GEN.mcap`). The best step is logged like any simulation, with
//! [`crate::simulate_and_log`], so `metab replay` re-checks it.

use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};

use metab_optimise::driver::{ProgressLine, ProgressSink};
use metab_runlog::{OptimiserProgress, RunLogWriter, RunMetadata, Sampling, WriteSummary};

use crate::{ModelSource, WalkLogError};

/// `config.kind` of an optimiser log.
pub const KIND: &str = "walk optimise";

/// A run log receiving optimiser progress. Cheap to clone; clones share the file.
#[derive(Clone)]
pub struct OptimiserLog {
    shared: Arc<Mutex<Shared>>,
}

struct Shared {
    writer: Option<RunLogWriter>,
    /// The first write error (a progress sink cannot return one); reported by `finish`.
    error: Option<String>,
}

impl OptimiserLog {
    /// Starts the log at `path`.
    ///
    /// # Errors
    /// [`WalkLogError::Start`]: an unwritable path.
    pub fn create(path: &Path, meta: &RunMetadata) -> Result<Self, WalkLogError> {
        let writer = RunLogWriter::create(path, meta).map_err(|source| WalkLogError::Start {
            path: path.to_owned(),
            source,
        })?;
        Ok(OptimiserLog {
            shared: Arc::new(Mutex::new(Shared {
                writer: Some(writer),
                error: None,
            })),
        })
    }

    /// Logs one generation and flushes it to disk. A write error is kept for
    /// [`finish`](Self::finish) and stops further logging; the search goes on.
    pub fn generation(&self, p: &OptimiserProgress) {
        let mut s = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        if s.error.is_some() {
            return;
        }
        let result = match s.writer.as_mut() {
            Some(w) => w.write(p).and_then(|()| w.flush_chunk()),
            None => return,
        };
        if let Err(e) = result {
            s.error = Some(e.to_string());
        }
    }

    /// A progress sink that logs each generation and then passes it on to `inner`.
    pub fn sink<S: ProgressSink>(&self, inner: S) -> OptimiserSink<S> {
        OptimiserSink {
            log: self.clone(),
            inner,
        }
    }

    /// Finishes the file (renames the `.partial` onto the log's path).
    ///
    /// # Errors
    /// [`WalkLogError::Optimiser`]: a write error during the search or a second `finish`;
    /// [`WalkLogError::RunLog`]: a failure to finish.
    pub fn finish(&self) -> Result<WriteSummary, WalkLogError> {
        let mut s = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        let writer = s.writer.take().ok_or_else(|| {
            WalkLogError::Optimiser("the optimiser log is already finished".into())
        })?;
        if let Some(e) = s.error.take() {
            return Err(WalkLogError::Optimiser(format!(
                "the optimiser log {} stopped at a write error: {e}",
                writer.path().display()
            )));
        }
        Ok(writer.finish()?)
    }
}

/// The record of one [`ProgressLine`]. `mean_cost` is NaN: the driver's line carries the
/// generation's best, not its mean; `best_cot`, `best_speed`, `best_periodicity` (the
/// scaled mean-square error) are NaN until a best step has been summarised, `sigma` for PSO.
pub fn progress_record(l: &ProgressLine) -> OptimiserProgress {
    let best = l.best.as_ref();
    OptimiserProgress {
        generation: l.generation,
        evaluations: l.evaluations,
        best_cost: l.best_cost,
        mean_cost: f64::NAN,
        sigma: l.sigma.unwrap_or(f64::NAN),
        best_cot: best.map_or(f64::NAN, |b| b.cost_of_transport_j_per_kg_m),
        best_speed: best.map_or(f64::NAN, |b| b.mean_speed_m_per_s),
        best_periodicity: best.map_or(f64::NAN, |b| b.periodicity.scaled_ms),
    }
}

/// A [`ProgressSink`] that logs to an [`OptimiserLog`] and passes everything on.
pub struct OptimiserSink<S> {
    log: OptimiserLog,
    inner: S,
}

impl<S: ProgressSink> ProgressSink for OptimiserSink<S> {
    fn generation(&mut self, line: &ProgressLine) {
        self.log.generation(&progress_record(line));
        self.inner.generation(line);
    }

    fn message(&mut self, text: &str) {
        self.inner.message(text);
    }
}

/// The metadata of an optimiser log: `config` = `{"kind": "walk optimise", "spec": spec}`,
/// `params` = the start vector (unit box), the seed, the model and its hash; the command
/// line is this process's, `git_commit` the commit to record.
///
/// # Errors
/// Unreadable model files.
pub fn optimiser_metadata(
    spec: serde_json::Value,
    seed: u64,
    start: Vec<f64>,
    source: &ModelSource,
    timestep_s: f64,
    git_commit: Option<String>,
) -> Result<RunMetadata, WalkLogError> {
    let (model_sha, muscles_sha) = source.hashes()?;
    Ok(RunMetadata {
        command_line: std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect(),
        config: serde_json::json!({
            "kind": KIND,
            "spec": spec,
            "muscles_sha256": muscles_sha,
        }),
        model_name: source.model_path.display().to_string(),
        model_sha256: model_sha,
        params: start,
        seed: Some(seed),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        git_commit,
        sampling: Sampling::every_step(timestep_s),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Count(usize);
    impl ProgressSink for Count {
        fn generation(&mut self, _: &ProgressLine) {
            self.0 += 1;
        }
        fn message(&mut self, _: &str) {}
    }

    #[test]
    fn generations_reach_the_file_and_the_inner_sink() {
        let dir = std::env::temp_dir().join(format!("metab-optlog-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("optimise.mcap");
        let meta = optimiser_metadata(
            serde_json::json!({"speed": 1.2}),
            7,
            vec![0.5; 3],
            &ModelSource::shipped(),
            0.002,
            None,
        )
        .unwrap();
        let log = OptimiserLog::create(&path, &meta).unwrap();
        let mut sink = log.sink(Count(0));
        for g in 1..=3u64 {
            sink.generation(&ProgressLine {
                generation: g,
                evaluations: 10 * g,
                wall_s: 0.0,
                best_cost: 1.0 / g as f64,
                generation_best: 1.0 / g as f64,
                sigma: Some(0.1),
                best: None,
            });
        }
        assert_eq!(sink.inner.0, 3);
        // Flushed per generation: the unfinished .partial already holds all three.
        let partial = metab_runlog::RunLog::open(metab_runlog::partial_path(&path)).unwrap();
        assert_eq!(partial.optimiser.len(), 3);
        log.finish().unwrap();
        assert!(log.finish().is_err());
        let run = metab_runlog::RunLog::open(&path).unwrap();
        assert!(run.recovery.complete);
        assert_eq!(run.metadata.seed, Some(7));
        assert_eq!(run.optimiser[2].generation, 3);
        assert_eq!(run.optimiser[2].best_cost, 1.0 / 3.0);
        assert!(run.optimiser[2].mean_cost.is_nan());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
