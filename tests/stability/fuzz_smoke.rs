//! The fuzz targets on stable Rust: the bodies of `fuzz/fuzz_targets/`
//! ([`super::targets`]) run on seeded inputs, 2 000 per target (mutations
//! of valid scene and HP-GL texts, and random bytes), and on every input
//! kept in `fuzz/regressions/<target>/` (what the fuzzers found). A body
//! panics exactly when it finds a bug, so these tests fail then.

use super::check::Rng;
use super::targets;
use std::path::{Path, PathBuf};

/// Seeded inputs per target.
const RUNS: usize = 2_000;

/// Words a mutation may insert: the scene language's and HP-GL's tokens
/// and hard numbers.
const WORDS: [&str; 40] = [
    "{",
    "}",
    "\"",
    ";",
    ",",
    " ",
    "\n",
    "#",
    "box",
    "sphere",
    "cylinder",
    "cone",
    "hull",
    "polyhedron",
    "group",
    "repeat",
    "grid",
    "use",
    "define",
    "camera",
    "light",
    "ground",
    "eye",
    "look_at",
    "size",
    "radius",
    "detail",
    "count",
    "step",
    "rotate",
    "about",
    "scale",
    "0",
    "-1",
    "1e308",
    "1e-320",
    "1e12",
    "999999999",
    "PD",
    "SC",
];

/// Mutates `seed` with one to four random edits.
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + rng.next_u64() % 4 {
        let at = |rng: &mut Rng, v: &Vec<u8>| (rng.next_u64() % (v.len() as u64 + 1)) as usize;
        match rng.next_u64() % 6 {
            0 if !v.is_empty() => {
                let i = at(rng, &v).min(v.len() - 1);
                v[i] = rng.next_u64() as u8;
            }
            1 => {
                let (a, b) = (at(rng, &v), at(rng, &v));
                v.drain(a.min(b)..a.max(b).min(a.min(b) + 40));
            }
            2 => {
                let (a, b) = (at(rng, &v), at(rng, &v));
                let piece: Vec<u8> = v[a.min(b)..a.max(b).min(a.min(b) + 80)].to_vec();
                let i = at(rng, &v);
                v.splice(i..i, piece);
            }
            3 => {
                let i = at(rng, &v);
                v.truncate(i);
            }
            _ => {
                let w = WORDS[(rng.next_u64() % WORDS.len() as u64) as usize];
                let i = at(rng, &v);
                v.splice(i..i, w.bytes().chain([b' ']));
            }
        }
    }
    v
}

fn random_bytes(rng: &mut Rng, max: usize, alphabet: Option<&[u8]>) -> Vec<u8> {
    let n = (rng.next_u64() % (max as u64 + 1)) as usize;
    (0..n)
        .map(|_| match alphabet {
            Some(a) => a[(rng.next_u64() % a.len() as u64) as usize],
            None => rng.next_u64() as u8,
        })
        .collect()
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The kept inputs of `fuzz/regressions/<target>/` (every file but
/// `README.md`), sorted by name.
fn regressions(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = root().join("fuzz/regressions").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut out: Vec<(PathBuf, Vec<u8>)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, bytes)
        })
        .collect();
    out.sort();
    out
}

/// Runs `body` on every regression input of `target`, naming the file on
/// failure.
fn run_regressions(target: &str, body: fn(&[u8])) -> usize {
    let inputs = regressions(target);
    for (path, bytes) in &inputs {
        let r = std::panic::catch_unwind(|| body(bytes));
        assert!(r.is_ok(), "regression input {} fails again", path.display());
    }
    inputs.len()
}

/// Seed texts of the scene language: the stability scenes and the
/// language fixtures that exist.
fn scene_seeds() -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = super::SCENES
        .iter()
        .map(|(_, t)| t.as_bytes().to_vec())
        .collect();
    for f in ["primitives", "generators", "transforms", "polyhedron_hull"] {
        if let Ok(t) = std::fs::read(root().join("fixtures/lang").join(format!("{f}.scene"))) {
            seeds.push(t);
        }
    }
    seeds
}

#[test]
fn scene_parser_on_seeded_mutations_and_regressions() {
    let seeds = scene_seeds();
    let mut rng = Rng(0xF022_0001);
    for i in 0..RUNS {
        let input = if i % 10 == 9 {
            random_bytes(&mut rng, 200, None)
        } else {
            mutate(&seeds[i % seeds.len()], &mut rng)
        };
        targets::scene_parser(&input);
    }
    let n = run_regressions("scene_parser", targets::scene_parser);
    eprintln!("scene_parser: {RUNS} seeded inputs, {n} regression inputs");
}

#[test]
fn hpgl_reader_on_seeded_mutations_and_regressions() {
    let mut seeds: Vec<Vec<u8>> = vec![
        b"IN;SP1;PU0,0;PD100,100,200,0,0,0;PU;SP2;PA500,500;PD;PR10,10,-10,10;PU;SP0;".to_vec(),
        b"IN;IP0,0,4000,4000;SC0,100,0,100;SP1;PD10,10,90,90;LBhello\x03DT@;LBx@PU;SP0;".to_vec(),
    ];
    if let Ok(entries) = std::fs::read_dir(root().join("fixtures/golden/plot")) {
        for p in entries.filter_map(|e| e.ok().map(|e| e.path())) {
            if p.extension().is_some_and(|x| x == "hpgl") {
                seeds.extend(std::fs::read(&p).ok());
            }
        }
    }
    let alphabet = b"INSPUDARLBTCFIVDT0123456789+-.,; \n\x03@";
    let mut rng = Rng(0xF022_0002);
    for i in 0..RUNS {
        let input = match i % 3 {
            0 => random_bytes(&mut rng, 120, Some(alphabet)),
            1 => random_bytes(&mut rng, 120, None),
            _ => mutate(&seeds[i % seeds.len()], &mut rng),
        };
        targets::hpgl_reader(&input);
    }
    let n = run_regressions("hpgl_reader", targets::hpgl_reader);
    eprintln!("hpgl_reader: {RUNS} seeded inputs, {n} regression inputs");
}

#[test]
fn random_scene_on_seeded_bytes_and_regressions() {
    let mut rng = Rng(0xF022_0003);
    let mut resolved = 0;
    for _ in 0..RUNS {
        let input = random_bytes(&mut rng, 64, None);
        let text = targets::random_scene_text(&input);
        if halftone::resolve(
            &halftone::parse_str(&text, Path::new("r.scene")).unwrap(),
            &Default::default(),
        )
        .is_ok()
        {
            resolved += 1;
        }
        targets::random_scene(&input);
    }
    let n = run_regressions("random_scene", targets::random_scene);
    eprintln!("random_scene: {RUNS} seeded inputs ({resolved} resolved and rendered), {n} regression inputs");
    // The generator mostly makes valid scenes; otherwise the target would
    // test nothing.
    assert!(resolved * 2 > RUNS, "{resolved} of {RUNS}");
}
