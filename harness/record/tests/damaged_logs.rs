//! Issue 15: a damaged MCAP log is reported as damage, never a panic or an
//! allocation from an impossible length: cut at every chunk boundary and
//! inside records, and with bytes flipped at a few hundred seeded positions,
//! the reader gives back a consistent part of the run (`Ok` with a
//! [`Damage`] report) or says the log is unreadable.

mod common;

use std::time::Instant;

use common::*;
use grasp_record::*;

/// A small run: the door handle's five cases (three chunks), with a simulated pose check and rollout.
/// Solved once for all the tests of this file; the wall-clock figures fixed.
fn small_run() -> RunRecord {
    static RUN: std::sync::OnceLock<RunRecord> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let (scenario, results) = solve("door_handle.toml");
        let mut record = with_simulation(RunRecord::from_results(&scenario, &results), 50);
        // the same bytes on every run, so the seeded positions hit the same records
        record.created_unix_ms = 1_700_000_000_000;
        record.cases.iter_mut().flat_map(|c| &mut c.poses).for_each(|p| p.solution.solve_us = 12.5);
        record
    })
    .clone()
}

/// The record as the reader gives it back (the scenario lists the cases' counts).
fn expected(record: &RunRecord) -> RunRecord {
    let mut e = record.clone();
    e.scenario.cases = e.case_infos();
    e
}

/// `(case index, pose index)` of every pose, in log order.
fn pose_keys(record: &RunRecord, ids: &[String]) -> Vec<(usize, usize)> {
    record
        .cases
        .iter()
        .flat_map(|c| {
            let ci = ids.iter().position(|id| *id == c.id).unwrap();
            c.poses.iter().map(move |p| (ci, p.index))
        })
        .collect()
}

/// Everything read is what was written (solve times aside: they come from the
/// wall-clock metadata, which has no CRC of its own); with `prefix`, the poses
/// read are the first ones written.
fn assert_consistent(written: &RunRecord, got: &RunRecord, prefix: bool, what: &str) {
    assert_eq!(got.scenario, written.scenario, "{what}: the scenario");
    for c in &got.cases {
        let o = written.cases.iter().find(|o| o.id == c.id).unwrap_or_else(|| panic!("{what}: case {}", c.id));
        assert_eq!((c.variant, &c.task, &c.params, &c.global), (o.variant, &o.task, &o.params, &o.global), "{what}");
        for p in &c.poses {
            let q = o.poses.iter().find(|q| q.index == p.index).unwrap_or_else(|| panic!("{what}: pose {}", p.index));
            let (mut p, mut q) = (p.clone(), q.clone());
            p.solution.solve_us = 0.0;
            q.solution.solve_us = 0.0;
            assert_eq!(p, q, "{what}: case {} pose {}", c.id, p.index);
        }
        if let Some(sim) = &c.simulation {
            let osim = o.simulation.as_ref().unwrap_or_else(|| panic!("{what}: a simulation of {}", c.id));
            assert_eq!((&sim.status, &sim.details), (&osim.status, &osim.details), "{what}");
            assert_eq!(sim.checks.len(), osim.checks.len(), "{what}");
            for (k, ok) in sim.checks.iter().zip(&osim.checks) {
                assert!(k.steps.iter().all(|s| ok.steps.contains(s)), "{what}: simulated steps");
                if prefix {
                    assert_eq!(k.steps[..], ok.steps[..k.steps.len()], "{what}: simulated steps are a prefix");
                }
                if k.verdict.is_some() {
                    assert_eq!(k.verdict, ok.verdict, "{what}");
                }
            }
        }
    }
    if prefix {
        let ids: Vec<String> = written.cases.iter().map(|c| c.id.clone()).collect();
        let (all, read) = (pose_keys(written, &ids), pose_keys(got, &ids));
        assert_eq!(read[..], all[..read.len()], "{what}: the poses read are the first ones written");
    }
}

/// Reads `bytes`: `Ok` with damage (checked consistent) or `Unreadable`; returns the poses read.
fn read_damaged(bytes: &[u8], written: &RunRecord, prefix: bool, what: &str) -> usize {
    match read_mcap(bytes) {
        Ok(outcome) => {
            assert!(outcome.damage.is_some(), "{what}: the damage is reported");
            assert_consistent(written, &outcome.record, prefix, what);
            outcome.record.cases.iter().map(|c| c.poses.len()).sum()
        }
        Err(RecordError::Unreadable { .. }) => 0,
        Err(RecordError::TooShort { bytes: n, .. }) if n < 8 && n == bytes.len() => 0,
        Err(e) => panic!("{what}: {e}"),
    }
}

/// Offsets of the top-level records (after the magic) and of the end magic.
fn record_offsets(bytes: &[u8]) -> Vec<(u8, usize, usize)> {
    let mut out = Vec::new();
    let mut off = 8;
    while off + 9 <= bytes.len() - 8 {
        let len = u64::from_le_bytes(bytes[off + 1..off + 9].try_into().unwrap()) as usize;
        out.push((bytes[off], off, 9 + len));
        off += 9 + len;
    }
    out
}

/// Issue 15: one flipped byte in a chunk header (its uncompressed size) made
/// the reader allocate 4e18 bytes and abort.
#[test]
fn a_chunk_size_from_a_flipped_byte_is_damage_not_an_allocation() {
    let record = small_run();
    let bytes = to_mcap_bytes(&record).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(summary.chunk_indexes.len() >= 2, "{} chunks", summary.chunk_indexes.len());
    let ci = &summary.chunk_indexes[1];
    // chunk record: opcode, length, then start, end, uncompressed_size
    let size_at = ci.chunk_start_offset as usize + 9 + 16;
    for (what, value) in [
        ("4e18", 4_000_000_000_000_000_000u64),
        ("above 1 GiB", (1 << 30) + 1),
        ("above 1000x", ci.compressed_size * 1000 + 1),
        ("a little too large", ci.uncompressed_size + 1),
        ("too small", ci.uncompressed_size - 1),
    ] {
        let mut bad = bytes.clone();
        bad[size_at..size_at + 8].copy_from_slice(&value.to_le_bytes());
        let outcome = read_mcap(&bad).unwrap();
        let damage = outcome.damage.as_ref().expect("damage");
        assert_eq!(damage.offset, Some(ci.chunk_start_offset), "{what}: {damage}");
        assert!(damage.errors.iter().any(|e| e.contains("chunk")), "{what}: {damage}");
        // the chunks after it are read: the wall-clock metadata (after every chunk) is there
        assert!(damage.missing.iter().all(|m| !m.contains("wall_clock")), "{what}: {damage}");
        assert_consistent(&expected(&record), &outcome.record, false, what);
        let got: usize = outcome.record.cases.iter().map(|c| c.poses.len()).sum();
        assert!(got > 0 && got < record.cases.iter().map(|c| c.poses.len()).sum(), "{what}: {got} poses");
    }
    // a record length past the end of the file
    let mut bad = bytes.clone();
    let at = ci.chunk_start_offset as usize + 1;
    bad[at..at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    let damage = read_mcap(&bad).unwrap().damage.unwrap();
    assert_eq!(damage.offset, Some(ci.chunk_start_offset), "{damage}");
}

#[test]
fn an_unreadable_or_non_mcap_file_names_its_path() {
    let dir = std::env::temp_dir().join(format!("grasp-record-damaged-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let not_mcap = dir.join("notes.txt");
    std::fs::write(&not_mcap, "not an mcap file at all").unwrap();
    let err = read_run(&not_mcap).unwrap_err();
    assert!(matches!(err, RecordError::NotMcap { .. }), "{err}");
    assert_eq!(err.to_string(), format!("{}: not an MCAP file", not_mcap.display()));
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &to_mcap_bytes(&small_run()).unwrap()[..40]).unwrap();
    let err = read_run(&cut).unwrap_err();
    assert!(matches!(err, RecordError::Unreadable { .. }), "{err}");
    assert!(err.to_string().starts_with(&format!("{}: unreadable log: ", cut.display())), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_log_cut_at_every_chunk_boundary_and_inside_records_reads_a_prefix() {
    let record = small_run();
    let written = expected(&record);
    let bytes = to_mcap_bytes(&record).unwrap();
    let started = Instant::now();
    let mut cuts = vec![0, 4, 8, 9, 12];
    for (_, off, len) in record_offsets(&bytes) {
        cuts.extend([off, off + 1, off + 5, off + 9, off + 9 + 30, off + len / 2, off + len - 1]);
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    for ci in &summary.chunk_indexes {
        let (s, l) = (ci.chunk_start_offset as usize, ci.chunk_length as usize);
        cuts.extend([s, s + l, s + l / 3, s + 2 * l / 3]);
    }
    cuts.extend([bytes.len() - 8, bytes.len() - 1]);
    cuts.retain(|c| *c < bytes.len());
    cuts.sort_unstable();
    cuts.dedup();
    let mut last = 0;
    let mut ok = 0;
    for &cut in &cuts {
        let got = read_damaged(&bytes[..cut], &written, true, &format!("cut at {cut} of {}", bytes.len()));
        assert!(got >= last, "cut at {cut}: a longer file gives back at least as much ({got} < {last})");
        last = got;
        ok += usize::from(got > 0);
    }
    assert!(ok > cuts.len() / 2, "{ok} of {} cuts read poses", cuts.len());
    eprintln!("{} cuts of a {}-byte log read in {:?}", cuts.len(), bytes.len(), started.elapsed());
}

/// xorshift64*: a tiny deterministic PRNG.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

#[test]
fn bytes_flipped_at_seeded_positions_are_damage_or_unreadable() {
    let record = small_run();
    let written = expected(&record);
    let bytes = to_mcap_bytes(&record).unwrap();
    let started = Instant::now();
    let mut rng = Rng(0x15_15_15_15);
    // random positions, and the record headers and chunk headers, where lengths are
    let mut positions: Vec<usize> = (0..250).map(|_| (rng.next() % bytes.len() as u64) as usize).collect();
    for (op, off, _) in record_offsets(&bytes) {
        let header = if op == mcap::records::op::CHUNK { 9 + 40 } else { 9 };
        positions.extend((0..4).map(|_| off + (rng.next() % header) as usize));
    }
    positions.extend(0..8);
    positions.extend(bytes.len() - 8..bytes.len());
    let (mut unreadable, mut partial) = (0, 0);
    for &at in &positions {
        let mut bad = bytes.clone();
        bad[at] ^= (rng.next() % 255 + 1) as u8;
        let what = format!("byte {at} of {} flipped", bytes.len());
        match read_damaged(&bad, &written, false, &what) {
            0 => unreadable += 1,
            _ => partial += 1,
        }
    }
    let elapsed = started.elapsed();
    eprintln!("{} flips: {partial} read with damage, {unreadable} unreadable, in {elapsed:?}", positions.len());
    assert!(partial > positions.len() / 2, "{partial} of {}", positions.len());
}
