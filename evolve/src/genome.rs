//! A genome: the weights and biases of one network, and its versioned JSON file.
//!
//! File format (version 1):
//! ```json
//! { "format": "sos-evolve-genome", "version": 1,
//!   "shape": { "inputs": 13, "hidden": 6, "outputs": 4 },
//!   "weights": [[w_0j, ..., w_(N-1)j], ...],   // one row per non-input neuron
//!   "biases": [b_j, ...],
//!   "provenance": { "run_seed": 1, "generation": 10, "ranking": "swiss", "rank": 0 } }
//! ```
//! Rows go hidden neurons first, then dash, turn, kick power, kick direction;
//! a row lists the weights from neurons 0..N (inputs, hidden, outputs).
//! Values are written as f64 decimals of the f32 genes, so a file reads back
//! bit for bit. Writes are atomic (temp file + rename).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::files::{atomic_write, bad_field, read_bounded, size, BoundedReadError};
use crate::network::{Shape, ShapeError, TeamController, MAX_HIDDEN};

/// The `format` tag of a genome file.
pub const GENOME_FORMAT: &str = "sos-evolve-genome";
/// The file version this build writes and reads.
pub const GENOME_VERSION: u32 = 1;

/// Most JSON bytes one gene may take in a file (pretty-printed: indentation,
/// the number, a comma and a newline; a compact f32 takes at most 16).
const BYTES_PER_GENE: u64 = 64;
/// Room for the keys, the shape and the provenance of one genome.
const BYTES_PER_GENOME: u64 = 4 << 10;

/// The most JSON bytes a genome of `shape` may take (whitespace included).
pub fn max_genome_bytes(shape: Shape) -> u64 {
    BYTES_PER_GENOME + BYTES_PER_GENE * shape.genes() as u64
}

/// The largest genome file [`Genome::load`] reads: one of the largest network
/// (hidden = [`MAX_HIDDEN`]) with generous whitespace, about 360 KiB. A larger
/// file is refused before it is parsed, so a huge file costs no memory.
pub fn max_genome_file_bytes() -> u64 {
    let largest = Shape {
        inputs: sos_soccer::units::OBS_SIZE,
        hidden: MAX_HIDDEN,
        outputs: sos_soccer::units::ACTION_SIZE,
    };
    max_genome_bytes(largest)
}

/// Where a genome came from.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// Seed of the training run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_seed: Option<u64>,
    /// Generation whose ranking this genome was taken from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generation: Option<u64>,
    /// Ranking method of the run: "swiss" or "round-robin".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking: Option<String>,
    /// Place in that generation's ranking (0 = champion).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank: Option<usize>,
}

/// The genes of one network in the layout of [`crate::network`]: one row of
/// N weights + bias per non-input neuron.
#[derive(Clone, Debug, PartialEq)]
pub struct Genome {
    pub shape: Shape,
    pub genes: Vec<f32>,
    pub provenance: Provenance,
}

/// Why a genome file could not be read or written.
#[derive(Debug, Error)]
pub enum GenomeError {
    #[error("cannot read genome file {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write genome file {path}: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} is {found} bytes ({}), more than any genome file holds ({limit} bytes at most); is it a genome?", size(*found))]
    TooLarge {
        path: PathBuf,
        found: u64,
        limit: u64,
    },
    #[error("{path} is not valid JSON ({message}): the file is damaged or not a genome")]
    Damaged { path: PathBuf, message: String },
    #[error("{path} is not a sos-evolve genome: expected \"format\": \"{GENOME_FORMAT}\", found {found}; {WHAT_A_GENOME_IS}")]
    Foreign { path: PathBuf, found: String },
    #[error("{path} is {what}, not a genome file; {WHAT_A_GENOME_IS}")]
    NotText { path: PathBuf, what: &'static str },
    #[error("{path} has genome file version {found}; this build reads version {GENOME_VERSION}")]
    Version { path: PathBuf, found: String },
    #[error("{path} is a damaged genome: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("{path} has the shape {found}, expected {expected}")]
    WrongShape {
        path: PathBuf,
        expected: Shape,
        found: Shape,
    },
}

/// Said whenever a file is not a genome.
const WHAT_A_GENOME_IS: &str =
    "a genome file is the JSON text sos-evolve writes (champion.json, hall_of_fame/gen-*.json)";

/// The on-disk form.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GenomeFile {
    format: String,
    version: u32,
    shape: Shape,
    weights: Vec<Vec<f64>>,
    biases: Vec<f64>,
    #[serde(default)]
    provenance: Provenance,
}

impl Genome {
    /// An all-zero genome of `shape`.
    pub fn zeros(shape: Shape) -> Self {
        Self {
            shape,
            genes: vec![0.0; shape.genes()],
            provenance: Provenance::default(),
        }
    }

    /// A genome from genes in the network layout; checks the count and finiteness.
    pub fn from_genes(shape: Shape, genes: Vec<f32>) -> Result<Self, String> {
        shape.validate().map_err(|e| e.to_string())?;
        if genes.len() != shape.genes() {
            return Err(format!("{} genes for the shape {shape}", genes.len()));
        }
        if let Some(i) = genes.iter().position(|g| !g.is_finite()) {
            return Err(format!("gene {i} is {}: genes must be finite", genes[i]));
        }
        Ok(Self {
            shape,
            genes,
            provenance: Provenance::default(),
        })
    }

    /// The incoming weights and bias of non-input neuron `row`.
    pub fn row(&self, row: usize) -> &[f32] {
        let len = self.shape.row_len();
        &self.genes[row * len..(row + 1) * len]
    }

    /// A controller for a team of `players` players.
    pub fn controller(&self, players: usize) -> Result<TeamController, ShapeError> {
        TeamController::new(self.shape, &self.genes, players)
    }

    /// L1 distance between the genes of two genomes of one shape.
    pub fn l1_distance(&self, other: &Genome) -> f64 {
        self.genes
            .iter()
            .zip(&other.genes)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum()
    }

    /// The JSON text of the file (keys in the documented order).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.file()).expect("a genome always serializes")
    }

    /// The file's JSON value (checkpoints embed genomes this way).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self.file()).expect("a genome always serializes")
    }

    fn file(&self) -> GenomeFile {
        let n = self.shape.neurons();
        GenomeFile {
            format: GENOME_FORMAT.to_string(),
            version: GENOME_VERSION,
            shape: self.shape,
            weights: self
                .genes
                .chunks_exact(n + 1)
                .map(|row| row[..n].iter().map(|&w| w as f64).collect())
                .collect(),
            biases: self
                .genes
                .chunks_exact(n + 1)
                .map(|row| row[n] as f64)
                .collect(),
            provenance: self.provenance.clone(),
        }
    }

    /// Parses a genome file's text; `path` only names the file in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, GenomeError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| GenomeError::Damaged {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        Self::from_value(value, path)
    }

    /// Checks and converts a genome file's JSON value; `path` names it in errors.
    pub fn from_value(value: serde_json::Value, path: &Path) -> Result<Self, GenomeError> {
        let path = path.to_path_buf();
        match value.get("format") {
            Some(serde_json::Value::String(s)) if s == GENOME_FORMAT => {}
            other => {
                return Err(GenomeError::Foreign {
                    path,
                    found: other.map_or("no \"format\" key".into(), |v| v.to_string()),
                })
            }
        }
        match value.get("version") {
            Some(v) if v.as_u64() == Some(GENOME_VERSION as u64) => {}
            other => {
                return Err(GenomeError::Version {
                    path,
                    found: other.map_or("(none)".into(), |v| v.to_string()),
                })
            }
        }
        let file: GenomeFile = serde_json::from_value(value.clone()).map_err(|e| {
            let good = serde_json::to_value(Genome::zeros(Shape::new(0).expect("valid")).file())
                .expect("a genome always serializes");
            let ok =
                |v: &serde_json::Value| serde_json::from_value::<GenomeFile>(v.clone()).is_ok();
            GenomeError::Invalid {
                path: path.clone(),
                message: match bad_field(&good, &value, &ok) {
                    Some(field) => format!("field `{field}`: {e}"),
                    None => e.to_string(),
                },
            }
        })?;
        let invalid = |message: String| GenomeError::Invalid {
            path: path.clone(),
            message,
        };
        let shape = file.shape;
        shape.validate().map_err(|e| invalid(e.to_string()))?;
        let n = shape.neurons();
        if file.weights.len() != shape.rows() || file.biases.len() != shape.rows() {
            return Err(invalid(format!(
                "{} weight rows and {} biases, the shape ({shape}) needs {} of each",
                file.weights.len(),
                file.biases.len(),
                shape.rows()
            )));
        }
        let mut genes = Vec::with_capacity(shape.genes());
        for (r, (row, &bias)) in file.weights.iter().zip(&file.biases).enumerate() {
            if row.len() != n {
                return Err(invalid(format!(
                    "weight row {r} has {} values, the shape ({shape}) needs {n}",
                    row.len()
                )));
            }
            for (c, &v) in row.iter().chain(std::iter::once(&bias)).enumerate() {
                let g = v as f32;
                if !g.is_finite() {
                    let at = if c < n {
                        format!("weights[{r}][{c}]")
                    } else {
                        format!("biases[{r}]")
                    };
                    return Err(invalid(format!(
                        "{at} is {v}: genes must be finite f32 numbers (|x| <= 3.4e38)"
                    )));
                }
                genes.push(g);
            }
        }
        Ok(Self {
            shape,
            genes,
            provenance: file.provenance,
        })
    }

    /// Reads a genome file.
    pub fn load(path: &Path) -> Result<Self, GenomeError> {
        let limit = max_genome_file_bytes();
        let bytes = read_bounded(path, limit).map_err(|e| match e {
            BoundedReadError::Io(source) => GenomeError::Read {
                path: path.to_path_buf(),
                source,
            },
            BoundedReadError::TooLarge { limit } => GenomeError::TooLarge {
                path: path.to_path_buf(),
                found: std::fs::metadata(path).map_or(limit + 1, |m| m.len()),
                limit,
            },
        })?;
        let text = String::from_utf8(bytes).map_err(|e| GenomeError::NotText {
            path: path.to_path_buf(),
            what: if e.as_bytes().starts_with(&[0x1f, 0x8b]) {
                "gzip-compressed (a replay, .json.gz?)"
            } else {
                "a binary file"
            },
        })?;
        Self::from_json(&text, path)
    }

    /// Reads a genome file that must have `expected` shape.
    pub fn load_with_shape(path: &Path, expected: Shape) -> Result<Self, GenomeError> {
        let genome = Self::load(path)?;
        if genome.shape != expected {
            return Err(GenomeError::WrongShape {
                path: path.to_path_buf(),
                expected,
                found: genome.shape,
            });
        }
        Ok(genome)
    }

    /// Writes the file atomically: the old file stays intact if anything fails.
    pub fn save(&self, path: &Path) -> Result<(), GenomeError> {
        atomic_write(path, self.to_json().as_bytes()).map_err(|source| GenomeError::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random(shape: Shape, seed: u64) -> Genome {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        // Raw bit patterns of finite floats: the hardest values to round-trip.
        let genes = (0..shape.genes())
            .map(|_| loop {
                let g = f32::from_bits(rng.random::<u32>());
                if g.is_finite() {
                    break g;
                }
            })
            .collect();
        let mut g = Genome::from_genes(shape, genes).unwrap();
        g.provenance = Provenance {
            run_seed: Some(seed),
            generation: Some(40),
            ranking: Some("swiss".into()),
            rank: Some(0),
        };
        g
    }

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sos-genome-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn a_compressed_or_binary_file_is_named_for_what_it_is() {
        let dir = std::env::temp_dir().join(format!("genome-kinds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes, what) in [
            (
                "game.json.gz",
                vec![0x1f, 0x8b, 8, 0, 0xff, 0xfe],
                "gzip-compressed",
            ),
            ("weights.bin", vec![0, 0xff, 0xfe, 0x80], "a binary file"),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            let e = Genome::load(&path).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains(name), "{e}");
            assert!(
                e.contains("champion.json"),
                "says what a genome file is: {e}"
            );
        }
        let e = Genome::load(&dir.join("missing.json")).unwrap_err();
        assert!(
            matches!(&e, GenomeError::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_is_bit_exact() {
        for (h, seed) in [(0, 1), (6, 2), (64, 3)] {
            let g = random(Shape::new(h).unwrap(), seed);
            let p = tmp(&format!("rt{h}.json"));
            g.save(&p).unwrap();
            let back = Genome::load(&p).unwrap();
            assert_eq!(back.shape, g.shape);
            assert_eq!(back.provenance, g.provenance);
            let bits = |g: &Genome| g.genes.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&back), bits(&g));
        }
    }

    #[test]
    fn wrong_shape_is_a_clear_error() {
        let g = random(Shape::new(4).unwrap(), 9);
        let p = tmp("shape4.json");
        g.save(&p).unwrap();
        let err = Genome::load_with_shape(&p, Shape::new(6).unwrap()).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, GenomeError::WrongShape { .. }), "{msg}");
        assert!(
            msg.contains("4 hidden") && msg.contains("6 hidden"),
            "{msg}"
        );
    }

    #[test]
    fn damaged_foreign_and_inconsistent_files_are_rejected() {
        let g = random(Shape::new(2).unwrap(), 5);
        let text = g.to_json();
        let path = Path::new("x.json");
        // Truncated.
        let e = Genome::from_json(&text[..text.len() / 2], path).unwrap_err();
        assert!(matches!(e, GenomeError::Damaged { .. }), "{e}");
        // Someone else's JSON.
        let e = Genome::from_json(r#"{"name": "policy", "layers": [1, 2]}"#, path).unwrap_err();
        assert!(matches!(e, GenomeError::Foreign { .. }), "{e}");
        assert!(e.to_string().contains("sos-evolve-genome"));
        // A future version.
        let e =
            Genome::from_json(&text.replace("\"version\": 1", "\"version\": 7"), path).unwrap_err();
        assert!(matches!(e, GenomeError::Version { .. }), "{e}");
        // Shape says 3 hidden, rows are for 2.
        let e =
            Genome::from_json(&text.replace("\"hidden\": 2", "\"hidden\": 3"), path).unwrap_err();
        assert!(matches!(e, GenomeError::Invalid { .. }), "{e}");
        // A row too short.
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["weights"][1].as_array_mut().unwrap().pop();
        let e = Genome::from_json(&v.to_string(), path).unwrap_err();
        assert!(e.to_string().contains("weight row 1"), "{e}");
        // A value too large for f32.
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["biases"][0] = serde_json::json!(1e300);
        let e = Genome::from_json(&v.to_string(), path).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        // Missing file.
        let e = Genome::load(Path::new("/nonexistent/dir/g.json")).unwrap_err();
        assert!(matches!(e, GenomeError::Read { .. }), "{e}");
    }

    #[test]
    fn failed_save_keeps_the_old_file() {
        let g = random(Shape::new(1).unwrap(), 11);
        let p = tmp("keep.json");
        g.save(&p).unwrap();
        let before = std::fs::read(&p).unwrap();
        // Saving into a missing folder fails and touches nothing.
        assert!(g.save(&tmp("no/such/dir.json")).is_err());
        assert_eq!(std::fs::read(&p).unwrap(), before);
    }
}
